//! Radau IIA of order 5 (after Hairer & Wanner's RADAU5): simplified Newton on
//! the collocation system, transformed into one real and one complex linear
//! system of size `n`, the exact Jacobian of the model, Gustafsson's
//! predictive step-size control and the collocation-polynomial dense output.
//!
//! Dense, banded or sparse linear algebra (`linear.rs`). One call of
//! [`Radau5::step`] attempts one step; the driver (`driver/`) owns the time,
//! limits and events. This file has the method's state, the step's frame
//! (its start, error estimate, acceptance and step-size control) and the
//! dense output; [`stages`] solves the step's stages. No allocation after
//! `new`. These files must not use any external crate, `crate::` path or
//! `unsafe`: they are pasted verbatim into generated code.

use super::linear::{Factor, Jacobian, Structure};
use super::lu::Complex;
use super::{err_norm, Eval, OdeSystem, StepOutcome};

pub mod stages;

const S6: f64 = 2.449_489_742_783_178;
const C: [f64; 3] = [(4.0 - S6) / 10.0, (4.0 + S6) / 10.0, 1.0];
const E: [f64; 3] = [
    (-13.0 - 7.0 * S6) / 3.0,
    (-13.0 + 7.0 * S6) / 3.0,
    -1.0 / 3.0,
];
/// The real eigenvalue of the inverse Radau matrix.
const MU_RE: f64 = 3.637_834_252_744_496;
/// The complex eigenvalue pair `MU_CR + i MU_CI` of the inverse Radau matrix.
const MU_CR: f64 = 2.681_082_873_627_752;
const MU_CI: f64 = -3.050_430_199_247_411;
/// Eigenvector basis `T` and its inverse `TI` (rows: real, complex re, complex im).
const T: [[f64; 3]; 3] = [
    [
        0.094_438_762_488_975_24,
        -0.1412552950209542,
        0.030_029_194_105_147_42,
    ],
    [
        0.2502131229653333,
        0.204_129_352_293_799_94,
        -0.3829421127572619,
    ],
    [1.0, 1.0, 0.0],
];
const TI: [[f64; 3]; 3] = [
    [
        4.178_718_591_551_904,
        0.327_682_820_761_062_37,
        0.523_376_445_499_449_5,
    ],
    [
        -4.178_718_591_551_904,
        -0.327_682_820_761_062_37,
        0.476_623_554_500_550_44,
    ],
    [
        0.502_872_634_945_786_8,
        -2.571_926_949_855_605,
        0.596_039_204_828_224_9,
    ],
];
/// Dense output: `y(t_old + s h) = y_old + sum_k Q_k s^(k+1)`, `Q = Z^T P`.
const P: [[f64; 3]; 3] = [
    [
        13.0 / 3.0 + 7.0 * S6 / 3.0,
        -23.0 / 3.0 - 22.0 * S6 / 3.0,
        10.0 / 3.0 + 5.0 * S6,
    ],
    [
        13.0 / 3.0 - 7.0 * S6 / 3.0,
        -23.0 / 3.0 + 22.0 * S6 / 3.0,
        10.0 / 3.0 - 5.0 * S6,
    ],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0],
];
const NEWTON_MAXITER: usize = 6;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
/// A switching function that a converged step moves by more than this many
/// times its size at the step start makes the Jacobian suspect (see
/// [`Radau5::step`]).
const LAW_MOVE: f64 = 10.0;

/// Result of the simplified Newton iteration.
enum Newton {
    Converged { iters: usize, rate: f64 },
    Diverged,
    NonFinite(usize),
}

/// RADAU5 workspace and controller state.
///
/// Invariants: `jac` is the Jacobian at the current step start when
/// `jac_ok && jac_fresh`, at an older accepted point or at the end of an
/// attempted step (`Radau5::law_moved`) when only `jac_ok`. `lu_re`/`lu_c` hold the factors of
/// `MU/h I - J` for `h == lu_h` (NaN: none). `f0 = f(t, x)` at the step start
/// when `f0_ok`. After an accepted step, `ynew` is the new state and
/// `q`, `y_old`, `t_old`, `h_old` the dense output (`has_sol`).
#[derive(Debug, Clone)]
pub struct Radau5 {
    n: usize,
    jac: Jacobian,
    jac_ok: bool,
    jac_fresh: bool,
    lu_re: Factor<f64>,
    lu_c: Factor<Complex>,
    /// The complex right-hand side and solution of `lu_c`.
    zc: Vec<Complex>,
    lu_h: f64,
    f0: Vec<f64>,
    f0_ok: bool,
    z: Vec<f64>,
    w: Vec<f64>,
    f: Vec<f64>,
    dw: Vec<f64>,
    scale: Vec<f64>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    err: Vec<f64>,
    q: Vec<f64>,
    y_old: Vec<f64>,
    t_old: f64,
    h_old: f64,
    has_sol: bool,
    first: bool,
    rejected: bool,
    h_acc_old: f64,
    err_acc_old: f64,
    /// The switching functions at the step start (`g0_ok`) and at the
    /// converged end of a step.
    g0: Vec<f64>,
    g1: Vec<f64>,
    g0_ok: bool,
    /// The switching functions where a failed continued iteration left
    /// the stages ([`Radau5::first_was_far`]).
    g_more: Vec<f64>,
    /// The stages of the first converged iteration, kept while it is
    /// continued with a Jacobian taken again.
    z_first: Vec<f64>,
}

impl Radau5 {
    /// Workspace for the system `sys` with the linear algebra of `structure`
    /// (a real and a complex factorisation).
    pub fn new<S: OdeSystem + ?Sized>(sys: &S, structure: &Structure) -> Self {
        let n = sys.n_states();
        Radau5 {
            n,
            jac: Jacobian::new(sys, structure),
            jac_ok: false,
            jac_fresh: false,
            lu_re: Factor::new(n, structure),
            lu_c: Factor::new(n, structure),
            zc: vec![Complex::default(); n],
            lu_h: f64::NAN,
            f0: vec![0.0; n],
            f0_ok: false,
            z: vec![0.0; 3 * n],
            w: vec![0.0; 3 * n],
            f: vec![0.0; 3 * n],
            dw: vec![0.0; 3 * n],
            scale: vec![0.0; n],
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            err: vec![0.0; n],
            q: vec![0.0; 3 * n],
            y_old: vec![0.0; n],
            t_old: 0.0,
            h_old: 0.0,
            has_sol: false,
            first: true,
            rejected: false,
            h_acc_old: 0.0,
            err_acc_old: 0.0,
            g0: vec![0.0; sys.n_switches()],
            g1: vec![0.0; sys.n_switches()],
            g_more: vec![0.0; sys.n_switches()],
            g0_ok: false,
            z_first: vec![0.0; 3 * n],
        }
    }

    /// Fresh start: the Jacobian, factorisations, extrapolation and step
    /// controller history are all forgotten (after an event or any outside
    /// change of modes or state).
    pub fn reset(&mut self) {
        self.jac_ok = false;
        self.jac_fresh = false;
        self.lu_h = f64::NAN;
        self.f0_ok = false;
        self.g0_ok = false;
        self.has_sol = false;
        self.first = true;
        self.rejected = false;
        self.h_acc_old = 0.0;
        self.err_acc_old = 0.0;
    }

    /// The state at the end of the last accepted step.
    pub fn x_new(&self) -> &[f64] {
        &self.ynew
    }

    /// Dense output (collocation polynomial) of the last accepted step at `t`;
    /// also valid as an extrapolation beyond it.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let s = (t - self.t_old) / self.h_old;
        for i in 0..n {
            out[i] = self.y_old[i] + s * (self.q[i] + s * (self.q[n + i] + s * self.q[2 * n + i]));
        }
    }

    fn factor(&mut self, h: f64, ev: &mut Eval) -> bool {
        ev.stats.lu_decomps += 2;
        let ok = self.lu_re.factor(MU_RE / h, &self.jac).is_ok()
            && self
                .lu_c
                .factor(Complex::new(MU_CR / h, MU_CI / h), &self.jac)
                .is_ok();
        self.lu_h = if ok { h } else { f64::NAN };
        ok
    }

    /// Gustafsson's predictive factor `h_new / h` (before safety and limits).
    fn predict(&self, h: f64, err: f64) -> f64 {
        let mult = if self.first || self.h_acc_old == 0.0 || err == 0.0 {
            1.0
        } else {
            h / self.h_acc_old * (self.err_acc_old / err).powf(0.25)
        };
        mult.min(1.0) * err.powf(-0.25)
    }

    /// Attempts one step of size `h` from `(t, x)`: the stages solved by
    /// the simplified Newton iteration ([`Radau5::converge`], checked
    /// beside a switch by [`Radau5::recheck_at_end`]), the error estimated
    /// ([`Radau5::error_estimate`]), and the step accepted
    /// ([`Radau5::accept`]) or rejected with Gustafsson's proposal.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
        rtol: f64,
        atol: &[f64],
    ) -> StepOutcome {
        let n = self.n;
        if let Err(i) = self.prepare(sys, ev, t, x, rtol, atol) {
            return StepOutcome::NonFinite { state: i };
        }
        let tol = (10.0 * f64::EPSILON / rtol).max(0.03f64.min(rtol.sqrt()));
        let (iters, rate) = match self.converge(sys, ev, t, x, h, tol) {
            Ok(first) => match self.recheck_at_end(sys, ev, t, x, h, tol, first) {
                Ok(solved) => solved,
                Err(outcome) => return outcome,
            },
            Err(outcome) => return outcome,
        };
        for i in 0..n {
            self.ynew[i] = x[i] + self.z[2 * n + i];
        }
        let err = self.error_estimate(sys, ev, t, x, h, rtol, atol);
        if !err.is_finite() {
            self.rejected = true;
            return StepOutcome::non_finite_in(&self.ynew);
        }
        let safety = 0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iters) as f64;
        if err > 1.0 {
            let factor = self.predict(h, err);
            self.rejected = true;
            return StepOutcome::Rejected {
                h_next: h * (safety * factor).max(FAC_MIN),
            };
        }
        self.accept(t, x, h, err, rate, safety)
    }

    /// The step start `(t, x)`: `f0` and the Jacobian there unless kept,
    /// and the error weights `scale`. `Err(i)`: `f0` is not finite in
    /// component `i`.
    fn prepare<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        rtol: f64,
        atol: &[f64],
    ) -> Result<(), usize> {
        if !self.f0_ok {
            ev.rhs(sys, t, x, &mut self.f0)?;
            self.f0_ok = true;
        }
        if !self.jac_ok {
            self.jac.evaluate(sys, ev, t, x, &self.f0);
            self.jac_ok = true;
            self.jac_fresh = true;
            self.lu_h = f64::NAN;
        }
        for i in 0..self.n {
            self.scale[i] = atol[i] + x[i].abs() * rtol;
        }
        Ok(())
    }

    /// The error of the step just solved, in units of the tolerance:
    /// `(MU_RE/h - J)^-1 (f0 + (E . Z)/h)`, and on a first or rejected step
    /// that fails it, the stiff-safe second estimate with `f` at `x + err`
    /// (the first kept when that is not finite).
    fn error_estimate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
        rtol: f64,
        atol: &[f64],
    ) -> f64 {
        let n = self.n;
        let z = &self.z;
        for i in 0..n {
            let ze = (E[0] * z[i] + E[1] * z[n + i] + E[2] * z[2 * n + i]) / h;
            self.dw[i] = ze; // keep ZE for a possible second estimate
            self.err[i] = self.f0[i] + ze;
        }
        self.lu_re.solve(&mut self.err);
        let mut err = err_norm(&self.err, x, &self.ynew, atol, rtol);
        if err > 1.0 && (self.first || self.rejected) {
            for i in 0..n {
                self.ytmp[i] = x[i] + self.err[i];
            }
            if ev.rhs(sys, t, &self.ytmp, &mut self.f[..n]).is_ok() {
                for i in 0..n {
                    self.err[i] = self.f[i] + self.dw[i];
                }
                self.lu_re.solve(&mut self.err);
                err = err_norm(&self.err, x, &self.ynew, atol, rtol);
            }
        }
        err
    }

    /// Accepts the step of size `h` from `(t, x)` with error `err` (at most
    /// 1), its Newton `rate` and step `safety` factor: the dense output, the
    /// Jacobian kept unless the iteration converged slowly, and the next
    /// step size (kept when within 20 % so that the factorisations are
    /// reused).
    fn accept(
        &mut self,
        t: f64,
        x: &[f64],
        h: f64,
        err: f64,
        rate: f64,
        safety: f64,
    ) -> StepOutcome {
        let n = self.n;
        let recompute_jac = rate > 1e-3;
        let mut factor = (safety * self.predict(h, err)).min(FAC_MAX);
        if self.rejected {
            factor = factor.min(1.0);
        }
        if !recompute_jac && (1.0..1.2).contains(&factor) {
            factor = 1.0; // keep h so that the factorisations can be reused
        }
        let z = &self.z;
        for k in 0..3 {
            for i in 0..n {
                self.q[k * n + i] = z[i] * P[0][k] + z[n + i] * P[1][k] + z[2 * n + i] * P[2][k];
            }
        }
        self.y_old.copy_from_slice(x);
        self.t_old = t;
        self.h_old = h;
        self.has_sol = true;
        self.f0_ok = false;
        self.g0_ok = false;
        if recompute_jac {
            self.jac_ok = false;
        }
        self.jac_fresh = false;
        self.h_acc_old = h;
        self.err_acc_old = err.max(1e-2);
        self.first = false;
        self.rejected = false;
        StepOutcome::Accepted { h_next: h * factor }
    }
}
