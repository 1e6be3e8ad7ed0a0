//! The stages of one Radau5 step: their starting values from the last
//! step's collocation polynomial, the simplified Newton iteration that
//! solves them (with the factorisations of `super`), and its re-check
//! beside a switch, where the Jacobian at the step start can make it look
//! converged while it barely moved a law's argument.
//!
//! No allocation. This file must not use any external crate, `crate::` path
//! or `unsafe`: it is pasted verbatim into generated code.

use super::super::lu::Complex;
use super::super::{Eval, OdeSystem, StepOutcome};
use super::{Newton, Radau5, C, LAW_MOVE, MU_CI, MU_CR, MU_RE, NEWTON_MAXITER, T, TI};

impl Radau5 {
    /// The stages' starting values: the last step's collocation polynomial
    /// extrapolated to this step's stage times (zero without one, or where
    /// it is not finite).
    fn start_stages(&mut self, t: f64, x: &[f64], h: f64) {
        let n = self.n;
        if self.has_sol {
            for s in 0..3 {
                let ts = t + C[s] * h;
                let sx = (ts - self.t_old) / self.h_old;
                for i in 0..n {
                    let q = &self.q;
                    self.z[s * n + i] =
                        self.y_old[i] + sx * (q[i] + sx * (q[n + i] + sx * q[2 * n + i])) - x[i];
                }
            }
            if !self.z.iter().all(|v| v.is_finite()) {
                self.z.iter_mut().for_each(|v| *v = 0.0);
            }
        } else {
            self.z.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    /// Solves the stages `z` by the simplified Newton iteration, factoring
    /// `MU/h I - J` when `h` changed; a divergence with an old Jacobian
    /// takes it again at `(t, x)` and starts over. `Ok((iterations,
    /// rate))`; `Err` the failed step (the matrix singular, a non-finite
    /// value, or a divergence with a fresh Jacobian).
    pub(super) fn converge<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
        tol: f64,
    ) -> Result<(usize, f64), StepOutcome> {
        loop {
            if self.lu_h != h && !self.factor(h, ev) {
                self.rejected = true;
                return Err(StepOutcome::Singular { h_next: 0.5 * h });
            }
            self.start_stages(t, x, h);
            match self.newton(sys, ev, t, x, h, tol) {
                Newton::Converged { iters, rate } => return Ok((iters, rate)),
                Newton::NonFinite(i) => {
                    self.rejected = true;
                    return Err(StepOutcome::NonFinite { state: i });
                }
                Newton::Diverged => {
                    if self.jac_fresh {
                        self.rejected = true;
                        return Err(StepOutcome::NewtonFailed { h_next: 0.5 * h });
                    }
                    self.jac.evaluate(sys, ev, t, x, &self.f0);
                    self.jac_fresh = true;
                    self.lu_h = f64::NAN;
                }
            }
        }
    }

    /// The simplified Newton iteration from the stages `z` with the
    /// factorisations of `h`: at most [`NEWTON_MAXITER`] iterations, given
    /// up (`Diverged`) as soon as the contraction rate predicts no
    /// convergence to `tol` within them.
    fn newton<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
        tol: f64,
    ) -> Newton {
        let n = self.n;
        // W = TI Z0
        for k in 0..3 {
            for i in 0..n {
                self.w[k * n + i] =
                    TI[k][0] * self.z[i] + TI[k][1] * self.z[n + i] + TI[k][2] * self.z[2 * n + i];
            }
        }
        let mut dw_norm_old = f64::NAN;
        let mut rate = f64::NAN;
        for k in 0..NEWTON_MAXITER {
            for s in 0..3 {
                for i in 0..n {
                    self.ytmp[i] = x[i] + self.z[s * n + i];
                }
                if let Err(i) = ev.rhs(
                    sys,
                    t + C[s] * h,
                    &self.ytmp,
                    &mut self.f[s * n..(s + 1) * n],
                ) {
                    return Newton::NonFinite(i);
                }
            }
            let (dre, rest) = self.dw.split_at_mut(n);
            let (dcr, dci) = rest.split_at_mut(n);
            let f = &self.f;
            let w = &self.w;
            for i in 0..n {
                let (f1, f2, f3) = (f[i], f[n + i], f[2 * n + i]);
                let (w0, w1, w2) = (w[i], w[n + i], w[2 * n + i]);
                dre[i] = TI[0][0] * f1 + TI[0][1] * f2 + TI[0][2] * f3 - MU_RE / h * w0;
                let fr = TI[1][0] * f1 + TI[1][1] * f2 + TI[1][2] * f3;
                let fi = TI[2][0] * f1 + TI[2][1] * f2 + TI[2][2] * f3;
                dcr[i] = fr - (MU_CR * w1 - MU_CI * w2) / h;
                dci[i] = fi - (MU_CR * w2 + MU_CI * w1) / h;
            }
            self.lu_re.solve(dre);
            for i in 0..n {
                self.zc[i] = Complex::new(dcr[i], dci[i]);
            }
            self.lu_c.solve(&mut self.zc);
            for i in 0..n {
                (dcr[i], dci[i]) = (self.zc[i].re, self.zc[i].im);
            }
            let mut sum = 0.0;
            for s in 0..3 {
                for i in 0..n {
                    let v = self.dw[s * n + i] / self.scale[i];
                    sum += v * v;
                }
            }
            let dw_norm = (sum / (3 * n) as f64).sqrt();
            if !dw_norm.is_finite() {
                return Newton::Diverged;
            }
            if k > 0 {
                rate = dw_norm / dw_norm_old;
                let left = (NEWTON_MAXITER - k) as i32;
                if rate >= 1.0 || rate.powi(left) / (1.0 - rate) * dw_norm > tol {
                    return Newton::Diverged;
                }
            }
            for idx in 0..3 * n {
                self.w[idx] += self.dw[idx];
            }
            for s in 0..3 {
                for i in 0..n {
                    self.z[s * n + i] =
                        T[s][0] * self.w[i] + T[s][1] * self.w[n + i] + T[s][2] * self.w[2 * n + i];
                }
            }
            if dw_norm == 0.0 || (k > 0 && rate / (1.0 - rate) * dw_norm < tol) {
                return Newton::Converged {
                    iters: k + 1,
                    rate: if k > 0 { rate } else { 0.0 },
                };
            }
            dw_norm_old = dw_norm;
        }
        Newton::Diverged
    }

    /// After the stages converged (`first`: its iterations and rate): when
    /// they moved a switching function too far ([`Radau5::law_moved`]), the
    /// iteration continued with the Jacobian at the step end
    /// ([`Radau5::newton_at_end`]); if that fails, the first stages are
    /// kept unless they were far from a solution
    /// ([`Radau5::first_was_far`]: the step fails). `Ok` the iterations
    /// and rate of the stages kept.
    pub(super) fn recheck_at_end<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
        tol: f64,
        first: (usize, f64),
    ) -> Result<(usize, f64), StepOutcome> {
        if !self.law_moved(sys, t, x, h, &ev.modes) {
            return Ok(first);
        }
        self.z_first.copy_from_slice(&self.z);
        match self.newton_at_end(sys, ev, t, x, h, tol) {
            Some((more, last)) => Ok((first.0 + more, last)),
            None if self.first_was_far(sys, t, x, h, &ev.modes) => {
                self.rejected = true;
                self.jac_ok = false;
                Err(StepOutcome::NewtonFailed { h_next: 0.5 * h })
            }
            None => {
                self.z.copy_from_slice(&self.z_first);
                Ok(first)
            }
        }
    }

    /// Whether the converged stages move a switching function that is not on
    /// hold (`modes[k] != 0`) by more than [`LAW_MOVE`] times its size at
    /// the step start `(t, x)`: then the state started beside the point
    /// where that function switches, where a law may have an infinite
    /// slope (`sqrt|e|` at `e = 0`), and the Jacobian taken there can make
    /// the simplified Newton iteration look converged while it barely moved
    /// the law's argument (its increments are swamped by the other states').
    fn law_moved<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        h: f64,
        modes: &[i8],
    ) -> bool {
        if self.g0.is_empty() {
            return false;
        }
        if !self.g0_ok {
            sys.switches(t, x, &mut self.g0);
            self.g0_ok = true;
        }
        self.end_of_stages(x);
        sys.switches(t + h, &self.ytmp, &mut self.g1);
        (0..self.g0.len()).any(|k| {
            let (a, b) = (self.g0[k], self.g1[k]);
            modes[k] != 0 && (b - a).abs() > LAW_MOVE * a.abs()
        })
    }

    /// After [`Radau5::law_moved`]: the Jacobian taken again at the end of
    /// the step (`x + z_3`, where the stages are), and the Newton iteration
    /// continued from the stages with it. The collocation solution does not
    /// depend on the Jacobian, only the iteration's convergence does.
    /// `Some((iterations, rate))`; `None` if the continued iteration failed
    /// (the caller then rejects the step or keeps the first one's stages:
    /// [`Radau5::first_was_far`]).
    fn newton_at_end<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
        tol: f64,
    ) -> Option<(usize, f64)> {
        self.end_of_stages(x);
        ev.rhs(sys, t + h, &self.ytmp, &mut self.err).ok()?;
        self.jac.evaluate(sys, ev, t + h, &self.ytmp, &self.err);
        self.jac_fresh = false;
        if !self.factor(h, ev) {
            return None;
        }
        match self.newton(sys, ev, t, x, h, tol) {
            Newton::Converged { iters, rate } => Some((iters, rate)),
            _ => None,
        }
    }

    /// After [`Radau5::newton_at_end`] failed: whether its iterates (the
    /// stages `z`) took a switching function that is not on hold deeper
    /// into its mode's side, to more than [`LAW_MOVE`] times its value at
    /// the end of the first iteration's stages (`g1`, from
    /// [`Radau5::law_moved`]), with no change of sign. Then the
    /// first iteration's convergence was false, its stages are no solution
    /// and the error estimate, filtered by the Jacobian beside the switch,
    /// would pass them: the reversing orifice went from dp = -0.01 to
    /// -7.5 Pa in one step of 1.1e-3 s, where the continued iteration
    /// reached -137 Pa and the solution -300 Pa. Otherwise the first
    /// stages are kept (the continued iteration failed its rate test near
    /// the solution: the relief valve at `rtol = 1e-11`).
    fn first_was_far<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        h: f64,
        modes: &[i8],
    ) -> bool {
        self.end_of_stages(x);
        sys.switches(t + h, &self.ytmp, &mut self.g_more);
        (0..self.g1.len()).any(|k| {
            let (first, more) = (self.g1[k], self.g_more[k]);
            let deeper = more * f64::from(modes[k]) > 0.0 && first * more > 0.0;
            modes[k] != 0 && deeper && more.abs() > LAW_MOVE * first.abs()
        })
    }

    /// `ytmp = x + z_3`: the state the stages reach at the step end.
    fn end_of_stages(&mut self, x: &[f64]) {
        let n = self.n;
        for i in 0..n {
            self.ytmp[i] = x[i] + self.z[2 * n + i];
        }
    }
}
