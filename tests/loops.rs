//! Algebraic loops through steep laws: Shockley diodes and switches that
//! meet at nodes with no storage (`tests/loops/*.bg`), each diode written in
//! both forms (`f = Is*(exp(e/Vt) - 1)`, the `_exp` models, and `e =
//! Vt*ln(1 + f/Is)`, the `_ln` ones), the buck's switch in both (`e = Rsw*f`
//! and `f = e/Rsw`). On a loop each law is solved in the direction that is
//! defined everywhere, with the diode's voltage as the unknown
//! (`causality::total_forms_on_loops`), and Newton's method damps by the
//! natural monotonicity test and stops at the residuals' round-off
//! (`runtime::newton`). Before, the buck with the conductance switch and the
//! diode bridge stopped with E0040, and every `_ln` model too.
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
    for name in ["bridge_exp", "bridge_ln"] {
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
    for name in ["bridge_rl_exp", "bridge_rl_ln"] {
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
/// diodes into a 10 ohm load: a loop of one unknown, the load's voltage,
/// whose Newton iteration from 0 V walks down the diodes' exponentials one
/// thermal voltage per iteration and gave up (E0040 at t = 0) before it got
/// near 11 V. It is solved by bracketing and bisection when Newton fails.
#[test]
fn two_supplies_ored_by_diodes_feed_the_load_from_the_higher() {
    let name = "oring_exp";
    let run = Run::of(name, 0.04);
    run.balances(name, |t, v| {
        let vout = v("vout");
        let v2 = 11.0 + 2.0 * (2.0 * PI * 50.0 * t).sin();
        vec![vec![diode(12.0 - vout), diode(v2 - vout), -vout / 10.0]]
    });
    for (t, row) in run.times.iter().zip(&run.rows) {
        let v2 = 11.0 + 2.0 * (2.0 * PI * 50.0 * t).sin();
        let (vout, i1, i2) = (row[run.col("vout")], row[run.col("i1")], row[run.col("i2")]);
        // The output is a diode drop (0.6 V to 0.8 V at about 1 A) below the
        // higher supply, and the higher supply carries most of the current.
        let drop = 12.0f64.max(v2) - vout;
        assert!((0.6..0.8).contains(&drop), "t = {t}: vout = {vout} V");
        if (v2 - 12.0).abs() > 0.1 {
            assert_eq!(v2 > 12.0, i2 > i1, "t = {t}: {i1} A and {i2} A");
        }
    }
}
