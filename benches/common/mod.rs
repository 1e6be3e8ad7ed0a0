//! What the benchmarks (and the adversarial tests) share: generated
//! families of models of any size, a chain of masses (flat, and written with
//! submodels: `tests/compose.rs` checks that they are one model), a star, a
//! hub junction with and without an algebraic loop.
#![allow(dead_code)] // each bench and test uses its part

use std::fmt::Write;
use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// This process's peak resident memory so far [MB], from `/proc`'s
/// `VmHWM` (NaN where that is not known: not Linux).
pub fn peak_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// This thread's CPU time so far [s], from `/proc/thread-self/schedstat`
/// (NaN where that is not known: not Linux). On a loaded machine a stage's
/// wall time also counts its waits for a core; this does not.
pub fn cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// Runs this benchmark's own binary again, `exe --child ARGS...`, so that a
/// measurement's peak memory is its own, and gives what it printed. It is
/// stopped after `seconds`, and when `memory_mb` is given it may take that
/// much address space at most (`ulimit -v`); a child stopped or dead says
/// why instead.
pub fn run_child(args: &[String], seconds: f64, memory_mb: Option<u64>) -> Result<String, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut command = match memory_mb {
        Some(mb) => {
            let mut sh = Command::new("sh");
            let script = format!("ulimit -v {}; exec \"$0\" \"$@\"", mb * 1024);
            sh.arg("-c").arg(script).arg(exe);
            sh
        }
        None => Command::new(exe),
    };
    let mut child = command
        .arg("--child")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start: {e}"))?;
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => {
                let mut out = String::new();
                if let Some(mut stdout) = child.stdout.take() {
                    let _ = stdout.read_to_string(&mut out);
                }
                return match status.success() {
                    true => Ok(out),
                    false => Err(format!("died ({status}; memory limit?)")),
                };
            }
            Ok(None) if start.elapsed().as_secs_f64() > seconds => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("over {seconds:.0} s: stopped"));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(format!("lost: {e}")),
        }
    }
}

/// `log(b/a) / log(n_b/n_a)`: how a measurement grows with the size, 1 for
/// linear growth, 2 for quadratic (NaN when a measurement is not positive).
pub fn exponent(a: f64, b: f64, na: usize, nb: usize) -> f64 {
    if a <= 0.0 || b <= 0.0 {
        return f64::NAN;
    }
    (b / a).ln() / (nb as f64 / na as f64).ln()
}

/// A chain of `n` masses, each joined to the next (the last to a wall) by
/// a spring and a damper in parallel; the first mass is pushed by a constant
/// force from t = 0.
pub fn chain(n: usize) -> String {
    chain_of(n, ["", "", "", ""])
}

/// The same chain with units on its parameters, so that the dimension
/// check runs on every law, bond and junction.
pub fn chain_with_units(n: usize) -> String {
    chain_of(n, [" [kg]", " [N/m]", " [N s/m]", " [N]"])
}

fn chain_of(n: usize, units: [&str; 4]) -> String {
    spring_chain(n, 100.0, 0.5, units)
}

/// The chain of [`chain`] with springs of stiffness `k` and dampers of
/// `b` (masses of 1): `b = 0` is undamped (its eigenvalues are imaginary,
/// up to `2 sqrt(k)`); a large `b` with a large `k` is stiff (real parts
/// down to about `-4 b`).
pub fn spring_chain(n: usize, k: f64, b: f64, [m, ku, bu, f]: [&str; 4]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model chain{n}\nparam m = 1{m}\nparam k = {k}{ku}\nparam b = {b}{bu}\nparam F = 1{f}"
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

/// A star: a flow source and a capacitor on one 0-junction with `n`
/// resistors (`n + 2` bonds, one state).
pub fn star(n: usize) -> String {
    let mut s = format!(
        "model star{n}\nSf source = 1\n0 hub\nC c = 1\nbond s: source -> hub\nbond c: hub -> c\n"
    );
    for i in 0..n {
        let _ = writeln!(s, "R r{i} = 1\nbond b{i}: hub -> r{i}");
    }
    s
}

/// A hub: a capacitor on a 0-junction fed through a resistor, with `n`
/// resistor-capacitor branches (`3 n + 4` bonds, `n + 1` states; the
/// Jacobian is an arrow).
pub fn hub(n: usize) -> String {
    hub_with(n, true)
}

/// A hub without its own capacitor: its effort is set by the branches
/// together, an algebraic loop through every branch (`3 n + 3` bonds, `n`
/// states, every state coupled to every other).
pub fn hub_loop(n: usize) -> String {
    hub_with(n, false)
}

fn hub_with(n: usize, capacitor: bool) -> String {
    let mut s = format!(
        "model hub{n}\nparam R = 1\nparam C = 1e-3\nSe source = 1\n1 feed\nR rf = R\n0 hub\n\
         bond s: source -> feed\nbond r: feed -> rf\nbond h: feed -> hub\n"
    );
    if capacitor {
        s.push_str("C ch = C\nbond c: hub -> ch\n");
    }
    for i in 0..n {
        let _ = writeln!(
            s,
            "1 b{i}\nR r{i} = R*(1 + {i}/{n})\nC c{i} = C\n\
             bond x{i}: hub -> b{i}\nbond y{i}: b{i} -> r{i}\nbond z{i}: b{i} -> c{i}"
        );
    }
    s.push_str("output v0 = c0.e [V]\n");
    s
}

/// A generated family of models: its name, its generator and the number of
/// bonds of a model of size `n`.
pub struct Family {
    pub name: &'static str,
    pub make: fn(usize) -> String,
    pub bonds: fn(usize) -> usize,
    /// The end time of a simulation (long enough for a few hundred steps).
    pub t_end: f64,
}

/// The families of the scaling benchmark and the adversarial tests.
pub const FAMILIES: [Family; 4] = [
    Family {
        name: "chain",
        make: chain,
        bonds: |n| 6 * n + 1,
        t_end: 1.0,
    },
    Family {
        name: "star",
        make: star,
        bonds: |n| n + 2,
        t_end: 1.0,
    },
    Family {
        name: "hub",
        make: hub,
        bonds: |n| 3 * n + 4,
        t_end: 0.01,
    },
    Family {
        name: "hub_loop",
        make: hub_loop,
        bonds: |n| 3 * n + 3,
        t_end: 0.01,
    },
];

impl Family {
    /// The size whose model has about `bonds` bonds (the bond count is
    /// linear in the size).
    pub fn size_for(&self, bonds: usize) -> usize {
        let (fixed, per) = ((self.bonds)(0), (self.bonds)(1) - (self.bonds)(0));
        (bonds.saturating_sub(fixed) / per).max(1)
    }
}

/// The same chain written in `.bg` with submodels: an array of `n` cells,
/// each joined to the next by a `for` loop.
pub fn composed_chain(n: usize) -> String {
    format!(
        "model chain{n}
param m = 1 [kg]
param k = 100 [N/m]
param b = 0.5 [N s/m]
param F = 1 [N]
submodel Cell(left, right) \"a mass, joined to the next by a spring and a damper\" {{
    param m [kg]
    param k [N/m]
    param b [N s/m]
    1 v
    I mass = m
    0 F
    1 d
    C spring = 1/k
    R damper = b
    bond inward: left -> v
    bond m: v -> mass
    bond a: v -> F
    bond b: F -> right
    bond c: F -> d
    bond s: d -> spring
    bond r: d -> damper
}}
Se force = F
Sf wall = 0
Cell cell[1..{n}](m = m, k = k, b = b)
bond push: force -> cell[1].left
for i in 1..{last} {{
    bond link[i]: cell[i].right -> cell[i+1].left
}}
bond end: cell[{n}].right -> wall
output x1 = cell[1].spring.q [m]
",
        last = n - 1
    )
}

/// One `junction` (`0` or `1`) driven by a source (a flow source on a
/// 0-junction, an effort source on a 1-junction), with `n` one-ports of
/// `kind` (`C`, `R` or `I`) on it.
#[allow(dead_code)] // used by the stages bench only
pub fn hub_of(kind: &str, junction: &str, n: usize) -> String {
    let source = if junction == "0" { "Sf" } else { "Se" };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model hub{n}\n{source} source = 1\n{junction} hub\nbond in: source -> hub"
    );
    for i in 1..=n {
        let _ = writeln!(s, "{kind} x{i} = 1\nbond b{i}: hub -> x{i}");
    }
    let _ = writeln!(s, "output y = x1.{}", if kind == "I" { "f" } else { "e" });
    s
}
