//! Dense and banded LU factorisations with partial pivoting, of real or
//! complex matrices ([`Scalar`]: `f64` and [`Complex`]): the one dense LU
//! of the runtime, for the implicit solvers (the sparse one is in
//! `solver/sparse.rs`) and for Newton's method of algebraic loops.
//!
//! [`DenseLu`] and [`BandLu`] own their storage, allocated once by `new`;
//! [`dense_factor`] and [`dense_solve`] work on storage the caller owns;
//! nothing here allocates when it factors or solves. The complex arithmetic is written out as the
//! textbook formulas (a quotient through the squared modulus), so a real
//! and a complex factorisation of the same matrix make the same choices.
//! Like all of `runtime/`, this file uses only `std`: it is pasted verbatim
//! into generated code.

use std::ops::{Add, Div, Mul, Sub};

/// The numbers a factorisation works on: `f64`, or [`Complex`] for the
/// complex system of Radau5.
pub trait Scalar:
    Copy
    + PartialEq
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// The real number `v`.
    fn real(v: f64) -> Self;
    /// The size of a pivot: `|re| + |im|`.
    fn size(self) -> f64;
    /// `1 / self`.
    fn recip(self) -> Self;
}

impl Scalar for f64 {
    const ZERO: f64 = 0.0;
    fn real(v: f64) -> f64 {
        v
    }
    fn size(self) -> f64 {
        self.abs()
    }
    fn recip(self) -> f64 {
        1.0 / self
    }
}

/// A complex number.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Complex {
    /// The real part.
    pub re: f64,
    /// The imaginary part.
    pub im: f64,
}

impl Complex {
    /// `re + i im`.
    pub fn new(re: f64, im: f64) -> Complex {
        Complex { re, im }
    }
}

impl Add for Complex {
    type Output = Complex;
    fn add(self, b: Complex) -> Complex {
        Complex::new(self.re + b.re, self.im + b.im)
    }
}

impl Sub for Complex {
    type Output = Complex;
    fn sub(self, b: Complex) -> Complex {
        Complex::new(self.re - b.re, self.im - b.im)
    }
}

impl Mul for Complex {
    type Output = Complex;
    fn mul(self, b: Complex) -> Complex {
        Complex::new(
            self.re * b.re - self.im * b.im,
            self.re * b.im + self.im * b.re,
        )
    }
}

impl Div for Complex {
    type Output = Complex;
    fn div(self, b: Complex) -> Complex {
        let d = b.re * b.re + b.im * b.im;
        Complex::new(
            (self.re * b.re + self.im * b.im) / d,
            (self.im * b.re - self.re * b.im) / d,
        )
    }
}

impl Scalar for Complex {
    const ZERO: Complex = Complex { re: 0.0, im: 0.0 };
    fn real(v: f64) -> Complex {
        Complex::new(v, 0.0)
    }
    fn size(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn recip(self) -> Complex {
        let d = self.re * self.re + self.im * self.im;
        Complex::new(self.re / d, -self.im / d)
    }
}

/// Dense LU factorisation `P A = L U` with partial (row) pivoting.
///
/// Invariant: `a` is row-major `n * n` (`a[i * n + j]` is row `i`, column `j`).
/// Fill it through [`DenseLu::a_mut`], then call [`DenseLu::factor`]; after a
/// successful `factor`, `a` holds `L` (unit diagonal, below) and `U` (on and
/// above) and `piv[k]` the row swapped with row `k` at step `k`.
#[derive(Debug, Clone)]
pub struct DenseLu<T: Scalar> {
    n: usize,
    a: Vec<T>,
    piv: Vec<usize>,
}

impl<T: Scalar> DenseLu<T> {
    /// Storage for an `n * n` system.
    pub fn new(n: usize) -> Self {
        DenseLu {
            n,
            a: vec![T::ZERO; n * n],
            piv: vec![0; n],
        }
    }

    /// The matrix to factor, row-major `n * n`.
    pub fn a_mut(&mut self) -> &mut [T] {
        &mut self.a
    }

    /// Factors the matrix in place ([`dense_factor`]). `Err(k)` if the pivot
    /// of column `k` is zero or not finite (the matrix is singular to
    /// working precision).
    pub fn factor(&mut self) -> Result<(), usize> {
        dense_factor(&mut self.a, self.n, &mut self.piv)
    }

    /// Solves `A x = b` in place (`b` becomes `x`). Requires a successful `factor`.
    pub fn solve(&self, b: &mut [T]) {
        dense_solve(&self.a, self.n, &self.piv, b);
    }
}

/// Factors the row-major `n * n` matrix `a` in place, `P A = L U` with
/// partial (row) pivoting: afterwards `a` holds `L` (unit diagonal, below)
/// and `U` (on and above) and `piv[k]` the row swapped with row `k` at step
/// `k`. `Err(k)` if the pivot of column `k` is zero or not finite (the
/// matrix is singular to working precision). The storage is the caller's
/// ([`DenseLu`] owns one; Newton's method of loops and emitted code pass
/// their own), so nothing allocates.
pub fn dense_factor<T: Scalar>(a: &mut [T], n: usize, piv: &mut [usize]) -> Result<(), usize> {
    // Rows as slices, so the loops carry no index arithmetic or bounds
    // checks; the operations and their order are those of the textbook
    // loops (the results are bit for bit the same).
    let a = &mut a[..n * n];
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].size();
        for (i, row) in a.chunks_exact(n).enumerate().skip(k + 1) {
            let v = row[k].size();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if best == 0.0 || !best.is_finite() {
            return Err(k);
        }
        if p != k {
            let (upper, lower) = a.split_at_mut(p * n);
            upper[k * n..(k + 1) * n].swap_with_slice(&mut lower[..n]);
        }
        let (done, below) = a.split_at_mut((k + 1) * n);
        let pivot_row = &done[k * n..];
        let inv = pivot_row[k].recip();
        let right = &pivot_row[k + 1..];
        for row in below.chunks_exact_mut(n) {
            let m = row[k] * inv;
            row[k] = m;
            if m != T::ZERO {
                for (v, &u) in row[k + 1..].iter_mut().zip(right) {
                    *v = *v - m * u;
                }
            }
        }
    }
    Ok(())
}

/// Solves `A x = b` in place (`b` becomes `x`) with the factors of a
/// successful [`dense_factor`] of `a`.
pub fn dense_solve<T: Scalar>(a: &[T], n: usize, piv: &[usize], b: &mut [T]) {
    // `dense_factor` swaps whole rows (multipliers included), so all swaps
    // come first, then the unit-lower-triangular solve. Both solves go row
    // by row: `b[i]` takes the terms of `b[0..i]` (of `b[i+1..n]`) in
    // increasing order, skipping zero `b[k]` in the lower solve, which is
    // the order and the skipping of the column-by-column loops.
    if n == 0 {
        return;
    }
    let a = &a[..n * n];
    let b = &mut b[..n];
    for (k, &p) in piv[..n].iter().enumerate() {
        if p != k {
            b.swap(k, p);
        }
    }
    for (i, row) in a.chunks_exact(n).enumerate() {
        let (known, rest) = b.split_at_mut(i);
        let mut s = rest[0];
        for (&l, &bk) in row[..i].iter().zip(known.iter()) {
            if bk != T::ZERO {
                s = s - l * bk;
            }
        }
        rest[0] = s;
    }
    for (i, row) in a.chunks_exact(n).enumerate().rev() {
        let (head, known) = b.split_at_mut(i + 1);
        let mut s = head[i];
        for (&u, &bj) in row[i + 1..].iter().zip(known.iter()) {
            s = s - u * bj;
        }
        head[i] = s / row[i];
    }
}

/// Banded LU with partial pivoting for a matrix with `ml` sub- and `mu`
/// super-diagonals.
///
/// Storage invariant: row `i` keeps the columns `i - ml ..= i + ml + mu` (the
/// extra `ml` columns on the right take the fill-in caused by row swaps) at
/// `u[i * w + (j + ml - i)]`, `w = 2 * ml + mu + 1`. Fill the matrix with
/// [`BandLu::clear`] and [`BandLu::set`] (only `-ml <= j - i <= mu` may be
/// set), then `factor`, then `solve`. The multipliers of step `k` are kept in
/// `l[k * ml ..]` unswapped (the solve applies swap `k`, then step `k`).
#[derive(Debug, Clone)]
pub struct BandLu<T: Scalar> {
    n: usize,
    ml: usize,
    mu: usize,
    w: usize,
    u: Vec<T>,
    l: Vec<T>,
    piv: Vec<usize>,
}

impl<T: Scalar> BandLu<T> {
    /// Storage for an `n * n` matrix of bandwidths `(ml, mu)`.
    pub fn new(n: usize, ml: usize, mu: usize) -> Self {
        let w = 2 * ml + mu + 1;
        BandLu {
            n,
            ml,
            mu,
            w,
            u: vec![T::ZERO; n * w],
            l: vec![T::ZERO; n * ml.max(1)],
            piv: vec![0; n],
        }
    }

    /// Sets every stored entry to zero.
    pub fn clear(&mut self) {
        self.u.iter_mut().for_each(|v| *v = T::ZERO);
    }

    /// Sets entry `(i, j)`; requires `i - ml <= j <= i + mu`.
    pub fn set(&mut self, i: usize, j: usize, v: T) {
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
            let mut best = self.u[k * w + ml].size();
            for i in k + 1..=last_row {
                let v = self.u[i * w + (k + ml - i)].size();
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
            let inv = self.u[k * w + ml].recip();
            for i in k + 1..=last_row {
                let m = self.u[i * w + (k + ml - i)] * inv;
                self.l[k * ml + (i - k - 1)] = m;
                self.u[i * w + (k + ml - i)] = T::ZERO;
                if m != T::ZERO {
                    for j in k + 1..=last_col {
                        let at = i * w + (j + ml - i);
                        self.u[at] = self.u[at] - m * self.u[k * w + (j + ml - k)];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place. Requires a successful `factor`.
    pub fn solve(&self, b: &mut [T]) {
        let (n, ml, w) = (self.n, self.ml, self.w);
        let reach = ml + self.mu;
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            if bk != T::ZERO {
                for i in k + 1..=(k + ml).min(n - 1) {
                    b[i] = b[i] - self.l[k * ml + (i - k - 1)] * bk;
                }
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..=(i + reach).min(n - 1) {
                s = s - self.u[i * w + (j + ml - i)] * b[j];
            }
            b[i] = s / self.u[i * w + ml];
        }
    }
}
