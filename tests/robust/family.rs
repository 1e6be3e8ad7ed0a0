//! The test family of robust simulation (issue 11): raw switching laws of
//! hydraulics and mechanics, each with an independent reference (a tight
//! run, the same law written without a switching function run tight, or an
//! analytic solution), and the helpers that load, run and compare them.
//! `tests/robust.rs` checks the family; `benches/robust.rs` prints a table
//! of what each case costs and which fallbacks it needed.
#![allow(dead_code)] // the test and the bench each use their part

use bgc::runtime::solver::Method;
use bgc::sim::run::{self, Given, Overrides, RunError, SetValue};

/// A checked model and its equations.
pub type Loaded = bgc::Model;

/// Checks and derives `source`; panics with the diagnostics on an error.
pub fn load_source(source: &str) -> Loaded {
    bgc::Model::from_source(source).unwrap_or_else(|e| panic!("{e}"))
}

/// The text of `models/NAME.bg`.
pub fn model_source(model: &str) -> String {
    let path = format!("{}/models/{model}.bg", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).expect("model file")
}

/// `models/NAME.bg`, loaded.
pub fn load(model: &str) -> Loaded {
    load_source(&model_source(model))
}

/// The rows of a run: `(t, values)`.
pub type Rows = Vec<(f64, Vec<f64>)>;

/// The rows of a run, or its diagnostic (`CODE: message`); and its report.
pub fn simulate(m: &Loaded, overrides: &Overrides) -> (run::Report, Result<Rows, String>) {
    let plan = run::plan(m.equations(), overrides).expect("a valid plan");
    let mut rows = Vec::new();
    let (report, outcome) = run::simulate(m.equations(), &plan, &mut |t, v| {
        rows.push((t, v.to_vec()));
        Ok(())
    });
    let outcome = match outcome {
        Ok(()) => Ok(rows),
        Err(RunError::Model(d)) => Err(format!("{}: {}", d.code.as_str(), d.message)),
        Err(RunError::Io(e)) => Err(e.to_string()),
    };
    (report, outcome)
}

/// The worst error of `rows` against `reference` over every column, as a
/// fraction of that column's range in the reference (`NaN` when the rows
/// differ in number).
pub fn worst_error(rows: &Rows, reference: &Rows) -> f64 {
    if rows.len() != reference.len() || rows.is_empty() {
        return f64::NAN;
    }
    let columns = reference[0].1.len();
    (0..columns)
        .map(|c| {
            let (worst, range) = column_error(rows, reference, c);
            worst / range
        })
        .fold(0.0, f64::max)
}

/// The largest difference of column `c` of `rows` from `reference` over
/// the rows, and the range of that column in the reference.
pub fn column_error(rows: &Rows, reference: &Rows, c: usize) -> (f64, f64) {
    let (lo, hi) = reference
        .iter()
        .map(|(_, v)| v[c])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let worst = rows
        .iter()
        .zip(reference)
        .map(|((_, a), (_, b))| (a[c] - b[c]).abs())
        .fold(0.0, f64::max);
    (worst, hi - lo)
}

/// What a case is checked against.
pub enum Reference {
    /// The same model at this `rtol`.
    Tight(f64),
    /// Another model (the law without a switching function) at this `rtol`.
    Smooth(String, f64),
    /// The columns as functions of time.
    Analytic(fn(f64) -> Vec<f64>),
}

/// One model (at one parameter point) of the family.
pub struct Case {
    pub name: String,
    pub source: String,
    /// `--set` values.
    pub set: Vec<SetValue>,
    pub reference: Reference,
}

impl Case {
    fn overrides(&self, method: Option<Method>, rtol: Option<f64>) -> Overrides {
        Overrides {
            given: Given {
                rtol,
                ..Given::default()
            },
            method,
            set: self.set.clone(),
        }
    }

    /// A run with `method` and `rtol` (`None`: the model's or the default).
    pub fn run(
        &self,
        method: Option<Method>,
        rtol: Option<f64>,
    ) -> (run::Report, Result<Rows, String>) {
        simulate(&load_source(&self.source), &self.overrides(method, rtol))
    }

    /// The reference rows; panics if the reference run fails.
    pub fn reference(&self) -> Rows {
        let (source, rtol) = match &self.reference {
            Reference::Tight(rtol) => (&self.source, *rtol),
            Reference::Smooth(source, rtol) => (source, *rtol),
            Reference::Analytic(f) => {
                let (_, rows) = self.run(None, None);
                let rows = rows.unwrap_or_else(|e| panic!("{}: {e}", self.name));
                return rows.into_iter().map(|(t, _)| (t, f(t))).collect();
            }
        };
        let (_, rows) = simulate(&load_source(source), &self.overrides(None, Some(rtol)));
        rows.unwrap_or_else(|e| panic!("{} (reference): {e}", self.name))
    }
}

/// The raw check valve of the cylinder (`models/check_valve_cylinder.bg`).
pub const CYLINDER_IF: &str = "f = if e > p_crack { Cd*A0*sqrt(2*(e - p_crack)/rho) } else { 0 }";
/// The same law with `max`.
pub const CYLINDER_MAX: &str = "f = Cd*A0*sqrt(2*max(e - p_crack, 0)/rho)";

/// The cylinder with its check valve written as `max`.
pub fn cylinder_max() -> String {
    let source = model_source("check_valve_cylinder");
    assert!(source.contains(CYLINDER_IF));
    source.replace(CYLINDER_IF, CYLINDER_MAX)
}

/// A tank filled from a supply pressure through a square-root orifice,
/// written as a linear C whose state is a volume of about 1e-9 m^3.
pub const TANK: &str = "
model tank_volume
param Ps = 2e5 [Pa]
param V = 1e-5 [m^3]
param B = 1.25e9 [Pa]
param k = 2.4e-9 [m^3/(s Pa^0.5)]
Se supply = Ps
1 j
R orifice { f = k*sign(e)*sqrt(abs(e)) }
0 P
C tank = V/B
bond 1: supply -> j
bond 2: j -> orifice
bond 3: j -> P
bond 4: P -> tank
output p = tank.e [Pa]
sim { t_end = 2.5e-3; dt = 1e-5 }
";

/// The tank's pressure: `q' = k sqrt(Ps - q/C)`, so with `u = sqrt(Ps -
/// P)`, `u' = -k/(2C)` and `P(t) = Ps - (sqrt(Ps) - k t/(2C))^2` until `P`
/// reaches `Ps` at `2 C sqrt(Ps)/k = 2.98 ms`.
pub fn tank_exact(t: f64) -> f64 {
    let (ps, c, k): (f64, f64, f64) = (2e5, 1e-5 / 1.25e9, 2.4e-9);
    ps - (ps.sqrt() - k * t / (2.0 * c)).powi(2)
}

/// A relay `f = Imax*sign(e)` between two capacitors fed by a flow
/// `F0 sin(w t)`: the relay's switching surface `e = q1/C1 - q2/C2 = 0` is
/// sliding from the start (`|f_eq| < Imax`), and the Filippov solution has
/// the relay carry the equivalent flow ([`relay_exact`]).
pub const RELAY: &str = "
model relay
param C1 = 1
param C2 = 3
param F0 = 1
param w = 10
param Imax = 2
Sf src = F0*sin(w*t)
0 P1
C c1 = C1
1 j
R relay { f = Imax*sign(e) }
C c2 = C2
bond 1: src -> P1
bond 2: P1 -> c1
bond 3: P1 -> j
bond 4: j -> relay
bond 5: j -> c2
output q2 = c2.q
sim { t_end = 1; dt = 1e-3 }
";

/// The relay's `q2 = C2/(C1 + C2) F0/w (1 - cos w t)`.
pub fn relay_exact(t: f64) -> f64 {
    0.75 * 0.1 * (1.0 - (10.0 * t).cos())
}

/// A line relieved by a poppet valve with a mass, a preloaded spring and a
/// stiff seat contact; the pump runs `PUMP`. With a constant flow the
/// poppet leaves its seat and floats; with a pulse it lands on the seat
/// again and bounces on the contact.
pub const POPPET: &str = "
model poppet
param Q = 1e-4 [m^3/s]
param B = 1.4e9 [Pa]
param V = 1e-4 [m^3]
param Ap = 1e-4 [m^2]
param mp = 0.05 [kg]
param kp = 2e4 [N/m]
param F0 = 50 [N]
param cp = 20 [N s/m]
param k_seat = 1e8 [N/m]
param c_seat = 1e3 [N s/m]
param Cd = 0.65
param w = 0.01 [m]
param rho = 870 [kg/m^3]
param Rl = 1e12 [Pa s/m^3]
let x = spring.q [m]
let v = mass.f [m/s]
Sf pump = PUMP
0 P
C line { der(e) = B/V*f }
R leak = Rl
R valve { f = if x > 0 { Cd*w*x*sqrt(2*abs(e)/rho) } else { 0 } }
TF area = 1/Ap
1 pv
I mass = mp
C spring { e = kp*q + F0 }
R damp = cp
R seat { e = if x < 0 { k_seat*x + c_seat*v } else { 0 } }
bond 1: pump -> P
bond 2: P -> line
bond 3: P -> valve
bond 4: P -> area
bond 5: area -> pv
bond 6: pv -> mass
bond 7: pv -> spring
bond 8: pv -> damp
bond 9: pv -> seat
bond 10: P -> leak
output p = line.e [Pa]
output xp = x [m]
sim { t_end = 0.1; dt = 1e-4 }
";

/// The poppet with the pump's flow `pump`.
pub fn poppet(pump: &str) -> String {
    POPPET.replace("PUMP", pump)
}

/// Two stiff volumes of size `VOL` joined by an orifice whose law `LAW` is
/// infinitely stiff at `e = 0`, where the run starts: both pressures 0, the
/// pump `FLOW` into the first one starting from 0 or not. The outputs are
/// the two pressures and their difference.
pub const TWO_VOLUMES: &str = "
model two_volumes
param B = 1.4e9 [Pa]
param V = VOL [m^3]
param Cd = 0.65
param A = 1e-6 [m^2]
param rho = 870 [kg/m^3]
param Q = 1e-5 [m^3/s]
param w = 100 [rad/s]
param d = 1e-9 [Pa]
Sf pump = FLOW
0 P1
C c1 { der(e) = B/V*f }
1 dP
R orif { f = LAW }
0 P2
C c2 { der(e) = B/V*f }
bond 1: pump -> P1
bond 2: P1 -> c1
bond 3: P1 -> dP
bond 4: dP -> orif
bond 5: dP -> P2
bond 6: P2 -> c2
output p1 = P1.e [Pa]
output p2 = P2.e [Pa]
output dp = orif.e [Pa]
sim { t_end = 0.05; dt = 5e-5 }
";

/// The two volumes with `vol`, `flow` and `law` filled in.
pub fn two_volumes(vol: &str, flow: &str, law: &str) -> String {
    TWO_VOLUMES
        .replace("VOL", vol)
        .replace("FLOW", flow)
        .replace("LAW", law)
}

/// The raw orifice of a flow reversal, and the smooth law it is checked
/// against: `e/sqrt(sqrt(e^2 + d^2))` with `d = 1e-9 Pa` has no switching
/// function and differs from `sign(e) sqrt|e|` by far less than the
/// tolerance.
pub const ORIFICE_RAW: &str = "sign(e)*Cd*A*sqrt(2*abs(e)/rho)";
pub const ORIFICE_SMOOTH: &str = "Cd*A*sqrt(2/rho)*e/sqrt(sqrt(e^2 + d^2))";
/// A check valve between the two volumes, and the same law with `max`.
pub const CHECK_RAW: &str = "if e > 0 { Cd*A*sqrt(2*e/rho) } else { 0 }";
pub const CHECK_SMOOTH: &str = "Cd*A*sqrt(2*max(e, 0)/rho)";
/// The pump of a flow reversal.
pub const REVERSING: &str = "Q*sin(w*t)";

/// The family: every case is a sound model that the default run must get
/// through, within 1e-3 of each column's range of its reference.
pub fn cases() -> Vec<Case> {
    let mut cases = Vec::new();
    let cylinder = model_source("check_valve_cylinder");
    for p in [1e5, 2e5, 4e5] {
        cases.push(Case {
            name: format!("cylinder if-law p_crack={p:e}"),
            source: cylinder.clone(),
            set: vec![SetValue::new("p_crack", p)],
            reference: Reference::Tight(1e-9),
        });
    }
    cases.push(Case {
        name: "cylinder max-law p_crack=1e5".to_string(),
        source: cylinder_max(),
        set: vec![SetValue::new("p_crack", 1e5)],
        reference: Reference::Tight(1e-9),
    });
    cases.push(Case {
        name: "poppet relief, seat".to_string(),
        source: poppet("Q*step(0.005)"),
        set: Vec::new(),
        reference: Reference::Tight(1e-9),
    });
    cases.push(Case {
        name: "poppet reseats on pulse".to_string(),
        source: poppet("Q*(step(0.005) - step(0.04))"),
        set: Vec::new(),
        reference: Reference::Tight(1e-9),
    });
    cases.push(Case {
        name: "relief valve (Gad 2013)".to_string(),
        source: model_source("relief_valve"),
        set: Vec::new(),
        reference: Reference::Tight(1e-9),
    });
    for vol in ["1e-6", "1e-8"] {
        cases.push(Case {
            name: format!("orifice reversal V={vol}"),
            source: two_volumes(vol, REVERSING, ORIFICE_RAW),
            set: Vec::new(),
            reference: Reference::Smooth(two_volumes(vol, REVERSING, ORIFICE_SMOOTH), 1e-10),
        });
    }
    for vol in ["1e-6", "1e-8"] {
        cases.push(Case {
            name: format!("check valve on surface V={vol}"),
            source: two_volumes(vol, "Q", CHECK_RAW),
            set: Vec::new(),
            reference: Reference::Smooth(two_volumes(vol, "Q", CHECK_SMOOTH), 1e-10),
        });
        cases.push(Case {
            name: format!("check valve reversal V={vol}"),
            source: two_volumes(vol, REVERSING, CHECK_RAW),
            set: Vec::new(),
            reference: Reference::Smooth(two_volumes(vol, REVERSING, CHECK_SMOOTH), 1e-10),
        });
    }
    cases.push(Case {
        name: "relay sliding".to_string(),
        source: RELAY.to_string(),
        set: Vec::new(),
        reference: Reference::Analytic(|t| vec![relay_exact(t)]),
    });
    cases.push(Case {
        name: "tank, volume state".to_string(),
        source: TANK.to_string(),
        set: Vec::new(),
        reference: Reference::Analytic(|t| vec![tank_exact(t)]),
    });
    cases
}

/// Which method covered how much of the run, when more than one did.
pub fn coverage(report: &run::Report) -> String {
    let log = &report.methods;
    if !log.switched() {
        return String::new();
    }
    let names = ["dopri5", "radau5", "rodas4"];
    let span = report.t_reached.max(f64::MIN_POSITIVE);
    let parts: Vec<String> = names
        .iter()
        .zip(&log.totals)
        .filter(|(_, (_, steps))| *steps > 0)
        .map(|(m, (time, steps))| format!("{m} {:.0}%/{steps}", 100.0 * time / span))
        .collect();
    format!(
        "{} in {} spans",
        parts.join(" "),
        log.spans().len() + log.more
    )
}
