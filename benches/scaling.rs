//! Scaling benchmark: every stage (check, derive, equations, explain, draw,
//! emit, and sim with each solver) on chains, stars and hub junctions from
//! 1e2 to 1e5 bonds, each measurement in a child process of its own under a
//! memory and a time limit, its time and peak memory printed in a table
//! with the growth of the time per tenfold size, so that a super-linear
//! stage shows up (a linear stage grows about 10 times). Asserts nothing.
//!
//! `cargo bench --bench scaling` runs it all; `-- --max 10000` stops at
//! 1e4 bonds, `-- --stage draw` (repeatable) and `-- --family hub` keep
//! one stage or family; `BENCH_LIMIT` (seconds, default 60) and
//! `BENCH_MEMORY` (MB, default 4096) set the limits of each child. A
//! stage that hits a limit is not run at the larger sizes.

mod common;

use common::{Family, FAMILIES};
use std::time::Instant;

const STAGES: &[&str] = &[
    "check",
    "derive",
    "equations",
    "explain",
    "draw",
    "emit",
    "sim-dopri5",
    "sim-radau5",
    "sim-rodas4",
    "sim-auto",
];

/// Runs one stage on one model in this process; gives a short note.
fn stage(name: &str, text: &str, t_end: f64) -> Result<String, String> {
    let derived = || {
        let d = bgc::derive(text);
        match (d.checked.graph, d.checked.causality, d.equations) {
            (Some(g), Some(c), Some(e)) => Ok((g, c, e)),
            _ => Err("the model does not derive".to_string()),
        }
    };
    match name {
        "check" => {
            let checked = bgc::check(text);
            Ok(format!("{} diagnostics", checked.diagnostics.len()))
        }
        "derive" => derived().map(|(_, _, e)| format!("{} states", e.states.len())),
        "equations" => {
            let (g, c, e) = derived()?;
            let d = bgc::teach::derivation::derivation(&g, &c, &e);
            Ok(format!("{} bytes", bgc::teach::render::text(&d).len()))
        }
        "explain" => {
            let checked = bgc::check(text);
            let (Some(g), Some(c)) = (&checked.graph, &checked.causality) else {
                return Err("no causality".into());
            };
            Ok(format!(
                "{} bytes",
                bgc::teach::explain::explain(g, c).text().len()
            ))
        }
        "draw" => {
            let checked = bgc::check(text);
            let (Some(g), Some(c)) = (&checked.graph, &checked.causality) else {
                return Err("no causality".into());
            };
            let drawing = bgc::draw::layout(bgc::draw::scene(g, c));
            Ok(format!("{} bytes", bgc::draw::svg::write(&drawing).len()))
        }
        "emit" => {
            let (_, _, e) = derived()?;
            let sources = bgc::syntax::SourceMap::single("model.bg", text);
            let input = bgc::codegen::Input {
                file: "model.bg",
                sources: &sources,
                equations: &e,
            };
            let options = bgc::codegen::Options {
                solver: true,
                main: true,
            };
            Ok(format!(
                "{} bytes",
                bgc::codegen::emit_rust(&input, &options).code.len()
            ))
        }
        sim if sim.starts_with("sim-") => {
            use bgc::runtime::solver::Method;
            let method = match &sim[4..] {
                "dopri5" => Method::Dopri5,
                "radau5" => Method::Radau5,
                "rodas4" => Method::Rodas4,
                _ => Method::Auto,
            };
            let (_, _, e) = derived()?;
            let overrides = bgc::sim::run::Overrides {
                given: bgc::sim::run::Given {
                    t_end: Some(t_end),
                    dt: Some(t_end / 100.0),
                    ..Default::default()
                },
                method: Some(method),
                ..Default::default()
            };
            let plan = bgc::sim::run::plan(&e, &overrides).map_err(|_| "no plan".to_string())?;
            let (report, outcome) = bgc::sim::run::simulate(&e, &plan, &mut |_, _| Ok(()));
            let steps = report.stats.steps + report.stats.rejected;
            match outcome {
                Ok(()) => Ok(format!("{steps} steps")),
                Err(_) => Ok(format!("{steps} steps, failed")),
            }
        }
        other => Err(format!("unknown stage {other}")),
    }
}

/// The child: runs `stage` on the model in `file`, prints `time peak note`.
fn child(stage_name: &str, file: &str, t_end: f64) {
    let text = std::fs::read_to_string(file).expect("the model file");
    let start = Instant::now();
    let note = stage(stage_name, &text, t_end).unwrap_or_else(|e| format!("error: {e}"));
    println!(
        "{:.6}\t{:.1}\t{note}",
        start.elapsed().as_secs_f64(),
        common::peak_mb()
    );
}

/// One measurement: seconds, peak MB and a note, or why there is none.
enum Cell {
    Done(f64, f64, String),
    Limit(String),
}

fn measure(stage_name: &str, file: &std::path::Path, t_end: f64, limit: f64, memory: u64) -> Cell {
    let args = [
        stage_name.to_string(),
        file.display().to_string(),
        t_end.to_string(),
    ];
    let out = match common::run_child(&args, limit, Some(memory)) {
        Ok(out) => out,
        Err(why) => return Cell::Limit(why),
    };
    let mut fields = out.trim().splitn(3, '\t');
    let seconds = fields.next().and_then(|v| v.parse().ok());
    let peak = fields.next().and_then(|v| v.parse().ok());
    match (seconds, peak) {
        (Some(s), Some(p)) => Cell::Done(s, p, fields.next().unwrap_or("").into()),
        _ => Cell::Limit("no measurement".into()),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--child") {
        let t_end = args.get(i + 3).and_then(|v| v.parse().ok()).unwrap_or(1.0);
        child(&args[i + 1], &args[i + 2], t_end);
        return;
    }
    let value = |flag: &str| -> Vec<String> {
        args.windows(2)
            .filter(|w| w[0] == flag)
            .map(|w| w[1].clone())
            .collect()
    };
    let max: usize = value("--max")
        .first()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let stages: Vec<String> = match value("--stage") {
        s if s.is_empty() => STAGES.iter().map(|s| s.to_string()).collect(),
        s => s,
    };
    let families: Vec<&Family> = match value("--family") {
        f if f.is_empty() => FAMILIES.iter().collect(),
        f => FAMILIES
            .iter()
            .filter(|x| f.iter().any(|n| n == x.name))
            .collect(),
    };
    let env = |key: &str, default: f64| {
        std::env::var(key)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let limit = env("BENCH_LIMIT", 60.0);
    let memory = env("BENCH_MEMORY", 4096.0) as u64;
    let dir = std::env::temp_dir().join(format!("bgc-scaling-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    println!("limits: {limit:.0} s and {memory} MB per measurement; growth = time ratio per tenfold bonds");
    println!(
        "{:<9} {:>7} {:>7}  {:<11} {:>9} {:>9} {:>7}  note",
        "family", "bonds", "size", "stage", "time [s]", "peak [MB]", "growth"
    );
    for family in families {
        let sizes: Vec<usize> = [100, 1_000, 10_000, 100_000]
            .into_iter()
            .filter(|&b| b <= max)
            .map(|b| family.size_for(b))
            .collect();
        let mut files = Vec::new();
        for &n in &sizes {
            let path = dir.join(format!("{}_{n}.bg", family.name));
            std::fs::write(&path, (family.make)(n)).expect("write the model");
            files.push((n, path));
        }
        for stage_name in &stages {
            let mut previous: Option<f64> = None;
            for (n, path) in &files {
                let bonds = (family.bonds)(*n);
                let cell = measure(stage_name, path, family.t_end, limit, memory);
                match cell {
                    Cell::Done(s, p, note) => {
                        let growth = previous
                            .filter(|&q| q > 1e-3)
                            .map_or(String::new(), |q| format!("{:.1}", s / q));
                        println!(
                            "{:<9} {bonds:>7} {n:>7}  {stage_name:<11} {s:>9.3} {p:>9.1} {growth:>7}  {note}",
                            family.name
                        );
                        previous = Some(s);
                    }
                    Cell::Limit(why) => {
                        println!(
                            "{:<9} {bonds:>7} {n:>7}  {stage_name:<11} {:>9} {:>9} {:>7}  {why}",
                            family.name, "-", "-", ""
                        );
                        break;
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
