//! The robust-simulation family of `tests/robust/family.rs` (issue 11), run
//! with each method: per case and method, the method `auto` chose, the
//! steps accepted and rejected, the right-hand sides, the fallbacks the
//! driver needed (its recovery record, as `--stats` prints it: which method
//! covered how much time, restarts at switching points, holds, method
//! switches), the wall time (best of three) and the worst error against the
//! case's reference as a fraction of each column's range. Prints a table;
//! asserts nothing (the test asserts the default runs). Run with `cargo
//! bench --bench robust [-- FILTER]`, FILTER a part of a case's name.
//!
//! `cargo bench --bench robust -- --rtol-grid [FILTER]` runs instead every
//! case of the family and every model of `models/` and the std-parts
//! exercises at `--rtol` 1e-3, 1e-4, ..., 1e-10 with auto, radau5 and rodas4
//! (and dopri5 where auto chose it): per case and method, a cell per rtol
//! holding the worst error against the case's reference in units of that
//! rtol (of each column's range), or the failure's code; then each failure
//! with its time and steps.

#[path = "../tests/robust/family.rs"]
mod family;
#[path = "robust/grid.rs"]
mod grid;

use bgc::runtime::solver::recovery::RecoveryStats;
use bgc::runtime::solver::Method;
use bgc::sim::run;
use std::time::Instant;

/// The remedies of the recovery, when any was needed.
fn remedies(r: &RecoveryStats) -> String {
    [
        (r.surface_restarts, "restart"),
        (r.surface_holds, "hold"),
        (r.fresh_restarts, "fresh"),
        (r.fallbacks, "fallback"),
        (r.stiffness_switches, "stiff"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{what} {n}"))
    .collect::<Vec<_>>()
    .join(", ")
}

/// The run's `W0018` (an output cancelling its states), when it warned.
fn warned(report: &run::Report) -> &'static str {
    if report.warnings.iter().any(|d| d.code.as_str() == "W0018") {
        " [W0018]"
    } else {
        ""
    }
}

fn main() {
    let filter = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_default();
    if std::env::args().any(|a| a == "--rtol-grid") {
        grid::run(&filter);
        return;
    }
    println!(
        "{:<30} {:<7} {:<7} {:>7} {:>6} {:>8} {:>5} {:>8} {:>9}  fallbacks (time%/steps per method; remedies)",
        "case", "solver", "chosen", "steps", "rej", "rhs", "zeno", "wall ms", "error"
    );
    for case in family::cases() {
        if !case.name.contains(&filter) {
            continue;
        }
        let reference = case.reference();
        for (method, name) in Method::ALL {
            let method = (*method != Method::Auto).then_some(*method);
            let mut wall = f64::INFINITY;
            let mut last = None;
            for _ in 0..3 {
                let start = Instant::now();
                let run = case.run(method, None);
                wall = wall.min(start.elapsed().as_secs_f64());
                last = Some(run);
            }
            let (report, rows) = last.expect("three runs");
            let error = match &rows {
                Ok(rows) => format!("{:.2e}", family::worst_error(rows, &reference)),
                Err(e) => e.split(':').next().unwrap_or("failed").to_string(),
            };
            let s = &report.stats;
            println!(
                "{:<30} {:<7} {:<7} {:>7} {:>6} {:>8} {:>5} {:>8.1} {:>9}  {}{}{}{}",
                case.name,
                name,
                report.method.map_or("-", |m| m.name()),
                s.steps,
                s.rejected,
                s.rhs_evals,
                s.zeno_holds,
                wall * 1e3,
                error,
                family::coverage(&report),
                if report.methods.switched() && report.recovery != RecoveryStats::default() {
                    "; "
                } else {
                    ""
                },
                remedies(&report.recovery),
                warned(&report),
            );
        }
    }
}
