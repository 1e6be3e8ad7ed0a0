//! `bgc sim model.bg`: simulate a model, stream its outputs as CSV, plot them.
//!
//! Its parts: this file loads the model, claims the outputs and runs;
//! `args.rs` the command line (`SimArgs`, with the run settings and the
//! plot options `bgc sweep` shares); `stats.rs` what a run writes to stderr
//! (the progress bar, the stop line, the `--stats` table).

mod args;
mod stats;

pub(crate) use args::plot_title;
pub use args::{PlotArgs, RunArgs, SimArgs, SolverArg};
use stats::Progress;
pub(crate) use stats::{stats_table, stop_line};

use super::output::{write_error, Claims, Destination, FileOutput};
use super::report::{print_diagnostics, summary_line};
use super::{derive_model, ColorChoice};
use bgc::diagnostics::Diagnostic;
use bgc::sim::csv::CsvWriter;
use bgc::sim::plot::{self, PlotError, PlotFormat};
use bgc::sim::run::{Overrides, Plan, RunError};
use bgc::syntax::SourceMap;
use bgc::{LoadError, Model};
use std::io;
use std::path::PathBuf;
use std::time::Instant;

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
