//! Switching-function events: the sign convention, root location of a
//! crossing on the dense output (Illinois), and the Zeno (chattering) guard.
//!
//! Nothing here integrates or allocates after construction. This file must
//! not use any external crate, `crate::` path or `unsafe`: it is pasted
//! verbatim into generated code.

/// More mode changes than this of one switching function inside one Zeno
/// window, or each within [`ZENO_STEPS`] accepted steps of the one before,
/// put that function on hold (see [`Zeno`]).
pub const ZENO_EVENTS: u32 = 20;
/// Mode changes of one function at most this many accepted steps apart
/// count as one run of chattering, however long the steps.
pub const ZENO_STEPS: usize = 2;
/// This many mode changes of one switching function at the very same time
/// (no step in between got past it: each side pushes the state back across)
/// put it on hold at once.
pub const ZENO_SAME_TIME: u32 = 2;

/// The mode of a switching function value: `-1`, `0` or `+1` (NaN gives 0).
pub fn sign(g: f64) -> i8 {
    if g > 0.0 {
        1
    } else if g < 0.0 {
        -1
    } else {
        0
    }
}

/// Whether a switching function with frozen mode `mode` has crossed to the
/// other side at value `g`: for a mode of `+1` or `-1`, `g` has the opposite
/// sign (reaching exactly 0 is touching, not crossing); for mode 0 (the
/// function was 0 when its mode was set), `g` is no longer 0.
pub fn crossed(mode: i8, g: f64) -> bool {
    let s = sign(g);
    if mode == 0 {
        s != 0
    } else {
        s == -mode
    }
}

/// The time tolerance for locating a crossing inside `[t_a, t_b]`:
/// `1e-12 * max(|t_a|, |t_b|)` plus `1e-14` of the bracket (so that a bracket
/// at `t = 0` still terminates quickly).
pub fn root_tolerance(t_a: f64, t_b: f64) -> f64 {
    1e-12 * t_a.abs().max(t_b.abs()) + 1e-14 * (t_b - t_a).abs()
}

/// Locates the first `t` in `(lo, hi]` where `phi` stops being positive, by the
/// Illinois variant of regula falsi with a bisection safeguard.
///
/// Requires `phi_lo > 0 >= phi_hi` (a NaN value of `phi` counts as `<= 0`).
/// Returns the right end of the final bracket: a time where `phi <= 0`, at
/// most `tol` after the last time found where `phi > 0`. Never more than 200
/// evaluations of `phi`.
pub fn locate<F: FnMut(f64) -> f64>(
    mut phi: F,
    mut lo: f64,
    mut phi_lo: f64,
    mut hi: f64,
    mut phi_hi: f64,
    tol: f64,
) -> f64 {
    // -1: the last iterate replaced `hi`; +1: it replaced `lo`.
    let mut side = 0i8;
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mut tm = hi - phi_hi * (hi - lo) / (phi_hi - phi_lo);
        let margin = 0.25 * tol;
        if !(tm > lo + margin && tm < hi - margin) {
            tm = 0.5 * (lo + hi);
        }
        if tm <= lo || tm >= hi {
            break; // the bracket is down to adjacent floating-point numbers
        }
        let pm = phi(tm);
        if pm > 0.0 {
            lo = tm;
            phi_lo = pm;
            if side == 1 {
                phi_hi *= 0.5;
            }
            side = 1;
        } else {
            hi = tm;
            phi_hi = if pm.is_nan() { -phi_lo } else { pm };
            if side == -1 {
                phi_lo *= 0.5;
            }
            side = -1;
        }
    }
    hi
}

/// Per-switching-function bookkeeping of the Zeno guard.
///
/// Every mode change of function `k` at time `t` is recorded. When more than
/// [`ZENO_EVENTS`] changes fall within `window` of the first of them, or
/// follow each other with at most [`ZENO_STEPS`] accepted steps between
/// them (a body sticking just below its breakaway force chatters at steps
/// of 2e-10 s, an event per step, and never fills the time window), or
/// [`ZENO_SAME_TIME`] at one and the same time, `k` is put *on hold*: its mode is set to 0,
/// which [`super::Eval`] evaluates as the Filippov combination of the two
/// sides (the sliding motion, or the side the state is on: see
/// [`Filippov`]), and its crossings are not checked until `hold_until[k]`. Then the driver
/// renews a hold placed on chattering if the function still slides
/// ([`sliding`]; see [`Zeno::renews`]), and otherwise
/// releases it (its mode set to the sign of `g` again). Each new or renewed
/// hold of the same function lasts twice the previous one, from `hold_min`
/// up to `hold_max`, so a persistent sliding mode costs a few events and
/// one step per `hold_max` at most, not a chatter at every hold's end.
#[derive(Debug, Clone)]
pub struct Zeno {
    start: Vec<f64>,
    count: Vec<u32>,
    last: Vec<f64>,
    same: Vec<u32>,
    /// The accepted step of the last change, and the length of the run of
    /// changes each within [`ZENO_STEPS`] steps of the one before.
    last_step: Vec<usize>,
    run: Vec<u32>,
    held: Vec<bool>,
    hold_len: Vec<f64>,
    hold_until: Vec<f64>,
    chatter: Vec<bool>,
    /// The time window of [`ZENO_EVENTS`] changes that signals chattering.
    pub window: f64,
    /// The first hold of a function lasts this long.
    pub hold_min: f64,
    /// No hold lasts longer.
    pub hold_max: f64,
}

impl Zeno {
    /// Bookkeeping for `ns` switching functions, scaled to an integration
    /// span `span`: window `1e-9 * span`, holds from `1e-6 * span` to `1e-3 * span`.
    pub fn new(ns: usize, span: f64) -> Self {
        Zeno {
            start: vec![f64::NEG_INFINITY; ns],
            count: vec![0; ns],
            last: vec![f64::NAN; ns],
            same: vec![0; ns],
            last_step: vec![0; ns],
            run: vec![0; ns],
            held: vec![false; ns],
            hold_len: vec![0.0; ns],
            hold_until: vec![0.0; ns],
            chatter: vec![false; ns],
            window: 1e-9 * span,
            hold_min: 1e-6 * span,
            hold_max: 1e-3 * span,
        }
    }

    /// Rescales window and holds to a new span (keeps the history).
    pub fn set_span(&mut self, span: f64) {
        self.window = 1e-9 * span;
        self.hold_min = 1e-6 * span;
        self.hold_max = 1e-3 * span;
    }

    /// Whether function `k` is on hold (mode frozen at 0, crossings unchecked).
    pub fn is_held(&self, k: usize) -> bool {
        self.held[k]
    }

    /// Whether function `k` is on hold and its hold ends at or before `t`.
    pub fn expired(&self, k: usize, t: f64) -> bool {
        self.held[k] && t >= self.hold_until[k]
    }

    /// The earliest end of a hold (infinite if none): the driver does not step
    /// past it, so that a hold lasts its length and no more.
    pub fn next_release(&self) -> f64 {
        let mut t = f64::INFINITY;
        for k in 0..self.held.len() {
            if self.held[k] {
                t = t.min(self.hold_until[k]);
            }
        }
        t
    }

    /// Takes `k` off hold (the caller sets its mode from its sign).
    pub fn release(&mut self, k: usize) {
        self.held[k] = false;
        self.count[k] = 0;
        self.start[k] = f64::NEG_INFINITY;
        self.same[k] = 0;
        self.run[k] = 0;
    }

    /// Puts function `k` on hold from time `t` (the caller sets its mode to
    /// 0): for `hold_min`, or twice its previous hold, at most `hold_max`.
    pub fn hold(&mut self, k: usize, t: f64) {
        let len = if self.hold_len[k] == 0.0 {
            self.hold_min
        } else {
            (2.0 * self.hold_len[k]).min(self.hold_max)
        };
        self.hold_len[k] = len;
        self.hold_until[k] = t + len;
        self.held[k] = true;
        self.chatter[k] = false;
        self.count[k] = 0;
        self.same[k] = 0;
        self.run[k] = 0;
    }

    /// Whether the hold of function `k` was placed on chattering
    /// ([`Zeno::record`]) or renewed from one, so that it may be renewed
    /// when it ends while its function still slides. A hold the driver
    /// placed to recover from failing steps (a restart loop, a surface that
    /// keeps the steps failing) is not: there a side's law is undefined or
    /// infinitely steep beside the surface, and a Rodas4 run kept held on
    /// the check-valve cylinder ground through 228,000 steps where releases
    /// took 2,100.
    pub fn renews(&self, k: usize) -> bool {
        self.chatter[k]
    }

    /// Renews the chatter hold of function `k` from time `t` as
    /// [`Zeno::hold`] would place a new one (twice its previous length, at
    /// most `hold_max`): for a hold that ends while its function still slides.
    pub fn renew(&mut self, k: usize, t: f64) {
        self.hold(k, t);
        self.chatter[k] = true;
    }

    /// Records a mode change of function `k` at time `t`, after `step`
    /// accepted steps. Returns `true` if `k` is now put on hold (the caller
    /// must then set its mode to 0).
    pub fn record(&mut self, k: usize, t: f64, step: usize) -> bool {
        if t - self.start[k] <= self.window {
            self.count[k] += 1;
        } else {
            self.start[k] = t;
            self.count[k] = 1;
        }
        self.same[k] = if t == self.last[k] {
            self.same[k] + 1
        } else {
            1
        };
        self.last[k] = t;
        self.run[k] = if self.run[k] > 0 && step <= self.last_step[k] + ZENO_STEPS {
            self.run[k] + 1
        } else {
            1
        };
        self.last_step[k] = step;
        if self.count[k] > ZENO_EVENTS
            || self.run[k] > ZENO_EVENTS
            || self.same[k] >= ZENO_SAME_TIME
        {
            self.hold(k, t);
            self.chatter[k] = true;
            true
        } else {
            false
        }
    }
}

/// The most switching functions in mode 0 that one evaluation blends (each
/// doubles its cost); further ones are evaluated in mode 0 as they stand.
pub const MAX_BLEND: usize = 3;

/// The nodes of the tree of weights of [`RowBlend`]: one per function and
/// side above it, `2^MAX_BLEND - 1`.
pub const BLEND_NODES: usize = (1 << MAX_BLEND) - 1;

/// How a row at `(t, x)` combines the sides of the switching functions on
/// their surface, the same combination as the motion's
/// ([`super::Eval::row_blend`]): functions `which[..count]` are blended, the
/// weight of the `+1` side of level `l` at tree node `n` is `weights[n]`
/// (the root is node 0; the `-1` child of node `n` is `2n + 1`, the `+1`
/// child `2n + 2`), and `modes` are the true signs of the others at the row
/// (not the step's frozen modes: the row's state may lie across a surface
/// from the step's).
/// `count == 0`: nothing is on its surface, the row has the true signs.
#[derive(Debug, Clone)]
pub struct RowBlend {
    /// How many functions are blended (0: none).
    pub count: usize,
    /// The blended functions, outermost first.
    pub which: [usize; MAX_BLEND],
    /// The tree of weights of the `+1` sides.
    pub weights: [f64; BLEND_NODES],
    /// The modes of the row: 0 for the blended functions (and any other
    /// the step holds), the sign at the row for the rest.
    pub modes: Vec<i8>,
}

impl RowBlend {
    /// No blend, for `ns` switching functions.
    pub fn new(ns: usize) -> Self {
        RowBlend {
            count: 0,
            which: [0; MAX_BLEND],
            weights: [0.0; BLEND_NODES],
            modes: vec![0; ns],
        }
    }

    /// The number of corners (combinations of sides) of the blend.
    pub fn corners(&self) -> usize {
        1 << self.count
    }

    /// Corner `c` (bit `l` set: the `+1` side of level `l`): writes its
    /// modes into `modes` (a copy of [`RowBlend::modes`]) and returns its
    /// weight, the product of the weights on its path through the tree.
    pub fn corner(&self, c: usize, modes: &mut [i8]) -> f64 {
        let (mut node, mut weight) = (0, 1.0);
        for level in 0..self.count {
            let plus = (c >> level) & 1 == 1;
            let w = self.weights[node];
            weight *= if plus { w } else { 1.0 - w };
            modes[self.which[level]] = if plus { 1 } else { -1 };
            node = 2 * node + if plus { 2 } else { 1 };
        }
        weight
    }
}

/// The workspace of the Filippov evaluation of [`super::Eval`].
///
/// A switching function in mode 0 sits on its surface: on Zeno hold (a
/// sliding mode) or exactly 0 when its mode was set. There the model is
/// evaluated as Filippov's convex combination of the two sides, `f = f- +
/// w (f+ - f-)` (`f-`, `f+`: the field with the function's mode `-1`, `+1`),
/// with `w` from [`filippov_weight`]: the equivalent control that keeps the
/// state on the surface (`dg/dt = 0`) when both sides push towards it, and
/// otherwise the side the state is on. Up to [`MAX_BLEND`] functions are
/// blended, nested one in the other.
#[derive(Debug, Clone)]
pub struct Filippov {
    /// Per nesting level, the field with the function's mode at `-1`.
    pub lo: Vec<Vec<f64>>,
    /// Per nesting level, the field with the function's mode at `+1`.
    pub hi: Vec<Vec<f64>>,
    /// The blended functions of the evaluation under way (the first
    /// `count` entries are used).
    pub which: [usize; MAX_BLEND],
    /// How many functions the evaluation under way blends.
    pub count: usize,
    /// The switching functions at the point of the evaluation.
    pub g0: Vec<f64>,
    /// The switching functions at the probe state `y`.
    pub g1: Vec<f64>,
    /// A probe state.
    pub y: Vec<f64>,
    /// The time step of the difference quotient of `dg/dt` along a field.
    pub delta: f64,
}

impl Filippov {
    /// Workspace for `n` states and `ns` switching functions over an
    /// integration span `span` (the difference step is `1e-4 * span`).
    pub fn new(n: usize, ns: usize, span: f64) -> Self {
        let levels = if ns == 0 { 0 } else { MAX_BLEND };
        Filippov {
            lo: vec![vec![0.0; n]; levels],
            hi: vec![vec![0.0; n]; levels],
            which: [0; MAX_BLEND],
            count: 0,
            g0: vec![0.0; ns],
            g1: vec![0.0; ns],
            y: vec![0.0; if ns == 0 { 0 } else { n }],
            delta: 1e-4 * span,
        }
    }

    /// Records the functions in mode 0 (at most [`MAX_BLEND`]); returns how many.
    pub fn select(&mut self, modes: &[i8]) -> usize {
        self.count = 0;
        for (k, &m) in modes.iter().enumerate() {
            if m == 0 && self.count < MAX_BLEND {
                self.which[self.count] = k;
                self.count += 1;
            }
        }
        self.count
    }
}

/// Rates of a switching function below this fraction of `a - b` count as
/// zero in [`sliding`] (round-off at an equilibrium on the surface).
pub const SLIDING_SLACK: f64 = 1e-6;

/// Whether rates `a` (along the `-1` side's field) and `b` (the `+1` side's)
/// of a switching function make a sliding mode: both push towards the
/// surface (`a >= 0 >= b`, each within [`SLIDING_SLACK`] of `a - b > 0`).
pub fn sliding(a: f64, b: f64) -> bool {
    let span = a - b;
    span > 0.0 && a >= -SLIDING_SLACK * span && b <= SLIDING_SLACK * span
}

/// The Filippov weight of the `+1` side for a switching function at `g`
/// (its value at the point) whose rates along the two sides' fields are
/// `a` (`-1` side) and `b` (`+1` side), `None` for a side whose field is not
/// finite: `a / (a - b)` when both sides push towards the surface
/// (`a >= 0 >= b`, `a > b`: a sliding mode, the weight that makes
/// `dg/dt = 0`);
/// otherwise the side the state is on (`0` or `1`), or for `g == 0` the
/// side both fields lead to (`0.5` when they lead away on both sides). A
/// side whose field is not finite is never weighted unless the state is on
/// it.
pub fn filippov_weight(g: f64, a: Option<f64>, b: Option<f64>) -> f64 {
    match (a, b) {
        (Some(a), Some(b)) if sliding(a, b) => (a / (a - b)).clamp(0.0, 1.0),
        _ if g > 0.0 => 1.0,
        _ if g < 0.0 => 0.0,
        (Some(a), Some(b)) if a > 0.0 && b > 0.0 => 1.0,
        (Some(a), Some(b)) if a < 0.0 && b < 0.0 => 0.0,
        (Some(_), Some(_)) => 0.5,
        (None, Some(_)) => 1.0,
        _ => 0.0,
    }
}
