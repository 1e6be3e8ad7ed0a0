//! Damped Newton's method for the algebraic loops of a model, with the loop
//! body as a closure (the design, against circuit simulators' `pnjlim` and
//! `gmin`: docs/ARCHITECTURE.md, Decisions, "Loops through steep laws"): the interpreter's tape (`equations::tape`) and emitted
//! code (which pastes this file) both call [`newton`], so the iteration and
//! its constants are written once.

use super::kernels::{max_abs, pow};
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
    /// The Jacobian (and residuals, which are not read) with each
    /// exponential of the body evaluated by [`limited_exp`] in this pass
    /// (a power of a constant base by [`limited_pow`]): it moves the
    /// exponential's linearization point towards its argument and returns
    /// the slope there.
    LimitedJacobian,
    /// The residuals with each exponential evaluated by [`limited_exp`] in
    /// this pass: its tangent at the point of the last
    /// [`Pass::LimitedJacobian`]. The Jacobian must not be written.
    LimitedResidual,
}

impl Pass {
    /// Whether the body must write the Jacobian in this pass.
    pub fn writes_jacobian(self) -> bool {
        matches!(self, Pass::Newton | Pass::LimitedJacobian)
    }

    /// Whether the body's exponentials are evaluated by [`limited_exp`].
    pub fn is_limited(self) -> bool {
        matches!(self, Pass::LimitedJacobian | Pass::LimitedResidual)
    }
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
    k * k + 4 * k
}

/// Newton's method on `k = u.len()` unknowns from their values in `u`
/// (zeros if any is not finite, or if the residual there is not: the
/// previous solution may be where the laws overflow now): the damped
/// iteration ([`damped`]) first; if it fails and the loop's body has
/// exponentials, the limited iteration ([`limited`]) from the same start,
/// and the damped one again from where that stopped; if that fails too, a
/// loop of one unknown is solved by bracketing and bisection
/// ([`bracketed`]) if it can be. On failure the unknowns are NaN, and the
/// failure is the last damped iteration's.
///
/// `body(u, residuals, jacobian, pass, exps)` evaluates the loop at `u`,
/// writing what [`Pass`] asks for; in the limited passes each exponential
/// `j` of the body (in the body's order) is `limited_exp(pass, argument,
/// &mut exps[2 * j..2 * j + 2])`, or for a power whose base the loop does
/// not change `limited_pow(pass, base, exponent, ..)` on the same slice.
/// `exps` holds two values per exponential of the body (empty when it has
/// none: the limited iteration is skipped).
/// On return the last call of `body` was at the final `u` (with
/// [`Pass::Final`], or [`Pass::Newton`] when the residual was zero).
/// `work` holds [`work_len`]`(k)` values and `piv` `k`.
pub fn newton<F>(
    u: &mut [f64],
    linear: bool,
    work: &mut [f64],
    piv: &mut [usize],
    exps: &mut [f64],
    mut body: F,
) -> Result<(), NewtonFailure>
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass, &mut [f64]),
{
    let k = u.len();
    let (lu, rest) = work[..work_len(k)].split_at_mut(k * k);
    let (res, rest) = rest.split_at_mut(k);
    let (start, rest) = rest.split_at_mut(k);
    let mut w = Work {
        lu,
        res,
        rest,
        piv: &mut piv[..k],
    };
    if u.iter().any(|v| !v.is_finite()) {
        u.fill(0.0);
    }
    start.copy_from_slice(u);
    let mut failure = match damped(u, linear, &mut w, exps, &mut body) {
        Ok(()) => return Ok(()),
        Err(f) => f,
    };
    if !linear && !exps.is_empty() {
        u.copy_from_slice(start);
        if limited(u, &mut w, exps, &mut body) {
            return Ok(());
        }
        if u.iter().all(|v| v.is_finite()) {
            match damped(u, linear, &mut w, exps, &mut body) {
                Ok(()) => return Ok(()),
                Err(f) => failure = f,
            }
        }
    }
    let mut body1 =
        |u: &[f64], res: &mut [f64], lu: &mut [f64], pass: Pass| body(u, res, lu, pass, exps);
    if k == 1 && !linear && bracketed(u, start[0], w.res, w.lu, &mut body1) {
        body1(u, w.res, w.lu, Pass::Final);
        return Ok(());
    }
    u.fill(f64::NAN);
    body1(u, w.res, w.lu, Pass::Final);
    Err(failure)
}

/// The scratch of one solve: the matrix (then its factors), the residuals,
/// two vectors of `k` (the step and the iterate it starts from) and the
/// pivots.
struct Work<'a> {
    lu: &'a mut [f64],
    res: &'a mut [f64],
    rest: &'a mut [f64],
    piv: &'a mut [usize],
}

/// The damped iteration from `u`: each step is halved (at most
/// [`LINE_SEARCH_HALVINGS`] times) until the simplified Newton correction
/// at the trial point falls to `1 - lambda/4` of the step (the natural
/// monotonicity test, see [`line_search`]: a full step that only flips the
/// unknowns around a root of infinite slope, as `sign(e)*sqrt(abs(e))` does
/// at 0, is halved). A step whose last trial is still not finite (a law
/// overflowed there) is halved on, up to [`OVERFLOW_HALVINGS`] times, until
/// the test holds; such a step never counts as converged. A `linear` loop
/// takes one exact step. Stops when the step is below [`NEWTON_TOLERANCE`]
/// relative to the unknowns, when the residual is zero, or when every
/// residual is below the round-off of its own terms ([`at_round_off`]);
/// fails after [`MAX_NEWTON_ITERATIONS`] (or up to
/// [`MAX_FALLING_ITERATIONS`] while the residual keeps falling), on a
/// singular matrix, a non-finite residual or a step that no halving makes
/// finite and decreasing. A start whose residual is not finite is retried
/// from zero, once.
fn damped<F>(
    u: &mut [f64],
    linear: bool,
    w: &mut Work,
    exps: &mut [f64],
    body: &mut F,
) -> Result<(), NewtonFailure>
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass, &mut [f64]),
{
    let k = u.len();
    let Work { lu, res, rest, piv } = w;
    let (step, old) = rest.split_at_mut(k);
    let mut body =
        |u: &[f64], res: &mut [f64], lu: &mut [f64], pass: Pass| body(u, res, lu, pass, exps);
    let mut residual = f64::NAN;
    let mut singular = false;
    let mut stuck = false;
    let mut restarted = false;
    let mut iterations = 0;
    while iterations < MAX_FALLING_ITERATIONS {
        iterations += 1;
        body(u, res, lu, Pass::Newton);
        residual = max_abs(res.iter().copied());
        if !residual.is_finite() {
            // The previous solution is where the laws overflow now (a
            // far trial state of the solver): start again from zero, once.
            if iterations == 1 && !restarted && u.iter().any(|&v| v != 0.0) {
                restarted = true;
                u.fill(0.0);
                iterations = 0;
                continue;
            }
            break;
        }
        if residual == 0.0 {
            return Ok(());
        }
        if !linear && at_round_off(u, res, lu) {
            body(u, res, lu, Pass::Final);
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
        let Some((lambda, trial)) = line_search(u, old, step, res, lu, piv, &mut body) else {
            stuck = true;
            break;
        };
        let step_size = lambda * max_abs(step.iter().copied());
        let size = max_abs(u.iter().copied());
        let extended = lambda < LAST_HALVING;
        if !extended && step_size <= NEWTON_TOLERANCE * size {
            body(u, res, lu, Pass::Final);
            return Ok(());
        }
        if iterations >= MAX_NEWTON_ITERATIONS && trial >= residual {
            break;
        }
    }
    Err(NewtonFailure {
        iterations,
        residual,
        singular,
        stuck,
    })
}

/// The most iterations of [`limited`].
pub const MAX_LIMITED_ITERATIONS: usize = 100;
/// The most an exponential's argument may rise above its last
/// linearization point (or above 0) in one iteration of [`limited`] before
/// the rise is limited (see [`limited_exp`]): two e-folds, SPICE's `2 vt`.
pub const EXP_RISE: f64 = 2.0;

/// The exponential of a loop body's argument `a` in a limited pass;
/// `point` is the exponential's `[linearization point, argument]`, kept
/// by [`limited`] between passes. In [`Pass::LimitedJacobian`] the point
/// moves to `a`, unless `a` rises more than [`EXP_RISE`] above `base =
/// max(point, 0)`: then only to `base + ln(1 + a - base)` (SPICE's
/// `pnjlim` on the argument, in units of its e-fold); the slope
/// `exp(point)` is returned. In [`Pass::LimitedResidual`] it returns the
/// tangent at the point, `exp(point) * (1 + a - point)`: where the point
/// is `a`, exactly `exp(a)`. Any other pass gives `exp(a)`.
pub fn limited_exp(pass: Pass, a: f64, point: &mut [f64]) -> f64 {
    match pass {
        Pass::LimitedJacobian => {
            let base = point[0].max(0.0);
            let p = if a > base + EXP_RISE {
                base + (1.0 + (a - base)).ln()
            } else {
                a
            };
            point[0] = p;
            point[1] = a;
            p.exp()
        }
        Pass::LimitedResidual => {
            let p = point[0];
            p.exp() * (1.0 + (a - p))
        }
        Pass::Newton | Pass::Trial | Pass::Final => a.exp(),
    }
}

/// A power `a^b` of a loop body whose base `a` the loop does not change
/// (`10^(e/V10)`, `2^(f/f0)`: an exponential of the unknown exponent), in
/// any pass: in a limited pass, `exp(b ln a)` by [`limited_exp`] on the
/// argument `b ln a`, so its tangent and its limited point are those of
/// the exponential it is; otherwise `pow(a, b)`, as the tape and emitted
/// code compute it in every other pass. A base that is not positive has no
/// such exponential: it gives `pow(a, b)` in every pass, its point held
/// where it counts as not limited. The Jacobian's entry of such a power is
/// `a^b ln a` times the exponent's derivative, the power's own value times
/// a constant, so in [`Pass::LimitedJacobian`] it is the tangent's slope,
/// as for an `exp`.
pub fn limited_pow(pass: Pass, a: f64, b: f64, point: &mut [f64]) -> f64 {
    if !pass.is_limited() {
        return pow(a, b);
    }
    if a > 0.0 {
        limited_exp(pass, b * a.ln(), point)
    } else {
        point.fill(0.0);
        pow(a, b)
    }
}

/// The limited iteration, for a loop whose damped iteration failed: each
/// exponential of the body (an `exp`, or a power of a constant base) is
/// replaced by its tangent at a point that follows its argument but rises
/// at most `ln(1 + rise)` above the last
/// point when the argument rises more than [`EXP_RISE`] (see
/// [`limited_exp`]; the points start at 0), and the tangent system is
/// solved by a full Newton step. This is what circuit simulators do with
/// `pnjlim` on every junction, with the exponentials of the tape as the
/// junctions. Newton's step is exact for the tangents, so no iterate
/// overflows on the steep side of an exponential, and one from its flat
/// side lands near where the exponential takes the value the step needs
/// (`ln(1 + rise)` is Newton's step for the exponential's logarithm).
/// Once no point is limited the iteration is Newton's, undamped; it stops
/// (with [`Pass::Final`] at the solution, returning `true`) when no point
/// is limited and the residual is at round-off ([`at_round_off`]) or the
/// step below [`NEWTON_TOLERANCE`] relative to the unknowns. Returns
/// `false`, `u` at the last iterate, after [`MAX_LIMITED_ITERATIONS`], on
/// a value that is not finite or a singular matrix.
fn limited<F>(u: &mut [f64], w: &mut Work, exps: &mut [f64], body: &mut F) -> bool
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass, &mut [f64]),
{
    let k = u.len();
    let Work { lu, res, rest, piv } = w;
    let step = &mut rest[..k];
    for point in exps.chunks_mut(2) {
        point[0] = 0.0;
    }
    for _ in 0..MAX_LIMITED_ITERATIONS {
        body(u, res, lu, Pass::LimitedJacobian, exps);
        body(u, res, lu, Pass::LimitedResidual, exps);
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(res) || !finite(lu) {
            return false;
        }
        let exact = exps.chunks(2).all(|point| point[0] == point[1]);
        if exact && (max_abs(res.iter().copied()) == 0.0 || at_round_off(u, res, lu)) {
            body(u, res, lu, Pass::Final, exps);
            return true;
        }
        if dense_factor(lu, k, piv).is_err() {
            return false;
        }
        step.copy_from_slice(res);
        dense_solve(lu, k, piv, step);
        for j in 0..k {
            u[j] -= step[j];
        }
        let size = max_abs(u.iter().copied());
        if exact && max_abs(step.iter().copied()) <= NEWTON_TOLERANCE * size {
            body(u, res, lu, Pass::Final, exps);
            return true;
        }
    }
    false
}

/// The most doublings of the search for a change of sign in [`bracketed`]
/// (steps from 1e-3 up to about 1e16 of the unknown's unit).
pub const BRACKET_DOUBLINGS: usize = 64;
/// The most bisections of a bracket in [`bracketed`] (from 1e16 wide to
/// adjacent doubles near 1e-20 takes about 175).
pub const BISECTIONS: usize = 200;

/// The fallback for a loop of one unknown that Newton did not solve. Damped
/// Newton moves about one thermal voltage per iteration down the steep side
/// of an exponential: two supplies of 12 V and 11 V OR-ed by diodes into a
/// load, from a guess of 0 V, need some 460 iterations. Here the residual's
/// sign is sought at `start +- d`, `d` from 1e-3 (or 1e-3 of `|start|`)
/// doubling, until it differs from the sign at `start` (an infinite residual
/// has a sign: an exponential overflowed on the steep side; a NaN one is
/// skipped), and the bracket is bisected to adjacent doubles. The end with
/// the smaller residual is the root when that residual is below both of the
/// first bracket's: a pole inside the loop also changes the sign, but its
/// residual grows towards it. Leaves the root in `u[0]` and returns
/// `true`, or `false` with `u` undefined.
fn bracketed<F>(u: &mut [f64], start: f64, res: &mut [f64], lu: &mut [f64], body: &mut F) -> bool
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass),
{
    let mut eval = |x: f64, res: &mut [f64], lu: &mut [f64]| {
        u[0] = x;
        body(u, res, lu, Pass::Trial);
        res[0]
    };
    let mut base = if start.is_finite() { start } else { 0.0 };
    let mut r_base = eval(base, res, lu);
    if r_base.is_nan() && base != 0.0 {
        base = 0.0;
        r_base = eval(base, res, lu);
    }
    if r_base.is_nan() {
        return false;
    }
    if r_base == 0.0 {
        u[0] = base;
        return true;
    }
    let mut d = 1e-3f64.max(1e-3 * base.abs());
    let mut other = None;
    'search: for _ in 0..BRACKET_DOUBLINGS {
        for x in [base + d, base - d] {
            let r = eval(x, res, lu);
            if !r.is_nan() && r.signum() != r_base.signum() {
                other = Some((x, r));
                break 'search;
            }
        }
        d *= 2.0;
    }
    let Some((x, r)) = other else {
        return false;
    };
    let ((mut a, mut ra), (mut b, mut rb)) = ((base, r_base), (x, r));
    let ends = ra.abs().min(rb.abs());
    for _ in 0..BISECTIONS {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        let rm = eval(m, res, lu);
        if rm.is_nan() {
            return false;
        }
        if rm == 0.0 {
            (a, ra, b, rb) = (m, rm, m, rm);
            break;
        }
        if rm.signum() == ra.signum() {
            (a, ra) = (m, rm);
        } else {
            (b, rb) = (m, rm);
        }
    }
    let adjacent = a == b || 0.5 * (a + b) == a || 0.5 * (a + b) == b;
    let (root, r) = if ra.abs() <= rb.abs() {
        (a, ra)
    } else {
        (b, rb)
    };
    u[0] = root;
    adjacent && r.abs() < ends
}

/// How many units of round-off a residual may be and still count as zero
/// (see [`at_round_off`]).
pub const ROUND_OFF_ULPS: f64 = 256.0;

/// Whether every residual is below the round-off of its own terms: `|r_i|
/// <= ROUND_OFF_ULPS * eps * sum_j |J_ij| |u_j|`, the change of `r_i` that
/// rounding the unknowns to `f64` alone can cause. Such a point solves the
/// loop as well as `f64` can tell, however ill-conditioned the loop is: two
/// reverse-biased diodes in series share their voltage by currents that
/// differ in the 28th decimal, and a Newton step there is noise.
fn at_round_off(u: &[f64], res: &[f64], jac: &[f64]) -> bool {
    let k = u.len();
    res.iter().enumerate().all(|(i, r)| {
        let terms: f64 = (0..k).map(|j| (jac[i * k + j] * u[j]).abs()).sum();
        r.abs() <= ROUND_OFF_ULPS * f64::EPSILON * terms
    })
}

/// The damping factor of the last ordinary halving, `2^-LINE_SEARCH_HALVINGS`.
const LAST_HALVING: f64 = 1.0 / (1u64 << LINE_SEARCH_HALVINGS) as f64;

/// The line search of one Newton step `step = J^-1 F(old)`: sets `u = old -
/// lambda*step` for the first `lambda` of `1, 1/2, ...` whose trial is
/// finite and passes the natural monotonicity test (Deuflhard): the
/// simplified Newton correction there, `J^-1 F(u)` with the same factored
/// `J` (in `lu`, `piv`), falls to `1 - lambda/4` of `step` in max norm. Or
/// the last ordinary one when its trial is finite; returns `lambda` with the
/// trial's residual (max norm). The test measures progress in the
/// unknowns, so it does not depend on how the residuals are scaled: a
/// loop that mixes a voltage balance (round-off 1e-16 V) with a current
/// balance through a reverse-biased diode (1e-19 A) compares like with
/// like. Past [`LINE_SEARCH_HALVINGS`] it halves on only while the trial is
/// not finite or not decreasing, and returns `None` when
/// [`OVERFLOW_HALVINGS`] did not give such a point.
#[allow(clippy::too_many_arguments)]
fn line_search<F>(
    u: &mut [f64],
    old: &[f64],
    step: &[f64],
    res: &mut [f64],
    lu: &mut [f64],
    piv: &[usize],
    body: &mut F,
) -> Option<(f64, f64)>
where
    F: FnMut(&[f64], &mut [f64], &mut [f64], Pass),
{
    let k = u.len();
    let full = max_abs(step.iter().copied());
    let mut lambda = 1.0;
    let mut overflowed = false;
    for halving in 0..=OVERFLOW_HALVINGS {
        for j in 0..k {
            u[j] = old[j] - lambda * step[j];
        }
        body(u, res, lu, Pass::Trial);
        let trial = max_abs(res.iter().copied());
        overflowed |= !trial.is_finite();
        let decreased = trial.is_finite() && {
            dense_solve(lu, k, piv, res);
            max_abs(res.iter().copied()) <= (1.0 - 0.25 * lambda) * full
        };
        // The last ordinary trial is taken unless a trial overflowed, and
        // then still when its step is below the tolerance (the iteration
        // stops there).
        let last = halving == LINE_SEARCH_HALVINGS
            && trial.is_finite()
            && (!overflowed || lambda * full <= NEWTON_TOLERANCE * max_abs(u.iter().copied()));
        if decreased || last {
            return Some((lambda, trial));
        }
        lambda *= 0.5;
    }
    None
}
