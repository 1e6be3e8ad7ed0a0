//! Work-precision table: for each tolerance `rtol` = 1e-3 ... 1e-9 and
//! each method, the time of a run, its right-hand-side evaluations and
//! steps, and its error against a tight reference run, on the relief valve,
//! the check-valve cylinder (a switching law) and a chain of 100 masses.
//! Prints a table; asserts nothing. Run with `cargo bench --bench precision`
//! (`-- MODEL` for the models whose name contains MODEL).
//!
//! The error of a run is the largest difference from the reference over
//! every output row and column, as a fraction of that column's range in the
//! reference. The reference is Radau5 at `rtol = atol = 1e-10` (Rodas4 when
//! Radau5 fails there and Rodas4 does not; a failure is printed); the
//! table's first line per model gives its distance from the other method at
//! the same tolerance, the floor below which the error column means
//! nothing. Each run's absolute
//! tolerance (a fraction of each state's scale, as `--atol` is) equals its
//! `rtol`, as in Hairer and Wanner's work-precision diagrams: with bgc's
//! default `atol` a tight `rtol` would measure the default instead.

mod common;

use bgc::runtime::solver::Method;
use bgc::sim::run::{self, Overrides};
use std::time::Instant;

/// The tolerance of the reference runs (tighter ones grind on the valve's
/// seat contacts: `rtol = atol = 1e-11` takes 1.9 million steps to reach
/// t = 0.048).
const REFERENCE: f64 = 1e-10;

/// Loads one of the table's models.
type Loader = fn() -> Model;

/// The rows of a run: time, then the outputs.
type Rows = Vec<Vec<f64>>;

struct Model {
    name: &'static str,
    eqs: bgc::equations::Equations,
    graph: bgc::graph::BondGraph,
    base: Overrides,
}

fn load(name: &'static str, text: &str, base: Overrides) -> Model {
    let derived = bgc::derive(text);
    let eqs = derived
        .equations
        .unwrap_or_else(|| panic!("{name} does not derive"));
    let graph = derived.checked.graph.expect("a derived model has a graph");
    Model {
        name,
        eqs,
        graph,
        base,
    }
}

struct Run {
    rows: Rows,
    seconds: f64,
    steps: usize,
    rejected: usize,
    rhs: usize,
    method: &'static str,
    failed: Option<f64>,
}

/// Runs `model` with `method` at `rtol`; the time is the best of `repeats`.
fn run(model: &Model, method: Method, rtol: f64, repeats: usize) -> Run {
    let overrides = Overrides {
        rtol: Some(rtol),
        atol: Some(rtol),
        method: Some(method),
        ..model.base.clone()
    };
    let plan = run::plan(&model.graph, &overrides).expect("the settings are valid");
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let mut rows = Rows::new();
        let start = Instant::now();
        let (report, outcome) = run::simulate(&model.eqs, &plan, &mut |t, values| {
            let mut row = Vec::with_capacity(values.len() + 1);
            row.push(t);
            row.extend_from_slice(values);
            rows.push(row);
            Ok(())
        });
        best = best.min(start.elapsed().as_secs_f64());
        last = Some((report, outcome.is_err(), rows));
    }
    let (report, failed, rows) = last.expect("at least one run");
    Run {
        rows,
        seconds: best,
        steps: report.stats.steps,
        rejected: report.stats.rejected,
        rhs: report.stats.rhs_evals,
        method: report.method.map_or("-", Method::name),
        failed: failed.then_some(report.t_reached),
    }
}

/// The largest difference of `rows` from `reference` over the rows both
/// have, as a fraction of each column's range in the reference.
fn error(rows: &Rows, reference: &Rows) -> f64 {
    let columns = reference.first().map_or(0, |r| r.len());
    let mut worst: f64 = 0.0;
    for c in 1..columns {
        let (lo, hi) = reference
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r[c]), hi.max(r[c]))
            });
        let range = (hi - lo).max(f64::MIN_POSITIVE);
        for (row, reference) in rows.iter().zip(reference) {
            worst = worst.max((row[c] - reference[c]).abs() / range);
        }
    }
    worst
}

fn print_model(model: &Model) {
    let mut reference = run(model, Method::Radau5, REFERENCE, 1);
    let mut check = run(model, Method::Rodas4, REFERENCE, 1);
    for r in [&reference, &check] {
        if let Some(t) = r.failed {
            println!(
                "\n{} at rtol = atol = {REFERENCE:.0e} failed at t = {t:.4e} ({} steps)",
                r.method, r.steps
            );
        }
    }
    if reference.failed.is_some() && check.failed.is_none() {
        std::mem::swap(&mut reference, &mut check);
    }
    println!(
        "\n{}: {} states, {} rows; reference {} at rtol = atol = {REFERENCE:.0e} ({} steps), {} there differs by {:.1e} of range",
        model.name,
        model.eqs.n_states(),
        reference.rows.len(),
        reference.method,
        reference.steps,
        check.method,
        error(&check.rows, &reference.rows)
    );
    println!(
        "{:>8} {:>8} {:>8} {:>10} {:>8} {:>9} {:>10} {:>10}",
        "rtol", "method", "chosen", "time [ms]", "steps", "rejected", "rhs evals", "error"
    );
    for exponent in 3..=9 {
        let rtol = 10f64.powi(-exponent);
        for &(method, name) in Method::ALL {
            let r = run(model, method, rtol, 3);
            let failed = r
                .failed
                .map_or(String::new(), |t| format!("  (failed at t = {t:.4e})"));
            println!(
                "{:>8.0e} {:>8} {:>8} {:>10.2} {:>8} {:>9} {:>10} {:>10.1e}{failed}",
                rtol,
                name,
                r.method,
                r.seconds * 1e3,
                r.steps,
                r.rejected,
                r.rhs,
                error(&r.rows, &reference.rows)
            );
        }
    }
}

fn model_file(name: &str) -> String {
    let path = format!("{}/models/{name}.bg", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn main() {
    let filter = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_default();
    println!(
        "bgc work-precision table (release build; time = best of 3 runs of the integration alone)"
    );
    let models: [(&str, Loader); 3] = [
        ("relief_valve", || {
            let dt = Overrides {
                dt: Some(1e-3),
                ..Overrides::default()
            };
            load("relief_valve", &model_file("relief_valve"), dt)
        }),
        ("check_valve_cylinder", || {
            load(
                "check_valve_cylinder",
                &model_file("check_valve_cylinder"),
                Overrides::default(),
            )
        }),
        ("chain N = 100", || {
            let ten_seconds = Overrides {
                t_end: Some(10.0),
                dt: Some(0.01),
                ..Overrides::default()
            };
            load("chain N = 100", &common::chain(100), ten_seconds)
        }),
    ];
    for (name, make) in models {
        if name.contains(&filter) {
            print_model(&make());
        }
    }
}
