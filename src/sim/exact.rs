//! `bgc sim --solver exact`: the solution of a linear time-invariant model
//! whose inputs are constant between times known in advance, by the matrix
//! exponential, to round-off.
//!
//! Between two events the model is `x' = A x + g` with `A` and `g`
//! constant, so over a step `h`
//! `x(t + h) = e^{A h} x(t) + (integral_0^h e^{A s} ds) g`; both matrices
//! are the blocks of `exp([[A, I], [0, 0]] h)` (nalgebra's Padé
//! approximant with scaling and squaring). `A` is the compiled model's
//! Jacobian, `g` its right-hand side at `x = 0` in each interval, and the
//! outputs are the model's own at the exact states. That the model is
//! linear and its inputs piecewise constant is decided structurally, by
//! [`crate::teach::linear::check_lti`], before this runs.

use std::io;

use nalgebra::DMatrix;

use super::plan::Plan;
use super::run::{Report, RunError};
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::Equations;
use crate::runtime::solver::OdeSystem;
use crate::syntax::Span;

/// The most states the exact solver takes: the matrix exponential of a
/// `2n x 2n` matrix costs about `n^3` per step size (a few seconds at 250
/// states, and it grows eightfold with each doubling).
pub const EXACT_MAX: usize = 250;

/// `e^{A h}` and `integral_0^h e^{A s} ds`, each `n x n`.
struct Propagator {
    h: f64,
    phi: DMatrix<f64>,
    gamma: DMatrix<f64>,
}

impl Propagator {
    fn new(a: &DMatrix<f64>, h: f64) -> Self {
        let n = a.nrows();
        let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&(a * h));
        for i in 0..n {
            m[(i, n + i)] = h;
        }
        let e = m.exp();
        Propagator {
            h,
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma: e.view((0, n), (n, n)).into_owned(),
        }
    }

    /// `x <- phi x + gamma g`.
    fn apply(&self, x: &mut nalgebra::DVector<f64>, g: &nalgebra::DVector<f64>) {
        let next = &self.phi * &*x + &self.gamma * g;
        x.copy_from(&next);
    }
}

/// Runs the plan exactly, calling `row(t, values)` for every output time,
/// like [`super::run::simulate`]. The model must have passed
/// `check_lti`. The report counts one "step" per propagation.
pub fn simulate_exact(
    eqs: &Equations,
    plan: &Plan,
    row: &mut dyn FnMut(f64, &[f64]) -> io::Result<()>,
) -> (Report, Result<(), RunError>) {
    let mut report = Report {
        linear_algebra: "dense",
        t_reached: plan.settings.t_start,
        ..Report::default()
    };
    if let Some(d) = too_large(eqs) {
        return (report, Err(RunError::Model(d)));
    }
    let mut model = match eqs.compile(&plan.params) {
        Ok(model) => model,
        Err(e) => return (report, Err(RunError::Model(e.to_diagnostic()))),
    };
    let n = model.x0.len();
    let zeros = vec![0.0; n];
    let modes = model.true_modes(plan.settings.t_start, &zeros);
    let mut jac = vec![0.0; n * n];
    model.jacobian(plan.settings.t_start, &zeros, &modes, &mut jac);
    let a = DMatrix::from_row_slice(n, n, &jac);
    report.stats.jac_evals = 1;
    // The intervals between events, each with its constant `g`, evaluated
    // inside the interval (at an event itself a step has already switched).
    let mut breaks: Vec<f64> = model
        .time_events
        .iter()
        .copied()
        .filter(|&t| t > plan.settings.t_start && t < plan.settings.t_end)
        .collect();
    breaks.push(plan.settings.t_end);
    let mut inputs = Vec::with_capacity(breaks.len());
    let mut start = plan.settings.t_start;
    for &end in &breaks {
        let mid = 0.5 * (start + end);
        let modes = model.true_modes(mid, &zeros);
        let mut g = vec![0.0; n];
        model.rhs(mid, &zeros, &modes, &mut g);
        report.stats.rhs_evals += 1;
        inputs.push(nalgebra::DVector::from_vec(g));
        start = end;
    }
    report.stats.events = breaks.len() - 1;
    let mut outputs = model.output_evaluator();
    let use_outputs = !eqs.outputs.is_empty();
    let mut values = vec![0.0; if use_outputs { eqs.outputs.len() } else { n }];
    let mut x = nalgebra::DVector::from_vec(model.x0.clone());
    let mut t = plan.settings.t_start;
    let mut interval = 0;
    let mut cached: Option<Propagator> = None;
    for &target in &plan.grid() {
        // Propagate to `target`, stopping at each event on the way.
        while t < target {
            while breaks[interval] <= t && interval + 1 < breaks.len() {
                interval += 1;
            }
            let end = target.min(breaks[interval]);
            let h = end - t;
            if cached.as_ref().is_none_or(|p| p.h != h) {
                cached = Some(Propagator::new(&a, h));
                report.stats.lu_decomps += 1;
            }
            if let Some(p) = &cached {
                p.apply(&mut x, &inputs[interval]);
            }
            report.stats.steps += 1;
            t = end;
        }
        if use_outputs {
            outputs.eval(target, x.as_slice(), &mut values);
        } else {
            values.copy_from_slice(x.as_slice());
        }
        if values.iter().any(|v| !v.is_finite()) {
            // A linear model's solution is finite; only overflow gets here.
            let d = RunError::Model(overflow(eqs, target, &values));
            let kept = super::run::kept_rows(d, report.rows, report.t_reached);
            return (report, Err(kept));
        }
        if let Err(e) = row(target, &values) {
            return (report, Err(RunError::Io(e)));
        }
        report.rows += 1;
        report.t_reached = target;
    }
    (report, Ok(()))
}

/// The diagnostic of a model with more states than [`EXACT_MAX`], if it
/// has more (checked before a run, and by [`simulate_exact`] itself).
pub fn too_large(eqs: &Equations) -> Option<Diagnostic> {
    let n = eqs.states.len();
    if n <= EXACT_MAX {
        return None;
    }
    let d = Diagnostic::error(
        codes::EXACT_TOO_LARGE,
        format!("the exact solver takes at most {EXACT_MAX} states, and this model has {n}"),
    );
    let d = match eqs.states.first() {
        Some(s) => d.with_primary(s.span, format!("`{}` is the first of {n} states", s.name)),
        None => d,
    };
    let d = d.with_note(format!(
        "the exact solution is the exponential of a {m} x {m} matrix, whose cost grows with the cube of its size",
        m = 2 * n
    ));
    Some(d.with_help(
        "an integrator handles a model of any size: drop `--solver exact` (or write `--solver auto`)",
    ))
}

/// The diagnostic of a solution too large for a double: unstable poles run
/// for long enough. It points at the first output (or state) that overflowed.
fn overflow(eqs: &Equations, t: f64, values: &[f64]) -> Diagnostic {
    let k = values.iter().position(|v| !v.is_finite()).unwrap_or(0);
    let (name, span) = match eqs.outputs.get(k) {
        Some(o) if !eqs.outputs.is_empty() => (o.name.clone(), o.span),
        _ => match eqs.states.get(k) {
            Some(s) => (s.name.clone(), s.span),
            None => (String::new(), Span::new(0, 0)),
        },
    };
    Diagnostic::error(
        codes::EXACT_OVERFLOW,
        format!("the exact solution overflows at t = {}", number(t)),
    )
    .with_primary(span, format!("`{name}` is beyond the largest double here"))
    .with_note(
        "the model is linear with a pole of positive real part: its solution grows exponentially",
    )
    .with_help("shorten the run (`--t-end`), or check the signs of the parameters")
}
