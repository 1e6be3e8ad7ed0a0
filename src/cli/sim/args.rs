//! The command line of `bgc sim`: the run settings and plot options (both
//! shared with `bgc sweep`), the solver's names, and the parsers of
//! numbers, settings and `--set` assignments.

use super::Loaded;
use bgc::graph::BondGraph;
use bgc::runtime::solver::Method;
use bgc::sim::plot::PlotOptions;
use bgc::sim::run::{Overrides, SetValue};
use std::path::PathBuf;

/// `--solver`: one of the runtime's methods (named as in [`Method::ALL`]),
/// or `exact`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverArg {
    /// An integrator.
    Method(Method),
    /// The exact solution of a linear time-invariant model (`bgc sim` only).
    Exact,
}

/// What `--help` says of a method.
fn method_help(method: Method) -> &'static str {
    match method {
        Method::Auto => "Explicit unless the model is clearly stiff at the start (a state's own decay rate times the span over 1000); switches to a stiff method when the run becomes stiff",
        Method::Dopri5 => "Dormand-Prince 5(4), explicit",
        Method::Radau5 => "Radau IIA order 5, implicit (stiff)",
        Method::Rodas4 => "Rosenbrock 4(3), linearly implicit (stiff)",
    }
}

/// The parser of `--solver`: the names of [`Method::ALL`], then `exact`.
fn solver_arg() -> impl clap::builder::TypedValueParser<Value = SolverArg> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    let methods = Method::ALL
        .iter()
        .map(|&(method, name)| PossibleValue::new(name).help(method_help(method)));
    let exact = PossibleValue::new("exact").help(
        "The exact solution of a linear time-invariant model with step or constant \
         inputs (matrix exponential), to round-off (`bgc sim` only)",
    );
    PossibleValuesParser::new(methods.chain([exact]))
        .map(|name| Method::from_name(&name).map_or(SolverArg::Exact, SolverArg::Method))
}

/// Settings shared by `bgc sim` and `bgc sweep`: each replaces the model's.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Start time [s]: the initial state is the state then, rows from here.
    #[arg(long, value_parser = finite, allow_negative_numbers = true)]
    pub t_start: Option<f64>,
    /// End time [s].
    #[arg(long, value_parser = setting("t_end"))]
    pub t_end: Option<f64>,
    /// Interval between output rows [s].
    #[arg(long, value_parser = setting("dt"))]
    pub dt: Option<f64>,
    /// Relative tolerance (1e-14 to 0.1).
    #[arg(long, value_parser = setting("rtol"))]
    pub rtol: Option<f64>,
    /// Absolute tolerance, a fraction of each state's scale (its `nominal`, or its units, parameters and start value, grown with the magnitudes it reaches; 1e-100 to 0.1; default 1e-8, or rtol/100 for an rtol below 1e-6, down to 1e-10).
    #[arg(long, value_parser = setting("atol"))]
    pub atol: Option<f64>,
    /// Largest solver step [s] (a step is also never longer than a twentieth of a periodic input's period).
    #[arg(long, value_parser = setting("max_step"))]
    pub max_step: Option<f64>,
    /// Most step attempts before giving up (at least 1).
    #[arg(long, value_parser = at_least_one)]
    pub max_steps: Option<usize>,
    /// The solver.
    #[arg(long, value_parser = solver_arg())]
    pub solver: Option<SolverArg>,
    /// Give a parameter a value, e.g. `--set R=2.2` (repeatable), in its own unit or in one given: `--set 'R=2.2 [kohm]'`.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = assignment)]
    pub set: Vec<SetValue>,
}

impl RunArgs {
    pub(crate) fn overrides(&self) -> Overrides {
        Overrides {
            given: bgc::runtime::settings::Given {
                t_start: self.t_start,
                t_end: self.t_end,
                dt: self.dt,
                rtol: self.rtol,
                atol: self.atol,
                max_step: self.max_step,
                max_steps: self.max_steps,
            },
            method: match self.solver {
                Some(SolverArg::Method(method)) => Some(method),
                _ => None,
            },
            set: self.set.clone(),
        }
    }
}

/// What to plot and where: shared by `bgc sim` and `bgc sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// Plot the outputs against time (`.svg` or `.png`).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Plot only these outputs, in this order, e.g. `--outputs P,x`.
    #[arg(
        long,
        value_name = "NAME,...",
        value_delimiter = ',',
        requires = "plot"
    )]
    pub outputs: Vec<String>,
    /// Start of the plotted time window [s] (default: the start of the run).
    #[arg(long, value_name = "T", requires = "plot", value_parser = finite)]
    pub from: Option<f64>,
    /// End of the plotted time window [s] (default: the end of the run).
    #[arg(long, value_name = "T", requires = "plot", value_parser = finite)]
    pub to: Option<f64>,
}

/// Arguments of `bgc sim`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc sim models/rlc_series.bg                     # the CSV on stdout
  bgc sim models/relief_valve.bg -o valve.csv --plot valve.png --stats
  bgc sim models/relief_valve.bg --plot p.svg --outputs P,P1 --from 0.09 --to 0.25
  bgc sim models/rlc_series.bg --set R=0.5 --t-end 40 --solver exact")]
pub struct SimArgs {
    /// The model file.
    pub file: PathBuf,
    /// Write the CSV here instead of to stdout.
    #[arg(short, long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Print the solver's work and the wall time to stderr.
    #[arg(long)]
    pub stats: bool,
    /// Never show the progress bar.
    #[arg(long)]
    pub no_progress: bool,
    #[command(flatten, next_help_heading = "Plot")]
    pub plot: PlotArgs,
    #[command(
        flatten,
        next_help_heading = "Run settings (each replaces the model's)"
    )]
    pub run: RunArgs,
}

impl PlotArgs {
    /// The plot's options for a loaded model, or why they cannot be: an
    /// output `--outputs` names that the model lacks, or an empty window
    /// (exit code 2, before any run).
    pub(crate) fn options(&self, loaded: &Loaded, title: String) -> Result<PlotOptions, u8> {
        let (names, _) = loaded.model.equations().columns();
        for name in &self.outputs {
            if !names.contains(name) {
                eprintln!(
                    "error: --outputs names `{name}`, which {} does not have; its outputs are {}",
                    loaded.model.name(),
                    names.join(", ")
                );
                return Err(2);
            }
        }
        if let (Some(from), Some(to)) = (self.from, self.to) {
            if from >= to {
                eprintln!("error: the plot window --from {from} --to {to} is empty: --from must be before --to");
                return Err(2);
            }
        }
        let descriptions = loaded
            .model
            .graph()
            .outputs
            .iter()
            .filter_map(|o| Some((o.name.clone(), o.description.clone()?)))
            .collect();
        Ok(PlotOptions {
            title,
            descriptions,
            outputs: self.outputs.clone(),
            from: self.from,
            to: self.to,
            zoom: true,
        })
    }
}

/// The title of a model's plots: its name and description, not its path.
pub(crate) fn plot_title(graph: &BondGraph) -> String {
    match &graph.description {
        Some(d) => format!("{}: {d}", graph.name),
        None => graph.name.clone(),
    }
}

fn finite(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{s}` is not a finite number")),
    }
}

/// The parser of a setting's option: a number that `graph::settings::setting_error`
/// accepts for `key` (the model's `sim` block is checked by the same rule).
fn setting(key: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |s: &str| match s.trim().parse::<f64>() {
        Ok(v) => match bgc::graph::settings::setting_error(key, v) {
            Some(why) => Err(why),
            None => Ok(v),
        },
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

fn at_least_one(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(0) => Err("must be at least 1".to_string()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("`{s}` is not a whole number")),
    }
}

/// `NAME=VALUE` or `NAME=VALUE [UNIT]`.
fn assignment(s: &str) -> Result<SetValue, String> {
    let Some((name, value)) = s.split_once('=') else {
        return Err(format!("`{s}` is not NAME=VALUE"));
    };
    let name = name.trim();
    if name.is_empty() {
        return Err("the parameter name is empty".to_string());
    }
    let (value, unit) = bgc::sim::run::split_unit(value)?;
    match value.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(SetValue {
            unit,
            ..SetValue::new(name, v)
        }),
        _ => Err(format!("`{}` is not a finite number", value.trim())),
    }
}
