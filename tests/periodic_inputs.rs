//! Periodic inputs: a solver step longer than a feature of a `sin` input
//! steps over it, and no error estimate sees what no stage sampled. bgc
//! bounds each step by a twentieth of the shortest period of the `sin`,
//! `cos` and `tan` of time in the laws (`runtime::model::input_step_limit`).
//! Each model here was wrong by more than its range with the defaults
//! before that bound; each is checked against an oracle of its own: the
//! exact piecewise solution, and a fixed-step integration written here.

mod oracle;

use bgc::{Model, Overrides};
use oracle::{off_by, rk4};

fn load(source: &str) -> Model {
    Model::from_source(source).unwrap_or_else(|e| panic!("{e}"))
}

/// The column `name` of a default run of `model` with `overrides`, and its
/// times.
fn column(model: &Model, overrides: &Overrides, name: &str) -> (Vec<f64>, Vec<f64>) {
    let run = model
        .simulate(overrides)
        .unwrap_or_else(|e| panic!("{e:?}"));
    let tr = run.trajectory;
    let j = tr.names.iter().position(|n| n == name).expect("the column");
    let values = tr.rows.iter().map(|r| r[j]).collect();
    (tr.times, values)
}

const SQUARE: &str = "
model square \"An RC filter with tau = 1 s driven by a 50 Hz square wave\"
param V = 1 [V]
param f = 50 [Hz]
param w = 2*pi*f [rad/s]
param R = 1e3 [ohm]
param Cf = 1e-3 [F]
Se src = if sin(w*t) > 0 { V } else { -V }
1 loop
R res = R
C cap = Cf
bond 1: src -> loop
bond 2: loop -> res
bond 3: loop -> cap
output vc = cap.e [V]
sim { t_end = 2 }
";

/// The capacitor voltage of `SQUARE` at `t`, exactly: on each half period
/// `k` the source is `+V` (even `k`) or `-V` (odd `k`) and the voltage
/// relaxes to it with `tau = R C`.
fn square_exact(t: f64) -> f64 {
    let (v_src, half, tau) = (1.0, 0.01, 1.0);
    let mut v = 0.0;
    let mut k = 0;
    while (k + 1) as f64 * half <= t {
        let s = if k % 2 == 0 { v_src } else { -v_src };
        v = s + (v - s) * (-half / tau).exp();
        k += 1;
    }
    let s = if k % 2 == 0 { v_src } else { -v_src };
    s + (v - s) * (-(t - k as f64 * half) / tau).exp()
}

/// The square wave's 200 half periods are each a switching event: a step
/// over a whole period saw no sign change and kept the source's side (the
/// default run was off by 17 times the range of `vc`).
#[test]
fn a_square_wave_is_followed_half_period_by_half_period() {
    let model = load(SQUARE);
    for overrides in [
        Overrides::default(),
        Overrides::default().rtol(1e-3),
        Overrides::default().rtol(1e-9),
    ] {
        let (times, vc) = column(&model, &overrides, "vc");
        let exact: Vec<f64> = times.iter().map(|&t| square_exact(t)).collect();
        let off = off_by(&vc, &exact);
        assert!(
            off < 1e-4,
            "rtol {:?}: off by {off:e} of the range",
            overrides.given.rtol
        );
    }
}

/// `models/rectifier.bg` by a fixed-step classical Runge-Kutta of its one
/// equation, `C dv/dt = Is (exp((Vm sin(w t) - v)/Vt) - 1) - v/Rl`, with a
/// step (1e-6 s) far inside its stiffness bound (about 2e-5 s), sampled at
/// `times`.
fn rectifier_reference(times: &[f64]) -> Vec<f64> {
    let (vm, w, is, vt, c, rl) = (
        10.0,
        2.0 * std::f64::consts::PI * 50.0,
        1e-12,
        25.85e-3,
        100e-6,
        1e3,
    );
    let rate = |t: f64, v: f64| (is * (((vm * (w * t).sin() - v) / vt).exp() - 1.0) - v / rl) / c;
    rk4(rate, 0.0, times, 1e-6)
}

/// The diode conducts for about 4 ms near each crest. Before the bound,
/// every solver at every tolerance stepped over the second and later
/// crests: the output sagged as if the diode were gone, with currents of
/// 1e49 A at the rows that fell in the skipped windows.
#[test]
fn a_rectifier_charges_at_every_crest() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rectifier.bg");
    let model = Model::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    for overrides in [
        Overrides::default(),
        Overrides::default().rtol(1e-4),
        Overrides::default().rtol(1e-8),
        Overrides::default().solver(bgc::runtime::solver::Method::Radau5),
    ] {
        let (times, vout) = column(&model, &overrides, "vout");
        let reference = rectifier_reference(&times);
        let off = off_by(&vout, &reference);
        let what = format!("{:?} {:?}", overrides.given.rtol, overrides.method);
        assert!(off < 1e-3, "{what}: vout off by {off:e} of its range");
        // Every crest charges it back above 9.3 V (the last row is at a
        // crest's end, 0.1 s = 5 periods).
        for k in 0..5 {
            let crest = (k as f64 + 0.3) * 0.02;
            let i = times.iter().position(|&t| t >= crest).expect("a row");
            assert!(vout[i] > 9.3, "{what}: {} V after crest {k}", vout[i]);
        }
    }
}
