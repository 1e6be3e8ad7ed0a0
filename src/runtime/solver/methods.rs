//! The workspaces of the methods a run may use, and the one in use.
//!
//! A run starts on one method and may switch (the recovery of
//! [`super::recovery`], the stiffness switch of `auto`): every workspace it
//! can switch to is allocated when the integrator is made, so that nothing
//! allocates in the step loop. DOPRI5's is always there (it is `7 n`
//! numbers); a dense implicit method as a fallback only for models of at most
//! [`FALLBACK_DENSE_LIMIT`] states (Rodas4 on a banded or sparse model at
//! any size).
//!
//! This file must not use any external crate, `crate::` path or `unsafe`: it
//! is pasted verbatim into generated code.

use super::linear::{Structure, TooLarge};
use super::{Dopri5, Eval, Method, OdeSystem, Radau5, Rodas4, StepOutcome};

/// The most states for which a dense implicit method is kept ready as a
/// fallback (its workspace is a few `n * n` matrices).
pub const FALLBACK_DENSE_LIMIT: usize = 500;

/// The methods' workspaces and the one in use.
///
/// Invariant: the workspace of `active` exists; after [`Methods::switch_to`]
/// or [`Methods::reset`] the active method has no dense output until it
/// accepts a step.
#[derive(Debug, Clone)]
pub struct Methods {
    active: Method,
    dopri5: Option<Dopri5>,
    radau5: Option<Radau5>,
    rodas4: Option<Rodas4>,
}

impl Methods {
    /// Workspaces for the states of `sys` starting on `first` (never
    /// `Auto`), with the fallbacks when `fallbacks` is set. The implicit
    /// methods factor in `structure`; without one (`Err`), none is made
    /// (the driver refuses an implicit `first` before).
    pub fn new<S: OdeSystem + ?Sized>(
        sys: &S,
        structure: &Result<Structure, TooLarge>,
        first: Method,
        fallbacks: bool,
    ) -> Self {
        let n = sys.n_states();
        let small = n <= FALLBACK_DENSE_LIMIT;
        // A banded or sparse factorisation is cheap at any size.
        let cheap = small || matches!(structure, Ok(Structure::Band { .. } | Structure::Sparse(_)));
        let structure = structure.as_ref().ok();
        let radau5 = (first == Method::Radau5 || (fallbacks && small))
            .then_some(structure)
            .flatten()
            .map(|s| Radau5::new(sys, s));
        let rodas4 = (first == Method::Rodas4 || (fallbacks && cheap))
            .then_some(structure)
            .flatten()
            .map(|s| Rodas4::new(sys, s));
        let dopri5 = first == Method::Dopri5 || first == Method::Auto || fallbacks;
        Methods {
            active: if first == Method::Auto {
                Method::Dopri5
            } else {
                first
            },
            dopri5: dopri5.then(|| Dopri5::new(n)),
            radau5,
            rodas4,
        }
    }

    /// The method in use.
    pub fn active(&self) -> Method {
        self.active
    }

    /// Whether the run can switch to `m`.
    pub fn has(&self, m: Method) -> bool {
        match m {
            Method::Dopri5 => self.dopri5.is_some(),
            Method::Radau5 => self.radau5.is_some(),
            Method::Rodas4 => self.rodas4.is_some(),
            Method::Auto => false,
        }
    }

    /// Makes `m` the method in use, from a fresh start; `false` (and no
    /// change) when its workspace is missing.
    pub fn switch_to(&mut self, m: Method) -> bool {
        if !self.has(m) {
            return false;
        }
        self.active = m;
        self.reset();
        true
    }

    /// Attempts one step of the method in use.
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
        match self.active {
            Method::Radau5 => self.radau5_mut().step(sys, ev, t, x, h, rtol, atol),
            Method::Rodas4 => self.rodas4_mut().step(sys, ev, t, x, h, rtol, atol),
            _ => self.dopri5_mut().step(sys, ev, t, x, h, rtol, atol),
        }
    }

    /// The state at the end of the last accepted step.
    pub fn x_new(&self) -> &[f64] {
        match self.active {
            Method::Radau5 => self.radau5_ref().x_new(),
            Method::Rodas4 => self.rodas4_ref().x_new(),
            _ => self.dopri5_ref().x_new(),
        }
    }

    /// Dense output of the last accepted step.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        match self.active {
            Method::Radau5 => self.radau5_ref().dense(t, out),
            Method::Rodas4 => self.rodas4_ref().dense(t, out),
            _ => self.dopri5_ref().dense(t, out),
        }
    }

    /// Fresh start of the method in use (after an event, a switch or any
    /// outside change of modes or state).
    pub fn reset(&mut self) {
        match self.active {
            Method::Radau5 => self.radau5_mut().reset(),
            Method::Rodas4 => self.rodas4_mut().reset(),
            _ => self.dopri5_mut().reset(),
        }
    }

    /// Order + 1 of the error estimate, for the starting-step heuristic.
    pub fn hinit_order(&self) -> i32 {
        match self.active {
            Method::Radau5 | Method::Rodas4 => 4,
            _ => 5,
        }
    }

    /// DOPRI5's stiffness measure `h |lambda|` of its last accepted step
    /// (Hairer's test); `None` on another method.
    pub fn stiffness(&self) -> Option<f64> {
        match (self.active, &self.dopri5) {
            (Method::Dopri5, Some(d)) => Some(d.stiffness()),
            _ => None,
        }
    }

    /// The state that carries DOPRI5's stiffness in its last accepted step
    /// ([`Dopri5::stiff_state`]); `None` on another method.
    pub fn stiff_state(&self, rtol: f64, atol: &[f64]) -> Option<usize> {
        match (self.active, &self.dopri5) {
            (Method::Dopri5, Some(d)) => Some(d.stiff_state(rtol, atol)),
            _ => None,
        }
    }

    // The accessors below are only called for the active method, whose
    // workspace exists (the invariant); a missing one is a bug of this file.
    fn dopri5_mut(&mut self) -> &mut Dopri5 {
        self.dopri5.as_mut().expect("the DOPRI5 workspace")
    }
    fn dopri5_ref(&self) -> &Dopri5 {
        self.dopri5.as_ref().expect("the DOPRI5 workspace")
    }
    fn radau5_mut(&mut self) -> &mut Radau5 {
        self.radau5.as_mut().expect("the Radau5 workspace")
    }
    fn radau5_ref(&self) -> &Radau5 {
        self.radau5.as_ref().expect("the Radau5 workspace")
    }
    fn rodas4_mut(&mut self) -> &mut Rodas4 {
        self.rodas4.as_mut().expect("the Rodas4 workspace")
    }
    fn rodas4_ref(&self) -> &Rodas4 {
        self.rodas4.as_ref().expect("the Rodas4 workspace")
    }
}
