//! Work-precision table: for each tolerance `rtol` = 1e-3 ... 1e-9 and
//! each method, the time of a run, its right-hand-side evaluations and
//! steps, and its error against a tight reference run, on the relief valve,
//! the check-valve cylinder (a switching law) and a chain of 100 masses.
//! Prints a table; asserts nothing. Run with `cargo bench --bench precision`
//! (`-- MODEL` for the models whose name contains MODEL).
//!
//! The error of a run is the largest difference from the reference over
//! every output row and column, as a fraction of that column's range in the
//! reference (`family::worst_error`, shared with the robust-simulation
//! tests; `-` for a run that failed). The reference is Radau5 at
//! `rtol = atol = 1e-10` (Rodas4 when Radau5 fails there and Rodas4 does
//! not; a failure is printed); the table's first line per model gives its
//! distance from the other method at the same tolerance, the floor below
//! which the error column means nothing. Each run's absolute tolerance (a fraction of each state's scale, as `--atol` is) equals its
//! `rtol`, as in Hairer and Wanner's work-precision diagrams: with bgc's
//! default `atol` a tight `rtol` would measure the default instead.

mod common;
#[path = "../tests/robust/family.rs"]
mod family;

use bgc::runtime::solver::Method;
use bgc::sim::run::{Given, Overrides};
use family::{Loaded, Rows};
use std::time::Instant;

/// The tolerance of the reference runs (tighter ones grind on the valve's
/// seat contacts: `rtol = atol = 1e-11` takes 1.9 million steps to reach
/// t = 0.048).
const REFERENCE: f64 = 1e-10;

/// Loads one of the table's models.
type Loader = fn() -> Model;

struct Model {
    name: &'static str,
    loaded: Loaded,
    base: Overrides,
}

struct Run {
    /// The rows, or the diagnostic of the failure (`CODE: message`).
    rows: Result<Rows, String>,
    seconds: f64,
    steps: usize,
    rejected: usize,
    rhs: usize,
    method: &'static str,
    t_reached: f64,
}

/// Runs `model` with `method` at `rtol = atol = tol`; the time (of the
/// whole run: plan, integration, rows) is the best of `repeats`.
fn run(model: &Model, method: Method, tol: f64, repeats: usize) -> Run {
    let mut overrides = model.base.clone();
    overrides.given.rtol = Some(tol);
    overrides.given.atol = Some(tol);
    overrides.method = Some(method);
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let outcome = family::simulate(&model.loaded, &overrides);
        best = best.min(start.elapsed().as_secs_f64());
        last = Some(outcome);
    }
    let (report, rows) = last.expect("at least one run");
    Run {
        rows,
        seconds: best,
        steps: report.stats.steps,
        rejected: report.stats.rejected,
        rhs: report.stats.rhs_evals,
        method: report.method.map_or("-", Method::name),
        t_reached: report.t_reached,
    }
}

/// The error of `run` against `reference` ([`family::worst_error`]), or
/// `-` when either failed.
fn error(run: &Run, reference: &Run) -> String {
    match (&run.rows, &reference.rows) {
        (Ok(rows), Ok(reference)) => format!("{:.1e}", family::worst_error(rows, reference)),
        _ => "-".to_string(),
    }
}

fn print_model(model: &Model) {
    let mut reference = run(model, Method::Radau5, REFERENCE, 1);
    let mut check = run(model, Method::Rodas4, REFERENCE, 1);
    for r in [&reference, &check] {
        if let Err(why) = &r.rows {
            println!(
                "\n{} at rtol = atol = {REFERENCE:.0e} failed at t = {:.4e} ({} steps): {why}",
                r.method, r.t_reached, r.steps
            );
        }
    }
    if reference.rows.is_err() && check.rows.is_ok() {
        std::mem::swap(&mut reference, &mut check);
    }
    println!(
        "\n{}: {} states, {} rows; reference {} at rtol = atol = {REFERENCE:.0e} ({} steps), {} there differs by {} of range",
        model.name,
        model.loaded.eqs.n_states(),
        reference.rows.as_ref().map_or(0, Vec::len),
        reference.method,
        reference.steps,
        check.method,
        error(&check, &reference)
    );
    println!(
        "{:>8} {:>8} {:>8} {:>10} {:>8} {:>9} {:>10} {:>10}",
        "rtol", "method", "chosen", "time [ms]", "steps", "rejected", "rhs evals", "error"
    );
    for exponent in 3..=9 {
        let tol = 10f64.powi(-exponent);
        for &(method, name) in Method::ALL {
            let r = run(model, method, tol, 3);
            let failed = match &r.rows {
                Err(_) => format!("  (failed at t = {:.4e})", r.t_reached),
                Ok(_) => String::new(),
            };
            println!(
                "{:>8.0e} {:>8} {:>8} {:>10.2} {:>8} {:>9} {:>10} {:>10}{failed}",
                tol,
                name,
                r.method,
                r.seconds * 1e3,
                r.steps,
                r.rejected,
                r.rhs,
                error(&r, &reference)
            );
        }
    }
}

fn model(name: &'static str, text: &str, base: Overrides) -> Model {
    Model {
        name,
        loaded: family::load_source(text),
        base,
    }
}

fn main() {
    let filter = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_default();
    println!("bgc work-precision table (release build; time = best of 3 whole runs)");
    let models: [(&str, Loader); 3] = [
        ("relief_valve", || {
            let dt = Overrides::from(Given {
                dt: Some(1e-3),
                ..Given::default()
            });
            model("relief_valve", &family::model_source("relief_valve"), dt)
        }),
        ("check_valve_cylinder", || {
            model(
                "check_valve_cylinder",
                &family::model_source("check_valve_cylinder"),
                Overrides::default(),
            )
        }),
        ("chain N = 100", || {
            let ten_seconds = Overrides::from(Given {
                t_end: Some(10.0),
                dt: Some(0.01),
                ..Given::default()
            });
            model("chain N = 100", &common::chain(100), ten_seconds)
        }),
    ];
    for (name, make) in models {
        if name.contains(&filter) {
            print_model(&make());
        }
    }
}
