//! Scaling benchmark of the front stages (parse .. compile) on generated
//! chains and hub junctions of 1e3 .. 1e6 bonds: the time of each stage and
//! the peak memory after it, with the growth exponent between sizes, so
//! that a super-linear stage shows up. Prints a table; asserts nothing.
//!
//! Run with `cargo bench --bench stages` (all families up to 1e5 bonds),
//! or `cargo bench --bench stages -- FAMILY... [--max BONDS]` with the
//! families `chain`, `chain-units`, `hub`, `hub-c`, `hub-r`, `hub-i`
//! (and `--max BONDS`, 100000 by default, up to 1000000). The stages:
//! `bgc check` is parse .. derive, `compile` builds the tapes (`bgc sim`'s
//! start), `equations` is the derivation `bgc equations` prints. Each size runs in
//! a child process of its own (`common::run_child`), so that its peak memory
//! (`VmHWM`) is its own. Each stage's time is its CPU time (the machine may be
//! shared: the wall time would count the waits for a core too); the wall time
//! of `bgc check` is given beside its CPU time.
//!
//! Issue 15's target is `check` (parse .. derive) of a 100k-bond chain in
//! under 1 s, in under 1 KB per bond, linear up to 1M bonds:
//! `cargo bench --bench stages -- chain --max 1000000`. `B/bond` is the
//! child's whole peak resident memory over its bonds (the strict measure:
//! it counts the program and the model's text); `+B/bond` is what the stages
//! added to the peak before them, which is what grows with the model.
//! With `STAGE_PEAK=1` in the environment, each stage's peak is its own
//! (the high-water mark is reset before it, on Linux): it shows which stage
//! sets the peak, and the memory a stage frees (the AST, once the graph is
//! built) no longer hides behind the stages before it.

mod common;

use std::time::Instant;

/// The stages timed, in pipeline order.
const STAGES: [&str; 8] = [
    "parse",
    "elaborate",
    "graph",
    "dimensions",
    "causality",
    "derive",
    "compile",
    "equations",
];

/// The model of `family` with about `bonds` bonds.
fn generate(family: &str, bonds: usize) -> Option<String> {
    Some(match family {
        "chain" => common::chain((bonds / 6).max(1)),
        "chain-units" => common::chain_with_units((bonds / 6).max(1)),
        "hub" => common::hub((bonds / 3).max(1)),
        "hub-c" => common::hub_of("C", "0", bonds.max(2) - 1),
        "hub-r" => common::hub_of("R", "0", bonds.max(2) - 1),
        "hub-i" => common::hub_of("I", "1", bonds.max(2) - 1),
        _ => return None,
    })
}

/// Runs every stage on one model and prints `bonds`, then `wall cpu peak`
/// per stage, on one line (the child's side).
fn child(family: &str, bonds: usize) {
    let text = generate(family, bonds).expect("a known family");
    // The memory before the first stage: the program and the model's text.
    let base = common::peak_mb();
    let mut out = Vec::new();
    let mut cpu = common::cpu_s();
    let own_peaks = std::env::var_os("STAGE_PEAK").is_some();
    let mut lap = |start: Instant| {
        let now = common::cpu_s();
        out.push(Lap {
            wall: start.elapsed().as_secs_f64(),
            cpu: now - cpu,
            peak: common::peak_mb(),
        });
        if own_peaks {
            // Linux: the high-water mark starts again from the current RSS.
            let _ = std::fs::write("/proc/self/clear_refs", "5");
        }
        cpu = now;
    };
    let mut sink = bgc::diagnostics::Sink::new();
    // The text moves into the source map, as `bgc::check_file` takes it.
    let mut sources = bgc::syntax::SourceMap::single("model.bg", text);
    let start = Instant::now();
    let model = bgc::syntax::parse(&sources.files()[0].text, &mut sink);
    lap(start);
    let start = Instant::now();
    let root = bgc::elaborate::RootFile {
        key: "model.bg".into(),
        name: "model.bg".into(),
    };
    // What `bgc::check_file` keeps of each stage: the AST goes into the
    // flat model, whose statements are dropped once the graph is built.
    let mut flat = bgc::elaborate::elaborate(
        model,
        &root,
        &mut sources,
        &mut bgc::elaborate::NoFiles,
        &mut sink,
    );
    lap(start);
    let start = Instant::now();
    let graph = bgc::graph::build(&flat, &mut sink);
    flat.drop_items();
    lap(start);
    let start = Instant::now();
    let dimensions = bgc::dimensions::check(&graph, &mut sink);
    lap(start);
    let start = Instant::now();
    let causality = bgc::causality::assign(&graph, &mut sink);
    lap(start);
    let errors = sink.has_errors();
    let start = Instant::now();
    let eqs = bgc::equations::derive(&graph, &causality, &dimensions, &mut sink);
    lap(start);
    let start = Instant::now();
    let plan = bgc::sim::run::plan(&eqs, &Default::default());
    let compiled = plan.ok().map(|p| eqs.compile(&p.params).is_ok());
    lap(start);
    // `bgc equations`: the derivation as text.
    let start = Instant::now();
    let text = bgc::teach::render::text(&bgc::teach::derivation::derivation(
        &graph, &causality, &eqs,
    ));
    std::hint::black_box(text);
    lap(start);
    let status = match (errors || sink.has_errors(), compiled) {
        (false, Some(true)) => "ok",
        (true, _) => "errors",
        _ => "no-compile",
    };
    let cells: Vec<String> = out
        .iter()
        .map(|l| format!("{} {} {}", l.wall, l.cpu, l.peak))
        .collect();
    println!(
        "{} {} {} {}",
        graph.bond_count(),
        status,
        base,
        cells.join(" ")
    );
}

/// The time one size may take, all stages together [s].
const LIMIT_S: f64 = 300.0;

/// One stage of one size: its wall and CPU time [s] and the peak memory
/// after it [MB].
struct Lap {
    wall: f64,
    cpu: f64,
    peak: f64,
}

/// One size's results, read back from its child.
struct Run {
    bonds: usize,
    status: String,
    /// The peak memory before the first stage [MB].
    base: f64,
    stages: Vec<Lap>,
}

fn measure(family: &str, bonds: usize) -> Result<Run, String> {
    let text = common::run_child(&[family.to_string(), bonds.to_string()], LIMIT_S, None)?;
    let line = text.lines().last().ok_or("no output")?;
    let words: Vec<&str> = line.split_whitespace().collect();
    let num = |w: &str| w.parse::<f64>().map_err(|e| e.to_string());
    let mut stages = Vec::new();
    for lap in words[3..].chunks(3) {
        stages.push(Lap {
            wall: num(lap[0])?,
            cpu: num(lap[1])?,
            peak: num(lap[2])?,
        });
    }
    Ok(Run {
        bonds: words[0].parse().map_err(|_| "bonds")?,
        status: words[1].to_string(),
        base: num(words[2])?,
        stages,
    })
}

fn report(family: &str, sizes: &[usize]) {
    let peak = if std::env::var_os("STAGE_PEAK").is_some() {
        "its own peak RSS"
    } else {
        "peak RSS after it"
    };
    println!("\n{family}: CPU time of each stage [ms] ^ growth exponent, {peak} [MB]");
    print!("{:>8} {:>8}", "bonds", "status");
    for s in STAGES {
        print!(" {s:>20}");
    }
    println!(
        " {:>10} {:>10} {:>9} {:>8} {:>8}",
        "check cpu", "check wall", "peak [MB]", "B/bond", "+B/bond"
    );
    let mut previous: Option<Run> = None;
    for &size in sizes {
        let run = match measure(family, size) {
            Ok(run) => run,
            Err(e) => {
                println!("{size:>8} {e}");
                break;
            }
        };
        print!("{:>8} {:>8}", run.bonds, run.status);
        for (k, lap) in run.stages.iter().enumerate() {
            let growth = previous.as_ref().map_or(String::new(), |p| {
                let e = common::exponent(p.stages[k].cpu, lap.cpu, p.bonds, run.bonds);
                format!("^{e:.2}")
            });
            print!(" {:>8.1}{growth:>6}{:>6.0}", lap.cpu * 1e3, lap.peak);
        }
        // `bgc check`: parse .. derive, and its peak memory.
        let cpu: f64 = run.stages[..6].iter().map(|s| s.cpu).sum();
        let wall: f64 = run.stages[..6].iter().map(|s| s.wall).sum();
        let peak = run.stages[..6].iter().map(|s| s.peak).fold(0.0, f64::max);
        let per_bond = |mb: f64| mb * 1048576.0 / run.bonds as f64;
        println!(
            " {:>10.1} {:>10.1} {:>9.1} {:>8.0} {:>8.0}",
            cpu * 1e3,
            wall * 1e3,
            peak,
            per_bond(peak),
            per_bond(peak - run.base)
        );
        let slow = run.stages.iter().map(|s| s.wall).sum::<f64>() > 60.0;
        previous = Some(run);
        if slow {
            println!("(larger sizes skipped: this one took over a minute)");
            break;
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        child(&args[1], args[2].parse().expect("a size"));
        return;
    }
    let mut max = 100_000;
    let mut families = Vec::new();
    let mut words = args.iter().filter(|a| *a != "--bench");
    while let Some(a) = words.next() {
        if a == "--max" {
            max = words.next().and_then(|m| m.parse().ok()).unwrap_or(max);
        } else if generate(a, 10).is_some() {
            families.push(a.clone());
        }
    }
    if families.is_empty() {
        families = ["chain", "chain-units", "hub", "hub-c", "hub-r", "hub-i"]
            .map(String::from)
            .into();
    }
    let sizes: Vec<usize> = [1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000]
        .into_iter()
        .filter(|&s| s <= max)
        .collect();
    println!("bgc front-stage scaling (release build; one run per size, each in its own process)");
    if let Ok(load) = std::fs::read_to_string("/proc/loadavg") {
        let minute = load.split_whitespace().next().unwrap_or("?");
        println!("load average at the start: {minute}");
    }
    for family in &families {
        report(family, &sizes);
    }
}
