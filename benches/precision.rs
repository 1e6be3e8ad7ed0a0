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
//!
//! `-- --auto [MODEL]` prints `auto`'s table instead: at the default
//! tolerances, on the valve, the cylinder, chains of 100, 1000 and 10000
//! masses (lightly damped and undamped: oscillating, not stiff) and stiff
//! chains (stiff springs, strong dampers), the method `auto` started on
//! and which method covered how much of the run, against each method
//! forced, with its time, steps and error against a tight reference (Radau5
//! or Rodas4 for the stiff models, DOPRI5 for the chains; at `1e-9` for the
//! chains of 10000).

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
    /// Which method covered how much of the run, when more than one did.
    coverage: String,
    t_reached: f64,
}

/// Runs `model` with `method` at `rtol = atol = tol`; the time (of the
/// whole run: plan, integration, rows) is the best of `repeats`.
fn run(model: &Model, method: Method, tol: f64, repeats: usize) -> Run {
    let mut overrides = model.base.clone();
    overrides.given.rtol = Some(tol);
    overrides.given.atol = Some(tol);
    overrides.method = Some(method);
    run_with(model, &overrides, repeats)
}

/// Runs `model` with `overrides`, the time the best of `repeats`.
fn run_with(model: &Model, overrides: &Overrides, repeats: usize) -> Run {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let outcome = family::simulate(&model.loaded, overrides);
        best = best.min(start.elapsed().as_secs_f64());
        last = Some(outcome);
    }
    let (report, rows) = last.expect("at least one run");
    Run {
        coverage: family::coverage(&report),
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
        model.loaded.equations().n_states(),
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
    if std::env::args().any(|a| a == "--auto") {
        auto_table(&filter);
        return;
    }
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

/// A model of `auto`'s table: its settings, and the method of its
/// reference run.
struct Case {
    name: &'static str,
    source: String,
    base: Overrides,
    reference: Method,
    /// The tolerance of the reference (looser for the largest chains).
    tight: f64,
}

/// The output grid `t_end`, `dt`.
fn span(t_end: f64, dt: f64) -> Overrides {
    Overrides::from(Given {
        t_end: Some(t_end),
        dt: Some(dt),
        ..Given::default()
    })
}

fn auto_cases() -> Vec<Case> {
    let case = |name, source, base, reference, tight| Case {
        name,
        source,
        base,
        reference,
        tight,
    };
    let chain = |n, k, b| common::spring_chain(n, k, b, ["", "", "", ""]);
    vec![
        case(
            "relief_valve",
            family::model_source("relief_valve"),
            Overrides::from(Given {
                dt: Some(1e-3),
                ..Given::default()
            }),
            Method::Radau5,
            REFERENCE,
        ),
        case(
            "check_valve_cylinder",
            family::model_source("check_valve_cylinder"),
            Overrides::default(),
            Method::Rodas4,
            REFERENCE,
        ),
        case(
            "chain 100 damped",
            chain(100, 100.0, 0.5),
            span(10.0, 0.01),
            Method::Dopri5,
            REFERENCE,
        ),
        case(
            "chain 100 undamped",
            chain(100, 100.0, 0.0),
            span(10.0, 0.01),
            Method::Dopri5,
            REFERENCE,
        ),
        case(
            "chain 1000 damped",
            chain(1000, 100.0, 0.5),
            span(1.0, 0.01),
            Method::Dopri5,
            REFERENCE,
        ),
        case(
            "chain 1000 undamped",
            chain(1000, 100.0, 0.0),
            span(1.0, 0.01),
            Method::Dopri5,
            REFERENCE,
        ),
        case(
            "chain 10000 damped",
            chain(10000, 100.0, 0.5),
            span(1.0, 0.01),
            Method::Dopri5,
            1e-9,
        ),
        case(
            "chain 10000 undamped",
            chain(10000, 100.0, 0.0),
            span(1.0, 0.01),
            Method::Dopri5,
            1e-9,
        ),
        case(
            "stiff chain 100",
            chain(100, 1e6, 1e4),
            span(1.0, 0.01),
            Method::Radau5,
            REFERENCE,
        ),
        case(
            "stiff chain 1000",
            chain(1000, 1e6, 1e4),
            span(1.0, 0.01),
            Method::Rodas4,
            REFERENCE,
        ),
    ]
}

/// `auto`'s choice at the default tolerances: per model, what `auto` ran
/// (the method it started on, and which method covered how much of the
/// run), against each method forced, with its time, steps and error.
fn auto_table(filter: &str) {
    println!("bgc auto's choice at the default tolerances (release build; time = best of 3 whole runs, 1 for runs over 1 s)");
    println!(
        "{:<22} {:>7} {:>8} {:>10} {:>8} {:>9} {:>10} {:>9}  coverage",
        "model", "solver", "started", "time [ms]", "steps", "rejected", "rhs evals", "error"
    );
    for case in auto_cases() {
        if !case.name.contains(filter) {
            continue;
        }
        let m = model(case.name, &case.source, case.base.clone());
        let mut tight = case.base.clone();
        tight.given.rtol = Some(case.tight);
        tight.given.atol = Some(case.tight);
        tight.method = Some(case.reference);
        let reference = run_with(&m, &tight, 1);
        let n = m.loaded.equations().n_states();
        for &(method, name) in Method::ALL {
            if method == Method::Radau5 && n > 1000 {
                continue;
            }
            let o = Overrides {
                method: Some(method),
                ..case.base.clone()
            };
            let mut r = run_with(&m, &o, 1);
            if r.seconds < 1.0 {
                r = run_with(&m, &o, 3);
            }
            println!(
                "{:<22} {:>7} {:>8} {:>10.2} {:>8} {:>9} {:>10} {:>9}  {}",
                case.name,
                name,
                r.method,
                r.seconds * 1e3,
                r.steps,
                r.rejected,
                r.rhs,
                error(&r, &reference),
                r.coverage
            );
        }
    }
}
