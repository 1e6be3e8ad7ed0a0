//! Damped Newton's method for the algebraic loops of a model, with the loop
//! body as a closure: the interpreter's tape (`equations::tape`) and emitted
//! code (which pastes this file) both call [`newton`], so the iteration and
//! its constants are written once.

use super::kernels::max_abs;
use super::lu::{dense_factor, dense_solve};

/// Most Newton iterations for a nonlinear algebraic loop.
pub const MAX_NEWTON_ITERATIONS: usize = 50;
/// Newton stops when the step is this small relative to the unknowns (max norm).
pub const NEWTON_TOLERANCE: f64 = 1e-12;
/// The most halvings of a Newton step in the line search of a loop solve.
pub const LINE_SEARCH_HALVINGS: usize = 10;
/// The most halvings of a step whose trial point after
/// [`LINE_SEARCH_HALVINGS`] is still not finite (an exponential overflowed:
/// from a far guess on the flat side of a diode's law, the full Newton step
/// lands millions of volts away, and only a step of `2^-20` of it keeps
/// `exp` finite).
pub const OVERFLOW_HALVINGS: usize = 60;
/// The most Newton iterations while the residual keeps falling, past
/// [`MAX_NEWTON_ITERATIONS`]: after an event the unknowns of a loop through
/// an exponential law may have to travel far, and damped Newton moves about
/// one thermal voltage per iteration on the steep side.
pub const MAX_FALLING_ITERATIONS: usize = 400;

/// What an evaluation of the loop body must produce.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// The residuals and the row-major Jacobian `d residual / d unknown`.
    Newton,
    /// The residuals only (a trial point of the line search).
    Trial,
    /// The whole body at the final unknowns (its values are the loop's
    /// results); the residuals need not be written.
    Final,
}

/// Why [`newton`] failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonFailure {
    /// The iterations done.
    pub iterations: usize,
    /// The largest absolute residual at the last iterate.
    pub residual: f64,
    /// The Jacobian was singular.
    pub singular: bool,
    /// No halving of the last step gave a finite, smaller residual (the
    /// laws on the loop overflow or leave their domain along the whole step).
    pub stuck: bool,
}

/// The length of the `work` slice [`newton`] needs for `k` unknowns.
pub const fn work_len(k: usize) -> usize {
    k * k + 3 * k
}

/// Newton's method on `k = u.len()` unknowns from their values in `u`
/// (zeros if any is not finite), damped: each step is halved (at most
/// [`LINE_SEARCH_HALVINGS`] times) until the residual's max norm falls to
/// `1 - lambda/4` of its value (a sufficient decrease: a full step that only
/// flips the unknowns around a root of infinite slope, as
/// `sign(e)*sqrt(abs(e))` does at 0, is halved). A step whose last trial is
/// still not finite (a law overflowed there) is halved on, up to
/// [`OVERFLOW_HALVINGS`] times, until the decrease holds; such a step never
/// counts as converged. A `linear` loop takes one exact step. Stops when the
/// step is below [`NEWTON_TOLERANCE`] relative to the unknowns, when the
/// residual is zero, or when the steps stop shrinking at a residual 1e-8
/// times the first (round-off level); fails after [`MAX_NEWTON_ITERATIONS`]
/// (or up to [`MAX_FALLING_ITERATIONS`] while the residual keeps falling), on
/// a singular matrix, a non-finite residual or a step that no halving makes
/// finite and decreasing, leaving NaN in the unknowns.
///
/// `body(u, residuals, jacobian, pass)` evaluates the loop at `u`. On
/// return the last call of `body` was at the final `u` (with
/// [`Pass::Final`], or [`Pass::Newton`] when the residual was zero).
/// `work` holds [`work_len`]`(k)` values and `piv` `k`.
pub fn newton<F>(
    u: &mut [f64],
    linear: bool,
    work: &mut [f64],
    piv: &mut [usize],
    mut body: F,
) -> Result<(), NewtonFailure>
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass),
{
    let k = u.len();
    let (lu, rest) = work[..work_len(k)].split_at_mut(k * k);
    let (res, rest) = rest.split_at_mut(k);
    let (step, old) = rest.split_at_mut(k);
    let piv = &mut piv[..k];
    if u.iter().any(|v| !v.is_finite()) {
        u.fill(0.0);
    }
    let mut first_residual = f64::NAN;
    let mut previous_step = f64::INFINITY;
    let mut residual = f64::NAN;
    let mut singular = false;
    let mut stuck = false;
    let mut iterations = 0;
    while iterations < MAX_FALLING_ITERATIONS {
        let iteration = iterations;
        iterations += 1;
        body(u, res, lu, Pass::Newton);
        residual = max_abs(res.iter().copied());
        if !residual.is_finite() {
            break;
        }
        if iteration == 0 {
            first_residual = residual;
        }
        if residual == 0.0 {
            return Ok(());
        }
        if dense_factor(lu, k, piv).is_err() {
            singular = true;
            break;
        }
        step.copy_from_slice(res);
        dense_solve(lu, k, piv, step);
        old.copy_from_slice(u);
        if linear {
            for j in 0..k {
                u[j] = old[j] - step[j];
            }
            body(u, res, lu, Pass::Final);
            return Ok(());
        }
        let Some((lambda, trial)) = line_search(u, old, step, res, lu, residual, &mut body) else {
            stuck = true;
            break;
        };
        let step_size = lambda * max_abs(step.iter().copied());
        let size = max_abs(u.iter().copied());
        let stalled =
            iteration >= 2 && step_size >= previous_step && residual <= 1e-8 * first_residual;
        let extended = lambda < LAST_HALVING;
        if !extended && (step_size <= NEWTON_TOLERANCE * size || stalled) {
            body(u, res, lu, Pass::Final);
            return Ok(());
        }
        if iterations >= MAX_NEWTON_ITERATIONS && trial >= residual {
            break;
        }
        previous_step = step_size;
    }
    u.fill(f64::NAN);
    body(u, res, lu, Pass::Final);
    Err(NewtonFailure {
        iterations,
        residual,
        singular,
        stuck,
    })
}

/// The damping factor of the last ordinary halving, `2^-LINE_SEARCH_HALVINGS`.
const LAST_HALVING: f64 = 1.0 / (1u64 << LINE_SEARCH_HALVINGS) as f64;

/// The line search of one Newton step from `old` (residual max norm
/// `residual`): sets `u = old - lambda*step` for the first `lambda` of
/// `1, 1/2, ...` whose trial residual is finite and falls to
/// `1 - lambda/4` of `residual`, or the last ordinary one when its trial is
/// finite, and returns `lambda` with the trial's residual. Past
/// [`LINE_SEARCH_HALVINGS`] it halves on only while the trial is not finite
/// or not decreasing, and returns `None` when [`OVERFLOW_HALVINGS`] did not
/// give such a point.
fn line_search<F>(
    u: &mut [f64],
    old: &[f64],
    step: &[f64],
    res: &mut [f64],
    lu: &mut [f64],
    residual: f64,
    body: &mut F,
) -> Option<(f64, f64)>
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass),
{
    let mut lambda = 1.0;
    let mut overflowed = false;
    for halving in 0..=OVERFLOW_HALVINGS {
        for j in 0..u.len() {
            u[j] = old[j] - lambda * step[j];
        }
        body(u, res, lu, Pass::Trial);
        let trial = max_abs(res.iter().copied());
        overflowed |= !trial.is_finite();
        let decreased = trial.is_finite() && trial <= (1.0 - 0.25 * lambda) * residual;
        // The last ordinary trial is taken as today's iteration took it
        // unless a trial overflowed, and then still when its step is
        // below the tolerance (the iteration stops there).
        let last = halving == LINE_SEARCH_HALVINGS
            && trial.is_finite()
            && (!overflowed
                || lambda * max_abs(step.iter().copied())
                    <= NEWTON_TOLERANCE * max_abs(u.iter().copied()));
        if decreased || last {
            return Some((lambda, trial));
        }
        lambda *= 0.5;
    }
    None
}
