//! Oracles the accuracy suites share: a fixed-step integration written
//! apart from bgc's solvers, and the error of a column against a
//! reference as a fraction of the reference's range.
#![allow(dead_code)] // each suite uses its own part

/// The largest difference of `a` from `b`, as a fraction of `b`'s range.
pub fn off_by(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (lo, hi) = b
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
    let worst = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    worst / (hi - lo)
}

/// The solution of the scalar equation `x' = rate(t, x)` from `x0` at
/// `times[0]`, at each of `times` (increasing), by the classical
/// fourth-order Runge-Kutta method with steps of at most `h` (the last
/// before each time shortened to land on it).
pub fn rk4(rate: impl Fn(f64, f64) -> f64, x0: f64, times: &[f64], h: f64) -> Vec<f64> {
    let (mut t, mut x) = (times[0], x0);
    let mut out = Vec::with_capacity(times.len());
    for &target in times {
        while t < target - 1e-9 * h {
            let step = h.min(target - t);
            let k1 = rate(t, x);
            let k2 = rate(t + step / 2.0, x + step / 2.0 * k1);
            let k3 = rate(t + step / 2.0, x + step / 2.0 * k2);
            let k4 = rate(t + step, x + step * k3);
            x += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += step;
        }
        out.push(x);
    }
    out
}
