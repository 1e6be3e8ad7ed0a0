//! The tolerance rule of a run: one absolute tolerance per state, fitted to
//! the state's own scale, as CVODE and DASSL users do with nominal values.
//!
//! State `i` is held to `atol * s_i`, where `s_i` is its scale: a nominal
//! value the model declares, else the magnitude of its initial value, else
//! its *response* at the start (`|f_i / J_ii|`, how far the state moves
//! before its own feedback stops it: `C V` for a capacitor charged through a
//! resistor), else its largest response at the initial state over
//! [`RESPONSE_SAMPLES`] times spread over the run when that is below 1 (an
//! input that is zero at the start and switches on later: a sine, a
//! `step(t_on)`, a ramp), else 1. During the run the tolerance grows with the largest
//! magnitude the state has reached (`atol * max |x_i|`), so that a pressure
//! that rose to 1e6 Pa is not held to 1e-8 Pa when it crosses zero. A state
//! whose absolute tolerance the model gives is held to it all run long.
//!
//! Used by `bgc sim` and, pasted verbatim, by emitted code, so both hold
//! every state to the same tolerance. No allocation after
//! [`state_tolerances`]; this file must not use any external crate,
//! `crate::` path or `unsafe`.

use super::{sanitize, Method, OdeSystem, SolverOptions};

/// What a model says about the scale of one of its states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StateScale {
    /// Nothing: the scale comes from the initial value or the response.
    Unknown,
    /// The state's nominal magnitude (`init x = 0 nominal 1e-9`).
    Nominal(f64),
    /// The state's absolute tolerance itself (`init x = 0 atol 1e-15`),
    /// used as is for the whole run.
    Atol(f64),
}

impl StateScale {
    /// From the numbered form of emitted code: `kind` 1 is `nominal`, 2 is
    /// `atol`, anything else nothing declared.
    pub fn from_kind(kind: u8, value: f64) -> StateScale {
        match kind {
            1 => StateScale::Nominal(value),
            2 => StateScale::Atol(value),
            _ => StateScale::Unknown,
        }
    }
}

/// Where the scale of a state came from, for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleSource {
    /// Declared in the model (`nominal` or `atol`).
    Declared,
    /// The magnitude of the initial value.
    Initial,
    /// The response at the start, `|f_i / J_ii|`.
    Response,
    /// The largest response at the initial state over times spread over
    /// the run (none at the start), when below 1.
    RunResponse,
    /// Nothing known: 1 in the state's own unit.
    Default,
}

/// The largest state count for which the response is estimated from the
/// dense Jacobian (a banded model uses its band at any size).
pub const RESPONSE_DENSE_LIMIT: usize = 1000;

/// How many times over the run the response of a state with no scale at
/// the start is sampled.
pub const RESPONSE_SAMPLES: usize = 16;

/// The fractional part of the golden ratio: sample `k` of the run's
/// response is at the fraction `frac(k * GOLDEN)` of the span, a sequence
/// that fills the span evenly and whose gaps are never a rational fraction
/// of it, so that the samples do not all fall on the same phase of a
/// periodic input (a period is mostly a plain fraction of the span).
const GOLDEN: f64 = 0.618_033_988_749_894_8;

/// The tolerances of every state at the start of a run.
///
/// Invariants: every vector has one entry per state; `atol` entries are
/// finite and positive; `growth[i]` is 0 for a state with a declared
/// absolute tolerance and the run's base `atol` otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct StateTolerances {
    /// The absolute tolerance of each state at the start.
    pub atol: Vec<f64>,
    /// The factor of the largest magnitude seen (`SolverOptions::atol_growth`).
    pub growth: Vec<f64>,
    /// The scale of each state: its absolute tolerance is `atol * scale`
    /// unless declared.
    pub scale: Vec<f64>,
    /// Where each state's `scale` came from.
    pub source: Vec<ScaleSource>,
    /// What the run knows of each state's magnitude before it starts, from
    /// its initial value or its response (1 when neither says anything), to
    /// judge a declared tolerance against.
    pub magnitude: Vec<f64>,
    /// Where `magnitude` came from (`Initial`, `Response` or `Default`).
    pub magnitude_source: Vec<ScaleSource>,
}

/// The tolerance rule of a run from `(t0, x0)` to `t_end`: `atol` is the
/// base (a fraction of each state's scale), `given` what the model declares
/// per state (empty: nothing declared). Costs one evaluation of the
/// right-hand side and one of the Jacobian (a banded one for a banded
/// system; none for a dense system of more than [`RESPONSE_DENSE_LIMIT`]
/// states, whose unknown scales are then 1), and [`RESPONSE_SAMPLES`] more
/// of each when a state declares nothing, is zero and at rest at the start.
pub fn state_tolerances<S: OdeSystem + ?Sized>(
    sys: &mut S,
    (t0, t_end): (f64, f64),
    x0: &[f64],
    atol: f64,
    given: &[StateScale],
) -> StateTolerances {
    let n = x0.len();
    let mut magnitude = vec![1.0; n];
    let mut magnitude_source = vec![ScaleSource::Default; n];
    let mut need_response = false;
    for i in 0..n {
        if x0[i] != 0.0 && x0[i].is_finite() {
            magnitude[i] = x0[i].abs();
            magnitude_source[i] = ScaleSource::Initial;
        } else {
            need_response = true;
        }
    }
    // Not a nested `if let`: emitted code is linted under edition 2024 too.
    let response = if need_response {
        response_diagonal(sys, t0, x0)
    } else {
        None
    };
    if let Some(r) = response {
        take_response(
            &r,
            &mut magnitude,
            &mut magnitude_source,
            ScaleSource::Response,
        );
    }
    // A state still without a scale (nothing declared, zero and at rest at
    // the start): its largest response over the run, when that is below
    // the default 1. A larger one would only loosen the tolerance of a
    // state that has not moved yet, which the growth with its magnitude
    // does anyway once it moves; this way the rule never makes any state's
    // tolerance looser than the default.
    let unknown = |i: usize, source: &[ScaleSource]| {
        let declared = given.get(i).copied().unwrap_or(StateScale::Unknown);
        source[i] == ScaleSource::Default && declared == StateScale::Unknown
    };
    if (0..n).any(|i| unknown(i, &magnitude_source)) && t_end > t0 && t_end.is_finite() {
        let mut found = vec![0.0; n];
        let mut found_source = vec![ScaleSource::Default; n];
        for k in 1..=RESPONSE_SAMPLES {
            let t = t0 + (t_end - t0) * (k as f64 * GOLDEN).fract();
            if let Some(r) = response_diagonal(sys, t, x0) {
                take_response(&r, &mut found, &mut found_source, ScaleSource::RunResponse);
            }
        }
        for i in 0..n {
            let taken = found_source[i] == ScaleSource::RunResponse && found[i] < 1.0;
            if unknown(i, &magnitude_source) && taken {
                magnitude[i] = found[i];
                magnitude_source[i] = ScaleSource::RunResponse;
            }
        }
    }
    let mut out = StateTolerances {
        atol: vec![atol; n],
        growth: vec![atol; n],
        scale: magnitude.clone(),
        source: magnitude_source.clone(),
        magnitude,
        magnitude_source,
    };
    for i in 0..n {
        match given.get(i).copied().unwrap_or(StateScale::Unknown) {
            StateScale::Atol(a) if a > 0.0 && a.is_finite() => {
                out.atol[i] = a;
                out.growth[i] = 0.0;
                out.scale[i] = a / atol;
                out.source[i] = ScaleSource::Declared;
                continue;
            }
            StateScale::Nominal(v) if v != 0.0 && v.is_finite() => {
                out.scale[i] = v.abs();
                out.source[i] = ScaleSource::Declared;
            }
            _ => {}
        }
        out.atol[i] = atol * out.scale[i];
    }
    out
}

/// The solver options of a run with the tolerances `tol` (of
/// [`state_tolerances`]): the method, `rtol`, the step limit and the most
/// step attempts, recovery on (`super::super::run::options` applies it to
/// a run's settings).
pub fn options_with(
    tol: &StateTolerances,
    method: Method,
    rtol: f64,
    h_max: f64,
    max_steps: usize,
) -> SolverOptions {
    let mut opts = SolverOptions::new(tol.atol.len());
    opts.method = method;
    opts.rtol = rtol;
    opts.atol = tol.atol.clone();
    opts.atol_growth = tol.growth.clone();
    opts.h_max = h_max;
    opts.max_steps = max_steps;
    opts
}

/// The response `|f_i / J_ii|` of each state of `r` (of
/// [`response_diagonal`]) whose source is still `Default`, or whose
/// response is larger than `magnitude[i]` already taken from `source`:
/// written to `magnitude[i]`, `source[i]` set to `source`. A derivative
/// that is only the round-off of cancelling terms says nothing about the
/// state's scale.
fn take_response(
    (f, jii, terms): &(Vec<f64>, Vec<f64>, Vec<f64>),
    magnitude: &mut [f64],
    sources: &mut [ScaleSource],
    source: ScaleSource,
) {
    for i in 0..magnitude.len() {
        let significant = f[i].abs() > 1e-9 * terms[i];
        let d = f[i].abs() / jii[i].abs();
        let open = sources[i] == ScaleSource::Default || (sources[i] == source && d > magnitude[i]);
        if open && significant && jii[i] != 0.0 && d > 0.0 && d.is_finite() {
            magnitude[i] = d;
            sources[i] = source;
        }
    }
}

/// `f(t0, x0)`, the diagonal of the Jacobian and, per row, the magnitude of
/// its terms `|f_i| + sum_j |J_ij x_j|`; `None` when the derivative is not
/// finite or the system is too large for a dense Jacobian.
fn response_diagonal<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    x0: &[f64],
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let n = x0.len();
    let mut g = vec![0.0; sys.n_switches()];
    sys.switches(t0, x0, &mut g);
    let modes: Vec<i8> = g.iter().map(|&v| super::events::sign(v)).collect();
    let mut f = vec![0.0; n];
    sys.rhs(t0, x0, &modes, &mut f);
    if f.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut diag = vec![0.0; n];
    let mut terms: Vec<f64> = f.iter().map(|v| v.abs()).collect();
    match sys.bandwidth() {
        Some((ml, mu)) => {
            let w = ml + mu + 1;
            let mut band = vec![0.0; n * w];
            if !sys.jacobian_band(t0, x0, &modes, &mut band) {
                return None;
            }
            sanitize(&mut band);
            for i in 0..n {
                diag[i] = band[i * w + ml];
                for j in i.saturating_sub(ml)..=(i + mu).min(n - 1) {
                    terms[i] += (band[i * w + (j + ml - i)] * x0[j]).abs();
                }
            }
        }
        None if n <= RESPONSE_DENSE_LIMIT => {
            let mut jac = vec![0.0; n * n];
            sys.jacobian(t0, x0, &modes, &mut jac);
            sanitize(&mut jac);
            for i in 0..n {
                diag[i] = jac[i * n + i];
                for j in 0..n {
                    terms[i] += (jac[i * n + j] * x0[j]).abs();
                }
            }
        }
        None => return None,
    }
    Some((f, diag, terms))
}

/// After an accepted step: records the largest magnitude of each state in
/// `peak` and raises each absolute tolerance to `growth_i * peak_i`, so that
/// it follows the largest magnitude seen (`growth` may be empty).
pub fn grow(atol: &mut [f64], growth: &[f64], peak: &mut [f64], x: &[f64]) {
    for (p, &v) in peak.iter_mut().zip(x) {
        if v.abs() > *p {
            *p = v.abs();
        }
    }
    for ((a, &g), &p) in atol.iter_mut().zip(growth).zip(peak.iter()) {
        let t = g * p;
        if t > *a && t.is_finite() {
            *a = t;
        }
    }
}
