//! `bgc sweep model.bg --param yo=0..0.005/5`: one run per parameter value,
//! in parallel; one CSV and one plot with a curve per value.

use super::output::Claims;
use super::report::print_diagnostics;
use super::sim::{claim_outputs, fail, load, Loaded, PlotArgs, RunArgs};
use super::ColorChoice;
use bgc::diagnostics::{number, Diagnostic};
use bgc::runtime::csv::push_number;
use bgc::sim::plan::derived_override;
use bgc::sim::plot::{sweep_plot_with, SweepRun};
use bgc::sim::sweep::{check_axes, PointResult, SweepAxis};
use std::io::{self, IsTerminal};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `bgc sweep`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc sweep models/rlc_series.bg --param R=0.5..2/4 --plot rlc_sweep.svg
  bgc sweep models/relief_valve.bg --param yo=0..0.005/5 -o sweep.csv --plot sweep.png
  bgc sweep models/rlc_series.bg --param R=0.5,1,2 --param L=1,2   # a 3 x 2 grid")]
pub struct SweepArgs {
    /// The model file.
    pub file: PathBuf,
    /// A swept parameter: `NAME=START..STOP/COUNT` (COUNT values from START
    /// to STOP, both included: `R=1..2/5` is 1, 1.25, 1.5, 1.75, 2) or
    /// `NAME=V1,V2,...`, in the parameter's unit or in one written after
    /// them (`p=80..120/5 [bar]`). Several `--param`s sweep every combination.
    #[arg(long = "param", value_name = "SPEC", required = true, value_parser = SweepAxis::parse)]
    pub params: Vec<SweepAxis>,
    /// Write the CSV here instead of to stdout.
    #[arg(short, long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Threads to run the points on (default: all cores).
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
    /// Print each point's solver work and the wall time to stderr.
    #[arg(long)]
    pub stats: bool,
    /// Never show the count of runs done.
    #[arg(long)]
    pub no_progress: bool,
    #[command(flatten, next_help_heading = "Plot (one curve per point)")]
    pub plot: PlotArgs,
    #[command(
        flatten,
        next_help_heading = "Run settings (each replaces the model's)"
    )]
    pub run: RunArgs,
}

/// The CSV comment line after the rows of a point that failed:
/// `# failed: R = 2 at t = 0.0108: E0041 the solver stopped ...`.
fn failed_line(point: &str, r: &PointResult, d: &Diagnostic) -> String {
    format!(
        "# failed: {point} at t = {}: {} {}\n",
        number(r.report.t_reached),
        d.code.as_str(),
        d.message.replace('\n', " ")
    )
}

/// The unit a parameter is written in, which its swept values are in.
fn param_unit(graph: &bgc::graph::BondGraph, name: &str) -> Option<String> {
    let id = graph.param_by_name(name)?;
    graph.params[id.0]
        .unit
        .as_ref()
        .map(|u| u.unit.text.clone())
}

fn label(args: &SweepArgs, graph: &bgc::graph::BondGraph, values: &[f64]) -> String {
    args.params
        .iter()
        .zip(values)
        .map(|(a, v)| {
            let unit = param_unit(graph, &a.name).map_or(String::new(), |u| format!(" {u}"));
            format!("{} = {}{unit}", a.name, number(*v))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn run(args: &SweepArgs, color: ColorChoice) -> u8 {
    if args.run.solver == Some(super::sim::SolverArg::Exact) {
        eprintln!("error: `--solver exact` is for `bgc sim`; a sweep runs an integrator (`--solver auto`)");
        return 2;
    }
    let mut claims = Claims::reading(&[&args.file]);
    let (out, plot) = match claim_outputs(&mut claims, args.output.as_deref(), &args.plot) {
        Ok(outputs) => outputs,
        Err(code) => return code,
    };
    let overrides = args.run.overrides();
    if let Err(message) = check_axes(&args.params, &overrides) {
        eprintln!("error: {message}");
        return 2;
    }
    let loaded = match load(&args.file, &overrides, color, &mut claims) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let warnings: Vec<_> = args
        .params
        .iter()
        .filter_map(|a| {
            let defs = &loaded.model.equations().definitions;
            let id = defs.param_by_name(&a.name)?;
            derived_override(defs, id, &format!("--param {}=...", a.name))
        })
        .collect();
    print_diagnostics(color, loaded.model.sources(), &warnings);
    let names: Vec<&str> = args.params.iter().map(|a| a.name.as_str()).collect();
    let title = format!(
        "{}: sweep of {}",
        loaded.model.graph().name,
        names.join(", ")
    );
    let plot_options = match args.plot.options(&loaded, title) {
        Ok(options) => options,
        Err(code) => return code,
    };
    let threads = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let total: usize = args.params.iter().map(|a| a.values.len()).product();
    let tty = !args.no_progress && io::stderr().is_terminal();
    let start = Instant::now();
    let progress = |k: usize| {
        if tty {
            eprint!("\r{k}/{total} runs done");
        }
    };
    let results = match loaded
        .model
        .sweep(&overrides, &args.params, threads, &progress)
    {
        Ok(results) => results,
        Err(errors) => {
            fail(color, loaded.model.sources(), &errors);
            return 1;
        }
    };
    let wall = start.elapsed();
    if tty {
        eprint!("\r{}\r", " ".repeat(40));
    }
    let text = csv_text(args, &loaded, &results);
    if let Err(code) = out.write_all_and_finish(text.as_bytes(), "the CSV") {
        return code;
    }
    let code = report_points(args, color, &loaded, &results);
    if let Some(plot) = plot {
        let runs: Vec<SweepRun> = results
            .iter()
            .map(|r| SweepRun {
                label: label(args, loaded.model.graph(), &r.values),
                trajectory: r.trajectory.clone(),
                failed_at: r.error.as_ref().map(|_| r.report.t_reached),
            })
            .collect();
        if let Err(code) =
            plot.write(|format, out| sweep_plot_with(format, &runs, &plot_options, out))
        {
            return code;
        }
    }
    if args.stats {
        print_stats(args, &loaded, &results, threads, wall);
    }
    code
}

/// The sweep's CSV: the swept values, then each point's rows; a failed
/// point's comment line after its rows.
fn csv_text(args: &SweepArgs, loaded: &Loaded, results: &[PointResult]) -> String {
    let (columns, units) = loaded.model.equations().columns();
    let mut text = String::new();
    for axis in &args.params {
        let unit = param_unit(loaded.model.graph(), &axis.name);
        text.push_str(&bgc::runtime::csv::field(&axis.name, unit.as_deref()));
        text.push(',');
    }
    text.push_str(
        &bgc::runtime::csv::header_line(&bgc::runtime::csv::fields(&columns, &units))
            .unwrap_or_default(),
    );
    for r in results {
        for (t, row) in r.trajectory.times.iter().zip(&r.trajectory.rows) {
            for &v in r.values.iter().chain([t]) {
                push_number(&mut text, v);
                text.push(',');
            }
            for v in row {
                push_number(&mut text, *v);
                text.push(',');
            }
            text.pop();
            text.push('\n');
        }
        if let Some(d) = &r.error {
            text.push_str(&failed_line(
                &label(args, loaded.model.graph(), &r.values),
                r,
                d,
            ));
        }
    }
    text
}

/// Prints each point's warnings and failure (with the point), then the
/// failed points; the exit code (1 if any point failed).
fn report_points(
    args: &SweepArgs,
    color: ColorChoice,
    loaded: &Loaded,
    results: &[PointResult],
) -> u8 {
    let mut failed = Vec::new();
    for r in results {
        let point = label(args, loaded.model.graph(), &r.values);
        let warnings: Vec<_> = r
            .report
            .warnings
            .iter()
            .map(|w| w.clone().with_note(format!("in the run with {point}")))
            .collect();
        print_diagnostics(color, loaded.model.sources(), &warnings);
        if let Some(d) = &r.error {
            let d = d.clone().with_note(format!("in the run with {point}"));
            print_diagnostics(color, loaded.model.sources(), &[d]);
            failed.push(format!("{point} (at t = {})", number(r.report.t_reached)));
        }
    }
    if failed.is_empty() {
        0
    } else {
        let others = if failed.len() < results.len() {
            "; the other points are complete"
        } else {
            ""
        };
        eprintln!(
            "error: {} of {} points failed: {}{others}",
            failed.len(),
            results.len(),
            failed.join(", ")
        );
        1
    }
}

/// `--stats`: each point's steps, then the threads and the wall time.
fn print_stats(
    args: &SweepArgs,
    loaded: &Loaded,
    results: &[PointResult],
    threads: usize,
    wall: std::time::Duration,
) {
    for r in results {
        let s = &r.report.stats;
        eprintln!(
            "{:<24} {:>7} steps {:>6} rejected {:>8} rhs {:>6} LU",
            label(args, loaded.model.graph(), &r.values),
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.lu_decomps
        );
    }
    eprintln!(
        "{} runs on {} threads in {:.3} s",
        results.len(),
        threads.min(results.len()).max(1),
        wall.as_secs_f64()
    );
}
