//! Numerical kernels shared by the interpreter and emitted code: the
//! language's `^` and `sign`, the guarded functions of the Jacobian, truth
//! values, and the interpolation of tables (their values, derivatives,
//! switching function and the slopes of the monotone cubic).
//!
//! Constant evaluation (`graph::expr`), the IR's folding and the tape
//! call these functions, and the code generator pastes this file
//! verbatim into emitted Rust (as `runtime::kernels`), so emitted code
//! computes bit for bit what the interpreter computes. Like all of
//! `runtime/`, this file uses only `std` (see the module's doc).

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

/// `max(a, b)` in the frozen mode of its switching function `a - b`: `a`
/// for mode `+1`, `b` for `-1`, the true value for 0 (where both agree on
/// the surface). Frozen, the law is smooth between events, as an `if` is.
pub fn max_in(mode: i8, a: f64, b: f64) -> f64 {
    match mode {
        1 => a,
        -1 => b,
        _ => a.max(b),
    }
}

/// `min(a, b)` in the frozen mode of `a - b` (see [`max_in`]).
pub fn min_in(mode: i8, a: f64, b: f64) -> f64 {
    match mode {
        1 => b,
        -1 => a,
        _ => a.min(b),
    }
}

/// `abs(a)` in the frozen mode of `a` (see [`max_in`]).
pub fn abs_in(mode: i8, a: f64) -> f64 {
    match mode {
        1 => a,
        -1 => -a,
        _ => a.abs(),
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

/// The segment of a table at `u`: `Ok(k)` when `x[k] <= u < x[k + 1]`
/// (and for a NaN `u`, `Ok(0)`, so that the NaN propagates), `Err(0)`
/// below the first breakpoint, `Err(n - 1)` at or above the last one.
/// `x` is strictly increasing with at least two entries.
fn table_segment(x: &[f64], u: f64) -> Result<usize, usize> {
    let n = x.len();
    let count = x.partition_point(|&b| b <= u);
    if count == n {
        Err(n - 1)
    } else if count == 0 && u < x[0] {
        Err(0)
    } else {
        Ok(count.max(1) - 1)
    }
}

/// A table's value (`order` 0) or its derivative of order 1 to 3 at `u`:
/// linear between the points when `slopes` is empty, else the cubic
/// Hermite polynomial with `slopes[k]` the derivative at `x[k]`. Outside
/// `[x[0], x[n-1]]` the end values are held (the derivatives are 0). Each
/// segment is right-closed at its start: at a breakpoint the table is
/// exactly `y[k]` and its derivative is the segment's to the right.
pub fn table(x: &[f64], y: &[f64], slopes: &[f64], u: f64, order: u8) -> f64 {
    let k = match table_segment(x, u) {
        Ok(k) => k,
        Err(end) => return if order == 0 { y[end] } else { 0.0 },
    };
    let h = x[k + 1] - x[k];
    let s = (u - x[k]) / h;
    if slopes.is_empty() {
        return match order {
            0 => y[k] + (y[k + 1] - y[k]) * s,
            1 => (y[k + 1] - y[k]) / h,
            _ => 0.0,
        };
    }
    let (y0, y1) = (y[k], y[k + 1]);
    let (m0, m1) = (h * slopes[k], h * slopes[k + 1]);
    // The Hermite basis h00, h10, h01, h11 in s, and its derivatives in s.
    let r = 1.0 - s;
    let (b00, b10, b01, b11, scale) = match order {
        0 => (
            (1.0 + 2.0 * s) * r * r,
            s * r * r,
            s * s * (3.0 - 2.0 * s),
            s * s * (s - 1.0),
            1.0,
        ),
        1 => (
            6.0 * s * (s - 1.0),
            (3.0 * s - 4.0) * s + 1.0,
            6.0 * s * (1.0 - s),
            (3.0 * s - 2.0) * s,
            h,
        ),
        2 => (
            12.0 * s - 6.0,
            6.0 * s - 4.0,
            6.0 - 12.0 * s,
            6.0 * s - 2.0,
            h * h,
        ),
        3 => (12.0, 6.0, -12.0, 6.0, h * h * h),
        _ => return 0.0,
    };
    (b00 * y0 + b10 * m0 + b01 * y1 + b11 * m1) / scale
}

/// A switching function of a table at `u` whose sign changes at every
/// breakpoint and nowhere else: `(u - x[k]) (x[k+1] - u) / (x[k+1] - x[k])`
/// on segment `k`, with the sign `(-1)^k`; `u - x[0]` below the table and
/// `(-1)^(n-1) (u - x[n-1])` above it. Continuous, with slope of
/// magnitude 1 at each breakpoint, so a crossing is located like `u = x[k]`.
pub fn table_switch(x: &[f64], u: f64) -> f64 {
    let n = x.len();
    match table_segment(x, u) {
        Err(0) => u - x[0],
        Err(_) => {
            let g = u - x[n - 1];
            if (n - 1).is_multiple_of(2) {
                g
            } else {
                -g
            }
        }
        Ok(k) => {
            let g = (u - x[k]) * (x[k + 1] - u) / (x[k + 1] - x[k]);
            if k.is_multiple_of(2) {
                g
            } else {
                -g
            }
        }
    }
}

/// The slopes at the points of the monotone piecewise cubic through
/// `(x, y)` (Fritsch and Carlson's conditions, with Fritsch and Butland's
/// weighted harmonic mean at interior points and the shape-preserving
/// three-point formula at the ends, as MATLAB's `pchip` and SciPy's
/// `PchipInterpolator`): zero at a local extremum, so the curve never
/// overshoots the data; two points give the straight line.
pub fn monotone_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = (0..n - 1).map(|k| x[k + 1] - x[k]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![delta[0], delta[0]];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (delta[k - 1], delta[k]);
        if a == 0.0 || b == 0.0 || (a > 0.0) != (b > 0.0) {
            d[k] = 0.0;
        } else {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

/// The slope at an end of a monotone cubic: the three-point estimate,
/// set to 0 if its sign differs from the end segment's, and capped at
/// three times that segment's slope where the data turn.
fn end_slope(h0: f64, h1: f64, delta0: f64, delta1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * delta0 - h0 * delta1) / (h0 + h1);
    let sign = |v: f64| {
        if v > 0.0 {
            1
        } else if v < 0.0 {
            -1
        } else {
            0
        }
    };
    if sign(d) != sign(delta0) {
        0.0
    } else if sign(delta0) != sign(delta1) && d.abs() > 3.0 * delta0.abs() {
        3.0 * delta0
    } else {
        d
    }
}
