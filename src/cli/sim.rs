//! `bgc sim model.bg`: simulate a model, stream its outputs as CSV, plot them.

use super::output::{write_error, Claims, Destination, FileOutput};
use super::report::{print_diagnostics, summary_line};
use super::{derive_model, ColorChoice};
use bgc::diagnostics::Diagnostic;
use bgc::graph::BondGraph;
use bgc::runtime::solver::Method;
use bgc::sim::csv::CsvWriter;
use bgc::sim::plot::{self, PlotError, PlotFormat, PlotOptions};
use bgc::sim::run::{Overrides, Plan, Report, RunError, SetValue};
use bgc::syntax::SourceMap;
use bgc::{LoadError, Model};
use std::io::{self, IsTerminal};
use std::path::PathBuf;
use std::time::{Duration, Instant};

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

/// A model ready to run, and its plan.
pub(crate) struct Loaded {
    pub model: Model,
    pub plan: Plan,
}

/// Reads, checks and derives a model and resolves its plan; prints the
/// diagnostics (warnings too). The files it imports and its tables' files
/// join the inputs of `claims`. `Err(exit code)` when it cannot run.
pub(crate) fn load(
    path: &std::path::Path,
    overrides: &Overrides,
    color: ColorChoice,
    claims: &mut Claims,
) -> Result<Loaded, u8> {
    let derived = derive_model(path, claims)?;
    let checked = &derived.checked;
    print_diagnostics(color, &checked.sources, &checked.diagnostics);
    let model = match Model::from_derived(derived) {
        Ok(model) => model,
        Err(LoadError::Invalid(derived)) => {
            if let Some(line) = summary_line(&derived.checked.diagnostics) {
                eprintln!("error: {line}");
            }
            return Err(1);
        }
        Err(LoadError::Read(error)) => {
            eprintln!("error: {error}");
            return Err(2);
        }
    };
    let plan = match model.plan(overrides) {
        Ok(plan) => plan,
        Err(errors) => {
            fail(color, model.sources(), &errors);
            return Err(1);
        }
    };
    print_diagnostics(color, model.sources(), &plan.warnings);
    Ok(Loaded { model, plan })
}

/// Prints errors and the closing line.
pub(crate) fn fail(color: ColorChoice, sources: &SourceMap, errors: &[Diagnostic]) {
    print_diagnostics(color, sources, errors);
    if let Some(line) = summary_line(errors) {
        eprintln!("error: {line}");
    }
}

/// A progress bar on stderr, drawn at most ten times a second, only when
/// stderr is a terminal and the run has lasted half a second.
struct Progress {
    enabled: bool,
    t_start: f64,
    t_end: f64,
    start: Instant,
    last: Instant,
    drawn: bool,
}

impl Progress {
    fn new(enabled: bool, t_start: f64, t_end: f64) -> Self {
        let now = Instant::now();
        Progress {
            enabled: enabled && io::stderr().is_terminal(),
            t_start,
            t_end,
            start: now,
            last: now,
            drawn: false,
        }
    }

    fn update(&mut self, t: f64) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if now.duration_since(self.start) < Duration::from_millis(500)
            || now.duration_since(self.last) < Duration::from_millis(100)
        {
            return;
        }
        self.last = now;
        self.drawn = true;
        let frac = ((t - self.t_start) / (self.t_end - self.t_start)).clamp(0.0, 1.0);
        let width = 40;
        let done = (frac * width as f64) as usize;
        eprint!(
            "\r[{}{}] {:5.1}%  t = {:<12.6}",
            "=".repeat(done),
            " ".repeat(width - done),
            100.0 * frac,
            t
        );
    }

    fn finish(&mut self) {
        if self.drawn {
            eprint!("\r{}\r", " ".repeat(72));
        }
    }
}

/// The plot's format, from its path; a path that names none is a usage
/// error, reported before anything runs.
pub(crate) fn plot_format(path: &std::path::Path) -> Result<PlotFormat, u8> {
    PlotFormat::of_path(path).map_err(|_| {
        eprintln!(
            "error: cannot plot to {}: use a .svg or .png path",
            path.display()
        );
        2
    })
}

/// Claims a run's outputs before the run (see `output`): the CSV
/// destination (`-o`, or standard output) and the plot of `--plot`, if any.
/// `Err` is the exit code, the error printed.
pub(crate) fn claim_outputs(
    claims: &mut Claims,
    output: Option<&std::path::Path>,
    plot: &PlotArgs,
) -> Result<(Destination, Option<PlotOutput>), u8> {
    let out = Destination::open(claims, output)?;
    let plot = plot
        .plot
        .as_deref()
        .map(|p| PlotOutput::claim(claims, p))
        .transpose()?;
    Ok((out, plot))
}

/// A plot to draw after the run: its format, path and claimed file.
pub(crate) struct PlotOutput {
    pub format: PlotFormat,
    pub path: PathBuf,
    pub file: FileOutput,
}

impl PlotOutput {
    /// Claims the plot file `path` (before the run: see `output`).
    pub(crate) fn claim(claims: &mut Claims, path: &std::path::Path) -> Result<Self, u8> {
        let format = plot_format(path)?;
        Ok(PlotOutput {
            format,
            path: path.to_path_buf(),
            file: claims.claim(path)?,
        })
    }

    /// Writes the plot that `draw` writes into the claimed file, and puts
    /// it in place; exit code 2 when drawing or writing fails (the file
    /// is then left as it was).
    pub(crate) fn write(
        self,
        draw: impl FnOnce(PlotFormat, &mut dyn io::Write) -> Result<(), PlotError>,
    ) -> Result<(), u8> {
        let mut dest = Destination::File(self.file);
        let what = dest.name("the plot");
        match draw(self.format, &mut dest) {
            Ok(()) => write_error(dest.finish(), &what),
            Err(PlotError::Write(io::ErrorKind::BrokenPipe, _)) => Ok(()),
            Err(PlotError::Write(_, message)) => {
                eprintln!("error: cannot write {what}: {message}");
                Err(2)
            }
            Err(e) => {
                eprintln!(
                    "error: cannot write the plot `{}`: {e}",
                    self.path.display()
                );
                Err(2)
            }
        }
    }
}

pub(crate) fn run(args: &SimArgs, color: ColorChoice) -> u8 {
    let mut claims = Claims::reading(&[&args.file]);
    let (out, plot) = match claim_outputs(&mut claims, args.output.as_deref(), &args.plot) {
        Ok(outputs) => outputs,
        Err(code) => return code,
    };
    let loaded = match load(&args.file, &args.run.overrides(), color, &mut claims) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let plot_options = match args.plot.options(&loaded, plot_title(loaded.model.graph())) {
        Ok(options) => options,
        Err(code) => return code,
    };
    let exact = args.run.solver == Some(SolverArg::Exact);
    if let (true, Err(errors)) = (exact, loaded.model.check_exact()) {
        fail(color, loaded.model.sources(), &errors);
        return 1;
    }
    let (names, units) = loaded.model.equations().columns();
    if names.is_empty() {
        eprintln!(
            "warning: the model has no states and no outputs: only the time column is written"
        );
    }
    let csv_name = out.name("the CSV");
    let mut csv = match CsvWriter::new(out, &bgc::runtime::csv::fields(&names, &units)) {
        Ok(csv) => csv,
        Err(e) => {
            eprintln!("error: cannot write {csv_name}: {e}");
            return 2;
        }
    };
    let mut traj = plot.as_ref().map(|_| loaded.model.trajectory());
    let mut progress = Progress::new(
        !args.no_progress,
        loaded.plan.settings.t_start,
        loaded.plan.settings.t_end,
    );
    let start = Instant::now();
    let mut on_row = |t: f64, values: &[f64]| {
        progress.update(t);
        if let Some(traj) = traj.as_mut() {
            traj.push(t, values);
        }
        csv.write_row(t, values)
    };
    let (report, outcome) = if exact {
        match loaded.model.simulate_exact_rows(&loaded.plan, &mut on_row) {
            Ok(run) => run,
            Err(errors) => {
                fail(color, loaded.model.sources(), &errors);
                return 1;
            }
        }
    } else {
        loaded.model.simulate_rows(&loaded.plan, &mut on_row)
    };
    let wall = start.elapsed();
    progress.finish();
    print_diagnostics(color, loaded.model.sources(), &report.warnings);
    let mut code = 0;
    match outcome {
        Ok(()) => {}
        Err(RunError::Model(d)) => {
            // The rows before the failure are kept (and said to be).
            fail(color, loaded.model.sources(), &[d]);
            code = 1;
        }
        Err(RunError::Io(e)) if e.kind() == io::ErrorKind::BrokenPipe => return 0,
        Err(RunError::Io(e)) => {
            eprintln!("error: cannot write {csv_name}: {e}");
            return 2;
        }
    }
    let finished = csv.into_inner().and_then(Destination::finish);
    if let Err(code) = write_error(finished, &csv_name) {
        return code;
    }
    if let (Some(plot), Some(traj)) = (plot, &traj) {
        if let Err(code) =
            plot.write(|format, out| plot::plot_with(format, traj, &plot_options, out))
        {
            return code;
        }
    }
    if args.stats {
        eprint!("{}", stats_table(&report, wall, exact));
        if let Some(line) = stop_line(&loaded, &report) {
            eprintln!("{line}");
        }
    }
    code
}

/// The `--stats` line of a run that a `stop when` condition ended.
pub(crate) fn stop_line(loaded: &Loaded, report: &Report) -> Option<String> {
    let stop = &loaded.model.graph().stops[report.stopped_by?];
    let text = loaded.model.sources().text(stop.span);
    let text: Vec<&str> = text.split_whitespace().collect();
    Some(format!(
        "stopped       at t = {} by `{}`",
        bgc::diagnostics::number(report.t_reached),
        text.join(" ")
    ))
}

/// The `--stats` table; `exact` for a run of `--solver exact`, whose
/// "steps" are propagations and "LU" matrix exponentials.
pub(crate) fn stats_table(report: &Report, wall: Duration, exact: bool) -> String {
    let s = &report.stats;
    let method = match report.method {
        _ if exact => "exact (matrix exponential)",
        m => m.map_or("-", method_name),
    };
    let per_rhs = if s.rhs_evals > 0 {
        format!(
            " ({:.2} us per rhs incl. solver)",
            wall.as_secs_f64() * 1e6 / s.rhs_evals as f64
        )
    } else {
        String::new()
    };
    format!(
        "solver        {method}\n\
         {}\
         steps         {} accepted, {} rejected\n\
         rhs evals     {}\n\
         jacobians     {}\n\
         LU            {} ({})\n\
         events        {} ({} Zeno holds)\n\
         {}\
         rows          {} (t reached {})\n\
         wall time     {:.3} s{per_rhs}\n",
        method_spans(report),
        s.steps,
        s.rejected,
        s.rhs_evals,
        s.jac_evals,
        s.lu_decomps,
        report.linear_algebra,
        s.events,
        s.zeno_holds,
        recovery_line(&report.recovery),
        report.rows,
        report.t_reached,
        wall.as_secs_f64(),
    )
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Dopri5 => "dopri5",
        Method::Radau5 => "radau5",
        Method::Rodas4 => "rodas4",
        Method::Auto => "-",
    }
}

/// The methods that covered the run, when there was more than one: each
/// span (the first ones), then the totals per method.
fn method_spans(report: &Report) -> String {
    let log = &report.methods;
    if !log.switched() {
        return String::new();
    }
    let mut out = String::new();
    for span in log.spans() {
        out.push_str(&format!(
            "  {:<11} t = {} .. {} ({} steps)\n",
            method_name(span.method),
            bgc::diagnostics::number(span.t_start),
            bgc::diagnostics::number(span.t_end),
            span.steps
        ));
    }
    if log.more > 0 {
        out.push_str(&format!("  ... {} more spans\n", log.more));
    }
    let methods = [Method::Dopri5, Method::Radau5, Method::Rodas4];
    let totals: Vec<String> = methods
        .iter()
        .zip(&log.totals)
        .filter(|(_, (_, steps))| *steps > 0)
        .map(|(m, (time, steps))| {
            format!(
                "{} {} s ({} steps)",
                method_name(*m),
                bgc::diagnostics::number(*time),
                steps
            )
        })
        .collect();
    out.push_str(&format!("  in total    {}\n", totals.join(", ")));
    out
}

/// The remedies the solver needed, when it needed any.
fn recovery_line(s: &bgc::runtime::solver::recovery::RecoveryStats) -> String {
    let parts: Vec<String> = [
        (s.surface_restarts, "switching-point restarts"),
        (s.surface_holds, "holds at a switching surface"),
        (s.fresh_restarts, "fresh restarts"),
        (s.fallbacks, "method fallbacks"),
        (s.stiffness_switches, "stiffness switches"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    if parts.is_empty() {
        String::new()
    } else {
        format!("recovery      {}\n", parts.join(", "))
    }
}
