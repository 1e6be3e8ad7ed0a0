//! Robust simulation (issue 11), through the library's run API: default
//! tolerances that fit each state's scale (a tank in volume form against its
//! analytic solution), a raw check-valve law that the default run gets
//! through for every cracking pressure of a sweep (against tight reference
//! runs), singular laws named by the failure (`E0045`), and declared scales
//! written in units converted to SI; laws infinitely stiff at the initial
//! state (an orifice between equal pressures, a check valve on its surface)
//! against smooth forms of the same laws.

#[path = "robust/family.rs"]
mod family;

use bgc::runtime::solver::Method;
use bgc::sim::run::{self, Given, Overrides, SetValue};
use family::*;

#[test]
fn a_tank_in_volume_form_is_accurate_with_the_default_tolerances() {
    let m = load_source(TANK);
    let exact = tank_exact;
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
        let plan = run::plan(m.equations(), &Overrides::default()).expect("a valid plan");
        let model = m.equations().compile(&plan.params).expect("compiles");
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
        given: Given {
            rtol,
            ..Given::default()
        },
        set: p_crack
            .map(|p| SetValue::new("p_crack", p))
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
        let (worst, range) = column_error(rows, reference, c);
        assert!(
            worst <= rel * range,
            "{label}: column {c} off by {worst:e}, range {range:e}"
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

/// The check-valve cylinder at tight tolerances, Radau5 at `rtol = atol =
/// 1e-10` through its `t_end` of 10 s, equals the run at `1e-11` within
/// 1e-9 of each column's range (measured: 5e-11). From t = 2.3 its valve
/// sits open about 1e-7 Pa past its cracking pressure, where its flow
/// balances the leak: the held surface was released and held again at
/// nearly every step, and the run ended in E0041 at t = 2.6.
#[test]
fn the_cylinder_at_tight_tolerances_gets_through() {
    let m = load("check_valve_cylinder");
    let (rows, reference) = (run_tight(&m, 1e-10, 10.0), run_tight(&m, 1e-11, 10.0));
    assert_rows_close(&rows, &reference, 2, 1e-9, "rtol = atol = 1e-10");
}

/// A run of `m` with Radau5 at `rtol = atol = tol`, which must reach `t_end`.
fn run_tight(m: &Loaded, tol: f64, t_end: f64) -> Rows {
    let overrides = Overrides {
        method: Some(Method::Radau5),
        given: Given {
            rtol: Some(tol),
            atol: Some(tol),
            ..Given::default()
        },
        ..Overrides::default()
    };
    let (report, rows) = simulate(m, &overrides);
    let rows = rows.unwrap_or_else(|e| panic!("tolerance {tol:e}: {e}"));
    assert_eq!(report.t_reached, t_end, "tolerance {tol:e}");
    rows
}

/// The relief valve at Radau5 `rtol = atol = 1e-11` gets through its 1.5 s
/// (without the first it ended in E0041 at t =
/// 0.0477 after 30 s, measured on a branch) and equals the `1e-10` run
/// within 1e-9 of each column's range (measured: 1.7e-10, on `y`). It took
/// re-taking the Jacobian after a step that moved a switching function far
/// from where it was taken, and the step off a surface after a restart.
#[test]
fn the_relief_valve_at_tight_tolerances_gets_through() {
    let m = load("relief_valve");
    let (rows, reference) = (run_tight(&m, 1e-11, 1.5), run_tight(&m, 1e-10, 1.5));
    assert_rows_close(&rows, &reference, 5, 1e-9, "rtol = atol = 1e-11");
}

/// The cylinder with its check valve written as `max` (`sqrt(2*max(e -
/// p_crack, 0)/rho)`): `max` has a switching surface like `if`, so the
/// default run gets through every cracking pressure (before, 802k steps at
/// 1e5 and E0041 in the tight run).
#[test]
fn the_cylinder_with_a_max_law_gets_through_every_cracking_pressure() {
    let m = load_source(&cylinder_max());
    for i in 0..8 {
        assert_default_matches_tight(&m, Some(1e5 + 3e5 * i as f64 / 7.0), 2);
    }
}

/// A relay `f = Imax*sign(e)` between two capacitors fed by a flow
/// `F0 sin(w t)`: the relay's switching surface `e = q1/C1 - q2/C2 = 0` is
/// sliding from the start (`|f_eq| < Imax`), and the Filippov solution has
/// the relay carry the equivalent flow, so `q2 = C2/(C1 + C2) F0/w (1 -
/// cos w t)`. A held surface frozen at `sign = 0` gave `q2` 0.5 % of its range
/// off; DOPRI5 and the default both match to 1e-6 of it now.
#[test]
fn a_sliding_relay_follows_its_filippov_solution() {
    let m = load_source(RELAY);
    for method in [None, Some(Method::Dopri5), Some(Method::Radau5)] {
        let overrides = Overrides {
            method,
            ..Overrides::default()
        };
        let (report, rows) = simulate(&m, &overrides);
        let rows = rows.unwrap_or_else(|e| panic!("{method:?}: {e}"));
        let exact = relay_exact;
        for (t, v) in &rows {
            let off = (v[0] - exact(*t)).abs();
            assert!(
                off <= 1e-6 * 0.15,
                "{method:?} at t = {t}: q2 off by {off:e} ({:?})",
                report.recovery
            );
        }
    }
}

/// Every case of the family (`tests/robust/family.rs`: check valves with
/// and without a poppet mass, seat contacts, the relief valve's cracking,
/// flow reversals between stiff volumes, a sliding relay, a tank in volume
/// form) gets through with the default settings, within 1e-3 of each
/// column's range of its independent reference, and without `W0018`. The
/// one exception: at V = 1e-8 the orifice reversal's pressure difference,
/// a difference of two states 1e6 times its largest value, is off by
/// 1.02e-1 of its range (measured; 8.3e-2 before the step was bounded by
/// a twentieth of the pump's period), so it is checked to 1.5e-1 there: its
/// pressures are within 1.6e-7 of their range, inside the default
/// `rtol = 1e-6`, and 1e-3 of the difference asks 4e-9 of them. That run
/// is not silent: it warns `W0018` on the output (the next test checks
/// that its help resolves it).
#[test]
fn the_default_run_gets_through_every_case_of_the_family() {
    let mut failed = Vec::new();
    for case in cases() {
        let reference = case.reference();
        let (report, rows) = case.run(None, None);
        let rows = match rows {
            Ok(rows) => rows,
            Err(e) => {
                failed.push(format!("{}: {e}", case.name));
                continue;
            }
        };
        let cancels = case.name == "orifice reversal V=1e-8";
        let bound = if cancels { 1.5e-1 } else { 1e-3 };
        if warns_cancelling(&report) != cancels {
            failed.push(format!(
                "{}: W0018 {}",
                case.name,
                if cancels { "missing" } else { "given" }
            ));
        }
        let error = worst_error(&rows, &reference);
        if error.is_nan() || error > bound {
            failed.push(format!(
                "{}: off by {error:e} of a range ({:?})",
                case.name, report.recovery
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Whether the run warned `W0018` (an output cancelling its states).
fn warns_cancelling(report: &run::Report) -> bool {
    report.warnings.iter().any(|d| d.code.as_str() == "W0018")
}

/// The V = 1e-8 orifice reversal's `dp` (a difference of two pressures
/// 1e6 times its largest value) gets `W0018` at the default settings, and
/// the `--rtol` its help gives brings `dp` within 1e-3 of its range of the
/// smooth law's tight reference, without the warning; the V = 1e-6 case
/// (its bound 5.4e-3 of the range, measured) does not warn.
#[test]
fn a_difference_of_large_states_warns_and_its_help_resolves_it() {
    let case = cases()
        .into_iter()
        .find(|c| c.name == "orifice reversal V=1e-8")
        .expect("the case");
    let (report, _) = case.run(None, None);
    let w = report
        .warnings
        .iter()
        .find(|d| d.code.as_str() == "W0018")
        .expect("W0018 at the default settings");
    assert!(
        w.message.starts_with("`dp` is a small difference"),
        "{}",
        w.message
    );
    let help = w.help.first().expect("a help");
    let rtol: f64 = help
        .split("`--rtol ")
        .nth(1)
        .and_then(|rest| rest.split('`').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no --rtol in {help}"));
    let (report, rows) = case.run(None, Some(rtol));
    let rows = rows.expect("the run at the help's rtol");
    assert!(!warns_cancelling(&report), "{:?}", report.warnings);
    let (worst, range) = column_error(&rows, &case.reference(), 2);
    assert!(
        worst <= 1e-3 * range,
        "dp off by {:e} of its range at rtol {rtol:e}",
        worst / range
    );
    let small = two_volumes("1e-6", REVERSING, ORIFICE_RAW);
    let (report, _) = simulate(&load_source(&small), &Overrides::default());
    assert!(!warns_cancelling(&report), "{:?}", report.warnings);
}

/// Two mass-spring-dampers pushed by forces 0.1% apart, their positions
/// held to a declared `atol` of 1e-5 m (a thousandth of their travel):
/// `d`, the difference of the positions, is 2000 times smaller than its
/// terms, and the bound comes from the absolute tolerances, not from
/// `rtol`. The default run warns `W0018` with a help that gives an `atol`
/// per state, and with those the run is silent and `d` is within 1e-3 of
/// its range of the analytic step response (`d = -1e-3 x(t)`, `x` the
/// response of one of them to its force).
#[test]
fn a_difference_held_by_absolute_tolerances_gets_an_atol_help_that_resolves_it() {
    let source = TWINS.replace("ATOL1", "1e-5").replace("ATOL2", "1e-5");
    let (report, _) = simulate(&load_source(&source), &Overrides::default());
    let w = report
        .warnings
        .iter()
        .find(|d| d.code.as_str() == "W0018")
        .expect("W0018 at the declared tolerances");
    let help = w.help.first().expect("a help");
    let atol = |state: &str| -> String {
        help.split(&format!("`init {state} = ... atol "))
            .nth(1)
            .and_then(|rest| rest.split('`').next())
            .unwrap_or_else(|| panic!("no atol for {state} in {help}"))
            .to_string()
    };
    let source = TWINS
        .replace("ATOL1", &atol("s1.q"))
        .replace("ATOL2", &atol("s2.q"));
    let (report, rows) = simulate(&load_source(&source), &Overrides::default());
    assert!(!warns_cancelling(&report), "{:?}", report.warnings);
    let rows = rows.expect("the run at the help's atol");
    let (m, k, c, f) = (1.0f64, 100.0f64, 2.0f64, 1.0f64);
    let (wn, zeta) = ((k / m).sqrt(), c / (2.0 * (k * m).sqrt()));
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let x = |t: f64| {
        let decay = (-zeta * wn * t).exp();
        f / k * (1.0 - decay * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin()))
    };
    let exact: Vec<f64> = rows.iter().map(|(t, _)| -1e-3 * x(*t)).collect();
    let range = exact.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - exact.iter().cloned().fold(f64::INFINITY, f64::min);
    let worst = rows
        .iter()
        .zip(&exact)
        .map(|((_, v), e)| (v[0] - e).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= 1e-3 * range,
        "d off by {:e} of its range",
        worst / range
    );
}

const TWINS: &str = "model twins
param m = 1 [kg]
param k = 100 [N/m]
param c = 2 [N s/m]
param F = 1 [N]
Se f1 = F
Se f2 = F*(1 + 1e-3)
1 v1
1 v2
I m1 = m
I m2 = m
C s1 = 1/k
C s2 = 1/k
R c1 = c
R c2 = c
bond 1: f1 -> v1
bond 2: v1 -> m1
bond 3: v1 -> s1
bond 4: v1 -> c1
bond 5: f2 -> v2
bond 6: v2 -> m2
bond 7: v2 -> s2
bond 8: v2 -> c2
init s1.q = 0 atol ATOL1
init s2.q = 0 atol ATOL2
output d = s1.q - s2.q [m]
sim { t_end = 5; dt = 1e-3 }
";

/// The two volumes with `vol`, `flow` and `law` filled in, run with
/// `method` (`None`: auto) and `rtol` (`None`: the default).
fn run_two_volumes(
    vol: &str,
    flow: &str,
    law: &str,
    method: Option<Method>,
    rtol: Option<f64>,
) -> Rows {
    let source = two_volumes(vol, flow, law);
    let overrides = Overrides {
        method,
        given: Given {
            rtol,
            ..Given::default()
        },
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
    let (raw, smooth, flow) = (ORIFICE_RAW, ORIFICE_SMOOTH, REVERSING);
    for vol in ["1e-6", "1e-8"] {
        let reference = run_two_volumes(vol, flow, smooth, None, Some(1e-10));
        for method in [None, Some(Method::Dopri5)] {
            let rows = run_two_volumes(vol, flow, raw, method, None);
            assert_rows_close(
                &rows,
                &reference,
                2,
                1e-3,
                &format!("V = {vol}, {method:?}"),
            );
            // The difference, 1e6 times smaller than the pressures: a
            // held surface once froze the orifice shut (`sign = 0`) and let
            // it grow to 600 times its true value at V = 1e-8.
            let dp = |r: &Rows| r.iter().map(|(_, p)| p[0] - p[1]).collect::<Vec<_>>();
            let (dp_raw, dp_ref) = (dp(&rows), dp(&reference));
            let range = dp_ref.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            let p_range = reference
                .iter()
                .fold(0.0, |m: f64, (_, p)| m.max(p[0].abs()));
            for (a, b) in dp_raw.iter().zip(&dp_ref) {
                assert!(
                    (a - b).abs() <= 1e-2 * range + 1e-4 * p_range,
                    "V = {vol}, {method:?}: p1 - p2 = {a:e}, reference {b:e}"
                );
            }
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
    let (raw, smooth) = (CHECK_RAW, CHECK_SMOOTH);
    for vol in ["1e-6", "1e-8"] {
        let reference = run_two_volumes(vol, "Q", smooth, None, Some(1e-10));
        for method in [None, Some(Method::Dopri5), Some(Method::Radau5)] {
            let rows = run_two_volumes(vol, "Q", raw, method, None);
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

/// The rtol grid of [`the_hardest_cases_get_through_every_rtol`].
const RTOLS: [f64; 8] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];

/// The family's hardest cases (the flow reversals between stiff volumes,
/// whose start-up chatters across the infinitely stiff law within 1e-10 s)
/// get through at every `--rtol` from 1e-3 to 1e-10 with auto, radau5 and
/// rodas4: the V = 1e-8 orifice failed with `E0045` at 1e-7 .. 1e-9 (auto)
/// and 1e-6 (radau5), and `E0041` at 1e-4 (radau5), because the fallback
/// that got through the chatter counted as tried for the next failure in
/// the same 5e-8 s window. Each pressure equals the smooth law's reference
/// (itself at rtol 1e-10) within `k` rtol plus a floor of its range
/// (`dp`, a difference of the two, is `W0018`'s; its own test checks it).
/// Measured worst: the orifices 20 rtol, and 145 with rodas4 at 1e-10
/// (1.5e-8 of range); the check valve 350 rtol (auto, 1e-8) and 7.4e-6 of
/// range (rodas4, 1e-10): its closings are located less well.
#[test]
fn the_hardest_cases_get_through_every_rtol() {
    let cases_bounds = [
        ("orifice reversal V=1e-8", 30.0, 2e-8),
        ("orifice reversal V=1e-6", 30.0, 2e-8),
        ("check valve reversal V=1e-8", 500.0, 1e-5),
    ];
    let methods = [None, Some(Method::Radau5), Some(Method::Rodas4)];
    let mut failed = Vec::new();
    for case in cases() {
        let Some(&(_, k, floor)) = cases_bounds.iter().find(|b| b.0 == case.name) else {
            continue;
        };
        let reference = case.reference();
        for method in methods {
            for rtol in RTOLS {
                let label = format!("{} {method:?} rtol {rtol:e}", case.name);
                let rows = match case.run(method, Some(rtol)).1 {
                    Ok(rows) => rows,
                    Err(e) => {
                        failed.push(format!("{label}: {e}"));
                        continue;
                    }
                };
                let errors: Vec<f64> = (0..2)
                    .map(|c| {
                        let (worst, range) = column_error(&rows, &reference, c);
                        worst / range
                    })
                    .collect();
                if errors.iter().any(|e| e.is_nan() || *e > k * rtol + floor) {
                    failed.push(format!("{label}: {errors:?} of range"));
                }
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The meter-in circuit of `models/meter_in.bg` (library parts: a relief
/// valve, a metering spool, a cylinder) gets through every cracking
/// pressure of a sweep with the defaults, its piston stroke within 1e-3 of
/// its range of a tight run. (The values are in bar, the unit the instance
/// gives `p_crack` in.) The pressures are not compared: at 30 bar the relief
/// valve chatters, and two rtol 1e-12 references (Radau5, Rodas4) already
/// part by 1.6e-3 of the line pressure's range over the chatter's hundreds
/// of cycles. The same circuit written in SI ended with `E0042` at 70 bar
/// (a row in a Zeno hold read a law on the wrong side of its surface: the
/// solver test `a_row_in_a_sliding_mode_reads_the_other_functions_at_their_true_signs`);
/// written in these units its round-off takes another path. The reference
/// is at rtol 1e-8: at 1e-9 and 70 bar it takes the maximum number of
/// steps before the pump starts (left open in issue 11: the line's
/// pressure, at rest, has the scale 1 Pa, and the round-off of the
/// poppet's force balance on its seat, 1e-11 Pa in the line, is not below
/// its tolerance of 1e-10 Pa, so the error estimate is noise at any step).
#[test]
fn the_meter_in_circuit_gets_through_every_cracking_pressure() {
    let m = load("meter_in");
    for p in [30.0, 50.0, 70.0] {
        let set = vec![SetValue::new("relief.p_crack", p)];
        let at = |rtol| Overrides {
            given: Given {
                rtol,
                ..Given::default()
            },
            set: set.clone(),
            ..Overrides::default()
        };
        let (_, rows) = simulate(&m, &at(None));
        let rows = rows.unwrap_or_else(|e| panic!("p_crack = {p} bar: {e}"));
        let (_, reference) = simulate(&m, &at(Some(1e-8)));
        let reference = reference.expect("the reference run");
        assert_eq!(rows.len(), reference.len());
        let (worst, range) = column_error(&rows, &reference, 2);
        assert!(
            worst <= 1e-3 * range,
            "p_crack = {p} bar: stroke off by {:e} of its range",
            worst / range
        );
    }
}
