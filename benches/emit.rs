//! Benchmark of emitted code against the interpreter: the relief valve and
//! generated chains of N masses (N = 10, 100, 1000; the chain of
//! `benches/pipeline.rs`). For each model, the whole default run (`bgc
//! sim` without the CSV text: compile, integrate, evaluate the outputs), one
//! right-hand side and one Jacobian, each the best of several repetitions,
//! by the library and by the file of `bgc emit-rust` compiled with `rustc
//! -O`. Prints a table; asserts nothing. Run with `cargo bench --bench emit`
//! (needs `rustc` on the path; compiling the chain of 1000 takes a while).

mod common;

use bgc::runtime::solver::OdeSystem;
use bgc::sim::run::{self, Overrides};
use common::chain;
use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// The timings of one side, in seconds.
#[derive(Debug, Clone, Copy)]
struct Timing {
    sim: f64,
    rhs: f64,
    jac: f64,
}

/// How often to repeat: `reps` runs, `calls` evaluations per measurement.
fn counts(n: usize) -> (usize, usize) {
    (
        if n > 500 { 5 } else { 20 },
        (2_000_000 / n.max(1)).max(2_000),
    )
}

fn best(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        f();
        best = best.min(start.elapsed().as_secs_f64());
    }
    best
}

fn interpreted(source: &str) -> Timing {
    let derived = bgc::derive(source);
    let eqs = derived.equations.expect("equations");
    let plan = run::plan(&eqs, &Overrides::default()).expect("a plan");
    let (reps, calls) = counts(eqs.n_states());
    let sim = best(reps, || {
        let (_, outcome) = run::simulate(&eqs, &plan, &mut |t, values| {
            black_box((t, values));
            Ok(())
        });
        outcome.expect("the run");
    });
    let mut model = eqs.compile(&plan.params).expect("compiles");
    let x0 = model.x0.clone();
    let modes = model.true_modes(0.0, &x0);
    let mut dx = vec![0.0; x0.len()];
    let rhs = best(3, || {
        for _ in 0..calls {
            model.rhs(black_box(0.0), black_box(&x0), &modes, &mut dx);
            black_box(&dx);
        }
    }) / calls as f64;
    let jac = match model.bandwidth() {
        Some((ml, mu)) => {
            let mut band = vec![0.0; x0.len() * (ml + mu + 1)];
            best(3, || {
                for _ in 0..calls {
                    model.jacobian_band(black_box(0.0), black_box(&x0), &modes, &mut band);
                    black_box(&band);
                }
            })
        }
        None => {
            let mut jac = vec![0.0; x0.len() * x0.len()];
            best(3, || {
                for _ in 0..calls {
                    model.jacobian(black_box(0.0), black_box(&x0), &modes, &mut jac);
                    black_box(&jac);
                }
            })
        }
    } / calls as f64;
    Timing { sim, rhs, jac }
}

/// The bench program appended to the emitted model: the same three
/// measurements, printed as `sim rhs jac` in seconds.
fn bench_main(reps: usize, calls: usize) -> String {
    format!(
        r#"
fn best(reps: usize, mut f: impl FnMut()) -> f64 {{
    let mut best = f64::INFINITY;
    for _ in 0..reps {{
        let start = std::time::Instant::now();
        f();
        best = best.min(start.elapsed().as_secs_f64());
    }}
    best
}}

fn main() {{
    use std::hint::black_box;
    use solver::OdeSystem;
    let sim = best({reps}, || {{
        let mut model = Model::new(Params::default()).expect("parameters");
        let settings = Settings::new(model.values());
        simulate(&mut model, &settings, &mut |t, values| {{
            black_box((t, values));
            true
        }})
        .expect("the run");
    }});
    let mut model = Model::new(Params::default()).expect("parameters");
    let x0 = model.initial_state().to_vec();
    let modes = model.true_modes(0.0, &x0);
    let mut dx = vec![0.0; N_STATES];
    let rhs = best(3, || {{
        for _ in 0..{calls} {{
            model.rhs(black_box(0.0), black_box(&x0), &modes, &mut dx);
            black_box(&dx);
        }}
    }}) / {calls} as f64;
    let jac = match model.bandwidth() {{
        Some((ml, mu)) => {{
            let mut band = vec![0.0; N_STATES * (ml + mu + 1)];
            best(3, || {{
                for _ in 0..{calls} {{
                    model.jacobian_band(black_box(0.0), black_box(&x0), &modes, &mut band);
                    black_box(&band);
                }}
            }})
        }}
        None => {{
            let mut jac = vec![0.0; N_STATES * N_STATES];
            best(3, || {{
                for _ in 0..{calls} {{
                    model.jacobian(black_box(0.0), black_box(&x0), &modes, &mut jac);
                    black_box(&jac);
                }}
            }})
        }}
    }} / {calls} as f64;
    println!("{{sim:e}} {{rhs:e}} {{jac:e}}");
}}
"#
    )
}

/// Emits, compiles and runs the bench program; gives the timings and the
/// compile time.
fn emitted(name: &str, source: &str, dir: &std::path::Path) -> Result<(Timing, f64), String> {
    let derived = bgc::derive(source);
    let sources = derived.checked.sources;
    let eqs = derived.equations.ok_or("no equations")?;
    let input = bgc::codegen::Input {
        file: name,
        sources: &sources,
        equations: &eqs,
    };
    let (reps, calls) = counts(eqs.n_states());
    let code = bgc::codegen::emit_rust(&input, &bgc::codegen::Options::default()).code
        + &bench_main(reps, calls);
    let src = dir.join(format!("{}.rs", eqs.name));
    let exe = dir.join(&eqs.name);
    std::fs::write(&src, code).map_err(|e| e.to_string())?;
    let start = Instant::now();
    let out = Command::new("rustc")
        .args(["--edition", "2021", "-O"])
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .map_err(|e| format!("cannot run rustc: {e}"))?;
    let compile = start.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let out = Command::new(&exe).output().map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Vec<f64> = text
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect();
    if v.len() != 3 {
        return Err(format!("unexpected output: {text}"));
    }
    Ok((
        Timing {
            sim: v[0],
            rhs: v[1],
            jac: v[2],
        },
        compile,
    ))
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("bgc-bench-emit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let mut cases = vec![(
        "relief_valve".to_string(),
        std::fs::read_to_string(root.join("models/relief_valve.bg")).expect("the relief valve"),
    )];
    for n in [10, 100, 1000] {
        cases.push((format!("chain N = {n}"), chain(n)));
    }
    println!(
        "{:<16} {:>6} {:>9} | {:>10} {:>10} {:>6} | {:>10} {:>10} {:>6} | {:>10} {:>10} {:>6}",
        "model",
        "states",
        "rustc [s]",
        "sim [ms]",
        "emitted",
        "ratio",
        "rhs [us]",
        "emitted",
        "ratio",
        "jac [us]",
        "emitted",
        "ratio"
    );
    for (name, source) in cases {
        let n = bgc::derive(&source).equations.map_or(0, |e| e.n_states());
        let interp = interpreted(&source);
        match emitted(&name, &source, &dir) {
            Ok((emit, compile)) => println!(
                "{:<16} {:>6} {:>9.1} | {:>10.3} {:>10.3} {:>6.2} | {:>10.3} {:>10.3} {:>6.2} | {:>10.3} {:>10.3} {:>6.2}",
                name,
                n,
                compile,
                interp.sim * 1e3,
                emit.sim * 1e3,
                interp.sim / emit.sim,
                interp.rhs * 1e6,
                emit.rhs * 1e6,
                interp.rhs / emit.rhs,
                interp.jac * 1e6,
                emit.jac * 1e6,
                interp.jac / emit.jac,
            ),
            Err(e) => println!("{name:<16} {n:>6} emitted code failed: {e}"),
        }
    }
    println!("ratio: interpreted time / emitted time (the goal: at most 2)");
    let _ = std::fs::remove_dir_all(&dir);
}
