//! Accurate by default for a state that starts at zero and at rest, fed by
//! an input that is zero at the start and switches on later (a sine from
//! zero, `step(t_on)`): the response at the start says nothing of its
//! scale, and before the sampled response over the run (rule 4 of
//! `runtime::solver::tolerance`) such a state was held to `atol` in its own
//! unit, a large fraction of its size, at every `rtol`, with no warning
//! for the clipper (off by 1e-4 to 1e-3 of the range), `W0016` for the
//! steps (off by 39 % and 0.35 %). Each model is checked against an
//! independent reference: a fixed-step RK4 of the model's own equation
//! written here, or the exact solution.

mod oracle;

use bgc::runtime::solver::Method;
use bgc::{Model, Overrides};
use oracle::{off_by, rk4};

fn load(source: &str) -> Model {
    Model::from_source(source).unwrap_or_else(|e| panic!("{e}"))
}

/// The times and the column `name` of a run of `model` with `overrides`,
/// and the codes of its warnings.
fn column(model: &Model, overrides: &Overrides, name: &str) -> (Vec<f64>, Vec<f64>, Vec<String>) {
    let run = model
        .simulate(overrides)
        .unwrap_or_else(|e| panic!("{e:?}"));
    let codes = run
        .warnings
        .iter()
        .map(|d| d.code.as_str().to_string())
        .collect();
    let tr = run.trajectory;
    let j = tr.names.iter().position(|n| n == name).expect("the column");
    let values = tr.rows.iter().map(|r| r[j]).collect();
    (tr.times, values, codes)
}

/// The runs every model here is checked with: the defaults, two `rtol`s
/// and the two solvers `auto` does not choose for it.
fn settings() -> Vec<Overrides> {
    vec![
        Overrides::default(),
        Overrides::default().rtol(1e-8),
        Overrides::default().rtol(1e-10),
        Overrides::default().solver(Method::Dopri5),
        Overrides::default().solver(Method::Radau5),
    ]
}

/// Checks column `name` of every run of [`settings`] against `reference`
/// (its value at each output time) within `bound` of its range, with no
/// `W0016`.
fn check(model: &Model, name: &str, bound: f64, reference: &dyn Fn(&[f64]) -> Vec<f64>) {
    let mut expected: Option<Vec<f64>> = None;
    for overrides in settings() {
        let (times, values, codes) = column(model, &overrides, name);
        let expected = expected.get_or_insert_with(|| reference(&times));
        let off = off_by(&values, expected);
        let what = format!("{:?} {:?}", overrides.given.rtol, overrides.method);
        assert!(off < bound, "{what}: `{name}` off by {off:e} of its range");
        assert!(!codes.iter().any(|c| c == "W0016"), "{what}: {codes:?}");
    }
}

/// A diode clipper: a sine source, zero at t = 0, through a series resistor
/// and a small inductor into a diode with a load across it. Its only state,
/// the inductor's momentum `lead.p`, stays below 5e-5 V s; its scale used to
/// fall back to 1 V s (atol = 1e-8 V s, 2e-3 of its size below the crests).
struct Clipper {
    vm: f64,
    f0: f64,
    rs: f64,
    rl: f64,
    l: f64,
    t_end: f64,
}

const IS: f64 = 1e-12;
const VT: f64 = 25.85e-3;

impl Clipper {
    fn source(&self) -> String {
        format!(
            "model clip
param Vm = {} [V]
param f0 = {} [Hz]
param w = 2*pi*f0 [rad/s]
param Rs = {} [ohm]
param Rl = {} [ohm]
param Is = {IS:e} [A]
param Vt = {VT:e} [V]
param L = {} [H]
Se src = Vm*sin(w*t)
1 loop
R rs = Rs
I lead = L
0 n
R diode {{ f = Is*(exp(e/Vt) - 1) }}
R load = Rl
bond 1: src -> loop
bond 2: loop -> rs
bond 3: loop -> lead
bond 4: loop -> n
bond 5: n -> diode
bond 6: n -> load
output vn = n.e [V]
sim {{ t_end = {} }}
",
            self.vm, self.f0, self.rs, self.rl, self.l, self.t_end
        )
    }

    /// The node voltage for the current `i` through diode and load:
    /// `Is (exp(v/Vt) - 1) + v/Rl = i`, by bisection (the left side rises
    /// with `v`).
    fn node(&self, i: f64) -> f64 {
        let (mut lo, mut hi) = (-2.0 * self.vm - 1.0, 1.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if IS * ((mid / VT).exp() - 1.0) + mid / self.rl > i {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// `dp/dt = Vm sin(w t) - Rs i - v(i)`, `i = p/L`.
    fn rate(&self, t: f64, p: f64) -> f64 {
        let i = p / self.l;
        self.vm * (2.0 * std::f64::consts::PI * self.f0 * t).sin() - self.rs * i - self.node(i)
    }

    /// `vn` at `times` (an even grid from 0 to `t_end`), by RK4 with 100
    /// steps per output interval (the step is then well inside RK4's
    /// stability bound for the fastest rate, `(Rs + Rl)/L`).
    fn reference(&self, times: &[f64]) -> Vec<f64> {
        let h = self.t_end / ((times.len() - 1) * 100) as f64;
        let momentum = rk4(|t, p| self.rate(t, p), 0.0, times, h);
        momentum.iter().map(|p| self.node(p / self.l)).collect()
    }
}

/// The clipper of issue 11's report (before: off by 1.9e-4 of the range
/// at the defaults, 1e-3 with DOPRI5, at every `rtol`; now about 1e-5).
#[test]
fn a_diode_clipper_fed_by_a_sine_from_zero_is_accurate_by_default() {
    let clip = Clipper {
        vm: 5.0,
        f0: 50.0,
        rs: 100.0,
        rl: 1e3,
        l: 1e-3,
        t_end: 0.04,
    };
    check(&load(&clip.source()), "vn", 1e-4, &|t| clip.reference(t));
}

/// A second clipper: a smaller source and a larger resistor and load (its
/// momentum below 4e-5 V s) at 60 Hz over three periods.
#[test]
fn a_second_clipper_is_accurate_by_default() {
    let clip = Clipper {
        vm: 2.0,
        f0: 60.0,
        rs: 470.0,
        rl: 1e4,
        l: 1e-2,
        t_end: 0.05,
    };
    check(&load(&clip.source()), "vn", 1e-4, &|t| clip.reference(t));
}

/// A capacitor of 1 nF charged through 1 Mohm by a 1 V step at 2 ms: its
/// charge of 1e-9 C was held to 1e-8 C (off by 39 % of the range, W0016);
/// exactly `1 - exp(-(t - t_on)/tau)` V, `tau` = 1 ms.
#[test]
fn a_step_into_an_rc_is_accurate_by_default() {
    let model = load(
        "model rc_step
param V = 1 [V]
param R = 1e6 [ohm]
param Cf = 1e-9 [F]
param t_on = 2e-3 [s]
Se src = V*step(t_on)
1 loop
R res = R
C cap = Cf
bond 1: src -> loop
bond 2: loop -> res
bond 3: loop -> cap
output vc = cap.e [V]
sim { t_end = 1e-2 }
",
    );
    let exact = |t: f64| {
        if t < 2e-3 {
            0.0
        } else {
            1.0 - (-(t - 2e-3) / 1e-3).exp()
        }
    };
    check(&model, "vc", 1e-4, &|ts| {
        ts.iter().map(|&t| exact(t)).collect()
    });
}

/// A coil of 1 mH fed through 10 ohm by a 1 mV step at 0.2 ms: its momentum
/// of 1e-7 V s was held to 1e-8 V s (off by 0.35 % of the range, W0016);
/// exactly `V/R (1 - exp(-(t - t_on) R/L))` A.
#[test]
fn a_step_into_an_rl_is_accurate_by_default() {
    let model = load(
        "model rl_step
param V = 1e-3 [V]
param R = 10 [ohm]
param L = 1e-3 [H]
param t_on = 2e-4 [s]
Se src = V*step(t_on)
1 loop
R res = R
I coil = L
bond 1: src -> loop
bond 2: loop -> res
bond 3: loop -> coil
output i = coil.f [A]
sim { t_end = 1e-3 }
",
    );
    let exact = |t: f64| {
        if t < 2e-4 {
            0.0
        } else {
            1e-4 * (1.0 - (-(t - 2e-4) / 1e-4).exp())
        }
    };
    check(&model, "i", 1e-4, &|ts| {
        ts.iter().map(|&t| exact(t)).collect()
    });
}

#[test]
fn the_error_keeps_falling_with_rtol_for_every_method() {
    // A damped oscillator started from a displaced spring: its momentum
    // starts at zero with a response scale of 5 N s, and with a fixed
    // default `atol` (1e-8 of the scale) every method's error stopped at
    // about 1e-7 of the range below `rtol = 1e-8` (1700 rtol at 1e-10).
    // With `atol` following a tighter `rtol` (down to its floor of 1e-10,
    // reached at `rtol = 1e-8`), the error stays within a small multiple of
    // `rtol` to 1e-9.
    let model = load(
        "model osc
param m = 1 [kg]
param k = 100 [N/m]
param c = 0.2 [N s/m]
1 v
I mass = m
C spring = 1/k
R damper = c
bond 1: v -> mass
bond 2: v -> spring
bond 3: v -> damper
init spring.q = 0.01
output x = spring.q [m]
sim { t_end = 10; dt = 0.01 }
",
    );
    let (wn, zeta) = (10.0f64, 0.01f64);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let exact =
        |t: f64| 0.01 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
    for method in [Method::Dopri5, Method::Radau5, Method::Rodas4] {
        for rtol in [1e-6, 1e-8, 1e-9] {
            let overrides = Overrides::default().solver(method).rtol(rtol);
            let (times, values, _) = column(&model, &overrides, "x");
            let expected: Vec<f64> = times.iter().map(|&t| exact(t)).collect();
            let off = off_by(&values, &expected);
            assert!(
                off < 20.0 * rtol,
                "{method:?} at rtol {rtol}: off by {off:.2e} of the range"
            );
        }
    }
}
