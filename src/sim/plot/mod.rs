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
//!
//! `mod.rs` holds the public face (formats, errors, options, `plot` and
//! `sweep_plot`) and the panels and curves a plot is made of; `axes.rs`
//! the axes (ranges, ticks, decade factors, the zoomed transient);
//! `draw.rs` the drawing with plotters (title, panels, charts, legends).

use std::fmt;
use std::io::{self, Write};
use std::path::Path;

use super::trajectory::Trajectory;
use super::window::Window;

mod axes;
mod draw;

use axes::{axis_quantity, Axis};
use draw::{plain, render};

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
