//! Benchmark of the pipeline on generated chains of N masses, springs and
//! dampers, and on the models in `models/`. Prints a table; asserts nothing.
//! Run with `cargo bench --bench pipeline`.

use std::fmt::Write;
use std::time::Instant;

/// A chain of `n` masses joined by springs and dampers, the first one pushed
/// by a force step, the last one tied to the wall.
fn chain(n: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model chain{n}\nparam m = 1\nparam k = 100\nparam b = 0.5\nparam F = 1"
    );
    let _ = writeln!(s, "Se force = F\nbond f: force -> v1");
    for i in 1..=n {
        let _ = writeln!(s, "1 v{i}\nI m{i} = m\nbond m{i}: v{i} -> m{i}");
        let _ = writeln!(
            s,
            "0 s{i}\nC k{i} = 1/k\nR b{i} = b\nbond ks{i}: s{i} -> k{i}"
        );
        let _ = writeln!(
            s,
            "1 d{i}\nbond bd{i}: d{i} -> b{i}\nbond sd{i}: s{i} -> d{i}"
        );
        let _ = writeln!(s, "bond vs{i}: v{i} -> s{i}");
        if i < n {
            let _ = writeln!(s, "bond sv{i}: s{i} -> v{}", i + 1);
        } else {
            let _ = writeln!(s, "Sf wall = 0\nbond w: s{i} -> wall");
        }
    }
    let _ = writeln!(s, "output x1 = k1.q [m]");
    s
}

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let start = Instant::now();
    let value = f();
    (value, start.elapsed().as_secs_f64())
}

fn main() {
    println!(
        "{:<28} {:>10} {:>12} {:>12}",
        "model", "bonds", "parse [ms]", "check [ms]"
    );
    let mut cases: Vec<(String, String)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/models")) {
        let mut paths: Vec<_> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for path in paths {
            if let Ok(text) = std::fs::read_to_string(&path) {
                cases.push((
                    path.file_name().unwrap().to_string_lossy().into_owned(),
                    text,
                ));
            }
        }
    }
    for n in [10, 100, 1000, 10000] {
        cases.push((format!("chain N = {n}"), chain(n)));
    }
    for (name, text) in cases {
        let mut sink = bgc::diagnostics::Sink::new();
        let (model, parse) = time(|| bgc::syntax::parse(&text, &mut sink));
        let _ = model;
        let (checked, check) = time(|| bgc::check(&text));
        let bonds = checked.graph.as_ref().map_or(0, |g| g.graph.edge_count());
        let ok = if checked.has_errors() {
            " (errors)"
        } else {
            ""
        };
        println!(
            "{:<28} {:>10} {:>12.2} {:>12.2}{ok}",
            name,
            bonds,
            parse * 1e3,
            check * 1e3
        );
    }
}
