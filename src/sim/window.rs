//! The time window of a plot: curves clipped to it, and the transient of a
//! run found so that a plot can zoom on it.
//!
//! Pure functions of sampled data; they never draw and never panic on any
//! data (empty, non-finite, constant).

/// A closed time interval `[lo, hi]`, `lo < hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// The start.
    pub lo: f64,
    /// The end.
    pub hi: f64,
}

impl Window {
    /// The window, when `lo < hi` and both are finite.
    pub fn new(lo: f64, hi: f64) -> Option<Window> {
        (lo.is_finite() && hi.is_finite() && lo < hi).then_some(Window { lo, hi })
    }

    /// Its length, `hi - lo`.
    pub fn len(&self) -> f64 {
        self.hi - self.lo
    }
}

/// The samples of `points` (increasing in `t`) inside `window`, with the
/// curve interpolated linearly at the window's ends where it crosses them
/// (so a line runs to the edge of the plot and never past it). A
/// non-finite sample stays a break in the curve.
pub fn clip(points: &[(f64, f64)], window: Window) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let inside = |t: f64| t >= window.lo && t <= window.hi;
    for (i, &(t, v)) in points.iter().enumerate() {
        if let Some(&(tp, vp)) = i.checked_sub(1).and_then(|j| points.get(j)) {
            for edge in [window.lo, window.hi] {
                // The segment from the previous sample crosses an edge.
                if (tp < edge && t > edge) || (tp > edge && t < edge) {
                    let a = (edge - tp) / (t - tp);
                    out.push((edge, vp + a * (v - vp)));
                }
            }
        }
        if inside(t) {
            out.push((t, v));
        }
    }
    out
}

/// The part of a run where something happens, when it is short: for each
/// curve, the first time it leaves a band of 2 % of its range around its
/// first value and the last time it is outside that band around its last
/// value; over all curves, from the earliest start to the latest end,
/// padded and rounded to round numbers. `None` when that part fills more
/// than a third of `window` (the whole run is the transient) or nothing
/// moves.
pub fn transient<'a>(
    curves: impl Iterator<Item = &'a [(f64, f64)]>,
    window: Window,
) -> Option<Window> {
    let mut span: Option<(f64, f64)> = None;
    for points in curves {
        let finite: Vec<(f64, f64)> = points
            .iter()
            .copied()
            .filter(|&(t, v)| t.is_finite() && v.is_finite() && t >= window.lo && t <= window.hi)
            .collect();
        let (Some(&(_, first)), Some(&(_, last))) = (finite.first(), finite.last()) else {
            continue;
        };
        let (min, max) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(_, v)| {
                (a.min(v), b.max(v))
            });
        let band = 0.02 * (max - min);
        if band.is_nan() || band <= 0.0 {
            continue;
        }
        let start = finite.iter().find(|p| (p.1 - first).abs() > band);
        let end = finite.iter().rev().find(|p| (p.1 - last).abs() > band);
        if let (Some(&(a, _)), Some(&(b, _))) = (start, end) {
            span = Some(span.map_or((a, b), |(lo, hi)| (lo.min(a), hi.max(b))));
        }
    }
    let (a, b) = span?;
    let len = (b - a).max(window.len() * 1e-3);
    if len > window.len() / 3.0 {
        return None;
    }
    let step = nice_step(len / 8.0);
    let lo = ((a - 0.2 * len) / step).floor() * step;
    let hi = ((b + 0.5 * len) / step).ceil() * step;
    Window::new(lo.max(window.lo), hi.min(window.hi))
}

/// The round number (1, 2 or 5 times a power of ten) at or above `x > 0`.
fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_interpolates_at_the_edges() {
        let points = [(0.0, 0.0), (1.0, 10.0), (2.0, 20.0), (3.0, 30.0)];
        let w = Window::new(0.5, 2.25).unwrap();
        assert_eq!(
            clip(&points, w),
            [(0.5, 5.0), (1.0, 10.0), (2.0, 20.0), (2.25, 22.5)]
        );
        assert!(clip(&points, Window::new(5.0, 6.0).unwrap()).is_empty());
    }

    #[test]
    fn a_short_step_response_has_a_transient() {
        // Flat until 0.1, a first-order rise with a time constant of 0.01,
        // flat again: the transient is [0.1, about 0.14] of a 1.5 s run.
        let points: Vec<(f64, f64)> = (0..=15000)
            .map(|i| {
                let t = i as f64 * 1e-4;
                let v = if t < 0.1 {
                    0.0
                } else {
                    1.0 - (-(t - 0.1) / 0.01).exp()
                };
                (t, v)
            })
            .collect();
        let w = Window::new(0.0, 1.5).unwrap();
        let z = transient(std::iter::once(&points[..]), w).unwrap();
        assert!(z.lo <= 0.1 && z.lo >= 0.08, "{z:?}");
        assert!(z.hi >= 0.14 && z.hi <= 0.2, "{z:?}");
        // A curve that moves all the time has none.
        let sine: Vec<(f64, f64)> = points.iter().map(|&(t, _)| (t, (9.0 * t).sin())).collect();
        assert_eq!(transient(std::iter::once(&sine[..]), w), None);
        // Nor has a constant one.
        let flat: Vec<(f64, f64)> = points.iter().map(|&(t, _)| (t, 3.0)).collect();
        assert_eq!(transient(std::iter::once(&flat[..]), w), None);
    }

    #[test]
    fn round_steps() {
        assert_eq!(nice_step(0.003), 0.005);
        assert_eq!(nice_step(0.01), 0.01);
        assert_eq!(nice_step(0.011), 0.02);
        assert_eq!(nice_step(7.0), 10.0);
    }
}
