//! The `--rtol-grid` mode of `benches/robust.rs`: every case of the family
//! and every model file that simulates, at each rtol of [`RTOLS`] and each
//! stiff method (and dopri5 where `auto` chose it at the default rtol).

use crate::family::{self, Rows};
use bgc::runtime::solver::Method;
use bgc::sim::run::{self, Given, Overrides};

/// The grid of `--rtol`.
pub const RTOLS: [f64; 8] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];

/// The model files checked besides the family, against themselves at
/// `REFERENCE_RTOL`.
const FILES: &[&str] = &[
    "models/dc_motor.bg",
    "models/hydraulic_cylinder.bg",
    "models/lc_oscillator.bg",
    "models/mass_spring_damper.bg",
    "models/orifice_tank.bg",
    "models/rc_circuit.bg",
    "models/relief_valve_composed.bg",
    "models/relief_valve_table.bg",
    "models/rlc_series.bg",
    "models/two_mass.bg",
    "docs/exercises/14-valve-assembly/solution.bg",
    "docs/exercises/15-hydraulic-press/solution.bg",
];

/// The reference rtol of a model file.
const REFERENCE_RTOL: f64 = 1e-11;

/// A run: the report and the rows or the diagnostic.
type Outcome = (run::Report, Result<Rows, String>);

/// One row of the grid: a name, a runner and a reference.
struct Subject {
    name: String,
    run: Box<dyn Fn(Option<Method>, Option<f64>) -> Outcome>,
    reference: Rows,
}

fn file_subject(path: &'static str) -> Subject {
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    let model = bgc::Model::from_file(&full).unwrap_or_else(|e| panic!("{path}: {e}"));
    let run = move |method: Option<Method>, rtol: Option<f64>| {
        let overrides = Overrides {
            given: Given {
                rtol,
                ..Given::default()
            },
            method,
            set: Vec::new(),
        };
        family::simulate(&model, &overrides)
    };
    let reference = run(Some(Method::Radau5), Some(REFERENCE_RTOL))
        .1
        .unwrap_or_else(|e| panic!("{path} (reference): {e}"));
    let name = path.rsplit('/').take(2).collect::<Vec<_>>();
    Subject {
        name: format!("{}/{}", name[1], name[0]),
        run: Box::new(run),
        reference,
    }
}

fn subjects(filter: &str) -> Vec<Subject> {
    let mut all = Vec::new();
    for case in family::cases() {
        if case.name.contains(filter) {
            let reference = case.reference();
            all.push(Subject {
                name: case.name.clone(),
                run: Box::new(move |m, r| case.run(m, r)),
                reference,
            });
        }
    }
    for path in FILES {
        if path.contains(filter) {
            all.push(file_subject(path));
        }
    }
    all
}

/// The cell of one run, and its failure line if it failed.
fn cell(subject: &Subject, method: &str, rtol: f64, outcome: &Outcome) -> (String, Option<String>) {
    let (report, rows) = outcome;
    match rows {
        Ok(rows) => {
            let error = family::worst_error(rows, &subject.reference) / rtol;
            (format!("{error:.2}"), None)
        }
        Err(e) => {
            let code = e.split(':').next().unwrap_or("failed").to_string();
            let line = format!(
                "{:<34} {:<7} {:>6.0e} {} at t = {:.3e} after {} steps ({} rejected): {}",
                subject.name,
                method,
                rtol,
                code,
                report.t_reached,
                report.stats.steps,
                report.stats.rejected,
                e.split(": ").nth(1).unwrap_or(""),
            );
            (code, Some(line))
        }
    }
}

/// Prints the grid of the subjects whose name contains `filter`.
pub fn run(filter: &str) {
    print!("{:<34} {:<7}", "case (error / rtol, of range)", "solver");
    for r in RTOLS {
        print!(" {r:>7.0e}");
    }
    println!(" {:>9}", "steps");
    let mut failures = Vec::new();
    for subject in subjects(filter) {
        let chosen = (subject.run)(None, None).0.method;
        let mut methods = vec![
            (None, "auto"),
            (Some(Method::Radau5), "radau5"),
            (Some(Method::Rodas4), "rodas4"),
        ];
        if chosen == Some(Method::Dopri5) {
            methods.push((Some(Method::Dopri5), "dopri5"));
        }
        for (method, name) in methods {
            print!("{:<34} {:<7}", subject.name, name);
            let mut steps = 0;
            for rtol in RTOLS {
                let outcome = (subject.run)(method, Some(rtol));
                steps += outcome.0.stats.steps;
                let (text, failure) = cell(&subject, name, rtol, &outcome);
                print!(" {text:>7}");
                failures.extend(failure);
            }
            println!(" {steps:>9}");
        }
    }
    println!("\nfailures: {}", failures.len());
    for line in failures {
        println!("{line}");
    }
}
