//! Numerical kernels shared by the interpreter and emitted code: the
//! language's `^` and `sign`, the guarded functions of the Jacobian, truth
//! values, and the small dense LU and Newton constants of algebraic loops.
//!
//! Constant evaluation (`graph::expr`), the IR's folding and the tape
//! call these functions, and the code generator pastes this file
//! verbatim into emitted Rust (as `mod kernels`), so emitted code computes
//! bit for bit what the interpreter computes. This file must therefore use
//! only `std`: no external crate, no `crate::` or `super::` path, no
//! `unsafe`, no test module.

/// Most Newton iterations for a nonlinear algebraic loop.
pub const MAX_NEWTON_ITERATIONS: usize = 50;
/// Newton stops when the step is this small relative to the unknowns (max norm).
pub const NEWTON_TOLERANCE: f64 = 1e-12;
/// The most halvings of a Newton step in the line search of a loop solve.
pub const LINE_SEARCH_HALVINGS: usize = 10;

/// `a^b`, with integer exponents by repeated multiplication (exact and fast).
pub fn pow(a: f64, b: f64) -> f64 {
    if b == 2.0 {
        a * a
    } else if b == 3.0 {
        a * a * a
    } else if b == 1.0 {
        a
    } else if b == 0.5 {
        a.sqrt()
    } else if b.fract() == 0.0 && b.abs() <= 64.0 {
        a.powi(b as i32)
    } else {
        a.powf(b)
    }
}

/// `sign(x)` with `sign(0) = 0` (Rust's `f64::signum(0.0)` is 1) and
/// `sign(NaN) = NaN`.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x == 0.0 {
        0.0
    } else {
        f64::NAN
    }
}

/// 1 for true, 0 for false.
pub fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// `ssqrt(x, x_tr) = x / (x^2 + x_tr^2)^(1/4)`: the signed square root,
/// linear near zero.
pub fn ssqrt(x: f64, x_tr: f64) -> f64 {
    x / (x * x + x_tr * x_tr).sqrt().sqrt()
}

/// `1/x`, or 0 where that is not finite.
pub fn safe_recip(x: f64) -> f64 {
    let r = 1.0 / x;
    if r.is_finite() {
        r
    } else {
        0.0
    }
}

/// `x` if finite, else 0.
pub fn finite0(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// The largest absolute value, NaN if any value is NaN (0 for none).
pub fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(
        0.0,
        |m: f64, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) },
    )
}

/// In-place LU with partial pivoting of a row-major `k x k` matrix; `false` if singular.
pub fn lu_factor(a: &mut [f64], k: usize, piv: &mut [usize]) -> bool {
    for c in 0..k {
        let mut p = c;
        for i in c + 1..k {
            if a[i * k + c].abs() > a[p * k + c].abs() {
                p = i;
            }
        }
        piv[c] = p;
        if a[p * k + c] == 0.0 || !a[p * k + c].is_finite() {
            return false;
        }
        if p != c {
            for j in 0..k {
                a.swap(c * k + j, p * k + j);
            }
        }
        let d = a[c * k + c];
        for i in c + 1..k {
            let m = a[i * k + c] / d;
            a[i * k + c] = m;
            for j in c + 1..k {
                a[i * k + j] -= m * a[c * k + j];
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the factors of [`lu_factor`].
pub fn lu_solve(a: &[f64], k: usize, piv: &[usize], b: &mut [f64]) {
    for c in 0..k {
        b.swap(c, piv[c]);
    }
    for c in 0..k {
        for i in c + 1..k {
            b[i] -= a[i * k + c] * b[c];
        }
    }
    for c in (0..k).rev() {
        for j in c + 1..k {
            b[c] -= a[c * k + j] * b[j];
        }
        b[c] /= a[c * k + c];
    }
}
