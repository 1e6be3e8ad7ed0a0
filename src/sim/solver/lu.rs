//! Linear algebra for the implicit solvers: dense LU with partial pivoting
//! (real and complex) and a banded real LU with partial pivoting.
//!
//! Every factorisation owns its storage, allocated once by `new`; `factor`
//! and `solve` never allocate. This file must not use any external crate,
//! `crate::` path or `unsafe`: it is pasted verbatim into generated code.

/// Dense real LU factorisation `P A = L U` with partial (row) pivoting.
///
/// Invariant: `a` is row-major `n * n` (`a[i * n + j]` is row `i`, column `j`).
/// Fill it through [`Lu::a_mut`], then call [`Lu::factor`]; after a successful
/// `factor`, `a` holds `L` (unit diagonal, below) and `U` (on and above) and
/// `piv[k]` the row swapped with row `k` at step `k`.
#[derive(Debug, Clone)]
pub struct Lu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl Lu {
    /// Storage for an `n * n` system.
    pub fn new(n: usize) -> Self {
        Lu {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The matrix to factor, row-major `n * n`.
    pub fn a_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factors the matrix in place. `Err(k)` if the pivot of column `k` is zero
    /// or not finite (the matrix is singular to working precision).
    pub fn factor(&mut self) -> Result<(), usize> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return Err(k);
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv = 1.0 / a[k * n + k];
            for i in k + 1..n {
                let m = a[i * n + k] * inv;
                a[i * n + k] = m;
                if m != 0.0 {
                    for j in k + 1..n {
                        a[i * n + j] -= m * a[k * n + j];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place (`b` becomes `x`). Requires a successful `factor`.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        // `factor` swaps whole rows (multipliers included), so all swaps come
        // first, then the unit-lower-triangular solve.
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
        }
        for k in 0..n {
            let bk = b[k];
            if bk != 0.0 {
                for i in k + 1..n {
                    b[i] -= a[i * n + k] * bk;
                }
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s / a[i * n + i];
        }
    }
}

/// Dense complex LU factorisation with partial pivoting, real and imaginary
/// parts stored in separate row-major `n * n` arrays.
///
/// Invariant: same layout and protocol as [`Lu`]: fill `re`/`im` through
/// [`ComplexLu::parts_mut`], then `factor`, then `solve`.
#[derive(Debug, Clone)]
pub struct ComplexLu {
    n: usize,
    re: Vec<f64>,
    im: Vec<f64>,
    piv: Vec<usize>,
}

impl ComplexLu {
    /// Storage for an `n * n` complex system.
    pub fn new(n: usize) -> Self {
        ComplexLu {
            n,
            re: vec![0.0; n * n],
            im: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The real and imaginary parts of the matrix to factor, row-major.
    pub fn parts_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.re, &mut self.im)
    }

    /// Factors in place; `Err(k)` on a zero or non-finite pivot in column `k`.
    pub fn factor(&mut self) -> Result<(), usize> {
        let n = self.n;
        let (re, im) = (&mut self.re, &mut self.im);
        for k in 0..n {
            let mut p = k;
            let mut best = re[k * n + k].abs() + im[k * n + k].abs();
            for i in k + 1..n {
                let v = re[i * n + k].abs() + im[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return Err(k);
            }
            if p != k {
                for j in 0..n {
                    re.swap(k * n + j, p * n + j);
                    im.swap(k * n + j, p * n + j);
                }
            }
            let (pr, pi) = (re[k * n + k], im[k * n + k]);
            let d = pr * pr + pi * pi;
            let (ir, ii) = (pr / d, -pi / d);
            for i in k + 1..n {
                let (ar, ai) = (re[i * n + k], im[i * n + k]);
                let mr = ar * ir - ai * ii;
                let mi = ar * ii + ai * ir;
                re[i * n + k] = mr;
                im[i * n + k] = mi;
                if mr != 0.0 || mi != 0.0 {
                    for j in k + 1..n {
                        let (ur, ui) = (re[k * n + j], im[k * n + j]);
                        re[i * n + j] -= mr * ur - mi * ui;
                        im[i * n + j] -= mr * ui + mi * ur;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place for `b = br + i bi`.
    pub fn solve(&self, br: &mut [f64], bi: &mut [f64]) {
        let n = self.n;
        let (re, im) = (&self.re, &self.im);
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                br.swap(k, p);
                bi.swap(k, p);
            }
        }
        for k in 0..n {
            let (xr, xi) = (br[k], bi[k]);
            if xr != 0.0 || xi != 0.0 {
                for i in k + 1..n {
                    let (mr, mi) = (re[i * n + k], im[i * n + k]);
                    br[i] -= mr * xr - mi * xi;
                    bi[i] -= mr * xi + mi * xr;
                }
            }
        }
        for i in (0..n).rev() {
            let (mut sr, mut si) = (br[i], bi[i]);
            for j in i + 1..n {
                let (ur, ui) = (re[i * n + j], im[i * n + j]);
                sr -= ur * br[j] - ui * bi[j];
                si -= ur * bi[j] + ui * br[j];
            }
            let (pr, pi) = (re[i * n + i], im[i * n + i]);
            let d = pr * pr + pi * pi;
            br[i] = (sr * pr + si * pi) / d;
            bi[i] = (si * pr - sr * pi) / d;
        }
    }
}

/// Banded real LU with partial pivoting for a matrix with `ml` sub- and `mu`
/// super-diagonals.
///
/// Storage invariant: row `i` keeps the columns `i - ml ..= i + ml + mu` (the
/// extra `ml` columns on the right take the fill-in caused by row swaps) at
/// `u[i * w + (j + ml - i)]`, `w = 2 * ml + mu + 1`. Fill the matrix with
/// [`BandLu::clear`] and [`BandLu::set`] (only `-ml <= j - i <= mu` may be
/// set), then `factor`, then `solve`. The multipliers of step `k` are kept in
/// `l[k * ml ..]` unswapped (the solve applies swap `k`, then step `k`).
#[derive(Debug, Clone)]
pub struct BandLu {
    n: usize,
    ml: usize,
    mu: usize,
    w: usize,
    u: Vec<f64>,
    l: Vec<f64>,
    piv: Vec<usize>,
}

impl BandLu {
    /// Storage for an `n * n` matrix of bandwidths `(ml, mu)`.
    pub fn new(n: usize, ml: usize, mu: usize) -> Self {
        let w = 2 * ml + mu + 1;
        BandLu {
            n,
            ml,
            mu,
            w,
            u: vec![0.0; n * w],
            l: vec![0.0; n * ml.max(1)],
            piv: vec![0; n],
        }
    }

    /// Sets every stored entry to zero.
    pub fn clear(&mut self) {
        self.u.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Sets entry `(i, j)`; requires `i - ml <= j <= i + mu`.
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j + self.ml >= i && j <= i + self.mu);
        self.u[i * self.w + (j + self.ml - i)] = v;
    }

    /// Factors in place; `Err(k)` on a zero or non-finite pivot in column `k`.
    pub fn factor(&mut self) -> Result<(), usize> {
        let (n, ml, w) = (self.n, self.ml, self.w);
        let reach = ml + self.mu;
        for k in 0..n {
            let last_row = (k + ml).min(n - 1);
            let last_col = (k + reach).min(n - 1);
            let mut p = k;
            let mut best = self.u[k * w + ml].abs();
            for i in k + 1..=last_row {
                let v = self.u[i * w + (k + ml - i)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return Err(k);
            }
            if p != k {
                for j in k..=last_col {
                    self.u.swap(k * w + (j + ml - k), p * w + (j + ml - p));
                }
            }
            let inv = 1.0 / self.u[k * w + ml];
            for i in k + 1..=last_row {
                let m = self.u[i * w + (k + ml - i)] * inv;
                self.l[k * ml + (i - k - 1)] = m;
                self.u[i * w + (k + ml - i)] = 0.0;
                if m != 0.0 {
                    for j in k + 1..=last_col {
                        self.u[i * w + (j + ml - i)] -= m * self.u[k * w + (j + ml - k)];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place. Requires a successful `factor`.
    pub fn solve(&self, b: &mut [f64]) {
        let (n, ml, w) = (self.n, self.ml, self.w);
        let reach = ml + self.mu;
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            if bk != 0.0 {
                for i in k + 1..=(k + ml).min(n - 1) {
                    b[i] -= self.l[k * ml + (i - k - 1)] * bk;
                }
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..=(i + reach).min(n - 1) {
                s -= self.u[i * w + (j + ml - i)] * b[j];
            }
            b[i] = s / self.u[i * w + ml];
        }
    }
}
