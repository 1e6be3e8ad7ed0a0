//! Algebraic loops through steep laws: Shockley diodes and switches that
//! meet at nodes with no storage (`tests/loops/*.bg`), each diode written in
//! both forms (`f = Is*(exp(e/Vt) - 1)`, the `_exp` models, and `e =
//! Vt*ln(1 + f/Is)`, the `_ln` ones), the buck's switch in both (`e = Rsw*f`
//! and `f = e/Rsw`). On a loop each law is solved in the direction that is
//! defined everywhere, with the diode's voltage as the unknown
//! (`causality::total_forms_on_loops`), and Newton's method damps by the
//! natural monotonicity test and stops at the residuals' round-off
//! (`runtime::newton`). Before, the buck with the conductance switch and the
//! diode bridge stopped with E0040, and every `_ln` model too. The `_mix`
//! models mix both forms; with the clamped coil, the ladder and the Zener
//! regulator (a law of two exponentials) they are loops of two to four
//! unknowns through exponentials; the `_pow` models write an exponential
//! as a power of a constant (`10^(e/V10)`, `2^(e/V2f)`). The `oring` models of two unknowns and
//! the clamped coil stopped (E0040 at t = 0, NaN at the second opening of
//! the switch) until the limited iteration (`newton::limited`, each `exp`
//! replaced by its tangent at a limited point) followed a failed damped
//! one; the mixed bridges, the ladder and the regulator ran before.
//!
//! The oracles: at every row, Kirchhoff's laws at each loop node with the
//! laws as written (the currents of the diodes computed from the voltages
//! the run wrote), and the bridge's output against a fixed-step RK4 of its
//! capacitor whose node voltages are found by bisection at every stage.

mod oracle;

use bgc::{Model, Overrides};
use std::f64::consts::PI;

const IS: f64 = 1e-12;
const VT: f64 = 25.85e-3;

/// The current of a diode at voltage `v`, anode to cathode.
fn diode(v: f64) -> f64 {
    IS * ((v / VT).exp() - 1.0)
}

/// A finished default run of `tests/loops/NAME.bg`: times and named columns.
struct Run {
    times: Vec<f64>,
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Run {
    fn of(name: &str, t_end: f64) -> Run {
        let path = format!("{}/tests/loops/{name}.bg", env!("CARGO_MANIFEST_DIR"));
        let model = Model::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let run = model
            .simulate(&Overrides::default())
            .unwrap_or_else(|e| panic!("{name}: {e:?}"));
        let tr = run.trajectory;
        assert_eq!(*tr.times.last().unwrap(), t_end, "{name} reaches t_end");
        Run {
            times: tr.times,
            names: tr.names,
            rows: tr.rows,
        }
    }

    fn col(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap()
    }

    /// Asserts that at every row each balance (a list of signed terms)
    /// sums to zero within 1e-8 of its terms (or of 1e-6 when they are all
    /// smaller: a reverse-biased diode's 1e-12 A).
    fn balances(&self, name: &str, terms: impl Fn(f64, &dyn Fn(&str) -> f64) -> Vec<Vec<f64>>) {
        for (t, row) in self.times.iter().zip(&self.rows) {
            let get = |c: &str| row[self.col(c)];
            for (k, balance) in terms(*t, &get).iter().enumerate() {
                let sum: f64 = balance.iter().sum();
                let scale: f64 = balance.iter().map(|x| x.abs()).sum();
                assert!(
                    sum.abs() <= 1e-8 * scale.max(1e-6),
                    "{name}, t = {t}, balance {k}: terms {balance:?} sum to {sum}"
                );
            }
        }
    }
}

/// The mains of the diode models: 10 V (5 V for the series pair) at 50 Hz.
fn mains(vm: f64, t: f64) -> f64 {
    vm * (2.0 * PI * 50.0 * t).sin()
}

#[test]
fn two_diodes_in_series_share_one_current() {
    for name in ["series_exp", "series_ln"] {
        let run = Run::of(name, 0.04);
        run.balances(name, |t, v| {
            let i = v("i");
            vec![
                vec![diode(v("v1")), -i],
                vec![diode(v("v2")), -i],
                vec![mains(5.0, t), -v("v1"), -v("v2"), -1e3 * i],
            ]
        });
        let peak = run.rows.iter().map(|r| r[run.col("i")]).fold(0.0, f64::max);
        assert!((3.5e-3..4.0e-3).contains(&peak), "{name}: peak {peak} A");
    }
}

#[test]
fn a_diode_clamp_holds_its_node() {
    for name in ["clamp_exp", "clamp_ln"] {
        let run = Run::of(name, 0.04);
        run.balances(name, |t, v| {
            let vn = v("vn");
            vec![vec![(mains(10.0, t) - vn) / 1e3, -diode(vn), -vn / 10e3]]
        });
        let top = run
            .rows
            .iter()
            .map(|r| r[run.col("vn")])
            .fold(0.0, f64::max);
        assert!((0.5..0.75).contains(&top), "{name}: clamped at {top} V");
    }
}

#[test]
fn a_voltage_doubler_charges_to_twice_the_crest() {
    for name in ["doubler_exp", "doubler_ln"] {
        let run = Run::of(name, 0.1);
        run.balances(name, |t, v| {
            let (va, is) = (v("va"), v("is"));
            vec![
                // Node a: the source's current into D1 (to ground) and D2.
                vec![is, -(-diode(-va)), -diode(va - v("vout"))],
                vec![mains(10.0, t), -10.0 * is, -v("vc1"), -va],
            ]
        });
        let last = run.rows.last().unwrap()[run.col("vout")];
        assert!((16.0..19.0).contains(&last), "{name}: vout = {last} V");
    }
}

/// Kirchhoff's current law at the bridge's nodes `p` and `n`, with the
/// load side's current `load`.
fn bridge_nodes(t: f64, vp: f64, vn: f64, load: f64) -> Vec<Vec<f64>> {
    let vs = mains(10.0, t);
    vec![
        vec![diode(vs - vp), diode(-vp), -load],
        vec![load, -diode(vn - vs), -diode(vn)],
    ]
}

#[test]
fn a_diode_bridge_into_an_rc_matches_its_reference() {
    let (c, r) = (100e-6, 1e3);
    // The load side's current at output voltage `v`: node p's voltage by
    // bisection of its current balance (decreasing in it; n = p - v).
    let load = |t: f64, v: f64| {
        let vs = mains(10.0, t);
        let clip = |x: f64| IS * ((x / VT).min(700.0).exp() - 1.0);
        let balance = |p: f64| clip(vs - p) + clip(-p) - clip(p - v - vs) - clip(p - v);
        let (mut lo, mut hi) = (-30.0, 30.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if balance(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let p = 0.5 * (lo + hi);
        clip(vs - p) + clip(-p)
    };
    let mut reference = None;
    for name in ["bridge_exp", "bridge_ln", "bridge_mix"] {
        let run = Run::of(name, 0.1);
        run.balances(name, |t, v| {
            let mut b = bridge_nodes(t, v("vp"), v("vn"), v("icap") + v("iload"));
            b.push(vec![v("vp"), -v("vn"), -v("vout")]);
            b
        });
        let reference = reference.get_or_insert_with(|| {
            oracle::rk4(|t, v| (load(t, v) - v / r) / c, 0.0, &run.times, 5e-6)
        });
        let vout: Vec<f64> = run.rows.iter().map(|row| row[run.col("vout")]).collect();
        let off = oracle::off_by(&vout, reference);
        assert!(
            off < 1e-3,
            "{name}: vout {off} of its range from the reference"
        );
    }
}

#[test]
fn a_diode_bridge_into_an_rl_load_conducts_both_half_waves() {
    for name in ["bridge_rl_exp", "bridge_rl_ln", "bridge_rl_mix"] {
        let run = Run::of(name, 0.1);
        run.balances(name, |t, v| bridge_nodes(t, v("vp"), v("vn"), v("il")));
        // The coil's current never reverses (the bridge rectifies), and
        // with L/R = 1 ms it follows the rectified sine less two drops, over
        // the load: a crest of (10 - 1.4) V / 100 ohm = 86 mA.
        let il: Vec<f64> = run.rows.iter().map(|r| r[run.col("il")]).collect();
        assert!(
            il.iter().all(|&i| i > -1e-9),
            "{name}: the coil's current reverses"
        );
        let peak = il.iter().copied().fold(0.0, f64::max);
        assert!(
            (0.078..0.088).contains(&peak),
            "{name}: il peaks at {peak} A"
        );
    }
}

#[test]
fn a_diode_and_a_switch_in_a_loop_are_solved_at_every_row() {
    // When the switch opens, the node's voltage must jump from the supply
    // to a diode drop below ground; with the switch as a conductance the
    // diode's law is used inverted, and its `ln` is NaN at the first guess.
    for name in ["buck", "buck_g", "buck_ln", "buck_g_ln"] {
        let run = Run::of(name, 5e-3);
        let (ws, th) = (2.0 * PI * 20e3, (PI * 0.4).cos());
        let (mut on, mut off) = (0, 0);
        for (t, row) in run.times.iter().zip(&run.rows) {
            let closed = (ws * t).cos() > th;
            // Rows at a switching instant may be on either side of it.
            if ((ws * t).cos() - th).abs() < 1e-6 {
                continue;
            }
            let rsw = if closed { 0.05 } else { 1e6 };
            let (e, i_coil) = (row[run.col("vn")], row[run.col("il")]);
            let switch = (24.0 - e) / rsw;
            let diode = -diode(-e);
            let balance = switch - diode - i_coil;
            let scale = switch.abs() + diode.abs() + i_coil.abs();
            assert!(
                balance.abs() <= 1e-8 * scale.max(1e-6),
                "{name}, t = {t}: {switch} A in, {diode} A + {i_coil} A out"
            );
            if closed {
                on += 1;
            } else {
                off += 1;
            }
        }
        assert!(
            on > 100 && off > 100,
            "{name}: {on} rows closed, {off} open"
        );
        // The output settles near the duty cycle's share of the supply, less
        // the diode's drop while the switch is open: 9.0 V.
        let last = run.rows.last().unwrap()[run.col("vout")];
        assert!((8.5..9.6).contains(&last), "{name}: vout = {last} V");
    }
}

/// Two supplies (12 V, and 11 V with a 2 V ripple at 50 Hz) OR-ed by
/// diodes into a 10 ohm load. With both diodes in exp form it is a loop of
/// one unknown, the load's voltage, whose Newton iteration from 0 V walks
/// down the diodes' exponentials one thermal voltage per iteration and gave
/// up (E0040 at t = 0) before it got near 11 V; it is solved by bracketing
/// and bisection. With one diode in `ln` form or both, it has two unknowns
/// (a diode's voltage and the load's) and stopped with E0040 at t = 0 until
/// the limited iteration (`newton::limited`) took over from the damped one.
/// With a diode written as a power of 10 or 2 of its voltage (`Is*(10^(e/V10)
/// - 1)`, and its `log10` form, which is solved through that power), the
/// `_pow` models stopped the same way until the limited iteration limited
/// such a power as the exponential it is (`newton::limited_pow`).
#[test]
fn two_supplies_ored_by_diodes_feed_the_load_from_the_higher() {
    for name in [
        "oring_exp",
        "oring_ln",
        "oring_mix",
        "oring_pow",
        "oring_pow2",
    ] {
        let run = Run::of(name, 0.04);
        let v2 = |t: f64| 11.0 + 2.0 * (2.0 * PI * 50.0 * t).sin();
        // Kirchhoff's law at the load with the laws as written, and with
        // each diode's current as the run wrote it (a law alone is checked
        // within the round-off of the node: a diode that is almost off
        // carries 1e-7 A of the load's 1 A).
        run.balances(name, |t, v| {
            let (vout, i1, i2) = (v("vout"), v("i1"), v("i2"));
            let (d1, d2) = (diode(12.0 - vout), diode(v2(t) - vout));
            vec![
                vec![d1, d2, -vout / 10.0],
                vec![i1, d2, -vout / 10.0],
                vec![d1, i2, -vout / 10.0],
            ]
        });
        for (t, row) in run.times.iter().zip(&run.rows) {
            let v2 = v2(*t);
            let (vout, i1, i2) = (row[run.col("vout")], row[run.col("i1")], row[run.col("i2")]);
            // The output is a diode drop (0.6 V to 0.8 V at about 1 A) below
            // the higher supply, and the higher supply carries most of the
            // current.
            let drop = 12.0f64.max(v2) - vout;
            assert!(
                (0.6..0.8).contains(&drop),
                "{name}, t = {t}: vout = {vout} V"
            );
            if (v2 - 12.0).abs() > 0.1 {
                assert_eq!(v2 > 12.0, i2 > i1, "{name}, t = {t}: {i1} A and {i2} A");
            }
        }
    }
}

/// Three supplies (12 V; 11 V with a 2 V ripple; 10 V with a 4 V ripple
/// shifted by 2 rad) OR-ed by diodes of both forms into a 10 ohm load: two
/// loop unknowns, stopped with E0040 at t = 0 before the limited iteration.
#[test]
fn three_supplies_ored_by_diodes_feed_the_load_from_the_highest() {
    let name = "oring3_mix";
    let run = Run::of(name, 0.04);
    let supplies = |t: f64| {
        let wt = 2.0 * PI * 50.0 * t;
        [12.0, 11.0 + 2.0 * wt.sin(), 10.0 + 4.0 * (wt + 2.0).sin()]
    };
    // Kirchhoff's law at the load with the laws as written, and with each
    // diode's current in turn as the run wrote it.
    run.balances(name, |t, v| {
        let vout = v("vout");
        let written = [v("i1"), v("i2"), v("i3")];
        let laws = supplies(t).map(|vs| diode(vs - vout));
        let mut b = vec![vec![laws[0], laws[1], laws[2], -vout / 10.0]];
        for k in 0..3 {
            let mut terms = laws.to_vec();
            terms[k] = written[k];
            terms.push(-vout / 10.0);
            b.push(terms);
        }
        b
    });
    let mut fed_by = [0; 3];
    for (t, row) in run.times.iter().zip(&run.rows) {
        let vs = supplies(*t);
        let vout = row[run.col("vout")];
        let i = [row[run.col("i1")], row[run.col("i2")], row[run.col("i3")]];
        let top = (0..3).max_by(|&a, &b| vs[a].total_cmp(&vs[b])).unwrap();
        let drop = vs[top] - vout;
        assert!((0.6..0.8).contains(&drop), "t = {t}: vout = {vout} V");
        // The highest supply carries the most current unless another is
        // within 0.1 V of it.
        let second = (0..3)
            .filter(|&k| k != top)
            .map(|k| vs[k])
            .fold(f64::MIN, f64::max);
        if vs[top] - second > 0.1 {
            let most = (0..3).max_by(|&a, &b| i[a].total_cmp(&i[b])).unwrap();
            assert_eq!(most, top, "t = {t}: supplies {vs:?}, currents {i:?}");
            fed_by[top] += 1;
        }
    }
    assert!(
        fed_by.iter().all(|&n| n > 20),
        "rows fed by each: {fed_by:?}"
    );
}

/// A Zener-like law of two exponentials, `f = Is*exp((e - Vz)/Vt) -
/// Is*(exp(-e/Vt) - 1)`: it conducts above `Vz` = 5.1 V, and below 0 as a
/// forward diode.
fn zener(v: f64) -> f64 {
    IS * ((v - 5.1) / VT).exp() - IS * ((-v / VT).exp() - 1.0)
}

/// A coil of 10 mH and 10 ohm switched from 12 V at 1 kHz (0.1 ohm closed,
/// 1 Mohm open); when the switch opens, its current freewheels through a
/// diode in `ln` form and a Zener in series: three loop unknowns. The old
/// damped iteration stopped (NaN) at the second opening, when the node had
/// to jump from 12 V to 6.5 V below ground.
#[test]
fn a_coil_clamped_by_a_diode_and_a_zener_freewheels_when_the_switch_opens() {
    let name = "clamp_rl";
    let run = Run::of(name, 5e-3);
    let ws = 2.0 * PI * 1e3;
    let (mut open, mut closed) = (0, 0);
    for (t, row) in run.times.iter().zip(&run.rows) {
        let s = (ws * t).sin();
        // Rows at a switching instant may be on either side of it.
        if s.abs() < 1e-6 {
            continue;
        }
        let rsw = if s > 0.0 { 0.1 } else { 1e6 };
        let get = |c: &str| row[run.col(c)];
        let (vn, il, id, vd, vz) = (get("vn"), get("il"), get("iD"), get("vD"), get("vZ"));
        for (k, balance) in [
            vec![(12.0 - vn) / rsw, id, -il],
            vec![vn, vd, vz],
            vec![diode(vd), -id],
            vec![zener(vz), -id],
        ]
        .iter()
        .enumerate()
        {
            let sum: f64 = balance.iter().sum();
            let scale: f64 = balance.iter().map(|x| x.abs()).sum();
            assert!(
                sum.abs() <= 1e-8 * scale.max(1e-6),
                "t = {t}, balance {k}: terms {balance:?} sum to {sum}"
            );
        }
        assert!(il > -1e-9, "t = {t}: the coil's current {il} A reverses");
        if s < 0.0 && id > 1e-3 {
            // Freewheeling: the node a diode drop and a Zener voltage below
            // ground.
            assert!((-6.8..-5.7).contains(&vn), "t = {t}: vn = {vn} V");
            open += 1;
        } else if s > 0.0 {
            assert!((11.8..12.0).contains(&vn), "t = {t}: vn = {vn} V");
            closed += 1;
        }
    }
    assert!(
        open > 100 && closed > 100,
        "{open} rows open, {closed} closed"
    );
}

/// A 10 V, 50 Hz cosine through four diodes in series (`ln`, exp, `ln`,
/// exp), with 1, 2, 5 and 10 kohm to ground after each: four loop unknowns,
/// started at the crest.
#[test]
fn a_ladder_of_four_diodes_drops_one_diode_voltage_per_rung() {
    let name = "ladder_mix";
    let run = Run::of(name, 0.04);
    let vs = |t: f64| 10.0 * (2.0 * PI * 50.0 * t).cos();
    let rungs = ["va", "vb", "vc", "vd"];
    let currents = ["i1", "i2", "i3", "i4"];
    let to_ground = [1e3, 2e3, 5e3, 1e4];
    run.balances(name, |t, v| {
        let mut b = Vec::new();
        let mut above = vs(t);
        for k in 0..4 {
            let (vk, ik) = (v(rungs[k]), v(currents[k]));
            b.push(vec![diode(above - vk), -ik]);
            let next = if k < 3 { v(currents[k + 1]) } else { 0.0 };
            b.push(vec![ik, -vk / to_ground[k], -next]);
            above = vk;
        }
        b
    });
    for (t, row) in run.times.iter().zip(&run.rows) {
        let mut above = vs(*t);
        for rung in rungs {
            let v = row[run.col(rung)];
            if vs(*t) > 5.0 {
                let drop = above - v;
                assert!((0.5..0.75).contains(&drop), "t = {t}: {rung} = {v} V");
            } else if vs(*t) < 0.0 {
                assert!(v.abs() < 1e-6, "t = {t}: {rung} = {v} V");
            }
            above = v;
        }
    }
}

/// A 20 V, 50 Hz cosine through a rectifier diode in `ln` form and 100 ohm
/// into a 5.1 V Zener (two exponentials) and a 1 kohm load: three loop
/// unknowns, started at the crest.
#[test]
fn a_zener_regulates_a_rectified_cosine() {
    let name = "zener_reg";
    let run = Run::of(name, 0.04);
    run.balances(name, |t, v| {
        let vs = 20.0 * (2.0 * PI * 50.0 * t).cos();
        let (vn, vd, is, iz) = (v("vn"), v("vD"), v("is"), v("iz"));
        vec![
            vec![is, -vn / 1e3, -iz],
            vec![vs, -vd, -100.0 * is, -vn],
            vec![diode(vd), -is],
            vec![zener(vn), -iz],
        ]
    });
    let mut regulated = 0;
    for (t, row) in run.times.iter().zip(&run.rows) {
        let (vn, iz) = (row[run.col("vn")], row[run.col("iz")]);
        assert!((-1e-6..5.9).contains(&vn), "t = {t}: vn = {vn} V");
        if iz > 1e-3 {
            assert!(vn > 5.1, "t = {t}: vn = {vn} V with {iz} A in the Zener");
            regulated += 1;
        }
    }
    assert!(regulated > 100, "{regulated} rows regulated");
}

/// The runtime's Newton on the two-unknown OR-ing as a closure (the
/// voltage of the 12 V supply's diode `u[0]` and the load's `u[1]`, the
/// 11 V supply's diode in exp form), from 0 V: the damped iteration fails
/// (the 11 V diode starts 11 V forward, a residual of 1e172 A) and the
/// limited one solves it in a few iterations, to the load voltage that
/// bisection finds.
#[test]
fn the_limited_iteration_solves_the_ored_supplies_from_zero() {
    use bgc::runtime::newton::{limited_exp, newton, work_len};
    let (v1, v2, rl) = (12.0, 11.0, 10.0);
    let mut u = [0.0, 0.0];
    let mut work = [0.0; work_len(2)];
    let mut piv = [0; 2];
    let mut exps = [0.0; 4];
    let mut limited = 0;
    let solved = newton(
        &mut u,
        false,
        &mut work,
        &mut piv,
        &mut exps,
        |u, res, jac, pass, exps| {
            let (a1, a2) = (u[0] / VT, (v2 - u[1]) / VT);
            let (e1, e2) = if pass.is_limited() {
                limited += 1;
                let e1 = limited_exp(pass, a1, &mut exps[0..2]);
                (e1, limited_exp(pass, a2, &mut exps[2..4]))
            } else {
                (a1.exp(), a2.exp())
            };
            res[0] = IS * (e1 - 1.0) + IS * (e2 - 1.0) - u[1] / rl;
            res[1] = u[1] - (v1 - u[0]);
            if pass.writes_jacobian() {
                jac.copy_from_slice(&[IS * e1 / VT, -IS * e2 / VT - 1.0 / rl, 1.0, 1.0]);
            }
        },
    );
    assert_eq!(solved, Ok(()));
    let balance = |v: f64| diode(v1 - v) + diode(v2 - v) - v / rl;
    let (mut lo, mut hi) = (0.0, v1);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if balance(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!((u[1] - lo).abs() < 1e-12 * lo, "{} V against {lo} V", u[1]);
    assert!((u[0] + u[1] - v1).abs() < 1e-12 * v1);
    let iterations = limited / 2;
    assert!(
        (1..=20).contains(&iterations),
        "{iterations} limited iterations"
    );
}

/// The runtime's Newton on the two-unknown OR-ing of
/// `the_limited_iteration_solves_the_ored_supplies_from_zero`, with the 11
/// V supply's diode written `Is*(10^((v2 - u1)/V10) - 1)` and evaluated
/// in the limited passes by `newton::limited_pow`: the power is limited as
/// the exponential it is, so the iteration takes as many limited steps as
/// with `exp` and ends at the same load voltage (to round-off: `10^x` and
/// `exp(x ln 10)` differ in the last bits).
#[test]
fn a_power_of_ten_is_limited_as_the_exponential_it_is() {
    use bgc::runtime::newton::{limited_exp, limited_pow, newton, work_len};
    let (v1, v2, rl) = (12.0, 11.0, 10.0);
    let v10 = VT * 10f64.ln();
    let solve = |power: bool| {
        let mut u = [0.0, 0.0];
        let mut work = [0.0; work_len(2)];
        let mut piv = [0; 2];
        let mut exps = [0.0; 4];
        let mut limited = 0;
        let solved = newton(
            &mut u,
            false,
            &mut work,
            &mut piv,
            &mut exps,
            |u, res, jac, pass, exps| {
                let e1 = if pass.is_limited() {
                    limited += 1;
                    limited_exp(pass, u[0] / VT, &mut exps[0..2])
                } else {
                    (u[0] / VT).exp()
                };
                // The second diode's current and its slope in the load's
                // voltage, either as a power of 10 or as an exp.
                let (e2, slope2) = if power {
                    let p = limited_pow(pass, 10.0, (v2 - u[1]) / v10, &mut exps[2..4]);
                    (p, -p * 10f64.ln() / v10)
                } else if pass.is_limited() {
                    let p = limited_exp(pass, (v2 - u[1]) / VT, &mut exps[2..4]);
                    (p, -p / VT)
                } else {
                    let p = ((v2 - u[1]) / VT).exp();
                    (p, -p / VT)
                };
                res[0] = IS * (e1 - 1.0) + IS * (e2 - 1.0) - u[1] / rl;
                res[1] = u[1] - (v1 - u[0]);
                if pass.writes_jacobian() {
                    jac.copy_from_slice(&[IS * e1 / VT, IS * slope2 - 1.0 / rl, 1.0, 1.0]);
                }
            },
        );
        assert_eq!(solved, Ok(()), "power: {power}");
        (u[1], limited / 2)
    };
    let (v_exp, n_exp) = solve(false);
    let (v_pow, n_pow) = solve(true);
    assert!(n_pow > 0, "the limited iteration ran");
    assert_eq!(n_pow, n_exp, "limited iterations as a power and as exp");
    assert!(
        (v_pow - v_exp).abs() < 1e-12 * v_exp,
        "{v_pow} V against {v_exp} V"
    );
}

/// Two supplies (12 V, and 11 V with a 2 V ripple at 50 Hz; the cells 1.2
/// V and 1.1 V with 0.3 V) each through a steep law `g` and a series
/// resistor `Rs` into a load `Rl`: loops of two or three unknowns through
/// laws steep in other ways than a diode's, each in Kirchhoff's laws and
/// its own laws (as written, with the run's currents and voltages) at
/// every row, and the higher supply carrying the larger current. They ran
/// before the powers were limited; they are here so that they keep
/// running: Butler-Volmer electrodes (`exp` on both sides), contacts of
/// `max(0, e)^10` (one in its root form), quadratic orifices, a `tan` law
/// with an `atan` law.
#[test]
fn supplies_through_other_steep_laws_feed_the_load_from_the_higher() {
    type Law = fn(f64, f64) -> f64;
    let family: [(&str, [f64; 5], Law, Law); 4] = [
        (
            "cells_bv",
            [1.2, 1.1, 0.3, 0.01, 1.0],
            |e, f| f - 1e-3 * ((19.4 * e).exp() - (-19.4 * e).exp()),
            |e, f| f - 1e-3 * ((19.4 * e).exp() - (-19.4 * e).exp()),
        ),
        (
            "contacts_pow",
            [12.0, 11.0, 2.0, 0.1, 10.0],
            |e, f| e - f64::max(0.0, f / 1e-3).powf(0.1),
            |e, f| f - 1e-3 * f64::max(0.0, e).powi(10),
        ),
        (
            "orifices",
            [12.0, 11.0, 2.0, 0.1, 10.0],
            |e, f| e - 1e3 * f * f.abs(),
            |e, f| e - 1e3 * f * f.abs(),
        ),
        (
            "tan_atan",
            [12.0, 11.0, 2.0, 0.1, 10.0],
            |e, f| e - f.tan(),
            |e, f| f - e.atan(),
        ),
    ];
    for (name, [v1, v2, va, rs, rl], law1, law2) in family {
        let run = Run::of(name, 0.04);
        run.balances(name, |t, v| {
            let vs2 = v2 + va * (2.0 * PI * 50.0 * t).sin();
            let (vout, i1, i2, e1, e2) = (v("vout"), v("i1"), v("i2"), v("e1"), v("e2"));
            vec![
                vec![i1, i2, -vout / rl],
                vec![v1, -e1, -rs * i1, -vout],
                vec![vs2, -e2, -rs * i2, -vout],
            ]
        });
        for (t, row) in run.times.iter().zip(&run.rows) {
            let get = |c: &str| row[run.col(c)];
            let (i1, i2) = (get("i1"), get("i2"));
            for (k, r) in [law1(get("e1"), i1), law2(get("e2"), i2)]
                .iter()
                .enumerate()
            {
                assert!(r.abs() < 1e-9, "{name}, t = {t}: law {} off by {r}", k + 1);
            }
            let vs2 = v2 + va * (2.0 * PI * 50.0 * t).sin();
            if (vs2 - v1).abs() > 0.05 {
                assert_eq!(vs2 > v1, i2 > i1, "{name}, t = {t}: {i1} A and {i2} A");
            }
        }
    }
}
