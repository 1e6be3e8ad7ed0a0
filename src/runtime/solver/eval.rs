//! The one door through which the methods evaluate the model: [`Eval`],
//! the frozen modes of the switching functions (Filippov's combination on a
//! held surface, in the right-hand side and the Jacobian alike) and the
//! work counters, and [`sanitize`] for the Jacobians it hands on.
//!
//! No allocation after [`Eval::new`]. This file must not use any external
//! crate, `crate::` path or `unsafe`: it is pasted verbatim into generated
//! code.

use super::{events, OdeSystem, Stats};

/// The frozen modes plus the work counters: every evaluation of the model by
/// a method goes through here. A switching function in mode 0 (on Zeno hold,
/// or exactly 0 when its mode was set) is evaluated as Filippov's convex
/// combination of its two sides ([`events::Filippov`]), in the right-hand
/// side and the Jacobian alike, so that a held surface gives the sliding
/// motion, not the law's middle value.
///
/// Invariant: `held` is at least the number of modes that are 0 (exactly
/// that number outside a Filippov evaluation, which sets a held mode to
/// `-1` and `+1` for a while), so that an evaluation with no function on
/// its surface, the common case, does not scan the modes. Change a mode
/// with [`Eval::set_mode`], or call [`Eval::recount`] after writing
/// `modes` directly.
#[derive(Debug, Clone)]
pub struct Eval {
    /// The frozen mode of each switching function (see the invariant).
    pub modes: Vec<i8>,
    held: usize,
    /// Work counters.
    pub stats: Stats,
    /// The workspace of the Filippov evaluation.
    pub filippov: events::Filippov,
}

impl Eval {
    /// Modes `modes` for `n` states, over an integration span `span`.
    pub fn new(modes: Vec<i8>, n: usize, span: f64) -> Self {
        let ns = modes.len();
        let mut ev = Eval {
            modes,
            held: 0,
            stats: Stats::default(),
            filippov: events::Filippov::new(n, ns, span),
        };
        ev.recount();
        ev
    }

    /// Sets the mode of switching function `k` to `m`, keeping the count of
    /// held modes.
    pub fn set_mode(&mut self, k: usize, m: i8) {
        let old = self.modes[k];
        if old == 0 && m != 0 {
            self.held -= 1;
        } else if old != 0 && m == 0 {
            self.held += 1;
        }
        self.modes[k] = m;
    }

    /// Counts the held modes again (after `modes` was written directly).
    pub fn recount(&mut self) {
        self.held = self.modes.iter().filter(|&&m| m == 0).count();
    }

    /// Whether some switching function may be in mode 0.
    fn any_held(&self) -> bool {
        self.held > 0
    }

    /// `dx = f(t, x)` in the frozen modes; `Err(i)`: `dx[i]` is the first
    /// non-finite component.
    pub fn rhs<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<(), usize> {
        if !self.any_held() || self.filippov.select(&self.modes) == 0 {
            sys.rhs(t, x, &self.modes, dx);
            self.stats.rhs_evals += 1;
        } else {
            sys.switches(t, x, &mut self.filippov.g0);
            self.field(sys, t, x, dx, 0);
        }
        match dx.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(i),
            None => Ok(()),
        }
    }

    /// The field with the blended functions from `level` on blended (see
    /// [`events::Filippov`]); `filippov.g0` holds the switching functions at
    /// `(t, x)`.
    fn field<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        out: &mut [f64],
        level: usize,
    ) {
        if level == self.filippov.count {
            sys.rhs(t, x, &self.modes, out);
            self.stats.rhs_evals += 1;
            return;
        }
        let (w, _, _) = self.corners(sys, t, x, level);
        let (lo, hi) = (&self.filippov.lo[level], &self.filippov.hi[level]);
        for i in 0..out.len() {
            out[i] = if w == 0.0 {
                lo[i]
            } else if w == 1.0 {
                hi[i]
            } else {
                lo[i] + w * (hi[i] - lo[i])
            };
        }
    }

    /// The fields of the two sides of the function blended at `level` (in
    /// `filippov.lo[level]`, `filippov.hi[level]`), its Filippov weight, and
    /// its rates along the two sides' fields (see [`Eval::side_rates`]).
    fn corners<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        level: usize,
    ) -> (f64, Option<f64>, Option<f64>) {
        let k = self.filippov.which[level];
        let mut lo = std::mem::take(&mut self.filippov.lo[level]);
        let mut hi = std::mem::take(&mut self.filippov.hi[level]);
        self.modes[k] = -1;
        self.field(sys, t, x, &mut lo, level + 1);
        self.modes[k] = 1;
        self.field(sys, t, x, &mut hi, level + 1);
        self.modes[k] = 0;
        let a = self.rate(sys, t, x, &lo, k);
        let b = self.rate(sys, t, x, &hi, k);
        self.filippov.lo[level] = lo;
        self.filippov.hi[level] = hi;
        (events::filippov_weight(self.filippov.g0[k], a, b), a, b)
    }

    /// The rates `dg_k/dt` of switching function `k` (in mode 0) at `(t,
    /// x)` along the field of its `-1` side and of its `+1` side (`None`:
    /// that field is not finite there), where the switching functions are
    /// `g` (the other functions in mode 0 as they stand). The function
    /// slides when both push towards its surface ([`events::sliding`]).
    pub fn side_rates<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        g: &[f64],
        k: usize,
    ) -> (Option<f64>, Option<f64>) {
        self.filippov.g0.copy_from_slice(g);
        self.filippov.which[0] = k;
        self.filippov.count = 1;
        let (_, a, b) = self.corners(sys, t, x, 0);
        (a, b)
    }

    /// `dg_k/dt` along the field `f` at `(t, x)` (a forward difference of
    /// the switching function), `None` if `f` is not finite.
    fn rate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        f: &[f64],
        k: usize,
    ) -> Option<f64> {
        if f.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let fl = &mut self.filippov;
        let d = fl.delta;
        for i in 0..x.len() {
            fl.y[i] = x[i] + d * f[i];
        }
        sys.switches(t + d, &fl.y, &mut fl.g1);
        let rate = (fl.g1[k] - fl.g0[k]) / d;
        rate.is_finite().then_some(rate)
    }

    /// The blend of a row at `(t, x)` (see [`events::RowBlend`]): the
    /// functions in mode 0 and their Filippov weights, computed as the
    /// field's are ([`Eval::corners`] at every level and side). Nothing
    /// (`count == 0`) when no function is in mode 0, at the cost of one test.
    /// The model evaluations are not counted in the work counters (they are
    /// the rows', not the solver's).
    pub fn row_blend<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        blend: &mut events::RowBlend,
    ) {
        blend.count = 0;
        if !self.any_held() || self.filippov.select(&self.modes) == 0 {
            return;
        }
        let counted = self.stats.rhs_evals;
        sys.switches(t, x, &mut self.filippov.g0);
        self.blend_weights(sys, t, x, 0, 0, &mut blend.weights);
        self.stats.rhs_evals = counted;
        blend.count = self.filippov.count;
        blend.which = self.filippov.which;
        // The functions not blended read their true signs at the row, as a
        // row with no blend does: the dense output may carry the state
        // across a surface the step's frozen mode is on the other side of
        // (a pressure noise of 1e-11 Pa about 0), and that mode's law read
        // there can be undefined (`abs(e)` as `e < 0` under a square root).
        for (m, (&step, &g)) in blend
            .modes
            .iter_mut()
            .zip(self.modes.iter().zip(&self.filippov.g0))
        {
            *m = if step == 0 { 0 } else { events::sign(g) };
        }
    }

    /// The weights of the blend from `level` on at tree node `node`.
    fn blend_weights<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        level: usize,
        node: usize,
        weights: &mut [f64],
    ) {
        if level == self.filippov.count {
            return;
        }
        let (w, _, _) = self.corners(sys, t, x, level);
        weights[node] = w;
        let k = self.filippov.which[level];
        for (child, m) in [(1, -1), (2, 1)] {
            self.modes[k] = m;
            self.blend_weights(sys, t, x, level + 1, 2 * node + child, weights);
        }
        self.modes[k] = 0;
    }

    /// For a Jacobian at `(t, x)`: the first function in mode 0, its mode set
    /// to the side of the larger Filippov weight, the weight `w` of the `+1`
    /// side, and the fields of both sides in `filippov.lo[0]`, `hi[0]`.
    /// `None`: no function is in mode 0.
    pub(super) fn jacobian_blend<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
    ) -> Option<(usize, f64)> {
        if !self.any_held() || self.filippov.select(&self.modes) == 0 {
            return None;
        }
        sys.switches(t, x, &mut self.filippov.g0);
        let (w, _, _) = self.corners(sys, t, x, 0);
        Some((self.filippov.which[0], w))
    }

    /// The dense row-major Jacobian, non-finite entries replaced by 0.
    pub fn jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        jac: &mut [f64],
    ) {
        sys.jacobian(t, x, &self.modes, jac);
        self.stats.jac_evals += 1;
        sanitize(jac);
    }

    /// The banded Jacobian (layout of [`OdeSystem::jacobian_band`]) from the
    /// system or, if it has none, by grouped forward differences around
    /// `f0 = f(t, x)` using the scratch vectors `y` and `fy`. Non-finite
    /// entries are replaced by 0.
    pub fn jacobian_band<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        ml: usize,
        mu: usize,
        f0: &[f64],
        band: &mut [f64],
        y: &mut [f64],
        fy: &mut [f64],
    ) {
        self.stats.jac_evals += 1;
        if !sys.jacobian_band(t, x, &self.modes, band) {
            let n = x.len();
            let w = ml + mu + 1;
            band.iter_mut().for_each(|v| *v = 0.0);
            for group in 0..w.min(n) {
                y.copy_from_slice(x);
                let mut j = group;
                while j < n {
                    y[j] += (f64::EPSILON * x[j].abs().max(1e-5)).sqrt();
                    j += w;
                }
                sys.rhs(t, y, &self.modes, fy);
                self.stats.rhs_evals += 1;
                let mut j = group;
                while j < n {
                    let d = y[j] - x[j];
                    for i in j.saturating_sub(mu)..=(j + ml).min(n - 1) {
                        band[i * w + (j + ml - i)] = (fy[i] - f0[i]) / d;
                    }
                    j += w;
                }
            }
        }
        sanitize(band);
    }

    /// The Jacobian's entries at the system's sparsity pattern, non-finite
    /// ones replaced by 0.
    pub fn jacobian_sparse<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        values: &mut [f64],
    ) {
        sys.jacobian_sparse(t, x, &self.modes, values);
        self.stats.jac_evals += 1;
        sanitize(values);
    }
}

/// Replaces every non-finite entry by 0; returns how many there were.
pub fn sanitize(v: &mut [f64]) -> usize {
    let mut count = 0;
    for e in v.iter_mut() {
        if !e.is_finite() {
            *e = 0.0;
            count += 1;
        }
    }
    count
}
