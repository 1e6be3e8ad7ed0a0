//! Periodic inputs whose rate changes in time: a linear chirp, an
//! exponential sweep, a square-wave chirp and a frequency-modulated source,
//! each into an RC filter and into a half-wave rectifier (a diode into a
//! capacitor with a load across it). A step that grew while the frequency
//! was low steps over whole periods late in the sweep, with no stage
//! inside them: the rectifier then misses crests, the filter misses sign
//! changes of the square wave. bgc bounds every step by the rates of such
//! inputs at both its ends (`periods`, `OdeSystem::varying_step_limit`).
//!
//! Each default run is checked against a fixed-step classical Runge-Kutta
//! integration of the circuit's one equation written here (on the square
//! wave, piece by piece between its sign changes, found from its phase).
//! main ebcbc04, whose step bound knew only inputs linear in time, was off
//! by 0.65 of the range on the square-wave filter and by 0.38 to 0.48 on
//! each rectifier (measured in the doc of each test).

mod oracle;

use bgc::{Model, Overrides};
use oracle::{off_by, rk4};
use std::f64::consts::PI;

/// The parameters every model declares (those a source does not use are
/// warned of, not refused).
const PARAMS: &str = "
param V = 10 [V]
param f0 = 1 [Hz]
param f1 = 200 [Hz]
param T = 1 [s]
param k = 200*pi [1/s^2]
param fc = 100 [Hz]
param fm = 2 [Hz]
param b = 40
";

/// An RC filter, `tau = R C = 0.1 s`, driven by the source `src`.
fn filter(src: &str) -> String {
    format!(
        "model filter \"An RC filter driven by a sweep\"
{PARAMS}
param R = 1e3 [ohm]
param Cf = 1e-4 [F]
Se src = {src}
1 loop
R res = R
C cap = Cf
bond 1: src -> loop
bond 2: loop -> res
bond 3: loop -> cap
output v = cap.e [V]
sim {{ t_end = 1 }}
"
    )
}

/// A half-wave rectifier driven by `src`: the diode law `diode` into a
/// smoothing capacitor of 100 uF with a 1 kohm load across it.
fn rectifier(src: &str, diode: &str) -> String {
    format!(
        "model rectifier \"A half-wave rectifier driven by a sweep\"
{PARAMS}
param Is = 1e-12 [A]
param Vt = 25.85e-3 [V]
param Vf = 0.6 [V]
param Ron = 10 [ohm]
param Cs = 100e-6 [F]
param Rl = 1e3 [ohm]
Se src = {src}
1 loop
R diode {{ f = {diode} }}
0 out
C cap = Cs
R load = Rl
bond 1: src -> loop
bond 2: loop -> diode
bond 3: loop -> out
bond 4: out -> cap
bond 5: out -> load
output v = out.e [V]
sim {{ t_end = 1 }}
"
    )
}

/// Shockley's diode, as `models/rectifier.bg` has it.
const SHOCKLEY: &str = "Is*(exp(e/Vt) - 1)";
/// A diode of 0.6 V and 10 ohm when on.
const PIECEWISE: &str = "max(e - Vf, 0)/Ron";

/// The parameters' values, as `PARAMS`, `filter` and `rectifier` give them.
const V: f64 = 10.0;
const TAU: f64 = 0.1;
const IS: f64 = 1e-12;
const VT: f64 = 25.85e-3;
const VF: f64 = 0.6;
const RON: f64 = 10.0;
const CS: f64 = 100e-6;
const RL: f64 = 1e3;

/// The times and the column `v` of a default run of `source`.
fn default_run(source: &str) -> (Vec<f64>, Vec<f64>) {
    let model = Model::from_source(source).unwrap_or_else(|e| panic!("{e}"));
    let run = model
        .simulate(&Overrides::default())
        .unwrap_or_else(|e| panic!("{e:?}"));
    let tr = run.trajectory;
    let j = tr.names.iter().position(|n| n == "v").expect("the column");
    let values = tr.rows.iter().map(|r| r[j]).collect();
    (tr.times, values)
}

/// The filter's voltage by RK4 (step 1e-5 s, far below a period of 200 Hz)
/// for the source voltage `vs(t)`.
fn filter_reference(vs: impl Fn(f64) -> f64, times: &[f64]) -> Vec<f64> {
    rk4(|t, v| (vs(t) - v) / TAU, 0.0, times, 1e-5)
}

/// The rectifier's voltage with Shockley's diode by RK4, with a step (1e-6
/// s) far inside its stiffness bound (about 2e-5 s).
fn rectifier_reference(vs: impl Fn(f64) -> f64, times: &[f64]) -> Vec<f64> {
    let rate = |t: f64, v: f64| (IS * (((vs(t) - v) / VT).exp() - 1.0) - v / RL) / CS;
    rk4(rate, 0.0, times, 1e-6)
}

/// Asserts that the default run of `source` is within 1e-3 of the range
/// of `reference` (of the run's times), and returns how far it is.
fn check(what: &str, source: &str, reference: impl Fn(&[f64]) -> Vec<f64>) -> f64 {
    let (times, v) = default_run(source);
    let off = off_by(&v, &reference(&times));
    assert!(off < 1e-3, "{what}: off by {off:e} of the range");
    off
}

/// `V sin(2 pi (f0 t + (f1 - f0)/(2 T) t^2))`, 1 Hz to 200 Hz in 1 s.
/// main: filter 4.9e-6, rectifier 0.38 of the range.
#[test]
fn a_linear_chirp_is_followed_to_its_top_frequency() {
    let src = "V*sin(2*pi*(f0*t + (f1 - f0)/(2*T)*t^2))";
    let vs = |t: f64| V * (2.0 * PI * (t + 199.0 / 2.0 * t * t)).sin();
    check("filter", &filter(src), |ts| filter_reference(vs, ts));
    check("rectifier", &rectifier(src, SHOCKLEY), |ts| {
        rectifier_reference(vs, ts)
    });
}

/// The exponential sweep from 1 Hz to 200 Hz in 1 s, `f(t) = f0
/// (f1/f0)^(t/T)`. main: filter 1.9e-6, rectifier 0.40 of the range.
#[test]
fn an_exponential_sweep_is_followed_to_its_top_frequency() {
    let src = "V*sin(2*pi*f0*T/ln(f1/f0)*(exp(t/T*ln(f1/f0)) - 1))";
    let l = 200f64.ln();
    let vs = move |t: f64| V * (2.0 * PI / l * ((t * l).exp() - 1.0)).sin();
    check("filter", &filter(src), |ts| filter_reference(vs, ts));
    check("rectifier", &rectifier(src, SHOCKLEY), |ts| {
        rectifier_reference(vs, ts)
    });
}

/// A carrier of 100 Hz modulated in phase by `40 sin(2 pi 2 t)`: its
/// frequency swings from 20 to 180 Hz and back twice a second. main bounded
/// the step by the modulation's period alone: filter 4.2e-6, rectifier 0.43
/// of the range.
#[test]
fn a_frequency_modulated_source_is_followed_at_its_fastest() {
    let src = "V*sin(2*pi*fc*t + b*sin(2*pi*fm*t))";
    let vs = |t: f64| V * (2.0 * PI * 100.0 * t + 40.0 * (2.0 * PI * 2.0 * t).sin()).sin();
    check("filter", &filter(src), |ts| filter_reference(vs, ts));
    check("rectifier", &rectifier(src, SHOCKLEY), |ts| {
        rectifier_reference(vs, ts)
    });
}

/// The sign changes of `sin(k t^2)` with `k = 200 pi` up to `t_end`:
/// `t_m = sqrt(m pi / k)`.
fn square_switches(t_end: f64) -> Vec<f64> {
    let k = 200.0 * PI;
    (1..)
        .map(|m| (m as f64 * PI / k).sqrt())
        .take_while(|&t| t <= t_end)
        .collect()
}

/// `x' = rate(t, x, s)` from 0 at `times[0] = 0`, at each of `times`,
/// where `s` is +1 before the first of `switches` and changes sign at each:
/// RK4 of steps at most `h` on each piece, so that no step straddles a sign
/// change.
fn rk4_square(
    rate: impl Fn(f64, f64, f64) -> f64,
    switches: &[f64],
    times: &[f64],
    h: f64,
) -> Vec<f64> {
    let (mut t, mut x, mut s) = (times[0], 0.0, 1.0);
    let mut next = 0;
    let mut out = Vec::with_capacity(times.len());
    for &target in times {
        while t < target {
            let switch = switches.get(next).copied().filter(|&ts| ts <= target);
            let stop = switch.unwrap_or(target);
            let ends = rk4(|tt, xx| rate(tt, xx, s), x, &[t, stop], h);
            (t, x) = (stop, ends[1]);
            if switch.is_some() {
                s = -s;
                next += 1;
            }
        }
        out.push(x);
    }
    out
}

/// `if sin(k t^2) > 0 { V } else { -V }`, 0 to 200 Hz in 1 s: 200 sign
/// changes, the last 2.5 ms apart, and no bound at all at `t = 0`, where
/// its rate is 0. main stepped over pairs of them: the filter was off by
/// 0.65 of the range, the rectifier (a diode of 0.6 V and 10 ohm when on)
/// by 0.48.
#[test]
fn a_square_wave_chirp_is_followed_sign_change_by_sign_change() {
    let src = "if sin(k*t^2) > 0 { V } else { -V }";
    let switches = square_switches(1.0);
    assert_eq!(switches.len(), 200);
    check("filter", &filter(src), |ts| {
        rk4_square(|_, v, s| (s * V - v) / TAU, &switches, ts, 1e-5)
    });
    let diode = |u: f64| (u - VF).max(0.0) / RON;
    check("rectifier", &rectifier(src, PIECEWISE), |ts| {
        rk4_square(
            |_, v, s| (diode(s * V - v) - v / RL) / CS,
            &switches,
            ts,
            1e-6,
        )
    });
}
