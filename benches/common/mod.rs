//! What the benchmarks share: the generated chain of masses.

use std::fmt::Write;

/// A chain of `n` masses, each joined to the next (the last to a wall) by
/// a spring and a damper in parallel; the first mass is pushed by a constant
/// force from t = 0.
pub fn chain(n: usize) -> String {
    chain_of(n, ["", "", "", ""])
}

/// The same chain with units on its parameters, so that the dimension
/// check runs on every law, bond and junction.
#[allow(dead_code)] // used by the pipeline bench only
pub fn chain_with_units(n: usize) -> String {
    chain_of(n, [" [kg]", " [N/m]", " [N s/m]", " [N]"])
}

fn chain_of(n: usize, [m, k, b, f]: [&str; 4]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model chain{n}\nparam m = 1{m}\nparam k = 100{k}\nparam b = 0.5{b}\nparam F = 1{f}"
    );
    let _ = writeln!(s, "Se force = F\nSf wall = 0\nbond push: force -> v1");
    for i in 1..=n {
        let next = if i < n {
            format!("v{}", i + 1)
        } else {
            "wall".to_string()
        };
        let _ = writeln!(
            s,
            "1 v{i}\nI mass{i} = m\nbond m{i}: v{i} -> mass{i}\n\
             0 F{i}\n1 d{i}\nC spring{i} = 1/k\nR damper{i} = b\n\
             bond a{i}: v{i} -> F{i}\nbond b{i}: F{i} -> {next}\nbond c{i}: F{i} -> d{i}\n\
             bond s{i}: d{i} -> spring{i}\nbond r{i}: d{i} -> damper{i}"
        );
    }
    let _ = writeln!(s, "output x1 = spring1.q [m]");
    s
}
