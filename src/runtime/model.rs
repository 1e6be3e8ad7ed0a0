//! What a compiled model does besides evaluating its tapes, the same for
//! the interpreter's `equations::Model` and the `Model` of emitted code:
//! its time events in order, the step its periodic inputs allow, and its
//! Jacobian entries (given at their
//! positions) scattered into the dense and the banded storage the solvers
//! read (`OdeSystem::jacobian`, `OdeSystem::jacobian_band`).
//!
//! std-only: this file must not use any external crate, `crate::` path or
//! `unsafe`; it is pasted verbatim into emitted code, with or without the
//! solver.

/// Puts the time events of a model in the order the solver needs: the
/// finite ones, sorted, without duplicates.
pub fn order_events(events: &mut Vec<f64>) {
    events.retain(|t| t.is_finite());
    events.sort_by(f64::total_cmp);
    events.dedup();
}

/// Steps per period of a periodic input: the solver never takes a longer
/// step than this fraction of the shortest period.
pub const STEPS_PER_PERIOD: f64 = 20.0;

/// The longest step that samples every periodic input of a model (`sin`,
/// `cos`, `tan` of a linear function of time) often enough for the error
/// estimate to see its features: a [`STEPS_PER_PERIOD`]-th of the shortest
/// period `2 pi / |rate|`, from the inputs' angular `rates` \[rad/s\];
/// infinite when no rate is finite and nonzero (a constant argument).
pub fn input_step_limit(rates: &[f64]) -> f64 {
    let fastest = rates
        .iter()
        .map(|r| r.abs())
        .filter(|r| r.is_finite() && *r > 0.0)
        .fold(0.0, f64::max);
    if fastest > 0.0 {
        2.0 * std::f64::consts::PI / fastest / STEPS_PER_PERIOD
    } else {
        f64::INFINITY
    }
}

/// The dense row-major `n x n` Jacobian `jac` from its entries: zero, then
/// `value(k)` at `positions[k] = (row, col)`.
pub fn scatter_dense<F: Fn(usize) -> f64>(
    positions: &[(usize, usize)],
    n: usize,
    jac: &mut [f64],
    value: F,
) {
    jac.iter_mut().for_each(|v| *v = 0.0);
    for (k, &(i, j)) in positions.iter().enumerate() {
        jac[i * n + j] = value(k);
    }
}

/// The banded Jacobian `band` (`ml` bands below the diagonal, `mu` above;
/// row `i` holds columns `i - ml ..= i + mu` at `i * (ml + mu + 1) + (j +
/// ml - i)`) from its entries, as [`scatter_dense`].
pub fn scatter_band<F: Fn(usize) -> f64>(
    positions: &[(usize, usize)],
    (ml, mu): (usize, usize),
    band: &mut [f64],
    value: F,
) {
    let w = ml + mu + 1;
    band.iter_mut().for_each(|v| *v = 0.0);
    for (k, &(i, j)) in positions.iter().enumerate() {
        band[i * w + (j + ml - i)] = value(k);
    }
}
