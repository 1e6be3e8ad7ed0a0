//! Robust simulation (issue 11), through the library's run API: default
//! tolerances that fit each state's scale (a tank in volume form against its
//! analytic solution), a raw check-valve law that the default run gets
//! through for every cracking pressure of a sweep (against tight reference
//! runs), singular laws named by the failure (`E0045`), and declared scales
//! written in units converted to SI; laws infinitely stiff at the initial
//! state (an orifice between equal pressures, a check valve on its surface)
//! against smooth forms of the same laws.

use bgc::runtime::solver::Method;
use bgc::sim::run::{self, Overrides, RunError};

struct Loaded {
    graph: bgc::graph::BondGraph,
    eqs: bgc::equations::Equations,
}

fn load_source(source: &str) -> Loaded {
    let derived = bgc::derive(source);
    let errors: Vec<_> = derived
        .checked
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
    Loaded {
        graph: derived.checked.graph.expect("graph"),
        eqs: derived.equations.expect("equations"),
    }
}

fn load(model: &str) -> Loaded {
    let path = format!("{}/models/{model}.bg", env!("CARGO_MANIFEST_DIR"));
    load_source(&std::fs::read_to_string(path).expect("model file"))
}

/// The rows of a run: `(t, values)`.
type Rows = Vec<(f64, Vec<f64>)>;

/// The rows of a run, or its diagnostic; and its report.
fn simulate(m: &Loaded, overrides: &Overrides) -> (run::Report, Result<Rows, String>) {
    let plan = run::plan(&m.graph, overrides).expect("a valid plan");
    let mut rows = Vec::new();
    let (report, outcome) = run::simulate(&m.eqs, &plan, &mut |t, v| {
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

/// A tank filled from a supply pressure through a square-root orifice,
/// written as a linear C whose state is a volume of about 1e-9 m^3.
const TANK: &str = "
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

#[test]
fn a_tank_in_volume_form_is_accurate_with_the_default_tolerances() {
    // q' = k sqrt(Ps - q/C): with u = sqrt(Ps - P), u' = -k/(2C), so
    // P(t) = Ps - (sqrt(Ps) - k t/(2C))^2 until P reaches Ps at 2 C sqrt(Ps)/k = 2.98 ms.
    let m = load_source(TANK);
    let (ps, c, k): (f64, f64, f64) = (2e5, 1e-5 / 1.25e9, 2.4e-9);
    let exact = |t: f64| ps - (ps.sqrt() - k * t / (2.0 * c)).powi(2);
    let (_, rows) = simulate(&m, &Overrides::default());
    let rows = rows.expect("the default run succeeds");
    assert_eq!(rows.len(), 251);
    let worst = rows
        .iter()
        .map(|(t, v)| (v[0] - exact(*t)).abs() / exact(*t).abs().max(1.0))
        .fold(0.0, f64::max);
    assert!(worst <= 1e-6, "P off by {worst:e} relative");
}

/// A `nominal` or `atol` written with a unit is converted to SI, and one
/// given on the effort of a linear C to its volume (`q = C e`), as the
/// initial value is.
#[test]
fn a_declared_scale_in_a_unit_is_converted_to_si() {
    use bgc::runtime::solver::tolerance::StateScale;
    let c = 1e-5 / 1.25e9;
    for (init, want) in [
        ("init tank.q = 0 nominal 1e-9", StateScale::Nominal(1e-9)),
        (
            "init tank.q = 0 nominal 1 [mm^3]",
            StateScale::Nominal(1e-9),
        ),
        ("init tank.q = 0 atol 1e-3 [mm^3]", StateScale::Atol(1e-12)),
        (
            "init tank.e = 0 nominal 2 [bar]",
            StateScale::Nominal(2e5 * c),
        ),
    ] {
        let m = load_source(&TANK.replace("output p", &format!("{init}\noutput p")));
        let plan = run::plan(&m.graph, &Overrides::default()).expect("a valid plan");
        let model = m.eqs.compile(&plan.params).expect("compiles");
        let (got, want) = match (model.state_scales[0], want) {
            (StateScale::Nominal(a), StateScale::Nominal(b)) => (a, b),
            (StateScale::Atol(a), StateScale::Atol(b)) => (a, b),
            (got, _) => panic!("{init}: {got:?}"),
        };
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "{init}: {got:e}, not {want:e}"
        );
    }
}

/// A run of `m` with `p_crack` set (if given) and `rtol` (default if `None`).
fn run_at(m: &Loaded, p_crack: Option<f64>, rtol: Option<f64>) -> (run::Report, Rows) {
    let overrides = Overrides {
        rtol,
        set: p_crack
            .map(|p| ("p_crack".to_string(), p))
            .into_iter()
            .collect(),
        ..Overrides::default()
    };
    let (report, rows) = simulate(m, &overrides);
    let rows = rows.unwrap_or_else(|e| panic!("p_crack = {p_crack:?}, rtol {rtol:?}: {e}"));
    (report, rows)
}

/// The default run equals a tight (`rtol = 1e-9`) run within 1e-3 of the
/// range of each of the first `columns` columns, at every row.
fn assert_default_matches_tight(m: &Loaded, p_crack: Option<f64>, columns: usize) {
    let (report, rows) = run_at(m, p_crack, None);
    let (_, reference) = run_at(m, p_crack, Some(1e-9));
    let label = format!("p_crack = {p_crack:?} ({:?})", report.recovery);
    assert_rows_close(&rows, &reference, columns, 1e-3, &label);
}

/// `rows` equals `reference` within `rel` of the range of each of the first
/// `columns` columns, at every row.
fn assert_rows_close(rows: &Rows, reference: &Rows, columns: usize, rel: f64, label: &str) {
    assert_eq!(rows.len(), reference.len(), "{label}");
    for c in 0..columns {
        let column = reference.iter().map(|(_, v)| v[c]);
        let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let worst = rows
            .iter()
            .zip(reference)
            .map(|((_, a), (_, b))| (a[c] - b[c]).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= rel * (hi - lo),
            "{label}: column {c} off by {worst:e}, range {:e}",
            hi - lo
        );
    }
}

#[test]
fn the_check_valve_cylinder_gets_through_every_cracking_pressure_with_the_defaults() {
    let m = load("check_valve_cylinder");
    for i in 0..8 {
        assert_default_matches_tight(&m, Some(1e5 + 3e5 * i as f64 / 7.0), 2);
    }
}

/// A line relieved by a poppet check valve with a mass, a preloaded spring
/// and a stiff seat contact: the valve opens, the poppet leaves its seat.
const POPPET: &str = "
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
let x = spring.q [m]
let v = mass.f [m/s]
Sf pump = Q*step(0.005)
0 P
C line { der(e) = B/V*f }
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
output p = line.e [Pa]
output xp = x [m]
sim { t_end = 0.1; dt = 1e-4 }
";

#[test]
fn a_poppet_valve_with_a_seat_contact_matches_a_tight_run() {
    let m = load_source(POPPET);
    assert_default_matches_tight(&m, None, 2);
}

/// Two stiff volumes of size `VOL` joined by an orifice whose law `LAW` is
/// infinitely stiff at `e = 0`, where the run starts: both pressures 0, the
/// pump `FLOW` into the first one starting from 0 or not.
const TWO_VOLUMES: &str = "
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
sim { t_end = 0.05; dt = 5e-5 }
";

/// The two volumes with `vol`, `flow` and `law` filled in, run with
/// `method` (`None`: auto) and `rtol` (`None`: the default).
fn two_volumes(
    vol: &str,
    flow: &str,
    law: &str,
    method: Option<Method>,
    rtol: Option<f64>,
) -> Rows {
    let source = TWO_VOLUMES
        .replace("VOL", vol)
        .replace("FLOW", flow)
        .replace("LAW", law);
    let overrides = Overrides {
        method,
        rtol,
        ..Overrides::default()
    };
    let (report, rows) = simulate(&load_source(&source), &overrides);
    rows.unwrap_or_else(|e| panic!("V = {vol}, {law}, {method:?}: {e} ({:?})", report.recovery))
}

/// A flow reversal through a raw square-root orifice from two equal
/// pressures: the law's slope is infinite at the initial state, the state
/// chatters across `e = 0` within its tolerance, and DOPRI5 stepped from
/// crossing to crossing (`auto` ended in "the maximum number of steps" at
/// t = 7e-6 for V = 1e-8). Now `auto` turns stiff and `--solver dopri5`
/// falls back to a stiff method; both match the smooth law
/// `e/sqrt(sqrt(e^2 + d^2))` (d = 1e-9 Pa, no switching function) run at
/// `rtol = 1e-10`, and the sum of the pressures is its analytic value
/// (the orifice only moves oil between equal volumes).
#[test]
fn a_sqrt_orifice_from_equal_pressures_gets_through_and_matches_a_smooth_law() {
    let raw = "sign(e)*Cd*A*sqrt(2*abs(e)/rho)";
    let smooth = "Cd*A*sqrt(2/rho)*e/sqrt(sqrt(e^2 + d^2))";
    let flow = "Q*sin(w*t)";
    for vol in ["1e-6", "1e-8"] {
        let reference = two_volumes(vol, flow, smooth, None, Some(1e-10));
        for method in [None, Some(Method::Dopri5)] {
            let rows = two_volumes(vol, flow, raw, method, None);
            assert_rows_close(
                &rows,
                &reference,
                2,
                1e-3,
                &format!("V = {vol}, {method:?}"),
            );
            let v: f64 = vol.parse().unwrap();
            let sum = |t: f64| 1.4e9 / v * 1e-5 / 100.0 * (1.0 - (100.0 * t).cos());
            let range = sum(0.01 * std::f64::consts::PI);
            for (t, p) in &rows {
                let off = (p[0] + p[1] - sum(*t)).abs();
                assert!(
                    off <= 1e-5 * range,
                    "V = {vol}, {method:?}: sum off by {off:e} at {t}"
                );
            }
        }
    }
}

/// A check valve whose switching surface (`e > 0`) holds the initial state,
/// between two stiff volumes: the default run and DOPRI5 against the same
/// law without a switching function (`max(e, 0)`) at `rtol = 1e-10`.
#[test]
fn a_check_valve_whose_surface_holds_the_initial_state_matches_a_smooth_law() {
    let raw = "if e > 0 { Cd*A*sqrt(2*e/rho) } else { 0 }";
    let smooth = "Cd*A*sqrt(2*max(e, 0)/rho)";
    for vol in ["1e-6", "1e-8"] {
        let reference = two_volumes(vol, "Q", smooth, None, Some(1e-10));
        for method in [None, Some(Method::Dopri5), Some(Method::Radau5)] {
            let rows = two_volumes(vol, "Q", raw, method, None);
            assert_rows_close(
                &rows,
                &reference,
                2,
                1e-3,
                &format!("V = {vol}, {method:?}"),
            );
        }
    }
}

/// The first diagnostic of a run that must fail.
fn failure(source: &str) -> String {
    let m = load_source(source);
    let (_, outcome) = simulate(&m, &Overrides::default());
    outcome.expect_err("the run fails")
}

#[test]
fn a_law_with_a_pole_in_the_state_is_named() {
    let message = failure(
        "
model pole
1 v
I mass = 1
C spring = 1
R odd { e = 1/(spring.q - 0.5) }
bond 1: v -> mass
bond 2: v -> spring
bond 3: v -> odd
init spring.q = 1
sim { t_end = 2; dt = 0.25 }
",
    );
    assert!(message.starts_with("E0045: `odd` is singular"), "{message}");
    assert!(
        message.contains("divides by a quantity that reaches zero"),
        "{message}"
    );
}

#[test]
fn a_source_with_a_pole_in_time_is_named_at_the_pole() {
    let message = failure(
        "
model pole_in_time
Se src = 1/(1 - t)
1 j
R r = 1
C c = 1
0 P
bond 1: src -> j
bond 2: j -> r
bond 3: j -> P
bond 4: P -> c
sim { t_end = 2; dt = 0.25 }
",
    );
    assert!(
        message.starts_with("E0045: `src` is singular at t = 1:"),
        "{message}"
    );
    assert!(message.contains("a pole in time"), "{message}");
}
