//! What the benchmarks share: the generated chain of masses.

use std::fmt::Write;

/// A chain of `n` masses, each joined to the next (the last to a wall) by
/// a spring and a damper in parallel; the first mass is pushed by a constant
/// force from t = 0.
pub fn chain(n: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model chain{n}\nparam m = 1\nparam k = 100\nparam b = 0.5\nparam F = 1"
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
