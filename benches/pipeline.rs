//! Benchmark of the pipeline on generated chains of N masses, springs and
//! dampers, and on the models in `models/`. Prints a table; asserts nothing.
//! Run with `cargo bench --bench pipeline`.

mod common;

use common::{chain, chain_with_units, composed_chain};
use std::time::Instant;

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let start = Instant::now();
    let value = f();
    (value, start.elapsed().as_secs_f64())
}

/// The mean time of one right-hand-side evaluation at the initial state [us].
fn rhs_time(model: &mut bgc::equations::Model) -> f64 {
    use bgc::runtime::solver::OdeSystem;
    let x0 = model.x0.clone();
    let modes = model.true_modes(0.0, &x0);
    let mut dx = vec![0.0; x0.len()];
    let reps = (2_000_000 / x0.len().max(1)).clamp(20, 100_000);
    let start = Instant::now();
    for k in 0..reps {
        model.rhs(1e-9 * k as f64, &x0, &modes, &mut dx);
    }
    start.elapsed().as_secs_f64() * 1e6 / reps as f64
}

fn method_name(m: Option<bgc::runtime::solver::Method>) -> &'static str {
    use bgc::runtime::solver::Method;
    match m {
        Some(Method::Dopri5) => "dopri5",
        Some(Method::Radau5) => "radau5",
        Some(Method::Rodas4) => "rodas4",
        _ => "-",
    }
}

struct Row {
    name: String,
    bonds: usize,
    states: usize,
    front: f64,
    derive: f64,
    sim: f64,
    report: Option<bgc::sim::run::Report>,
    rhs_us: f64,
    failed: Option<String>,
}

/// Parses, checks, derives and simulates one model (with `overrides`).
fn measure(name: &str, text: &str, overrides: &bgc::sim::run::Overrides) -> Row {
    let (checked, front) = time(|| bgc::check(text));
    let mut row = Row {
        name: name.to_string(),
        bonds: checked.graph.as_ref().map_or(0, |g| g.bond_count()),
        states: 0,
        front,
        derive: 0.0,
        sim: 0.0,
        report: None,
        rhs_us: 0.0,
        failed: None,
    };
    let (Some(graph), Some(dimensions), Some(causality)) =
        (&checked.graph, &checked.dimensions, &checked.causality)
    else {
        row.failed = Some("model errors".into());
        return row;
    };
    let mut sink = bgc::diagnostics::Sink::new();
    let (eqs, derive) = time(|| bgc::equations::derive(graph, causality, dimensions, &mut sink));
    row.derive = derive;
    row.states = eqs.n_states();
    let plan = match bgc::sim::run::plan(&eqs, overrides) {
        Ok(plan) => plan,
        Err(_) => {
            row.failed = Some("settings".into());
            return row;
        }
    };
    if let Ok(mut model) = eqs.compile(&plan.params) {
        row.rhs_us = rhs_time(&mut model);
    }
    let ((report, outcome), sim) =
        time(|| bgc::sim::run::simulate(&eqs, &plan, &mut |_, _| Ok(())));
    row.sim = sim;
    if outcome.is_err() {
        row.failed = Some(format!("failed at t = {}", report.t_reached));
    }
    row.report = Some(report);
    row
}

fn print_header() {
    println!(
        "{:<24} {:>7} {:>7} {:>11} {:>11} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9}",
        "model",
        "bonds",
        "states",
        "check [ms]",
        "derive [ms]",
        "sim [ms]",
        "solver",
        "steps",
        "rhs evals",
        "rhs [us]",
        "step [us]"
    );
}

fn print_row(r: &Row) {
    let (solver, steps, rhs) = r.report.as_ref().map_or(("-", 0, 0), |rep| {
        (
            method_name(rep.method),
            rep.stats.steps + rep.stats.rejected,
            rep.stats.rhs_evals,
        )
    });
    let per_step = if steps > 0 {
        r.sim * 1e6 / steps as f64
    } else {
        0.0
    };
    println!(
        "{:<24} {:>7} {:>7} {:>11.2} {:>11.2} {:>9.1} {:>8} {:>8} {:>9} {:>9.3} {:>9.1}{}",
        r.name,
        r.bonds,
        r.states,
        r.front * 1e3,
        r.derive * 1e3,
        r.sim * 1e3,
        solver,
        steps,
        rhs,
        r.rhs_us,
        per_step,
        r.failed
            .as_ref()
            .map_or(String::new(), |f| format!("  ({f})"))
    );
}

fn main() {
    println!("bgc pipeline benchmark (release build; wall times of one run each)");
    println!(
        "check = parse + graph + dimensions + causality; sim = compile + integrate with the model's settings;"
    );
    println!("rhs = one right-hand-side evaluation at x0; step = sim time per step attempt\n");
    print_header();
    if let Ok(entries) = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/models")) {
        let mut paths: Vec<_> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for path in paths {
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            print_row(&measure(&name, &text, &Default::default()));
        }
    }
    println!("\nchains of N masses, springs and dampers, simulated for 10 s (auto solver)\n");
    print_header();
    let ten_seconds = bgc::sim::run::Overrides::from(bgc::sim::run::Given {
        t_end: Some(10.0),
        dt: Some(0.01),
        ..Default::default()
    });
    for n in [10, 100, 1000, 10000] {
        print_row(&measure(&format!("chain N = {n}"), &chain(n), &ten_seconds));
    }
    println!("\nthe same chains written with submodels (an array of N cells and a for loop):");
    println!("check time against the flat text's; the composed text's parse and elaboration");
    println!("(which make the flat model the graph stage takes) in all and per instance\n");
    println!(
        "{:<24} {:>9} {:>11} {:>15} {:>15} {:>16}",
        "model", "instances", "flat [ms]", "composed [ms]", "elaborate [ms]", "per instance [us]"
    );
    for n in [10, 100, 1000, 10000] {
        let (flat, flat_time) = time(|| bgc::check(&chain(n)));
        let text = composed_chain(n);
        let (composed, composed_time) = time(|| bgc::check(&text));
        assert!(!flat.has_errors() && !composed.has_errors());
        let (_, elaborate_time) = time(|| {
            let mut sink = bgc::diagnostics::Sink::new();
            let mut sources = bgc::syntax::SourceMap::single("chain.bg", &text);
            let model = bgc::syntax::parse(&text, &mut sink);
            let root = bgc::elaborate::RootFile {
                key: "chain.bg".into(),
                name: "chain.bg".into(),
            };
            bgc::elaborate::elaborate(
                model,
                &root,
                &mut sources,
                &mut bgc::elaborate::NoFiles,
                &mut sink,
            )
        });
        let instances = composed.flat.as_ref().map_or(0, |f| f.instances.len());
        println!(
            "{:<24} {:>9} {:>11.2} {:>15.2} {:>15.2} {:>16.1}",
            format!("chain N = {n}"),
            instances,
            flat_time * 1e3,
            composed_time * 1e3,
            elaborate_time * 1e3,
            elaborate_time * 1e6 / instances as f64
        );
    }
    dimension_check();
}

/// The cost of the dimension check: `bgc::check` on the chain without
/// units (the check is skipped: the cost before it existed) and with units
/// on its parameters, and the dimension pass alone.
fn dimension_check() {
    println!("\ndimension check on the chains (wall times of one run; best of 3)\n");
    println!(
        "{:>8} {:>8} {:>16} {:>16} {:>16} {:>14}",
        "N", "bonds", "check, no units", "check, units", "dimensions", "per bond"
    );
    for n in [1000, 10000, 100000] {
        let best = |f: &dyn Fn() -> f64| (0..3).map(|_| f()).fold(f64::INFINITY, f64::min);
        let plain = chain(n);
        let with_units = chain_with_units(n);
        let before = best(&|| time(|| bgc::check(&plain)).1);
        let after = best(&|| time(|| bgc::check(&with_units)).1);
        let checked = bgc::check(&with_units);
        assert!(!checked.has_errors(), "the chain builds");
        let graph = checked.graph.expect("the chain builds");
        let bonds = graph.bond_count();
        let pass = best(&|| {
            let mut sink = bgc::diagnostics::Sink::new();
            let (dims, t) = time(|| bgc::dimensions::check(&graph, &mut sink));
            assert!(!sink.has_errors() && dims.bonds().all(|(e, _)| e.determined));
            t
        });
        println!(
            "{:>8} {:>8} {:>13.1} ms {:>13.1} ms {:>13.1} ms {:>11.2} us",
            n,
            bonds,
            before * 1e3,
            after * 1e3,
            pass * 1e3,
            pass * 1e6 / bonds as f64
        );
    }
}
