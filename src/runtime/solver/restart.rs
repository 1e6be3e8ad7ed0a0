//! How the driver (re)starts the integration at a point: Hairer's starting
//! step, and the restart at a switching point that the run cannot step
//! across in its frozen modes (the first remedy of [`super::recovery`]).
//!
//! No allocation; this file must not use any external crate, `crate::` path
//! or `unsafe`: it is pasted verbatim into generated code.

use super::events::{self, Zeno};
use super::{err_norm, Eval, OdeSystem};

/// The largest error (in units of the tolerance) of the Euler step of a
/// switching-point restart: well below a step's, because a state parked on a
/// switching surface may need many restarts, whose errors add up.
pub const SURFACE_ERROR: f64 = 0.01;

/// Scratch vectors of length `n` owned by the integrator.
#[derive(Debug, Clone)]
pub struct Scratch {
    /// The field at the point the driver starts or restarts from.
    pub f0: Vec<f64>,
    /// The field at a trial point (after a restart, the field in the new
    /// modes).
    pub f1: Vec<f64>,
    /// A trial state (or, in a restart's error test, the error vector).
    pub y: Vec<f64>,
    /// Saved modes (length `ns`).
    pub modes: Vec<i8>,
    /// The modes a switching-point restart found (length `ns`).
    pub new_modes: Vec<i8>,
    /// The restart's point on the surface, before `step_off` moved it.
    pub x_c: Vec<f64>,
    /// The field where `step_off` moves to.
    pub f_off: Vec<f64>,
    /// The switching functions where `step_off` moves to (length `ns`).
    pub g_off: Vec<f64>,
}

impl Scratch {
    /// Scratch for `n` states and `ns` switching functions.
    pub fn new(n: usize, ns: usize) -> Self {
        Scratch {
            f0: vec![0.0; n],
            f1: vec![0.0; n],
            y: vec![0.0; n],
            modes: vec![0; ns],
            new_modes: vec![0; ns],
            x_c: vec![0.0; n],
            f_off: vec![0.0; n],
            g_off: vec![0.0; ns],
        }
    }
}

/// Hairer's starting step from `(t, x)` for a method whose error estimate
/// has order `order - 1`, at most `limit`, never below `floor`.
/// `Err(i)`: the derivative at `(t, x)` itself is not finite in component `i`.
pub fn starting_step<S: OdeSystem + ?Sized>(
    sys: &mut S,
    ev: &mut Eval,
    t: f64,
    x: &[f64],
    rtol: f64,
    atol: &[f64],
    order: i32,
    limit: f64,
    floor: f64,
    s: &mut Scratch,
) -> Result<f64, usize> {
    let n = x.len();
    ev.rhs(sys, t, x, &mut s.f0)?;
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..n {
        let sk = atol[i] + rtol * x[i].abs();
        dnf += (s.f0[i] / sk).powi(2);
        dny += (x[i] / sk).powi(2);
    }
    dnf /= n.max(1) as f64;
    dny /= n.max(1) as f64;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(limit);
    let mut der2 = f64::NAN;
    for _ in 0..20 {
        for i in 0..n {
            s.y[i] = x[i] + h * s.f0[i];
        }
        if ev.rhs(sys, t + h, &s.y, &mut s.f1).is_ok() {
            let mut sum = 0.0;
            for i in 0..n {
                let sk = atol[i] + rtol * x[i].abs();
                sum += ((s.f1[i] - s.f0[i]) / sk).powi(2);
            }
            der2 = (sum / n.max(1) as f64).sqrt() / h;
            break;
        }
        h *= 0.1;
    }
    if !der2.is_finite() {
        return Ok(h);
    }
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order as f64)
    };
    // A state at zero beside one with a large derivative can make the
    // heuristic's step absurdly small (it compares norms over all states):
    // start no lower than `floor` and let the error control shrink the step
    // if it must.
    Ok((100.0 * h).min(h1).max(floor).min(limit))
}

/// The switching-point restart: follows the Euler line `x + s f(t, x)` for
/// `s` up to `s_max` (the step the run could not take) and, if a switching
/// function that is not on hold crosses to its other side on it, locates the
/// first crossing `s_c` (the right end of the final bracket, where the sign
/// has changed; 0 for a function that is exactly 0 now and leaves to the
/// other side) and puts the state there into `x_out` when that Euler step
/// passes the error test of its Heun companion (`rtol`, `atol`, within
/// [`SURFACE_ERROR`]), the
/// derivative past the crossing taken in the new modes (in `s.f1`); a state
/// exactly on a surface is then moved off it (`step_off`). Gives
/// `Some((s_c, d))` on success, the state `x_out` at `t + s_c + d` (`s.x_c`
/// at `t + s_c` when `d > 0`), with the new modes in `s.new_modes` and the
/// switching functions at `x_out` in `g_tmp`; the caller sets the modes. `g` holds the
/// switching functions at `(t, x)`; `ev.modes` are as they were on return.
pub fn surface_restart<S: OdeSystem + ?Sized>(
    sys: &mut S,
    ev: &mut Eval,
    t: f64,
    x: &[f64],
    s_max: f64,
    rtol: f64,
    atol: &[f64],
    g: &[f64],
    g_tmp: &mut [f64],
    zeno: &Zeno,
    s: &mut Scratch,
    x_out: &mut [f64],
) -> Option<(f64, f64)> {
    let n = x.len();
    if g.is_empty() || s_max.is_nan() || s_max <= 0.0 || ev.rhs(sys, t, x, &mut s.f0).is_err() {
        return None;
    }
    let s_c = first_crossing(sys, ev, t, x, s_max, g, g_tmp, zeno, s)?;
    for i in 0..n {
        x_out[i] = x[i] + s_c * s.f0[i];
    }
    sys.switches(t + s_c, x_out, g_tmp);
    if !modes_past(ev, g_tmp, zeno, s) {
        return None;
    }
    let (saved, new_modes) = (&mut s.modes, &s.new_modes);
    if !rhs_in_modes(sys, ev, t + s_c, x_out, &mut s.f1, saved, new_modes) {
        return None;
    }
    for i in 0..n {
        s.y[i] = 0.5 * s_c * (s.f1[i] - s.f0[i]);
    }
    if err_norm(&s.y, x, x_out, atol, rtol) > SURFACE_ERROR {
        return None;
    }
    let off = step_off(sys, ev, t + s_c, x_out, rtol, atol, g_tmp, zeno, s);
    Some((s_c, off))
}

/// The first crossing `s_c` on the Euler line `x + s f0` (`f0` in `s.f0`)
/// for `s` in `[0, s_max]` of a switching function that is not on hold
/// and is on the other side at `s_max` (located to
/// [`events::root_tolerance`]; 0 for a function exactly 0 now). On
/// return `s.new_modes[k]` is the side function `k` goes to (0: it does
/// not cross). `None` when none crosses.
fn first_crossing<S: OdeSystem + ?Sized>(
    sys: &mut S,
    ev: &Eval,
    t: f64,
    x: &[f64],
    s_max: f64,
    g: &[f64],
    g_tmp: &mut [f64],
    zeno: &Zeno,
    s: &mut Scratch,
) -> Option<f64> {
    let n = x.len();
    for i in 0..n {
        s.y[i] = x[i] + s_max * s.f0[i];
    }
    sys.switches(t + s_max, &s.y, g_tmp);
    for k in 0..g.len() {
        let mode = ev.modes[k];
        s.new_modes[k] = if !zeno.is_held(k) && mode != 0 && events::crossed(mode, g_tmp[k]) {
            events::sign(g_tmp[k])
        } else {
            0
        };
    }
    let tol = events::root_tolerance(t, t + s_max);
    let mut s_c = f64::INFINITY;
    for k in 0..g.len() {
        if s.new_modes[k] == 0 {
            continue;
        }
        let m = ev.modes[k] as f64;
        let phi_a = m * g[k];
        if phi_a == 0.0 {
            // Already on the switching surface, and leaving it.
            s_c = 0.0;
            continue;
        }
        if phi_a.is_nan() || phi_a < 0.0 {
            continue;
        }
        sys.switches(t + s_max, &s.y, g_tmp);
        let phi_b = m * g_tmp[k];
        let f0 = &s.f0;
        let y = &mut s.y;
        let g_probe = &mut *g_tmp;
        let tau = events::locate(
            |tau| {
                for i in 0..n {
                    y[i] = x[i] + tau * f0[i];
                }
                sys.switches(t + tau, y, g_probe);
                m * g_probe[k]
            },
            0.0,
            phi_a,
            s_max,
            phi_b,
            tol,
        );
        s_c = s_c.min(tau);
        for i in 0..n {
            s.y[i] = x[i] + s_max * s.f0[i];
        }
    }
    if s_c.is_nan() || s_c < 0.0 || s_c.is_infinite() {
        return None;
    }
    Some(s_c)
}

/// The modes past the crossing, from the switching functions `g` at the
/// crossing point: the side there, or, for a function exactly 0 there, the
/// side it goes to (`s.new_modes`, which then holds the modes past it).
/// `false` when no mode changes.
fn modes_past(ev: &Eval, g: &[f64], zeno: &Zeno, s: &mut Scratch) -> bool {
    let mut changed = false;
    for k in 0..g.len() {
        let mode = ev.modes[k];
        let new = if zeno.is_held(k) {
            mode
        } else if mode != 0 && events::crossed(mode, g[k]) {
            events::sign(g[k])
        } else if g[k] == 0.0 && s.new_modes[k] != 0 {
            s.new_modes[k]
        } else {
            mode
        };
        changed |= new != mode;
        s.new_modes[k] = new;
    }
    changed
}

/// The field at `(t, y)` in the modes `modes` (into `out`), the modes of
/// `ev` as they were on return (`saved` their scratch copy). `false` when
/// it is not finite.
fn rhs_in_modes<S: OdeSystem + ?Sized>(
    sys: &mut S,
    ev: &mut Eval,
    t: f64,
    y: &[f64],
    out: &mut [f64],
    saved: &mut [i8],
    modes: &[i8],
) -> bool {
    saved.copy_from_slice(&ev.modes);
    ev.modes.copy_from_slice(modes);
    ev.recount();
    let finite = ev.rhs(sys, t, y, out).is_ok();
    ev.modes.copy_from_slice(saved);
    ev.recount();
    finite
}

/// After [`surface_restart`] put the state `x_out` at `t_c` and found the
/// new modes (`s.new_modes`, the field there in them in `s.f1`, the
/// switching functions in `g`): if a function is exactly `0` there, the
/// state is moved off its surface along `s.f1` by [`SURFACE_ERROR`] of the
/// tolerance, onto the side of its new mode, so that no method starts on the
/// surface itself, where a law of the new mode may have an infinite slope
/// (`sqrt(e)` at `e = 0`) and the Newton iteration of the implicit methods
/// fails at every step size. Gives the time moved (`0`: the state stays, as
/// when the move does not reach that side, changes another function's side
/// or its field is not finite); on a move `x_out`, `g` and `s.f1` are at the
/// new point, and `s.x_c` keeps the point on the surface.
fn step_off<S: OdeSystem + ?Sized>(
    sys: &mut S,
    ev: &mut Eval,
    t_c: f64,
    x_out: &mut [f64],
    rtol: f64,
    atol: &[f64],
    g: &mut [f64],
    zeno: &Zeno,
    s: &mut Scratch,
) -> f64 {
    // A borrow of the field alone: emitted code is edition 2015, whose
    // closures capture all of `s`.
    let new_modes = &s.new_modes;
    let on_surface = |k: usize| !zeno.is_held(k) && new_modes[k] != 0 && g[k] == 0.0;
    if !(0..g.len()).any(on_surface) {
        return 0.0;
    }
    let n = x_out.len();
    let mut rate = 0.0f64;
    for i in 0..n {
        rate = rate.max(s.f1[i].abs() / (atol[i] + rtol * x_out[i].abs()));
    }
    let d = SURFACE_ERROR / rate;
    if !d.is_finite() || d <= 0.0 {
        return 0.0;
    }
    for i in 0..n {
        s.x_c[i] = x_out[i];
        s.y[i] = x_out[i] + d * s.f1[i];
    }
    sys.switches(t_c + d, &s.y, &mut s.g_off);
    let lands = (0..g.len()).all(|k| {
        let mode = s.new_modes[k];
        if on_surface(k) {
            events::sign(s.g_off[k]) == mode
        } else {
            zeno.is_held(k) || mode == 0 || !events::crossed(mode, s.g_off[k])
        }
    });
    if !lands {
        return 0.0;
    }
    let (saved, new_modes) = (&mut s.modes, &s.new_modes);
    if !rhs_in_modes(sys, ev, t_c + d, &s.y, &mut s.f_off, saved, new_modes) {
        return 0.0;
    }
    x_out.copy_from_slice(&s.y);
    g.copy_from_slice(&s.g_off);
    d
}
