//! Simulation end to end, through the library's run API (`bgc::Model`,
//! `sim::run::plan`, `sim::run::simulate`): the textbook models against
//! their analytic solutions on every solver, energy conservation of the
//! lossless LC, the power balance at every junction along trajectories, a
//! stiff non-smooth orifice model, and the relief valve's transient. The
//! exact solution of the linear models (`sim::exact`, the matrix
//! exponential) is a second oracle: it matches the analytic solutions to
//! round-off, and every solver matches it on every linear model.

use bgc::equations::Model as Compiled;
use bgc::graph::{BondGraph, NodeKind};
use bgc::runtime::solver::{integrate, Method, OdeSystem};
use bgc::sim::run::{self, Given, Overrides, Plan, RunError, SetValue};
use bgc::Model;

const SOLVERS: [Method; 4] = [Method::Dopri5, Method::Radau5, Method::Rodas4, Method::Auto];

fn load_source(source: &str) -> Model {
    Model::from_source(source).unwrap_or_else(|e| panic!("{e}"))
}

/// A model of `models/`, its tables read beside it.
fn load(model: &str) -> Model {
    let path = format!("{}/models/{model}.bg", env!("CARGO_MANIFEST_DIR"));
    Model::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

struct Run {
    names: Vec<String>,
    rows: Vec<(f64, Vec<f64>)>,
    report: run::Report,
}

impl Run {
    fn column(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.names))
    }
}

fn simulate(m: &Model, overrides: &Overrides) -> Result<Run, String> {
    run_with(m, overrides, false)
}

/// The exact solution of a linear model (`bgc sim --solver exact`).
fn exact(m: &Model) -> Run {
    bgc::teach::linear::check_lti(m.graph(), m.causality(), m.equations()).expect("linear");
    run_with(m, &Overrides::default(), true).expect("an exact run")
}

fn run_with(m: &Model, overrides: &Overrides, exact: bool) -> Result<Run, String> {
    let plan = run::plan(m.equations(), overrides).map_err(|e| format!("{e:#?}"))?;
    let (names, _) = m.equations().columns();
    let mut rows = Vec::new();
    let mut on_row = |t: f64, v: &[f64]| {
        rows.push((t, v.to_vec()));
        Ok(())
    };
    let (report, outcome) = if exact {
        bgc::sim::exact::simulate_exact(m.equations(), &plan, &mut on_row)
    } else {
        run::simulate(m.equations(), &plan, &mut on_row)
    };
    match outcome {
        Ok(()) => Ok(Run {
            names,
            rows,
            report,
        }),
        Err(RunError::Model(d)) => Err(format!("{d:#?}")),
        Err(RunError::Io(e)) => Err(e.to_string()),
    }
}

fn tight(method: Method) -> Overrides {
    Overrides {
        given: Given {
            rtol: Some(1e-10),
            atol: Some(1e-12),
            ..Given::default()
        },
        method: Some(method),
        ..Overrides::default()
    }
}

/// `|got - want| <= 1e-6 * max|want|` at every row: relative to the size of
/// the solution (a pointwise relative error is meaningless at its zeros).
fn assert_matches(run: &Run, column: &str, exact: impl Fn(f64) -> f64, what: &str) {
    assert_within(run, column, exact, what, 1e-6);
}

/// The exact solution, to round-off: `1e-11 * max|want|` at every row.
fn assert_exact(run: &Run, column: &str, exact: impl Fn(f64) -> f64) {
    assert_within(run, column, exact, "exact", 1e-11);
}

fn assert_within(run: &Run, column: &str, exact: impl Fn(f64) -> f64, what: &str, tol: f64) {
    let c = run.column(column);
    let scale = run
        .rows
        .iter()
        .map(|(t, _)| exact(*t).abs())
        .fold(0.0, f64::max);
    let worst = run
        .rows
        .iter()
        .map(|(t, v)| (v[c] - exact(*t)).abs() / scale)
        .fold(0.0, f64::max);
    assert!(worst <= tol, "{what}: {column} off by {worst:e} relative");
}

#[test]
fn output_grid_from_zero_to_t_end() {
    let m = load("rlc_series");
    let run = simulate(&m, &Overrides::default()).unwrap();
    // sim { t_end = 20; dt = 0.01 }
    assert_eq!(run.rows.len(), 2001);
    assert_eq!(run.rows[0].0, 0.0);
    assert_eq!(run.rows.last().unwrap().0, 20.0);
    assert!(run.rows.windows(2).all(|w| w[1].0 > w[0].0));
    // A t_end that is not a multiple of dt still ends exactly there.
    let ov = Overrides::from(Given {
        t_end: Some(1.005),
        dt: Some(0.1),
        ..Given::default()
    });
    let run = simulate(&m, &ov).unwrap();
    let times: Vec<f64> = run.rows.iter().map(|r| r.0).collect();
    assert_eq!(times.len(), 12);
    assert_eq!(*times.last().unwrap(), 1.005);
    assert!((times[10] - 1.0).abs() < 1e-15);
}

#[test]
fn rlc_matches_the_analytic_solution_on_every_solver() {
    // q'' + q' + q = 1 from rest (R = L = C = 1, V = 1).
    let w = 3f64.sqrt() / 2.0;
    let q = |t: f64| 1.0 - (-t / 2.0).exp() * ((w * t).cos() + (w * t).sin() / (2.0 * w));
    let i = |t: f64| (-t / 2.0).exp() * (w * t).sin() / w;
    let m = load("rlc_series");
    for method in SOLVERS {
        let run = simulate(&m, &tight(method)).unwrap();
        let what = format!("{method:?}");
        assert_matches(&run, "q", q, &what);
        assert_matches(&run, "i", i, &what);
    }
    let run = exact(&m);
    assert_exact(&run, "q", q);
    assert_exact(&run, "i", i);
}

#[test]
fn mass_spring_damper_matches_the_analytic_solution_on_every_solver() {
    // m = 1, k = 4, b = 0.4: w0 = 2, zeta = 0.1, x(0) = 1, v(0) = 0.
    let (w0, zeta) = (2.0f64, 0.1f64);
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let s = zeta * w0;
    let x = |t: f64| (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin());
    let v = |t: f64| -(-s * t).exp() * (w0 * w0 / wd) * (wd * t).sin();
    let m = load("mass_spring_damper");
    for method in SOLVERS {
        let run = simulate(&m, &tight(method)).unwrap();
        let what = format!("{method:?}");
        assert_matches(&run, "x", x, &what);
        assert_matches(&run, "v", v, &what);
    }
    let run = exact(&m);
    assert_exact(&run, "x", x);
    assert_exact(&run, "v", v);
}

/// `exp(A t)` of a 2x2 matrix, row-major.
fn expm2(a: [f64; 4], t: f64) -> [f64; 4] {
    let s = 0.5 * (a[0] + a[3]);
    let det = a[0] * a[3] - a[1] * a[2];
    let disc = s * s - det;
    let (c, sh) = if disc > 0.0 {
        let q = disc.sqrt();
        ((q * t).cosh(), (q * t).sinh() / q)
    } else if disc < 0.0 {
        let q = (-disc).sqrt();
        ((q * t).cos(), (q * t).sin() / q)
    } else {
        (1.0, t)
    };
    let e = (s * t).exp();
    [
        e * (c - s * sh + sh * a[0]),
        e * sh * a[1],
        e * sh * a[2],
        e * (c - s * sh + sh * a[3]),
    ]
}

#[test]
fn dc_motor_matches_the_analytic_solution_on_every_solver() {
    let (v, t_on, ra, la, k, j, b): (f64, f64, f64, f64, f64, f64, f64) =
        (12.0, 0.01, 1.0, 1e-3, 0.05, 1e-4, 1e-5);
    // x = (i, w): La i' = V - Ra i - K w, J w' = K i - b w, from t_on.
    let a = [-ra / la, -k / la, k / j, -b / j];
    let det = a[0] * a[3] - a[1] * a[2];
    // x_ss = -A^-1 B V with B = (1/La, 0).
    let bu = [v / la, 0.0];
    let x_ss = [
        -(a[3] * bu[0] - a[1] * bu[1]) / det,
        -(-a[2] * bu[0] + a[0] * bu[1]) / det,
    ];
    assert!((x_ss[1] - k * v / (ra * b + k * k)).abs() < 1e-9);
    let state = |t: f64| -> [f64; 2] {
        if t <= t_on {
            return [0.0, 0.0];
        }
        let e = expm2(a, t - t_on);
        [
            x_ss[0] - (e[0] * x_ss[0] + e[1] * x_ss[1]),
            x_ss[1] - (e[2] * x_ss[0] + e[3] * x_ss[1]),
        ]
    };
    let m = load("dc_motor");
    for method in SOLVERS {
        let run = simulate(&m, &tight(method)).unwrap();
        let what = format!("{method:?}");
        assert_matches(&run, "current", |t| state(t)[0], &what);
        assert_matches(&run, "speed", |t| state(t)[1], &what);
        assert_matches(&run, "torque", |t| k * state(t)[0], &what);
        assert!(run.report.stats.steps > 0);
    }
    // The step at t_on is an event: the exact run stops there.
    let run = exact(&m);
    assert_exact(&run, "current", |t| state(t)[0]);
    assert_exact(&run, "speed", |t| state(t)[1]);
    assert_eq!(run.report.stats.events, 1);
}

/// Every linear model of `models/`, its exact solution against every
/// solver; the nonlinear ones are refused with the law that is not linear.
#[test]
fn every_solver_matches_the_exact_solution_of_every_linear_model() {
    let dir = format!("{}/models", env!("CARGO_MANIFEST_DIR"));
    let mut linear = 0;
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
        .collect();
    files.sort();
    for path in files {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let m = load(&name);
        if let Err(why) = bgc::teach::linear::check_lti(m.graph(), m.causality(), m.equations()) {
            assert!(
                [
                    "relief_valve",
                    "relief_valve_composed",
                    "relief_valve_table",
                    "orifice_tank",
                    "check_valve_cylinder",
                    "rectifier",
                    "meter_in",
                ]
                .contains(&name.as_str()),
                "{name}: {why}"
            );
            assert!(
                why.why.contains("not linear") && why.span.is_some(),
                "{name}: {why:?}"
            );
            continue;
        }
        linear += 1;
        let exact = exact(&m);
        for method in SOLVERS {
            let run = simulate(&m, &tight(method)).unwrap();
            assert_eq!(run.rows.len(), exact.rows.len());
            for (c, column) in exact.names.iter().enumerate() {
                let want = |t: f64| {
                    let k = exact.rows.partition_point(|r| r.0 < t);
                    exact.rows[k].1[c]
                };
                assert_matches(&run, column, want, &format!("{name}, {method:?}"));
            }
        }
    }
    assert_eq!(linear, 7);
}

#[test]
fn lossless_lc_conserves_energy_over_many_periods() {
    // L = 1, C = 0.25: period pi; 100 periods.
    let m = load("lc_oscillator");
    for method in [Method::Dopri5, Method::Radau5, Method::Rodas4] {
        let mut ov = tight(method);
        ov.given.t_end = Some(100.0 * std::f64::consts::PI);
        ov.given.dt = Some(0.05);
        let run = simulate(&m, &ov).unwrap();
        let e = run.column("E");
        let e0 = run.rows[0].1[e];
        assert!((e0 - 2.0).abs() < 1e-15, "E(0) = q0^2/(2C) = 2, got {e0}");
        let drift = run
            .rows
            .iter()
            .map(|(_, v)| (v[e] - e0).abs() / e0)
            .fold(0.0, f64::max);
        assert!(drift < 1e-6, "{method:?}: energy drift {drift:e}");
        // And it really oscillates: the charge reverses every half period.
        let q = run.column("q");
        let min_q = run.rows.iter().map(|(_, v)| v[q]).fold(f64::MAX, f64::min);
        assert!(min_q < -0.999, "{method:?}: q reaches -1, got {min_q}");
    }
}

/// The signed power sum at every junction, with the sum of |e f| as scale.
fn junction_power(graph: &BondGraph, model: &mut Compiled, t: f64, x: &[f64]) -> Vec<(f64, f64)> {
    let mut values = vec![0.0; 2 * graph.bond_count()];
    model.bond_values(t, x, &mut values);
    let mut out = Vec::new();
    for node in graph.nodes() {
        if !matches!(graph[node].kind, NodeKind::Junction(_)) {
            continue;
        }
        let (mut sum, mut scale) = (0.0, 0.0);
        for bond in graph.bonds_at(node) {
            let p = values[2 * bond.index()] * values[2 * bond.index() + 1];
            sum += if graph.is_inward(node, bond) { p } else { -p };
            scale += p.abs();
        }
        out.push((sum, scale));
    }
    out
}

#[test]
fn power_balances_at_every_junction_along_trajectories() {
    for name in [
        "relief_valve",
        "dc_motor",
        "two_mass",
        "hydraulic_cylinder",
        "rlc_series",
    ] {
        let m = load(name);
        let plan: Plan = run::plan(m.equations(), &Overrides::default()).unwrap();
        let mut model = m.equations().compile(&plan.params).unwrap();
        let x0 = model.x0.clone();
        let opts = plan.solver_options(&mut model);
        let grid = bgc::runtime::settings::output_grid(
            0.0,
            plan.settings.t_end,
            plan.settings.t_end / 200.0,
        );
        let mut states = Vec::new();
        integrate(&mut model, 0.0, &x0, &grid, &opts, &mut |t, x| {
            states.push((t, x.to_vec()));
            true
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(states.len(), grid.len());
        let mut junctions = 0;
        for (t, x) in &states {
            for (sum, scale) in junction_power(m.graph(), &mut model, *t, x) {
                junctions += 1;
                assert!(
                    sum.abs() <= 1e-12 * scale + 1e-300,
                    "{name} at t = {t}: power sum {sum:e} of {scale:e}"
                );
            }
        }
        assert!(junctions >= states.len(), "{name} has junctions");
    }
}

/// A square-root orifice between a sinusoidal pressure and a stiff chamber
/// (V/B = 1e-14 m^3/Pa): the flow reverses twice a period, through the
/// law's infinite slope.
const ORIFICE_FLOW_REVERSAL: &str = "
model reversing
param p0 = 1e6 [Pa]
param freq = 50 [Hz]
param k = 1e-7 [m^3/(s Pa^0.5)]
param B_V = 1e14 [Pa/m^3]
0 P
1 Q
MSe supply = p0*sin(2*pi*freq*t)
R orifice { f = k*sign(e)*sqrt(abs(e)) }
C chamber { der(e) = B_V*f }
bond 1: supply -> Q
bond 2: Q -> orifice
bond 3: Q -> P
bond 4: P -> chamber
output p = chamber.e [Pa]
output q = orifice.f [m^3/s]
sim { t_end = 0.1; dt = 1e-4; rtol = 1e-6; atol = 1e-6 }
";

#[test]
fn stiff_solvers_get_through_an_orifice_with_reversing_flow() {
    let m = load_source(ORIFICE_FLOW_REVERSAL);
    for method in [Method::Radau5, Method::Rodas4, Method::Auto] {
        let ov = Overrides {
            method: Some(method),
            ..Overrides::default()
        };
        let run = simulate(&m, &ov).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        assert_eq!(run.rows.len(), 1001);
        let (p, q) = (run.column("p"), run.column("q"));
        // An orifice cannot pump: the chamber stays within the supply's
        // range (up to the tolerance rtol = 1e-6 of the run).
        let peak = run.rows.iter().map(|(_, v)| v[p].abs()).fold(0.0, f64::max);
        assert!(
            peak <= 1e6 * (1.0 + 1e-5),
            "{method:?}: |p| reached {peak:e}"
        );
        assert!(
            peak > 0.99e6,
            "{method:?}: the chamber follows the supply, peak {peak:e}"
        );
        // The flow changes sign (five periods: ten reversals at least).
        let reversals = run
            .rows
            .windows(2)
            .filter(|w| w[0].1[q].signum() != w[1].1[q].signum())
            .count();
        assert!(reversals >= 10, "{method:?}: {reversals} flow reversals");
        assert!(
            run.report.stats.steps < 50_000,
            "{method:?}: {:?}",
            run.report.stats
        );
    }
}

#[test]
fn raw_square_root_orifice_tank_matches_its_implicit_solution() {
    // t = tau (-ln(1 - s) - s), s = sqrt(P / P_ss), tau = 2e-4 s, P_ss = 1e6 Pa.
    let m = load("orifice_tank");
    let t_of = |p: f64| {
        let s = (p / 1e6).sqrt();
        2e-4 * (-(1.0 - s).ln() - s)
    };
    for method in [Method::Radau5, Method::Rodas4, Method::Auto] {
        let ov = Overrides {
            given: Given {
                rtol: Some(1e-8),
                t_end: Some(2e-3),
                ..Given::default()
            },
            method: Some(method),
            ..Overrides::default()
        };
        let run = simulate(&m, &ov).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        let p = run.column("pressure");
        for (t, v) in &run.rows {
            if *t < 1e-5 || *t > 1.5e-3 {
                continue; // s -> 1 makes t(P) ill-conditioned at the end
            }
            let err = (t_of(v[p]) - t).abs();
            assert!(
                err < 1e-6 * 2e-4 + 1e-4 * t,
                "{method:?}: P({t}) = {} gives t = {}",
                v[p],
                t_of(v[p])
            );
        }
    }
}

#[test]
fn relief_valve_step_response_settles_at_a_steady_state() {
    let m = load("relief_valve");
    let run = simulate(&m, &Overrides::default()).unwrap();
    let (p, p1, p2, x, y) = (
        run.column("P"),
        run.column("P1"),
        run.column("P2"),
        run.column("x"),
        run.column("y"),
    );
    let first = &run.rows[0].1;
    let last = &run.rows.last().unwrap().1;
    // PARAMETERS.md section 4: P = P1 = P2 = (rho/2)(Qp/(Cdv av_max))^2 at t = 0.
    assert!((first[p] - first[p1]).abs() < 1e-6 * first[p]);
    assert!((first[p] - first[p2]).abs() < 1e-6 * first[p]);
    assert!(first[x] < 0.0 && first[y] < 0.0, "both seated at t = 0");
    // The DCV closes at t0 = 0.1 s: P rises by more than an order of magnitude.
    assert!(last[p] > 10.0 * first[p]);
    assert!(
        last[p] > last[p1] && last[p1] > last[p2],
        "P > P1 > P2 at the end"
    );
    assert!(
        last[x] > 0.0 && last[y] > 0.0,
        "both valves open at the end"
    );
    // Overshoot, then settling.
    let peak = run.rows.iter().map(|(_, v)| v[p]).fold(0.0, f64::max);
    assert!(
        peak > 1.05 * last[p],
        "overshoot: peak {peak:e}, final {:e}",
        last[p]
    );
    // The independent implementation quoted in PARAMETERS.md D6: overshoot
    // (peak - final) / final = 22.175 %, within 2 % of the final value 74.2 ms
    // after the DCV starts closing (t0 = 0.1 s), at 0.1 ms output resolution.
    let overshoot = (peak - last[p]) / last[p];
    assert!((overshoot - 0.22175).abs() < 1e-3, "overshoot {overshoot}");
    let t_settle = run
        .rows
        .iter()
        .filter(|(_, v)| (v[p] - last[p]).abs() > 0.02 * last[p])
        .map(|(t, _)| *t)
        .fold(0.0, f64::max);
    assert!(
        (t_settle - 0.1 - 0.0742).abs() <= 2.5e-4,
        "2 % settling {:.4} s after t0",
        t_settle - 0.1
    );
    let settled = run
        .rows
        .iter()
        .filter(|(t, _)| *t > 1.0)
        .all(|(_, v)| (v[p] - last[p]).abs() < 1e-4 * last[p]);
    assert!(settled, "P is steady after t = 1 s");
    // The end state is a steady state: every derivative is small against
    // the state's own scale over the run's duration.
    let plan = run::plan(m.equations(), &Overrides::default()).unwrap();
    let mut model = m.equations().compile(&plan.params).unwrap();
    let x0 = model.x0.clone();
    let opts = plan.solver_options(&mut model);
    let mut states = Vec::new();
    integrate(&mut model, 0.0, &x0, &[0.0, 1.5], &opts, &mut |_, x| {
        states.push(x.to_vec());
        true
    })
    .unwrap();
    let xe = states.pop().unwrap();
    let modes = model.true_modes(1.5, &xe);
    let mut dx = vec![0.0; xe.len()];
    model.rhs(1.5, &xe, &modes, &mut dx);
    for (i, name) in model.state_names.iter().enumerate() {
        let scale = xe[i].abs().max(1e-6);
        assert!(
            dx[i].abs() * 1.5 < 1e-3 * scale,
            "{name}: d/dt = {:e} at the end, value {:e}",
            dx[i],
            xe[i]
        );
    }
}

#[test]
fn set_changes_a_parameter_and_unknown_names_are_refused() {
    let m = load("rlc_series");
    let ov = Overrides {
        set: vec![SetValue::new("V", 2.0)],
        ..tight(Method::Auto)
    };
    let run = simulate(&m, &ov).unwrap();
    let q = run.column("q");
    // q -> C V = 2.
    assert!((run.rows.last().unwrap().1[q] - 2.0).abs() < 1e-3);
    let ov = Overrides {
        set: vec![SetValue::new("v", 2.0)],
        ..Overrides::default()
    };
    let errors = run::plan(m.equations(), &ov).unwrap_err();
    assert_eq!(errors[0].code.as_str(), "E0043");
    assert!(
        errors[0].help.iter().any(|h| h.contains("`V`")),
        "{errors:#?}"
    );
}

#[test]
fn a_set_that_makes_a_setting_invalid_is_an_error() {
    let m = load_source(
        "model m
param tau = 1
0 u
Sf s = 1
C c = tau
R r = 1
bond 1: s -> u
bond 2: u -> c
bond 3: u -> r
sim { t_end = 5*tau; dt = tau/10 }",
    );
    let ov = Overrides {
        set: vec![SetValue::new("tau", -1.0)],
        ..Overrides::default()
    };
    let errors = run::plan(m.equations(), &ov).unwrap_err();
    assert!(
        errors.iter().all(|d| d.code.as_str() == "E0020"),
        "{errors:#?}"
    );
    assert_eq!(errors.len(), 2, "t_end and dt");
}

#[test]
fn runs_are_deterministic() {
    let m = load("relief_valve");
    let a = simulate(&m, &Overrides::default()).unwrap();
    let b = simulate(&m, &Overrides::default()).unwrap();
    assert_eq!(a.rows, b.rows);
    assert_eq!(a.report.stats, b.report.stats);
}

#[test]
fn every_model_simulates_with_its_defaults() {
    let dir = format!("{}/models", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            if p.extension()? != "bg" {
                return None;
            }
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    assert!(names.len() >= 9);
    for name in names {
        let m = load(&name);
        let run = simulate(&m, &Overrides::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(run
            .rows
            .iter()
            .all(|(_, v)| v.iter().all(|x| x.is_finite())));
        assert!(run.report.method.is_some_and(|m| m != Method::Auto));
    }
}

fn friction_model(force: f64) -> String {
    format!(
        "model slider
param F = {force} [N]
param Fc = 1 [N]
param Fs = 3 [N]
param vs = 0.1 [m/s]
param v_eps = 1e-3 [m/s]
param b = 1 [N s/m]
1 v
Se push = F
I mass = 1
R friction {{ e = stribeck(f, Fc, Fs, vs, v_eps) + b*f }}
bond 1: push -> v
bond 2: v -> mass
bond 3: v -> friction
output v = mass.f [m/s]
sim {{ t_end = 20; dt = 0.1 }}"
    )
}

#[test]
fn stribeck_friction_sticks_below_breakaway_and_slides_above() {
    // Below the breakaway force Fs = 3 the slider creeps inside the band
    // v_eps = 1e-3: F = 3 tanh(v/v_eps) at v << vs.
    let m = load_source(&friction_model(2.0));
    let run = simulate(&m, &Overrides::default()).unwrap();
    let v = run.rows.last().unwrap().1[run.column("v")];
    let creep = 1e-3 * (2.0f64 / 3.0).atanh();
    assert!(
        (v - creep).abs() < 2e-5,
        "creeps at {v}, expected about {creep}"
    );
    // Above it, the slider breaks away; at speed the friction is the
    // Coulomb level 1 plus the viscous term v: F = 1 + v.
    let m = load_source(&friction_model(4.0));
    let run = simulate(&m, &Overrides::default()).unwrap();
    let v = run.rows.last().unwrap().1[run.column("v")];
    assert!((v - 3.0).abs() < 1e-4, "slides at {v}, expected 3");
}

/// A pressure step into a tiny cavity from P = 0, beside a state at rest
/// away from zero: the starting-step heuristic compares the norms of the
/// state and its derivative over all states, and used to give a first step
/// below the round-off limit (a failure at t = 0 after no step at all).
#[test]
fn a_pressure_step_into_a_tiny_cavity_starts() {
    let m = load_source(
        "model step_into_cavity
1 Q
0 P
1 v
Se up = 1e7*step(0)
R orifice { f = 1e-7*ssqrt(e, 100) }
C cavity { der(e) = 1e16*f }
I mass = 1
C spring = 1e-3
bond 1: up -> Q
bond 2: Q -> orifice
bond 3: Q -> P
bond 4: P -> cavity
bond 5: v -> mass
bond 6: v -> spring
init cavity.e = 0
init spring.q = -1.25e-5
output p = cavity.e [Pa]
sim { t_end = 0.01; dt = 1e-4 }",
    );
    for method in SOLVERS {
        let ov = Overrides {
            method: Some(method),
            ..Overrides::default()
        };
        let run = simulate(&m, &ov).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        let p = run.rows.last().unwrap().1[run.column("p")];
        assert!(
            (p - 1e7).abs() < 1e-3 * 1e7,
            "{method:?}: the cavity fills to 1e7 Pa, got {p:e}"
        );
    }
}

/// Two raw square-root orifices' worth of laws in an algebraic loop (no
/// volume between the resistors), driven through flow reversal: the loop's
/// pressure passes through zero, where `sign(e)*sqrt(abs(e))` has an
/// infinite slope. Checked against an independent solution of the same
/// equations: `c = (1 - t) - q = 2u + sign(u) sqrt|u|` by bisection for the
/// loop pressure `u`, and `dq/dt = u + sign(u) sqrt|u|`, by RK4.
#[test]
fn an_algebraic_loop_through_a_raw_orifice_gets_through_flow_reversal() {
    let m = load_source(
        "model orifices
1 Q
0 P1
0 T
MSe supply = 1 - t
R o1 { f = e }
R o2 { f = sign(e)*sqrt(abs(e)) }
R leak { e = f }
C tank = 1
bond 1: supply -> Q
bond 2: Q -> o1
bond 3: Q -> P1
bond 4: P1 -> o2
bond 5: P1 -> leak
bond 6: Q -> T
bond 7: T -> tank
output q = tank.q
sim { t_end = 2; dt = 0.1 }",
    );
    let s = |u: f64| u.signum() * u.abs().sqrt();
    let flow = |t: f64, q: f64| {
        let c = (1.0 - t) - q;
        let (mut lo, mut hi) = (-10.0f64, 10.0f64);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if 2.0 * mid + s(mid) < c {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let u = 0.5 * (lo + hi);
        u + s(u)
    };
    let (mut t, mut q, h) = (0.0f64, 0.0f64, 1e-5);
    let mut reference = vec![(0.0, 0.0)];
    for k in 1..=200_000 {
        let k1 = flow(t, q);
        let k2 = flow(t + h / 2.0, q + h / 2.0 * k1);
        let k3 = flow(t + h / 2.0, q + h / 2.0 * k2);
        let k4 = flow(t + h, q + h * k3);
        q += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t = k as f64 * h;
        if k % 10_000 == 0 {
            reference.push((t, q));
        }
    }
    for method in SOLVERS {
        let run = simulate(&m, &tight(method)).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        let c = run.column("q");
        assert_eq!(run.rows.len(), reference.len());
        for ((t, v), (tr, qr)) in run.rows.iter().zip(&reference) {
            assert!((t - tr).abs() < 1e-12);
            assert!(
                (v[c] - qr).abs() < 1e-6,
                "{method:?}: q({t}) = {}, reference {qr}",
                v[c]
            );
        }
        // The tank fills, then empties once the supply falls below it.
        let peak = run.rows.iter().map(|(_, v)| v[c]).fold(f64::MIN, f64::max);
        assert!(peak > run.rows.last().unwrap().1[c] + 0.1);
    }
}

/// A non-finite value names the operation that produced it and what it was
/// given, for each kind of operation: the help is tailored to it.
#[test]
fn a_non_finite_value_names_its_operation_and_arguments() {
    use bgc::equations::Cause;
    let cases: [(&str, f64, Cause); 5] = [
        ("sqrt(cap.q)", -4.0, Cause::Sqrt(-4.0)),
        ("ln(cap.q)", 0.0, Cause::Log(0.0)),
        ("2/cap.q", 0.0, Cause::Div { num: 2.0, den: 0.0 }),
        (
            "cap.q^0.5",
            -1.0,
            Cause::Pow {
                base: -1.0,
                exp: 0.5,
            },
        ),
        ("exp(cap.q)", 800.0, Cause::Overflow),
    ];
    for (law, q, cause) in cases {
        let source = format!(
            "model m\n0 u\nSf drain = 1\nC cap = 1\nbond 1: u -> drain\nbond 2: u -> cap\noutput y = {law}\n"
        );
        let m = load_source(&source);
        let params = m.graph().param_values(&[]).expect("parameters");
        let model = m.equations().compile(&params).expect("compiles");
        let found = model.output_evaluator().diagnose(0.0, &[q]);
        let Some(Ok(nf)) = found else {
            panic!("{law} at q = {q}: {found:?}")
        };
        assert_eq!(nf.cause, Some(cause), "{law} at q = {q}");
        let d = nf.to_diagnostic();
        assert_eq!(d.code.as_str(), "E0042", "{law}");
    }
}

/// A tank filled through a pump that starts at `t_on`, from `t_start`.
fn delayed_tank(t_on: f64) -> String {
    format!(
        "
model delayed_tank
Sf pump = 1e-4*step({t_on})
0 p
C tank = 1e-9
R leak = 1e9
bond 1: pump -> p
bond 2: p -> tank
bond 3: p -> leak
output P = tank.e
"
    )
}

#[test]
fn tolerances_are_taken_at_the_start_of_the_run() {
    // The same run shifted in time: a pump on from 1 s run from t = 2 s,
    // and a pump on from -1 s run from t = 0. The state's scale comes from
    // its response (it starts at 0), which must be taken at t_start: the
    // pump is off at t = 0 in the first model.
    let late = load_source(&delayed_tank(1.0));
    let early = load_source(&delayed_tank(-1.0));
    let at = |m: &Model, t_start: f64| {
        let overrides = Overrides::from(Given {
            t_start: Some(t_start),
            t_end: Some(t_start + 1.0),
            ..Given::default()
        });
        let plan = run::plan(m.equations(), &overrides).expect("a valid plan");
        let mut model = m.equations().compile(&plan.params).expect("compiles");
        let tol = plan.tolerances(&mut model);
        let rows = simulate(m, &overrides).expect("a run").rows;
        (tol, rows)
    };
    let (late_tol, late_rows) = at(&late, 2.0);
    let (early_tol, early_rows) = at(&early, 0.0);
    assert_eq!(late_tol, early_tol);
    assert_eq!(late_rows.len(), early_rows.len());
    for ((_, a), (_, b)) in late_rows.iter().zip(&early_rows) {
        assert!(
            (a[0] - b[0]).abs() <= 1e-9 * b[0].abs().max(1.0),
            "{a:?} {b:?}"
        );
    }
}
