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

/// Why [`newton`] failed (after [`MAX_NEWTON_ITERATIONS`] at most).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonFailure {
    /// The largest absolute residual at the last iterate.
    pub residual: f64,
    /// The Jacobian was singular.
    pub singular: bool,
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
/// `sign(e)*sqrt(abs(e))` does at 0, is halved). A `linear` loop takes one
/// exact step. Stops when the step is below [`NEWTON_TOLERANCE`] relative to
/// the unknowns, when the residual is zero, or when the steps stop shrinking
/// at a residual 1e-8 times the first (round-off level); fails after
/// [`MAX_NEWTON_ITERATIONS`], on a singular matrix or a non-finite residual,
/// leaving NaN in the unknowns.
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
    for iteration in 0..MAX_NEWTON_ITERATIONS {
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
        // Damped Newton: halve the step until the residual decreases (a full
        // step overshoots near a root of infinite slope, like an orifice's).
        let mut lambda = 1.0;
        for halving in 0..=LINE_SEARCH_HALVINGS {
            for j in 0..k {
                u[j] = old[j] - lambda * step[j];
            }
            if linear {
                break;
            }
            body(u, res, lu, Pass::Trial);
            let trial = max_abs(res.iter().copied());
            if (trial.is_finite() && trial <= (1.0 - 0.25 * lambda) * residual)
                || halving == LINE_SEARCH_HALVINGS
            {
                break;
            }
            lambda *= 0.5;
        }
        let step_size = lambda * max_abs(step.iter().copied());
        let size = max_abs(u.iter().copied());
        let stalled =
            iteration >= 2 && step_size >= previous_step && residual <= 1e-8 * first_residual;
        if linear || step_size <= NEWTON_TOLERANCE * size || stalled {
            body(u, res, lu, Pass::Final);
            return Ok(());
        }
        previous_step = step_size;
    }
    u.fill(f64::NAN);
    body(u, res, lu, Pass::Final);
    Err(NewtonFailure { residual, singular })
}
