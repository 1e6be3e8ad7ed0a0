//! What the driver tries before it gives up, and the record of which method
//! covered which span of time.
//!
//! When the step size collapses (every attempt at the current point fails:
//! error test, Newton, singular matrix, non-finite values), the driver tries,
//! in order, what an expert would:
//!
//! 1. **The switching point.** If a switching function is about to change
//!    sign (its sign along the Euler line from the current state differs
//!    within the step that failed), the crossing is located on that line, the
//!    state moved there if the Euler step passes the error test, and the run
//!    restarts with the new mode. This gets through a law that is undefined
//!    beyond its switch in the frozen mode (`sqrt(e - p)` in the open branch
//!    of a check valve that closes) and a state that grazes a switching
//!    surface. The driver tries it at once when a step fails on a
//!    non-finite value; when such failures repeat at a function that sits on
//!    its surface (within one step of it) without crossing, that function is
//!    put on Zeno hold ([`super::events::Zeno`]): a check valve held at its
//!    cracking pressure by an infinitely stiff orifice law.
//! 2. **A fresh start** of the method in use: new Jacobian, no
//!    extrapolated Newton start, the starting-step heuristic.
//! 3. **Another method for a stretch**: from a stiff method to the other
//!    stiff one, then to DOPRI5 (which needs no Jacobian: an infinite slope
//!    at a switching point is what stops Newton and Rosenbrock methods);
//!    from DOPRI5 to Rodas4, then Radau5. The fallback runs for a stretch of
//!    accepted steps (or, for DOPRI5, until it finds the problem stiff), then
//!    the run goes back to its own method. A failure soon after coming back
//!    doubles the next stretch.
//!
//! Each remedy is tried once per failure point (failures within
//! [`POINT_WINDOW`] of the span count as the same point), except that a
//! fallback whose stretch got through may be taken again at that point,
//! for a stretch twice as long. `auto` also
//! switches from DOPRI5 to its stiff method when Hairer's stiffness test
//! fires ([`Stiffness`]).
//!
//! No allocation; this file must not use any external crate, `crate::` path
//! or `unsafe`: it is pasted verbatim into generated code.

use super::Method;

/// Failures closer than this fraction of the span are one failure point.
pub const POINT_WINDOW: f64 = 1e-6;
/// The first stretch of a fallback method, in accepted steps.
pub const STRETCH: usize = 40;
/// No stretch is longer.
pub const STRETCH_MAX: usize = 40_960;
/// How many switching-point restarts one failure point may have.
pub const SURFACE_RESTARTS: u8 = 2;

/// What the recovery did in a run (kept apart from [`super::Stats`], the
/// work counters every error carries).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RecoveryStats {
    /// Restarts at a switching point the run could not step across.
    pub surface_restarts: usize,
    /// Switching functions put on hold because they sat on their surface
    /// while steps kept failing on non-finite values.
    pub surface_holds: usize,
    /// Fresh starts of the method in use after a collapse of the step size.
    pub fresh_restarts: usize,
    /// Switches to another method after a collapse of the step size.
    pub fallbacks: usize,
    /// Switches of `auto` from DOPRI5 to a stiff method.
    pub stiffness_switches: usize,
}

/// The remedies left at the current failure point, and the fallback in use.
#[derive(Debug, Clone)]
pub struct Recovery {
    /// The method the run prefers now (never `Auto`).
    pub primary: Method,
    /// Accepted steps left on a fallback method (0: on the primary).
    pub fallback_left: usize,
    stretch: usize,
    /// Accepted steps since the run went back to its primary method.
    since_back: usize,
    point: f64,
    surface_left: u8,
    fresh_left: bool,
    tried: [bool; 3],
    nan_point: f64,
    nan_count: u32,
}

fn index(m: Method) -> usize {
    match m {
        Method::Radau5 => 1,
        Method::Rodas4 => 2,
        _ => 0,
    }
}

impl Recovery {
    /// Nothing tried yet; the run prefers `primary`.
    pub fn new(primary: Method) -> Self {
        Recovery {
            primary,
            fallback_left: 0,
            stretch: STRETCH,
            since_back: usize::MAX,
            point: f64::NAN,
            surface_left: SURFACE_RESTARTS,
            fresh_left: true,
            tried: [false; 3],
            nan_point: f64::NAN,
            nan_count: 0,
        }
    }

    /// Counts a step that failed on a non-finite value at `t`; gives how
    /// many did within the window of the first of them.
    pub fn nonfinite_at(&mut self, t: f64, span: f64) -> u32 {
        if (t - self.nan_point).abs() <= POINT_WINDOW * span {
            self.nan_count += 1;
        } else {
            self.nan_point = t;
            self.nan_count = 1;
        }
        self.nan_count
    }

    /// A failure at `t` with method `active`: a new failure point unless it
    /// lies within the window of the last one.
    pub fn fail_at(&mut self, t: f64, span: f64, active: Method) {
        if (t - self.point).abs() <= POINT_WINDOW * span {
            return;
        }
        self.point = t;
        self.surface_left = SURFACE_RESTARTS;
        self.fresh_left = true;
        self.tried = [false; 3];
        self.tried[index(active)] = true;
    }

    /// Takes one switching-point restart, if any is left at this point.
    pub fn take_surface(&mut self) -> bool {
        let ok = self.surface_left > 0;
        self.surface_left = self.surface_left.saturating_sub(1);
        ok
    }

    /// Takes the fresh start, if it is left at this point.
    pub fn take_fresh(&mut self) -> bool {
        std::mem::replace(&mut self.fresh_left, false)
    }

    /// The next method to try at this point (marked tried), among those for
    /// which `available` holds: the other stiff method, then DOPRI5, from a
    /// stiff one; Rodas4, then Radau5, from DOPRI5.
    pub fn next_method(
        &mut self,
        active: Method,
        available: impl Fn(Method) -> bool,
    ) -> Option<Method> {
        let order = match active {
            Method::Radau5 => [Method::Rodas4, Method::Dopri5, Method::Radau5],
            Method::Rodas4 => [Method::Radau5, Method::Dopri5, Method::Rodas4],
            _ => [Method::Rodas4, Method::Radau5, Method::Dopri5],
        };
        // `iter().copied()`, not `into_iter()`: an array's `into_iter` gives
        // references before edition 2021, and emitted code compiles in 2015.
        let m = order
            .iter()
            .copied()
            .find(|&m| !self.tried[index(m)] && available(m))?;
        self.tried[index(m)] = true;
        Some(m)
    }

    /// Starts a fallback stretch (the method is switched by the caller): a
    /// failure soon after the last stretch ended doubles its length.
    pub fn start_fallback(&mut self) {
        if self.since_back < 4 * self.stretch {
            self.stretch = (2 * self.stretch).min(STRETCH_MAX);
        } else if self.since_back != usize::MAX {
            self.stretch = STRETCH;
        }
        self.fallback_left = self.stretch;
    }

    /// Counts an accepted step; `true` when a fallback stretch has just
    /// ended (the caller goes back to the primary method).
    ///
    /// A stretch that ends has got through: its method is no longer counted
    /// as tried at the failure point, so that a failure of the primary
    /// method soon after (within [`POINT_WINDOW`], as in the chatter of a
    /// start-up that spans 1e-10 s of a 0.05 s run) falls back to it again,
    /// for a stretch twice as long, instead of running out of methods.
    pub fn accepted(&mut self, on_primary: bool) -> bool {
        if on_primary {
            self.since_back = self.since_back.saturating_add(1);
            return false;
        }
        self.fallback_left = self.fallback_left.saturating_sub(1);
        if self.fallback_left == 0 {
            self.since_back = 0;
            self.tried = [false; 3];
            self.tried[index(self.primary)] = true;
            return true;
        }
        false
    }

    /// Ends a fallback stretch early (DOPRI5 found the problem stiff).
    pub fn end_fallback(&mut self) {
        self.fallback_left = 0;
        self.since_back = 0;
    }
}

/// Hairer's stiffness detection for DOPRI5: the problem is stiff when the
/// measure `h |lambda|` of the accepted steps exceeds 3.25 fifteen times
/// without six steps below it in a row. Also stiff: a run that steps from
/// crossing to crossing, [`CHATTER_EVENTS`] events in a row with at most
/// [`CHATTER_STEPS`] accepted steps between them. That is a law infinitely
/// stiff at its switching surface (`sign(e)*sqrt(abs(e))` between two stiff
/// volumes, from equal pressures): its difference of states stays within
/// the tolerance of the states, so every step crosses, the method restarts
/// there, and Hairer's test never sees fifteen steps in a row.
#[derive(Debug, Clone, Default)]
pub struct Stiffness {
    above: u32,
    below: u32,
    since_event: u32,
    chatter: u32,
}

/// Events in a row, each close after the last, that make DOPRI5's run stiff.
pub const CHATTER_EVENTS: u32 = 15;
/// At most this many accepted steps between two events of a chattering run.
pub const CHATTER_STEPS: u32 = 2;

impl Stiffness {
    /// Counts an event after the accepted steps since the last one; `true`
    /// when the run is found to chatter (the counters restart).
    pub fn event(&mut self) -> bool {
        self.chatter = if self.since_event <= CHATTER_STEPS {
            self.chatter + 1
        } else {
            1
        };
        self.since_event = 0;
        if self.chatter >= CHATTER_EVENTS {
            self.chatter = 0;
            return true;
        }
        false
    }

    /// Counts one accepted DOPRI5 step with measure `h_lambda`; `true` when
    /// the problem is found stiff (the counters restart).
    pub fn check(&mut self, h_lambda: f64) -> bool {
        self.since_event = self.since_event.saturating_add(1);
        if h_lambda > 3.25 {
            self.below = 0;
            self.above += 1;
            if self.above >= 15 {
                self.above = 0;
                return true;
            }
        } else {
            self.below += 1;
            if self.below >= 6 {
                self.above = 0;
            }
        }
        false
    }

    /// Forgets the counts (after a switch of method).
    pub fn reset(&mut self) {
        *self = Stiffness::default();
    }
}

/// One stretch of time covered by one method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodSpan {
    /// The method that took the steps (never `Auto` in a logged span).
    pub method: Method,
    /// Where the stretch starts \[s\].
    pub t_start: f64,
    /// Where the stretch ends \[s\].
    pub t_end: f64,
    /// Accepted steps in the stretch.
    pub steps: usize,
}

/// The most spans a [`MethodLog`] keeps one by one.
pub const LOG_SPANS: usize = 16;

/// Which method covered which time: the first [`LOG_SPANS`] spans one by one,
/// and per method the total time and steps of all of them.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodLog {
    spans: [MethodSpan; LOG_SPANS],
    len: usize,
    /// Spans after the first [`LOG_SPANS`] (counted in the totals only).
    pub more: usize,
    last: MethodSpan,
    /// Per method (DOPRI5, Radau5, Rodas4): the time covered and the steps.
    pub totals: [(f64, usize); 3],
}

impl MethodLog {
    /// An empty log.
    pub fn new() -> Self {
        let none = MethodSpan {
            method: Method::Auto,
            t_start: 0.0,
            t_end: 0.0,
            steps: 0,
        };
        MethodLog {
            spans: [none; LOG_SPANS],
            len: 0,
            more: 0,
            last: none,
            totals: [(0.0, 0); 3],
        }
    }

    /// Records an accepted step of `method` from `t0` to `t1`.
    pub fn step(&mut self, method: Method, t0: f64, t1: f64) {
        let i = index(method);
        self.totals[i].0 += t1 - t0;
        self.totals[i].1 += 1;
        if self.last.method == method && self.last.steps > 0 {
            self.last.t_end = t1;
            self.last.steps += 1;
        } else {
            self.last = MethodSpan {
                method,
                t_start: t0,
                t_end: t1,
                steps: 1,
            };
            if self.len < LOG_SPANS {
                self.len += 1;
            } else {
                self.more += 1;
            }
        }
        if self.more == 0 {
            self.spans[self.len - 1] = self.last;
        }
    }

    /// The spans kept one by one, in time order.
    pub fn spans(&self) -> &[MethodSpan] {
        &self.spans[..self.len]
    }

    /// Whether more than one method took steps.
    pub fn switched(&self) -> bool {
        self.len + self.more > 1
    }
}

impl Default for MethodLog {
    fn default() -> Self {
        MethodLog::new()
    }
}
