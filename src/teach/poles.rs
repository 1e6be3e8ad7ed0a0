//! The poles of a linear model: the eigenvalues of its `A` matrix (nalgebra's
//! real Schur decomposition), each told as a student reads it: a time
//! constant for a real pole, a natural frequency and a damping ratio for a
//! complex pair, an integrator for a pole at zero.

use nalgebra::DMatrix;
use std::fmt::Write;

/// One pole, or one complex-conjugate pair (`im > 0`; the pair is
/// `re ± im i`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// The real part [1/s]: negative for a mode that decays.
    pub re: f64,
    /// The imaginary part [rad/s], never negative: 0 for a real pole.
    pub im: f64,
}

impl Pole {
    /// Whether this is a conjugate pair.
    pub fn is_pair(&self) -> bool {
        self.im > 0.0
    }

    /// The natural frequency `|lambda|` [rad/s].
    pub fn natural_frequency(&self) -> f64 {
        self.re.hypot(self.im)
    }

    /// The damping ratio `-re / |lambda|`.
    pub fn damping_ratio(&self) -> f64 {
        -self.re / self.natural_frequency()
    }

    /// What the pole means, in words.
    pub fn meaning(&self) -> String {
        let scale = self.natural_frequency();
        if scale == 0.0 || self.re.abs() <= 1e-12 * scale.max(1.0) && !self.is_pair() {
            return "an integrator: something is conserved or drifts".to_string();
        }
        if self.is_pair() {
            if self.re == 0.0 {
                return format!("natural frequency {} rad/s, undamped", short(scale));
            }
            let mut s = format!(
                "natural frequency {} rad/s, damping ratio {}",
                short(scale),
                short(self.damping_ratio())
            );
            if self.re > 0.0 {
                s.push_str(": unstable, the oscillation grows");
            }
            s
        } else if self.re < 0.0 {
            format!("time constant {} s", short(-1.0 / self.re))
        } else {
            format!("unstable: grows by e every {} s", short(1.0 / self.re))
        }
    }
}

/// Four significant digits, plain or scientific (`-0` as `0`).
fn short(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let digits = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).max(0) as usize
    };
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The poles of `a` (square, by rows), slowest first; `None` when `a` is
/// empty, not square or not finite.
pub fn poles(a: &[Vec<f64>]) -> Option<Vec<Pole>> {
    let n = a.len();
    if n == 0
        || a.iter()
            .any(|r| r.len() != n || r.iter().any(|v| !v.is_finite()))
    {
        return None;
    }
    let m = DMatrix::from_fn(n, n, |i, j| a[i][j]);
    let eig = m.complex_eigenvalues();
    let scale = a
        .iter()
        .flatten()
        .fold(0.0f64, |s, v| s.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut out: Vec<Pole> = eig
        .iter()
        .filter(|z| z.im >= -1e-12 * scale)
        .map(|z| Pole {
            re: if z.re.abs() <= 1e-12 * scale {
                0.0
            } else {
                z.re
            },
            im: if z.im.abs() <= 1e-12 * scale {
                0.0
            } else {
                z.im
            },
        })
        .collect();
    out.sort_by(|p, q| q.re.total_cmp(&p.re).then(p.im.total_cmp(&q.im)));
    Some(out)
}

/// The poles as text lines (`  lambda = -0.5 ± 0.866i   natural ...`).
pub fn text(poles: &[Pole]) -> String {
    let mut out = String::new();
    for p in poles {
        let value = if p.is_pair() {
            format!("{} ± {}i", short(p.re), short(p.im))
        } else {
            short(p.re)
        };
        let _ = writeln!(out, "  lambda = {value:<24} {}", p.meaning());
    }
    out
}

/// The poles as LaTeX rows of an `align*` (`\lambda &= ...`).
pub fn latex(poles: &[Pole]) -> Vec<String> {
    poles
        .iter()
        .map(|p| {
            let value = if p.is_pair() {
                format!("{} \\pm {}\\,i", short(p.re), short(p.im))
            } else {
                short(p.re)
            };
            format!("\\lambda &= {value} && \\text{{{}}}", p.meaning())
        })
        .collect()
}
