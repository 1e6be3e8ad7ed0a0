//! Rodas4 (Hairer & Wanner's RODAS, method 1): a 6-stage stiffly accurate,
//! L-stable Rosenbrock method of order 4(3) with its 3rd-order dense output,
//! on a dense, banded or sparse Jacobian (`linear.rs`).
//!
//! The time derivative `df/dt` is taken by one forward difference per step.
//! One call of [`Rodas4::step`] attempts one step; the driver (`driver/`) owns
//! the time, limits and events. No allocation after `new`. This file must not
//! use any external crate, `crate::` path or `unsafe`: it is pasted verbatim
//! into generated code.

use super::linear::{Factor, Jacobian, Structure};
use super::{err_norm, Eval, OdeSystem, StepOutcome};

const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.036_200_000_000_000_23;
const A21: f64 = 1.544;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 3.314_825_187_068_521;
const A42: f64 = 2.896_124_015_972_201;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 1.221_224_509_226_641;
const A52: f64 = 6.019_134_481_288_629;
const A53: f64 = 12.537_083_329_320_87;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430_093_356_833_875;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -9.594_562_251_023_355;
const C43: f64 = -20.470_286_148_096_16;
const C51: f64 = 7.496_443_313_967_647;
const C52: f64 = -10.246_804_314_643_52;
const C53: f64 = -33.999_903_528_199_05;
const C54: f64 = 11.708_908_932_061_6;
const C61: f64 = 8.083_246_795_921_522;
const C62: f64 = -7.981_132_988_064_893;
const C63: f64 = -31.521_594_328_743_71;
const C64: f64 = 16.319_305_431_231_36;
const C65: f64 = -6.058_818_238_834_054;
const GAMMA: f64 = 0.25;
const H21: f64 = 10.126_235_083_445_86;
const H22: f64 = -7.487_995_877_610_167;
const H23: f64 = -34.800_918_615_557_47;
const H24: f64 = -7.992_771_707_568_823;
const H25: f64 = 1.025_137_723_295_662;
const H31: f64 = -0.676_280_339_280_125_3;
const H32: f64 = 6.087_714_651_680_015;
const H33: f64 = 16.430_843_208_924_78;
const H34: f64 = 24.767_225_114_183_86;
const H35: f64 = -6.594_389_125_716_872;

const SAFE: f64 = 0.9;
/// `h_new / h` stays within `[1 / FAC_DOWN, FAC_UP]`.
const FAC_UP: f64 = 6.0;
const FAC_DOWN: f64 = 5.0;

/// Rodas4 workspace and controller state.
///
/// Invariants: when `jac_ok`, the Jacobian, `f0 = f(t, x)` and `dfdt` belong
/// to the current step start (they are recomputed after every accepted step
/// and kept across rejections). After an accepted step, `ynew` is the new
/// state and `y_old`, `ynew`, `cont` the dense output on `[t_old, t_old + h_old]`.
#[derive(Debug, Clone)]
pub struct Rodas4 {
    n: usize,
    jac: Jacobian,
    /// The factors of `1/(h gamma) I - J`.
    lu: Factor<f64>,
    jac_ok: bool,
    f0: Vec<f64>,
    dfdt: Vec<f64>,
    k: Vec<f64>,
    y: Vec<f64>,
    dy: Vec<f64>,
    ynew: Vec<f64>,
    y_old: Vec<f64>,
    cont: Vec<f64>,
    t_old: f64,
    h_old: f64,
    first: bool,
    rejected: bool,
    h_acc: f64,
    err_acc: f64,
}

impl Rodas4 {
    /// Workspace for the system `sys` with the linear algebra of `structure`.
    pub fn new<S: OdeSystem + ?Sized>(sys: &S, structure: &Structure) -> Self {
        let n = sys.n_states();
        Rodas4 {
            n,
            jac: Jacobian::new(sys, structure),
            lu: Factor::new(n, structure),
            jac_ok: false,
            f0: vec![0.0; n],
            dfdt: vec![0.0; n],
            k: vec![0.0; 6 * n],
            y: vec![0.0; n],
            dy: vec![0.0; n],
            ynew: vec![0.0; n],
            y_old: vec![0.0; n],
            cont: vec![0.0; 2 * n],
            t_old: 0.0,
            h_old: 0.0,
            first: true,
            rejected: false,
            h_acc: 0.0,
            err_acc: 0.0,
        }
    }

    /// Fresh start (after an event or any outside change of modes or state).
    pub fn reset(&mut self) {
        self.jac_ok = false;
        self.first = true;
        self.rejected = false;
    }

    /// The state at the end of the last accepted step.
    pub fn x_new(&self) -> &[f64] {
        &self.ynew
    }

    /// Dense output of the last accepted step at `t`.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let s = (t - self.t_old) / self.h_old;
        let s1 = 1.0 - s;
        for i in 0..n {
            out[i] = self.y_old[i] * s1
                + s * (self.ynew[i] + s1 * (self.cont[i] + s * self.cont[n + i]));
        }
    }

    /// Solves `(1/(h gamma) I - J) k = rhs` for stage `s` (in `k[s]`, which
    /// holds the right-hand side on entry).
    fn solve(&mut self, s: usize) {
        let n = self.n;
        self.lu.solve(&mut self.k[s * n..(s + 1) * n]);
    }

    fn factor(&mut self, h: f64, ev: &mut Eval) -> bool {
        ev.stats.lu_decomps += 1;
        self.lu.factor(1.0 / (h * GAMMA), &self.jac).is_ok()
    }

    /// Attempts one step of size `h` from `(t, x)`: the Jacobian and
    /// `df/dt` at the step start ([`Rodas4::prepare`]), the matrix factored,
    /// the six stages ([`Rodas4::stages`]), then the error test and the
    /// next step size ([`Rodas4::control`]).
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
        if let Err(i) = self.prepare(sys, ev, t, x, h) {
            return StepOutcome::NonFinite { state: i };
        }
        if !self.factor(h, ev) {
            self.rejected = true;
            return StepOutcome::Singular { h_next: 0.5 * h };
        }
        if let Err(i) = self.stages(sys, ev, t, x, h) {
            self.rejected = true;
            return StepOutcome::NonFinite { state: i };
        }
        let err = err_norm(&self.k[5 * n..6 * n], x, &self.ynew, atol, rtol);
        if !err.is_finite() {
            self.rejected = true;
            return StepOutcome::non_finite_in(&self.ynew);
        }
        self.control(t, x, h, err)
    }

    /// Unless kept from a rejected attempt (`jac_ok`): `f0`, the Jacobian
    /// and `df/dt` (by a forward difference, Hairer's increment; zero
    /// where that is not finite) at the step start `(t, x)`. `Err(i)`:
    /// `f0` is not finite in component `i`.
    fn prepare<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), usize> {
        if self.jac_ok {
            return Ok(());
        }
        ev.rhs(sys, t, x, &mut self.f0)?;
        self.jac.evaluate(sys, ev, t, x, &self.f0);
        let delt = (f64::EPSILON * t.abs().max(1e-5))
            .sqrt()
            .min(0.5 * h.abs().max(1e-300));
        if ev.rhs(sys, t + delt, x, &mut self.dy).is_ok() {
            for i in 0..self.n {
                self.dfdt[i] = (self.dy[i] - self.f0[i]) / delt;
            }
        } else {
            self.dfdt.iter_mut().for_each(|v| *v = 0.0);
        }
        self.jac_ok = true;
        Ok(())
    }

    /// The six stages `k` of the step of size `h` from `(t, x)` on the
    /// factored matrix, and the new state `ynew` (`k_6` is the error
    /// estimate). `Err(i)`: a stage's field is not finite in component `i`.
    fn stages<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), usize> {
        let n = self.n;
        let hc = [
            C21 / h,
            C31 / h,
            C32 / h,
            C41 / h,
            C42 / h,
            C43 / h,
            C51 / h,
            C52 / h,
            C53 / h,
            C54 / h,
            C61 / h,
            C62 / h,
            C63 / h,
            C64 / h,
            C65 / h,
        ];
        // Stage 1.
        for i in 0..n {
            self.k[i] = self.f0[i] + h * D1 * self.dfdt[i];
        }
        self.solve(0);
        // Stages 2..6: y = x + sum a_sj k_j, k_s = f(t + c_s h, y) + sum (c_sj/h) k_j (+ h d_s dfdt).
        let a_rows: [&[f64]; 4] = [&[A21], &[A31, A32], &[A41, A42, A43], &[A51, A52, A53, A54]];
        let c_rows: [&[f64]; 5] = [&hc[0..1], &hc[1..3], &hc[3..6], &hc[6..10], &hc[10..15]];
        let times = [C2, C3, C4, 1.0, 1.0];
        let hd = [h * D2, h * D3, h * D4, 0.0, 0.0];
        for s in 1..6 {
            if s < 5 {
                let a = a_rows[s - 1];
                for i in 0..n {
                    let mut v = x[i];
                    for (j, &aj) in a.iter().enumerate() {
                        v += aj * self.k[j * n + i];
                    }
                    self.y[i] = v;
                }
            } else {
                // The embedded solution: y5 + k5.
                for i in 0..n {
                    self.y[i] += self.k[4 * n + i];
                }
            }
            ev.rhs(sys, t + times[s - 1] * h, &self.y, &mut self.dy)?;
            let c = c_rows[s - 1];
            for i in 0..n {
                let mut v = self.dy[i] + hd[s - 1] * self.dfdt[i];
                for (j, &cj) in c.iter().enumerate() {
                    v += cj * self.k[j * n + i];
                }
                self.k[s * n + i] = v;
            }
            self.solve(s);
        }
        for i in 0..n {
            self.ynew[i] = self.y[i] + self.k[5 * n + i];
        }
        Ok(())
    }

    /// The error test of the step of size `h` from `(t, x)` with error
    /// `err` (finite): accepted, with the dense output and the next step
    /// size (the larger of the standard and Gustafsson's proposal, not
    /// above `h` right after a rejection), or rejected.
    fn control(&mut self, t: f64, x: &[f64], h: f64, err: f64) -> StepOutcome {
        let n = self.n;
        let mut fac = (err.powf(0.25) / SAFE).clamp(1.0 / FAC_UP, FAC_DOWN);
        if err > 1.0 {
            self.rejected = true;
            return StepOutcome::Rejected { h_next: h / fac };
        }
        if !self.first && self.h_acc > 0.0 {
            let gus = (self.h_acc / h * (err * err / self.err_acc).powf(0.25) / SAFE)
                .clamp(1.0 / FAC_UP, FAC_DOWN);
            fac = fac.max(gus);
        }
        self.h_acc = h;
        self.err_acc = err.max(1e-2);
        let mut h_next = h / fac;
        if self.rejected {
            h_next = h_next.min(h);
        }
        let k = &self.k;
        for i in 0..n {
            let (k1, k2, k3, k4, k5) = (k[i], k[n + i], k[2 * n + i], k[3 * n + i], k[4 * n + i]);
            self.cont[i] = H21 * k1 + H22 * k2 + H23 * k3 + H24 * k4 + H25 * k5;
            self.cont[n + i] = H31 * k1 + H32 * k2 + H33 * k3 + H34 * k4 + H35 * k5;
        }
        self.y_old.copy_from_slice(x);
        self.t_old = t;
        self.h_old = h;
        self.jac_ok = false;
        self.first = false;
        self.rejected = false;
        StepOutcome::Accepted { h_next }
    }
}
