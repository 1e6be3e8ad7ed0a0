//! Dormand-Prince 5(4) (DOPRI5): explicit Runge-Kutta with Hairer's error
//! control (Lund-stabilised step-size controller) and 4th-order dense output.
//!
//! One call of [`Dopri5::step`] attempts one step; the driver (`driver/`)
//! owns the time, limits and events. No allocation after `new`. This file must
//! not use any external crate, `crate::` path or `unsafe`: it is pasted
//! verbatim into generated code.

use super::{err_norm, Eval, OdeSystem, StepOutcome};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFE: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Largest step growth `h_new / h` and smallest shrink.
const FAC_MAX: f64 = 10.0;
const FAC_MIN: f64 = 0.2;

/// DOPRI5 workspace and controller state.
///
/// Invariants: `k1` holds `f(t, x)` at the current step start when `k1_ok`
/// (first same as last); after an accepted step, `ynew` is the new state and
/// `cont` (5 blocks of `n`) the dense-output coefficients on `[t_old, t_old + h_old]`.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    n: usize,
    k: Vec<f64>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    err: Vec<f64>,
    cont: Vec<f64>,
    k1_ok: bool,
    facold: f64,
    rejected: bool,
    t_old: f64,
    h_old: f64,
    stiff: f64,
}

impl Dopri5 {
    /// Workspace for `n` states.
    pub fn new(n: usize) -> Self {
        Dopri5 {
            n,
            k: vec![0.0; 7 * n],
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            err: vec![0.0; n],
            cont: vec![0.0; 5 * n],
            k1_ok: false,
            facold: 1e-4,
            rejected: false,
            t_old: 0.0,
            h_old: 0.0,
            stiff: 0.0,
        }
    }

    /// Forgets the FSAL stage and the controller history (after an event or
    /// any change of modes or state from outside).
    pub fn reset(&mut self) {
        self.k1_ok = false;
        self.facold = 1e-4;
        self.rejected = false;
    }

    /// The state at the end of the last accepted step.
    pub fn x_new(&self) -> &[f64] {
        &self.ynew
    }

    /// Hairer's stiffness measure of the last accepted step: `h |lambda|`
    /// estimated as `h |f(x_new) - f(y_6)| / |x_new - y_6|` from the last two
    /// stages. Above about 3.25 the step is held back by stability, not by
    /// accuracy.
    pub fn stiffness(&self) -> f64 {
        self.stiff
    }

    /// The state that carries the stiffness of the last accepted step: the
    /// largest component of `x_new - y_6` relative to its error weight
    /// `atol_i + rtol |x_new_i|`. That difference is what Hairer's measure
    /// ([`Dopri5::stiffness`]) divides by: a power-iteration step towards
    /// the fastest mode, whose error limits a step held back by stability.
    pub fn stiff_state(&self, rtol: f64, atol: &[f64]) -> usize {
        let mut best = (0, -1.0);
        for i in 0..self.n {
            let w = atol[i] + rtol * self.ynew[i].abs();
            let d = (self.ynew[i] - self.ytmp[i]).abs() / w;
            if d > best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// Dense output of the last accepted step at `t` in `[t_old, t_old + h]`.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let s = (t - self.t_old) / self.h_old;
        let s1 = 1.0 - s;
        let c = &self.cont;
        for i in 0..n {
            out[i] = c[i]
                + s * (c[n + i] + s1 * (c[2 * n + i] + s * (c[3 * n + i] + s1 * c[4 * n + i])));
        }
    }

    /// Attempts one step of size `h` from `(t, x)`: the seven stages
    /// ([`Dopri5::stages`]), the error test, and on acceptance the next step
    /// size by the PI controller and the dense output
    /// ([`Dopri5::accept`]).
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
        if let Err(i) = self.stages(sys, ev, t, x, h) {
            return StepOutcome::NonFinite { state: i };
        }
        let err = err_norm(&self.err, x, &self.ynew, atol, rtol);
        if !err.is_finite() {
            return StepOutcome::non_finite_in(&self.ynew);
        }
        let fac11 = err.powf(EXPO1);
        if err > 1.0 {
            self.rejected = true;
            return StepOutcome::Rejected {
                h_next: h / (fac11 / SAFE).min(1.0 / FAC_MIN),
            };
        }
        let fac = (fac11 / self.facold.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let mut h_next = h / fac;
        if self.rejected {
            h_next = h_next.min(h);
        }
        self.facold = err.max(1e-4);
        self.rejected = false;
        self.accept(t, x, h);
        StepOutcome::Accepted { h_next }
    }

    /// The stages `k_1..k_7` of the step of size `h` from `(t, x)` (`k_1`
    /// kept from the last step, first same as last), the new state `ynew`
    /// (`ytmp` left at the sixth stage's state) and the error estimate
    /// `err`. `Err(i)`: a stage's field is not finite in component `i`.
    fn stages<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), usize> {
        let n = self.n;
        let (k1, k2, k3, k4, k5, k6, k7) = stages_of(&mut self.k, n);
        let y = &mut self.ytmp;
        if !self.k1_ok {
            ev.rhs(sys, t, x, k1)?;
            self.k1_ok = true;
        }
        for i in 0..n {
            y[i] = x[i] + h * A21 * k1[i];
        }
        ev.rhs(sys, t + C2 * h, y, k2)?;
        for i in 0..n {
            y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        ev.rhs(sys, t + C3 * h, y, k3)?;
        for i in 0..n {
            y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        ev.rhs(sys, t + C4 * h, y, k4)?;
        for i in 0..n {
            y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        ev.rhs(sys, t + C5 * h, y, k5)?;
        for i in 0..n {
            y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        ev.rhs(sys, t + h, y, k6)?;
        let ynew = &mut self.ynew;
        for i in 0..n {
            ynew[i] =
                x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        ev.rhs(sys, t + h, ynew, k7)?;
        for i in 0..n {
            self.err[i] =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        Ok(())
    }

    /// Takes the step of size `h` from `(t, x)` whose stages passed the
    /// error test: the dense output's coefficients, Hairer's stiffness
    /// measure ([`Dopri5::stiffness`]) and `k_7` as the next step's `k_1`.
    fn accept(&mut self, t: f64, x: &[f64], h: f64) {
        let n = self.n;
        let (k1, _, k3, k4, k5, k6, k7) = stages_of(&mut self.k, n);
        let (y, ynew) = (&self.ytmp, &self.ynew);
        let c = &mut self.cont;
        for i in 0..n {
            let ydiff = ynew[i] - x[i];
            let bspl = h * k1[i] - ydiff;
            c[i] = x[i];
            c[n + i] = ydiff;
            c[2 * n + i] = bspl;
            c[3 * n + i] = ydiff - h * k7[i] - bspl;
            c[4 * n + i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            num += (k7[i] - k6[i]) * (k7[i] - k6[i]);
            den += (ynew[i] - y[i]) * (ynew[i] - y[i]);
        }
        self.stiff = if den > 0.0 {
            h * (num / den).sqrt()
        } else {
            0.0
        };
        k1.copy_from_slice(k7);
        self.t_old = t;
        self.h_old = h;
    }
}

/// The seven stages `k_1..k_7` of length `n` each, apart, in `k`.
type Stages<'a> = (
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
);

/// Splits `k` into its seven stages of length `n`.
#[inline]
fn stages_of(k: &mut [f64], n: usize) -> Stages<'_> {
    let (k1, rest) = k.split_at_mut(n);
    let (k2, rest) = rest.split_at_mut(n);
    let (k3, rest) = rest.split_at_mut(n);
    let (k4, rest) = rest.split_at_mut(n);
    let (k5, rest) = rest.split_at_mut(n);
    let (k6, k7) = rest.split_at_mut(n);
    (k1, k2, k3, k4, k5, k6, k7)
}
