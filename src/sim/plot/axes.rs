//! The axes of a plot: a y axis's range, ticks and decade factor
//! (`×1e7 Pa`), its label, and the time axes (the whole run, and a chart
//! zoomed on a short transient when there is one).
//!
//! An axis is made from any values (none, one, NaN, infinite, constant):
//! it never panics and always has a finite, non-empty range.

use super::draw::truncate;
use super::{Panel, PlotOptions};
use crate::sim::window::{transient, Window};

/// The quantity of a y axis: what its outputs measure and their names
/// (`pressure: P, P1, P2`), the names alone when the quantity is not
/// known, or `value` for none; long lists are cut with an ellipsis.
pub(super) fn axis_quantity(quantity: Option<&str>, names: &[String]) -> String {
    if names.is_empty() {
        return "value".to_string();
    }
    let names = truncate(&names.join(", "), 32);
    match quantity {
        Some(q) => format!("{q}: {names}"),
        None => names,
    }
}

/// A display axis: range in scaled units, the decade `exp` the data was
/// divided by, and its description.
pub(super) struct Axis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) exp: i32,
    pub(super) desc: String,
}

impl Axis {
    /// An axis covering the finite values of `values`; `pad` adds 5% margins.
    pub(super) fn new(
        values: impl Iterator<Item = f64>,
        quantity: Option<&str>,
        unit: Option<&str>,
        pad: bool,
    ) -> Self {
        let (lo, hi) = values
            .filter(|v| v.is_finite())
            .fold(None, |acc: Option<(f64, f64)>, v| {
                Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
            })
            .unwrap_or((0.0, 1.0));
        let m = lo.abs().max(hi.abs());
        let e = if m > 0.0 { m.log10().floor() as i32 } else { 0 };
        let exp = if (-2..=3).contains(&e) { 0 } else { e };
        let (mut lo, mut hi) = (scale(lo, exp), scale(hi, exp));
        let m = lo.abs().max(hi.abs());
        let min_span = (m * 1e-9).max(1e-12);
        if hi - lo < min_span {
            let mid = 0.5 * (lo + hi);
            let half = if m > 0.0 {
                0.1 * m
            } else if pad {
                1.0
            } else {
                0.5
            };
            // An unpadded (time) axis that starts at or after 0 stays there.
            let start = if !pad && lo >= 0.0 {
                (mid - half).max(0.0)
            } else {
                mid - half
            };
            (lo, hi) = (start, start + 2.0 * half);
        } else if pad {
            let p = 0.05 * (hi - lo);
            (lo, hi) = (lo - p, hi + p);
        }
        let scaled = match (exp, unit) {
            (0, Some(u)) => u.to_string(),
            (0, None) => String::new(),
            (e, Some(u)) => format!("×1e{e} {u}"),
            (e, None) => format!("×1e{e}"),
        };
        let desc = axis_label(quantity, &scaled);
        Axis { lo, hi, exp, desc }
    }

    /// Tick label for the scaled value `v`: enough decimals for the span,
    /// trailing zeros dropped.
    pub(super) fn tick(&self, v: f64) -> String {
        let span = self.hi - self.lo;
        if v.abs() < span * 1e-9 {
            return "0".to_string();
        }
        let decimals = (2.0 - span.log10().floor()).clamp(0.0, 12.0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// The label of an axis, `quantity [unit]`: the one place where axis
/// labels are made. `unit` is the displayed unit, with its decade factor
/// (`×1e7 Pa`), or empty.
fn axis_label(quantity: Option<&str>, unit: &str) -> String {
    match (quantity, unit.is_empty()) {
        (Some(q), true) => q.to_string(),
        (Some(q), false) => format!("{q} [{unit}]"),
        (None, _) => format!("[{unit}]"),
    }
}

/// `v / 10^exp`, in two steps so that neither power over- or underflows.
pub(super) fn scale(v: f64, exp: i32) -> f64 {
    let half = -exp / 2;
    v * 10f64.powi(half) * 10f64.powi(-exp - half)
}

/// A time axis: the window it shows, its ticks and its label.
pub(super) struct TimeAxis {
    pub(super) window: Window,
    pub(super) axis: Axis,
}

impl TimeAxis {
    pub(super) fn new(window: Window, note: &str) -> Self {
        let mut axis = Axis::new(
            [window.lo, window.hi].into_iter(),
            Some("t"),
            Some("s"),
            false,
        );
        axis.desc.push_str(note);
        TimeAxis { window, axis }
    }
}

/// The time windows of a plot: the one asked for (or the whole run), and
/// the transient's when the plot zooms on it.
pub(super) fn time_axes(
    options: &PlotOptions,
    panels: &[Panel],
    times: impl Iterator<Item = f64>,
) -> Vec<TimeAxis> {
    let (first, last) = times
        .filter(|t| t.is_finite())
        .fold(None, |acc: Option<(f64, f64)>, t| {
            Some(acc.map_or((t, t), |(lo, hi)| (lo.min(t), hi.max(t))))
        })
        .unwrap_or((0.0, 1.0));
    let lo = options.from.unwrap_or(first);
    let hi = options.to.unwrap_or(last);
    let Some(window) = Window::new(lo, hi) else {
        // One sample, or a window the run does not reach: a unit window.
        let axis = Axis::new([lo, hi].into_iter(), Some("t"), Some("s"), false);
        let window = Window::new(axis.lo, axis.hi).unwrap_or(Window { lo: 0.0, hi: 1.0 });
        return vec![TimeAxis { window, axis }];
    };
    let windowed = options.from.is_some() || options.to.is_some();
    let curves = panels
        .iter()
        .flat_map(|p| p.curves.iter().map(|c| c.points.as_slice()));
    match transient(curves, window).filter(|_| options.zoom && !windowed) {
        Some(zoom) => vec![
            TimeAxis::new(zoom, ", transient"),
            TimeAxis::new(window, ", whole run"),
        ],
        None => vec![TimeAxis::new(window, "")],
    }
}
