//! SVG and PNG plots of simulated trajectories and parameter sweeps.
//!
//! Outputs are drawn in vertically stacked panels sharing one time axis:
//! grouped by unit for a single run, one panel per output for a sweep. When
//! the run's transient is short (a step response that settles early), each
//! panel gets a second chart zoomed on it, to the left of the whole run.
//! [`PlotOptions`] selects outputs and a time window. Text
//! uses the DejaVu Sans font shipped in `assets/fonts` (through plotters'
//! `ab_glyph` support), so no system font library is needed. Every text
//! drawn (names, units, descriptions, the title) has its control characters
//! replaced, so the SVG is well-formed XML whatever the model's text. This
//! module only draws into memory: it must not run models or touch files,
//! and it must not panic on any data (empty, one sample, NaN or infinite
//! values, constant or extreme columns). A plot is written to a writer the
//! caller owns ([`plot_with`], [`sweep_plot_with`]): the command line
//! passes its output file, [`plot`] and [`sweep_plot`] a `Vec`.

use std::fmt;
use std::io::{self, Write};
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::trajectory::Trajectory;
use super::window::{clip, transient, Window};

const FAMILY: &str = "sans-serif";
const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 300;
const TITLE_HEIGHT: u32 = 50;
/// The longest legend label, in characters (a failed run's says when it failed).
const LEGEND_CHARS: usize = 60;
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

/// The file formats of a plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    /// Scalable vector graphics (text).
    Svg,
    /// A PNG image, 1000 pixels wide.
    Png,
}

impl PlotFormat {
    /// The format named by a path's extension (`.svg`, `.png`, any case).
    pub fn of_path(path: &Path) -> Result<PlotFormat, PlotError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        let ext = ext.unwrap_or_default();
        match ext.to_ascii_lowercase().as_str() {
            "svg" => Ok(PlotFormat::Svg),
            "png" => Ok(PlotFormat::Png),
            _ => Err(PlotError::UnsupportedExtension(ext)),
        }
    }
}

/// Why a plot could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlotError {
    /// The path's extension (given here, possibly empty) is neither `svg`
    /// nor `png`.
    UnsupportedExtension(String),
    /// The bundled font could not be loaded.
    Font,
    /// Drawing or encoding failed.
    Backend(String),
    /// The writer refused the plot's bytes: the kind of the I/O error and
    /// its message.
    Write(io::ErrorKind, String),
}

impl From<io::Error> for PlotError {
    fn from(error: io::Error) -> PlotError {
        PlotError::Write(error.kind(), error.to_string())
    }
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
            PlotError::Write(_, msg) => write!(f, "{msg}"),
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

/// What a plot shows besides the data.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotOptions {
    /// The line on top.
    pub title: String,
    /// `(output name, description)`: the legend gives the description
    /// beside the name.
    pub descriptions: Vec<(String, String)>,
    /// The outputs to plot, by name, in this order (empty: every output).
    pub outputs: Vec<String>,
    /// Start of the time window (`None`: the first sample).
    pub from: Option<f64>,
    /// End of the time window (`None`: the last sample).
    pub to: Option<f64>,
    /// Without a window given, add a chart zoomed on a short transient.
    pub zoom: bool,
}

impl PlotOptions {
    /// A title and the defaults: every output, the whole run, the zoom on.
    pub fn titled(title: &str) -> Self {
        PlotOptions {
            title: title.to_string(),
            zoom: true,
            ..PlotOptions::default()
        }
    }

    /// The columns of `names` to plot, in order.
    fn columns(&self, names: &[String]) -> Vec<usize> {
        if self.outputs.is_empty() {
            return (0..names.len()).collect();
        }
        let position = |o: &String| names.iter().position(|n| n == o);
        self.outputs.iter().filter_map(position).collect()
    }

    /// The legend text of output `name`.
    fn label(&self, name: &str) -> String {
        match self.descriptions.iter().find(|(n, _)| n == name) {
            Some((_, d)) if !d.is_empty() => format!("{name}: {d}"),
            _ => name.to_string(),
        }
    }
}

/// Plots a trajectory into memory (the bytes of an SVG or PNG file) with
/// the defaults of [`PlotOptions::titled`].
pub fn plot(format: PlotFormat, traj: &Trajectory, title: &str) -> Result<Vec<u8>, PlotError> {
    let mut bytes = Vec::new();
    plot_with(format, traj, &PlotOptions::titled(title), &mut bytes)?;
    Ok(bytes)
}

/// Plots a trajectory as an SVG or PNG file written to `out`: one panel per unit
/// (outputs without a unit share one), the y axis named by the quantity its
/// outputs measure and by the outputs (`pressure: P, P1, P2 [bar]`), a
/// legend of output names and descriptions. Non-finite values are left out
/// (the curve breaks there).
pub fn plot_with(
    format: PlotFormat,
    traj: &Trajectory,
    options: &PlotOptions,
    out: &mut dyn Write,
) -> Result<(), PlotError> {
    let mut panels: Vec<Panel> = Vec::new();
    for c in options.columns(&traj.names) {
        let name = &traj.names[c];
        let unit = traj.units.get(c).cloned().flatten();
        let quantity = traj.quantities.get(c).cloned().flatten();
        let curve = |colour| Curve::new(&options.label(name), colour, traj, c);
        match panels.iter_mut().find(|p| p.unit == unit) {
            Some(p) => {
                // Outputs of one unit that measure different things share
                // the axis under their names alone.
                if p.quantity != quantity {
                    p.quantity = None;
                }
                p.names.push(name.clone());
                p.curves.push(curve(p.curves.len()));
            }
            None => panels.push(Panel {
                names: vec![name.clone()],
                quantity,
                unit,
                curves: vec![curve(0)],
            }),
        }
    }
    render(format, options, panels, traj.times.iter().copied(), out)
}

/// One run of a sweep, for its plot: the label (e.g. `yo = 2.5e-3`), the
/// rows computed, and the time the run failed at, if it did.
#[derive(Debug, Clone)]
pub struct SweepRun {
    /// The legend's label of the run's curves.
    pub label: String,
    /// The rows the run computed.
    pub trajectory: Trajectory,
    /// When the run failed, if it did (its curves are dashed).
    pub failed_at: Option<f64>,
}

impl SweepRun {
    /// A run that reached its end.
    pub fn complete(label: impl Into<String>, trajectory: Trajectory) -> Self {
        SweepRun {
            label: label.into(),
            trajectory,
            failed_at: None,
        }
    }

    /// The legend's label: a failed run says when it failed.
    fn legend(&self) -> String {
        match self.failed_at {
            Some(t) => format!(
                "{} (failed at t = {})",
                self.label,
                crate::diagnostics::number(t)
            ),
            None => self.label.clone(),
        }
    }
}

/// Plots a parameter sweep into memory with the defaults of
/// [`PlotOptions::titled`].
pub fn sweep_plot(
    format: PlotFormat,
    runs: &[SweepRun],
    title: &str,
) -> Result<Vec<u8>, PlotError> {
    let mut bytes = Vec::new();
    sweep_plot_with(format, runs, &PlotOptions::titled(title), &mut bytes)?;
    Ok(bytes)
}

/// Plots a parameter sweep as an SVG or PNG file written to `out`: one panel per
/// output name (in order of first appearance across runs), one curve per run
/// that has that output, labelled with the run's label (e.g. `yo = 2.5e-3`).
/// A run that failed is drawn dashed, up to where it failed, and its label
/// says when (`yo = 4e-3 (failed at t = 0.0108)`).
pub fn sweep_plot_with(
    format: PlotFormat,
    runs: &[SweepRun],
    options: &PlotOptions,
    out: &mut dyn Write,
) -> Result<(), PlotError> {
    let mut panels: Vec<Panel> = Vec::new();
    for (run, r) in runs.iter().enumerate() {
        let (label, traj) = (r.legend(), &r.trajectory);
        for c in options.columns(&traj.names) {
            let name = &traj.names[c];
            // A run keeps its colour in every panel.
            let mut curve = Curve::new(&label, run, traj, c);
            curve.dashed = r.failed_at.is_some();
            match panels.iter_mut().find(|p| p.names == [name.clone()]) {
                Some(p) => p.curves.push(curve),
                None => panels.push(Panel {
                    names: vec![name.clone()],
                    quantity: traj.quantities.get(c).cloned().flatten(),
                    unit: traj.units.get(c).cloned().flatten(),
                    curves: vec![curve],
                }),
            }
        }
    }
    let times = runs.iter().flat_map(|r| r.trajectory.times.iter().copied());
    render(format, options, panels, times, out)
}

/// One labelled curve: `(t, value)` samples, possibly non-finite, the
/// index of its colour, and whether it is drawn dashed (a failed run).
struct Curve {
    label: String,
    colour: usize,
    points: Vec<(f64, f64)>,
    dashed: bool,
}

impl Curve {
    fn new(label: &str, colour: usize, traj: &Trajectory, column: usize) -> Self {
        let values = traj.rows.iter().map(|r| r.get(column).copied());
        let points = traj.times.iter().zip(values);
        Curve {
            label: plain(label),
            colour,
            points: points.map(|(&t, v)| (t, v.unwrap_or(f64::NAN))).collect(),
            dashed: false,
        }
    }
}

/// One panel: the outputs it shows (their names and what they measure make
/// the y axis's quantity), their unit, and its curves.
struct Panel {
    names: Vec<String>,
    /// What every output of the panel measures (`pressure`), if they agree.
    quantity: Option<String>,
    unit: Option<String>,
    curves: Vec<Curve>,
}

impl Panel {
    /// The y axis covering all curves of the panel inside `window`.
    fn y_axis(&self, window: Window) -> Axis {
        let values = self.curves.iter().flat_map(|c| {
            let inside = c
                .points
                .iter()
                .filter(move |p| p.0 >= window.lo && p.0 <= window.hi);
            inside.map(|p| p.1)
        });
        Axis::new(
            values,
            Some(&axis_quantity(self.quantity.as_deref(), &self.names)),
            self.unit.as_deref(),
            true,
        )
    }
}

/// The quantity of a y axis: what its outputs measure and their names
/// (`pressure: P, P1, P2`), the names alone when the quantity is not
/// known, or `value` for none; long lists are cut with an ellipsis.
fn axis_quantity(quantity: Option<&str>, names: &[String]) -> String {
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
        let desc = axis_label(quantity, &scaled);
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
fn scale(v: f64, exp: i32) -> f64 {
    let half = -exp / 2;
    v * 10f64.powi(half) * 10f64.powi(-exp - half)
}

fn colour(i: usize) -> RGBColor {
    let (r, g, b) = COLOURS[i % COLOURS.len()];
    RGBColor(r, g, b)
}

/// The finite stretches of a curve inside `window`, scaled, each reduced
/// to at most about [`MAX_POINTS`] points by keeping the min and max of
/// each bucket.
fn segments(points: &[(f64, f64)], window: Window, x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let clipped = clip(points, window);
    let scaled = clipped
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

/// A time axis: the window it shows, its ticks and its label.
struct TimeAxis {
    window: Window,
    axis: Axis,
}

impl TimeAxis {
    fn new(window: Window, note: &str) -> Self {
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
fn time_axes(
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

/// `text` with every control character replaced by U+FFFD: XML 1.0 allows
/// no C0 control but tab and line breaks, and a line break has no place in
/// a label either.
fn plain(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { '\u{fffd}' } else { c })
        .collect()
}

fn render(
    format: PlotFormat,
    options: &PlotOptions,
    mut panels: Vec<Panel>,
    times: impl Iterator<Item = f64>,
    out: &mut dyn Write,
) -> Result<(), PlotError> {
    if !crate::raster::register_fonts() {
        return Err(PlotError::Font);
    }
    if panels.is_empty() {
        panels.push(Panel {
            names: Vec::new(),
            quantity: None,
            unit: None,
            curves: Vec::new(),
        });
    }
    for panel in &mut panels {
        panel.names = panel.names.iter().map(|n| plain(n)).collect();
        panel.unit = panel.unit.as_deref().map(plain);
    }
    let x = time_axes(options, &panels, times);
    let size = plot_size(panels.len());
    let title = plain(&options.title);
    match format {
        PlotFormat::Svg => {
            let mut text = String::new();
            let area = SVGBackend::with_string(&mut text, size).into_drawing_area();
            draw(area, &title, &panels, &x).map_err(PlotError::Backend)?;
            Ok(out.write_all(text.as_bytes())?)
        }
        PlotFormat::Png => {
            let (w, h) = size;
            let mut pixels = vec![255u8; 3 * w as usize * h as usize];
            let area = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            draw(area, &title, &panels, &x).map_err(PlotError::Backend)?;
            let png = crate::raster::encode_png(&pixels, w, h).map_err(PlotError::Backend)?;
            Ok(out.write_all(&png)?)
        }
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    x: &[TimeAxis],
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
    let whole = x.last().map_or(Window { lo: 0.0, hi: 1.0 }, |t| t.window);
    let y_axes: Vec<Axis> = panels.iter().map(|p| p.y_axis(whole)).collect();
    let ticks = y_axes.iter().flat_map(|y| {
        let ticks = [y.lo, y.hi, 0.5 * (y.lo + y.hi), 0.9 * y.lo + 0.1 * y.hi];
        ticks.map(|v| y.tick(v))
    });
    let layout = Layout {
        y_labels: ticks.map(|t| width(&t)).max().unwrap_or(0) + 45,
        legend: panels
            .iter()
            .flat_map(|p| {
                p.curves
                    .iter()
                    .map(|c| width(&truncate(&c.label, LEGEND_CHARS)))
            })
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
    x: &[TimeAxis],
    y: &Axis,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let (plot_area, legend) = area.split_horizontally(w.saturating_sub(layout.legend));
    // The zoomed chart, when there is one, takes the larger share.
    let charts = match x {
        [_, _] => {
            let (pw, _) = plot_area.dim_in_pixel();
            let (left, right) = plot_area.split_horizontally(pw * 11 / 20);
            vec![left, right]
        }
        _ => vec![plot_area],
    };
    for (chart_area, time) in charts.iter().zip(x) {
        draw_chart(chart_area, panel, time, y, layout)?;
    }
    draw_legend(&legend, panel, h, layout)
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    time: &TimeAxis,
    y: &Axis,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let x = &time.axis;
    let mut chart = ChartBuilder::on(area)
        .margin_top(15)
        .margin_bottom(5)
        .margin_left(10)
        .margin_right(10)
        .x_label_area_size(45)
        .y_label_area_size(layout.y_labels)
        .build_cartesian_2d(x.lo..x.hi, y.lo..y.hi)?;
    let x_fmt = |v: &f64| x.tick(*v);
    let y_fmt = |v: &f64| y.tick(*v);
    let (chart_width, _) = area.dim_in_pixel();
    chart
        .configure_mesh()
        .x_desc(x.desc.as_str())
        .y_desc(y.desc.as_str())
        .x_labels(if chart_width < 600 { 6 } else { 10 })
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(layout.font.clone())
        .axis_desc_style((FAMILY, 16))
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;

    let mut drawn = false;
    for curve in &panel.curves {
        let style = colour(curve.colour).stroke_width(2);
        for seg in segments(&curve.points, time.window, x, y) {
            drawn = true;
            if seg.len() == 1 {
                let dot = Circle::new(seg[0], 3, colour(curve.colour).filled());
                chart.draw_series(std::iter::once(dot))?;
            } else if curve.dashed {
                chart.draw_series(DashedLineSeries::new(seg, 8, 5, style))?;
            } else {
                chart.draw_series(LineSeries::new(seg, style))?;
            }
        }
    }
    if !drawn {
        let style = layout.font.pos(Pos::new(HPos::Center, VPos::Center));
        let centre = (0.5 * (x.lo + x.hi), 0.5 * (y.lo + y.hi));
        chart.draw_series(std::iter::once(Text::new("no data", centre, style)))?;
    }
    Ok(())
}

/// Legend rows; what does not fit is summarised on the last row.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    panel: &Panel,
    h: u32,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let labels: Vec<String> = panel
        .curves
        .iter()
        .map(|c| truncate(&c.label, LEGEND_CHARS))
        .collect();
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
        if curve.dashed {
            for x in [10, 20, 30] {
                legend.draw(&PathElement::new(vec![(x, yy), (x + 5, yy)], swatch))?;
            }
        } else {
            legend.draw(&PathElement::new(vec![(10, yy), (34, yy)], swatch))?;
        }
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
