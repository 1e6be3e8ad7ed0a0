//! SVG and PNG plots of simulated trajectories and parameter sweeps.
//!
//! Outputs are drawn in vertically stacked panels sharing one time axis:
//! grouped by unit for a single run, one panel per output for a sweep. Text
//! uses the DejaVu Sans font shipped in `assets/fonts` (through plotters'
//! `ab_glyph` support), so no system font library is needed. This module
//! only draws: it must not run models, and it must not panic on any data
//! (empty, one sample, NaN or infinite values, constant or extreme columns).

use std::fmt;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};

use super::trajectory::Trajectory;

/// The bundled font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";
const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 300;
const TITLE_HEIGHT: u32 = 50;
/// Curves longer than this are reduced to a min/max envelope of about this
/// many points (keeps SVG files small without hiding spikes).
const MAX_POINTS: usize = 4000;
const LEGEND_ROW: i32 = 20;
const COLOURS: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Why a plot could not be written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlotError {
    /// The path's extension (given here, possibly empty) is neither `svg`
    /// nor `png`.
    UnsupportedExtension(String),
    /// The bundled font could not be loaded.
    Font,
    /// Drawing or writing the file failed (I/O or encoder error).
    Backend(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::UnsupportedExtension(ext) if ext.is_empty() => {
                write!(f, "plot path has no extension: use a .svg or .png path")
            }
            PlotError::UnsupportedExtension(ext) => {
                write!(f, "cannot plot to a .{ext} file: use a .svg or .png path")
            }
            PlotError::Font => write!(f, "the bundled plot font could not be loaded"),
            PlotError::Backend(msg) => write!(f, "cannot draw the plot: {msg}"),
        }
    }
}

impl std::error::Error for PlotError {}

/// Pixel size `(width, height)` of a plot with `panels` stacked panels
/// (at least one is drawn): 1000 wide, 50 for the title plus 300 per panel.
pub fn plot_size(panels: usize) -> (u32, u32) {
    let panels = u32::try_from(panels.max(1)).unwrap_or(u32::MAX / PANEL_HEIGHT);
    (
        WIDTH,
        TITLE_HEIGHT.saturating_add(PANEL_HEIGHT.saturating_mul(panels)),
    )
}

/// Plots a trajectory to `path` (`.svg` or `.png`, by extension): one panel
/// per unit (outputs without a unit share one), its axis labelled with the
/// quantity its curves measure and the unit (`pressure [bar]`), a legend of
/// output names, `title` on top. Non-finite values are left out (the curve
/// breaks there).
pub fn write_plot(path: &Path, traj: &Trajectory, title: &str) -> Result<(), PlotError> {
    let mut panels: Vec<Panel> = Vec::new();
    for (c, name) in traj.names.iter().enumerate() {
        let unit = traj.units.get(c).cloned().flatten();
        let quantity = traj.quantities.get(c).cloned().flatten();
        match panels.iter_mut().find(|p| p.unit == unit) {
            Some(p) => {
                // Curves of one unit that measure different things share
                // the axis under the unit alone.
                if p.unit.is_some() && p.quantity != quantity {
                    p.quantity = None;
                }
                p.curves.push(Curve::new(name, p.curves.len(), traj, c))
            }
            None => panels.push(Panel {
                quantity: match &unit {
                    None => Some("value".to_string()),
                    Some(_) => quantity,
                },
                unit,
                curves: vec![Curve::new(name, 0, traj, c)],
            }),
        }
    }
    render(path, title, panels, traj.times.iter().copied())
}

/// Plots a parameter sweep to `path` (`.svg` or `.png`): one panel per
/// output name (in order of first appearance across runs), one curve per run
/// that has that output, labelled with the run's label (e.g. `yo = 2.5e-3`).
pub fn write_sweep_plot(
    path: &Path,
    runs: &[(String, Trajectory)],
    title: &str,
) -> Result<(), PlotError> {
    let mut panels: Vec<Panel> = Vec::new();
    for (run, (label, traj)) in runs.iter().enumerate() {
        for (c, name) in traj.names.iter().enumerate() {
            // A run keeps its colour in every panel.
            let curve = Curve::new(label, run, traj, c);
            match panels
                .iter_mut()
                .find(|p| p.quantity.as_ref() == Some(name))
            {
                Some(p) => p.curves.push(curve),
                None => panels.push(Panel {
                    quantity: Some(name.clone()),
                    unit: traj.units.get(c).cloned().flatten(),
                    curves: vec![curve],
                }),
            }
        }
    }
    let times = runs.iter().flat_map(|(_, t)| t.times.iter().copied());
    render(path, title, panels, times)
}

/// One labelled curve: `(t, value)` samples, possibly non-finite, and the
/// index of its colour.
struct Curve {
    label: String,
    colour: usize,
    points: Vec<(f64, f64)>,
}

impl Curve {
    fn new(label: &str, colour: usize, traj: &Trajectory, column: usize) -> Self {
        let values = traj.rows.iter().map(|r| r.get(column).copied());
        let points = traj.times.iter().zip(values);
        Curve {
            label: label.to_string(),
            colour,
            points: points.map(|(&t, v)| (t, v.unwrap_or(f64::NAN))).collect(),
        }
    }
}

/// One panel: its y-axis quantity name and unit, and its curves.
struct Panel {
    quantity: Option<String>,
    unit: Option<String>,
    curves: Vec<Curve>,
}

impl Panel {
    /// The y axis covering all curves of the panel.
    fn y_axis(&self) -> Axis {
        let values = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1));
        Axis::new(values, self.quantity.as_deref(), self.unit.as_deref(), true)
    }
}

/// A display axis: range in scaled units, the decade `exp` the data was
/// divided by, and its description.
struct Axis {
    lo: f64,
    hi: f64,
    exp: i32,
    desc: String,
}

impl Axis {
    /// An axis covering the finite values of `values`; `pad` adds 5% margins.
    fn new(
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
        let desc = match (quantity, scaled.is_empty()) {
            (Some(q), true) => q.to_string(),
            (Some(q), false) => format!("{q} [{scaled}]"),
            (None, _) => format!("[{scaled}]"),
        };
        Axis { lo, hi, exp, desc }
    }

    /// Tick label for the scaled value `v`: enough decimals for the span,
    /// trailing zeros dropped.
    fn tick(&self, v: f64) -> String {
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

/// `v / 10^exp`, in two steps so that neither power over- or underflows.
fn scale(v: f64, exp: i32) -> f64 {
    let half = -exp / 2;
    v * 10f64.powi(half) * 10f64.powi(-exp - half)
}

fn colour(i: usize) -> RGBColor {
    let (r, g, b) = COLOURS[i % COLOURS.len()];
    RGBColor(r, g, b)
}

/// The finite stretches of a curve, scaled, each reduced to at most about
/// [`MAX_POINTS`] points by keeping the min and max of each bucket.
fn segments(points: &[(f64, f64)], x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let scaled = points
        .iter()
        .map(|&(t, v)| (scale(t, x.exp), scale(v, y.exp)));
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (t, v) in scaled {
        if t.is_finite() && v.is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push((t, v));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    for run in &mut runs {
        if run.len() > MAX_POINTS {
            let bucket = run.len().div_ceil(MAX_POINTS / 2);
            let mut kept = Vec::with_capacity(MAX_POINTS + 2);
            for chunk in run.chunks(bucket) {
                let by_y = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
                let lo = chunk.iter().enumerate().min_by(|a, b| by_y(&a.1, &b.1));
                let hi = chunk.iter().enumerate().max_by(|a, b| by_y(&a.1, &b.1));
                if let (Some((i, &p)), Some((j, &q))) = (lo, hi) {
                    kept.extend(if i <= j { [p, q] } else { [q, p] });
                }
            }
            *run = kept;
        }
    }
    runs
}

fn render(
    path: &Path,
    title: &str,
    mut panels: Vec<Panel>,
    times: impl Iterator<Item = f64>,
) -> Result<(), PlotError> {
    static FONT_OK: OnceLock<bool> = OnceLock::new();
    let font_ok = FONT_OK.get_or_init(|| {
        ["sans-serif", "serif", "monospace"]
            .iter()
            .all(|name| register_font(name, FontStyle::Normal, FONT).is_ok())
    });
    if !font_ok {
        return Err(PlotError::Font);
    }
    if panels.is_empty() {
        panels.push(Panel {
            quantity: Some("value".to_string()),
            unit: None,
            curves: Vec::new(),
        });
    }
    let x = Axis::new(times, Some("time"), Some("s"), false);
    let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
    let ext = ext.unwrap_or_default();
    let size = plot_size(panels.len());
    let result = match ext.to_ascii_lowercase().as_str() {
        "svg" => draw(
            SVGBackend::new(path, size).into_drawing_area(),
            title,
            &panels,
            &x,
        ),
        "png" => draw(
            BitMapBackend::new(path, size).into_drawing_area(),
            title,
            &panels,
            &x,
        ),
        _ => return Err(PlotError::UnsupportedExtension(ext)),
    };
    result.map_err(PlotError::Backend)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    x: &Axis,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (top, body) = root.split_vertically(TITLE_HEIGHT);
    let title: String = title.chars().take(120).collect();
    let centre = Pos::new(HPos::Center, VPos::Center);
    let style = TextStyle::from((FAMILY, 24).into_font()).pos(centre);
    let (w, _) = top.dim_in_pixel();
    let at = (w as i32 / 2, TITLE_HEIGHT as i32 / 2);
    top.draw_text(&title, &style, at).map_err(err)?;

    // One layout for all panels, so that their plotting areas line up: the
    // y tick labels and the legend (right) get the room the widest needs.
    let font = TextStyle::from((FAMILY, 14).into_font());
    let width = |s: &str| {
        root.estimate_text_size(s, &font)
            .map_or(8 * s.len() as u32, |d| d.0)
    };
    let y_axes: Vec<Axis> = panels.iter().map(Panel::y_axis).collect();
    let ticks = y_axes.iter().flat_map(|y| {
        let ticks = [y.lo, y.hi, 0.5 * (y.lo + y.hi), 0.9 * y.lo + 0.1 * y.hi];
        ticks.map(|v| y.tick(v))
    });
    let layout = Layout {
        y_labels: ticks.map(|t| width(&t)).max().unwrap_or(0) + 45,
        legend: panels
            .iter()
            .flat_map(|p| p.curves.iter().map(|c| width(&truncate(&c.label, 40))))
            .max()
            .map_or(120, |w| (w + 60).clamp(120, 360)),
        font: &font,
    };
    let areas = body.split_evenly((panels.len(), 1));
    for ((area, panel), y) in areas.iter().zip(panels).zip(&y_axes) {
        draw_panel(area, panel, x, y, &layout).map_err(err)?;
    }
    root.present().map_err(err)
}

/// Widths shared by all panels of a plot, and the label font.
struct Layout<'a> {
    y_labels: u32,
    legend: u32,
    font: &'a TextStyle<'a>,
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x: &Axis,
    y: &Axis,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let (plot_area, legend) = area.split_horizontally(w.saturating_sub(layout.legend));
    let labels: Vec<String> = panel
        .curves
        .iter()
        .map(|c| truncate(&c.label, 40))
        .collect();
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(15)
        .margin_bottom(5)
        .margin_left(10)
        .margin_right(10)
        .x_label_area_size(45)
        .y_label_area_size(layout.y_labels)
        .build_cartesian_2d(x.lo..x.hi, y.lo..y.hi)?;
    let x_fmt = |v: &f64| x.tick(*v);
    let y_fmt = |v: &f64| y.tick(*v);
    chart
        .configure_mesh()
        .x_desc(x.desc.as_str())
        .y_desc(y.desc.as_str())
        .x_labels(10)
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(layout.font.clone())
        .axis_desc_style((FAMILY, 16))
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;

    for curve in &panel.curves {
        let style = colour(curve.colour).stroke_width(2);
        for seg in segments(&curve.points, x, y) {
            if seg.len() == 1 {
                let dot = Circle::new(seg[0], 3, colour(curve.colour).filled());
                chart.draw_series(std::iter::once(dot))?;
            } else {
                chart.draw_series(LineSeries::new(seg, style))?;
            }
        }
    }

    let finite = |&(t, v): &(f64, f64)| t.is_finite() && v.is_finite();
    if !panel.curves.iter().any(|c| c.points.iter().any(finite)) {
        let style = layout.font.pos(Pos::new(HPos::Center, VPos::Center));
        let centre = (0.5 * (x.lo + x.hi), 0.5 * (y.lo + y.hi));
        chart.draw_series(std::iter::once(Text::new("no data", centre, style)))?;
    }

    // Legend rows; what does not fit is summarised on the last row.
    let top = 15;
    let fits = ((h as i32 - top - 50) / LEGEND_ROW).max(1) as usize;
    let shown = if labels.len() > fits {
        fits - 1
    } else {
        labels.len()
    };
    let rows = shown + usize::from(shown < labels.len());
    if rows > 0 {
        let bottom = top + 8 + LEGEND_ROW * rows as i32;
        let frame = [(2, top), (layout.legend as i32 - 10, bottom)];
        legend.draw(&Rectangle::new(frame, RGBColor(180, 180, 180)))?;
    }
    let text = layout.font.pos(Pos::new(HPos::Left, VPos::Center));
    for (i, (label, curve)) in labels.iter().zip(&panel.curves).take(shown).enumerate() {
        let yy = top + 14 + LEGEND_ROW * i as i32;
        let swatch = colour(curve.colour).stroke_width(3);
        legend.draw(&PathElement::new(vec![(10, yy), (34, yy)], swatch))?;
        legend.draw_text(label, &text, (42, yy))?;
    }
    if shown < labels.len() {
        let yy = top + 14 + LEGEND_ROW * shown as i32;
        let more = format!("… {} more", labels.len() - shown);
        legend.draw_text(&more, &text, (42, yy))?;
    }
    Ok(())
}

/// `s` cut to at most `max` characters, with an ellipsis when cut.
fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        s.chars()
            .take(max - 1)
            .chain(std::iter::once('…'))
            .collect()
    }
}
