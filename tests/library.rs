//! The standard library (`lib/std/*.bg`, documented in `docs/library.md`):
//! every part in a small circuit whose answer is known independently, an
//! analytic solution or a root found here by bisection, simulated through
//! the library's run API with tight tolerances.

use bgc::runtime::solver::Method;
use bgc::sim::run::{Given, Overrides};

struct Run {
    names: Vec<String>,
    rows: Vec<(f64, Vec<f64>)>,
}

impl Run {
    fn column(&self, name: &str) -> Vec<(f64, f64)> {
        let i = self
            .names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.names));
        self.rows.iter().map(|(t, v)| (*t, v[i])).collect()
    }

    fn last(&self, name: &str) -> f64 {
        self.column(name).last().expect("rows").1
    }
}

/// Checks and simulates a model up to `t_end`, with tight tolerances.
fn simulate(source: &str, t_end: f64) -> Run {
    let model = bgc::Model::from_source(source).unwrap_or_else(|e| panic!("{source}\n{e}"));
    let warnings = model.warnings();
    assert!(warnings.is_empty(), "{source}\n{warnings:#?}");
    let overrides = Overrides {
        given: Given {
            t_end: Some(t_end),
            dt: Some(t_end / 200.0),
            rtol: Some(1e-10),
            atol: Some(1e-12),
            ..Given::default()
        },
        method: Some(Method::Auto),
        ..Overrides::default()
    };
    let run = model
        .simulate(&overrides)
        .unwrap_or_else(|e| panic!("{source}\n{}", model.render_error(&e)));
    let trajectory = run.trajectory;
    Run {
        names: trajectory.names,
        rows: trajectory.times.into_iter().zip(trajectory.rows).collect(),
    }
}

/// `actual` within `rel` of `expected` (or `abs` of it near zero).
fn close(what: &str, actual: f64, expected: f64, rel: f64, abs: f64) {
    let tol = (rel * expected.abs()).max(abs);
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: {actual} differs from {expected} by {:e} (tolerance {tol:e})",
        (actual - expected).abs()
    );
}

/// Checks a column against a function of time at every row.
fn follows(run: &Run, column: &str, rel: f64, abs: f64, f: impl Fn(f64) -> f64) {
    for (t, v) in run.column(column) {
        close(&format!("{column} at t = {t}"), v, f(t), rel, abs);
    }
}

/// The root of an increasing function on [lo, hi], by bisection.
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    assert!(f(lo) < 0.0 && f(hi) > 0.0, "the root is not bracketed");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

const RHO: f64 = 870.0;

/// A pump of flow `q` into a chamber drained by `part` (ports a, b) to a
/// tank: the model, whose output `P` settles where the part passes `q`.
fn drained(q: f64, part: &str) -> String {
    format!(
        "model drained
import std.hydraulics
Pump pump(Q = {q})
0 P
Chamber line(V0 = 1e-4, B = 1e9)
{part}
Tank tank
bond 1: pump.p -> P
bond 2: P -> line.p
bond 3: P -> part.a
bond 4: part.b -> tank.p
output P = line.P [Pa]
output Q = part.Q [m^3/s]
"
    )
}

#[test]
fn pump_fills_a_rigid_chamber_linearly() {
    // dP/dt = B Q / V0.
    let run = simulate(
        "model fill
import std.hydraulics
Pump pump(Q = 1e-5)
Chamber c(V0 = 1e-3, B = 1.2e9, P0 = 1e5)
bond 1: pump.p -> c.p
output P = c.P
output delivery = pump.P
",
        0.5,
    );
    follows(&run, "P", 1e-9, 1e-6, |t| 1e5 + 1.2e9 * 1e-5 * t / 1e-3);
    follows(&run, "delivery", 1e-9, 1e-6, |t| {
        1e5 + 1.2e9 * 1e-5 * t / 1e-3
    });
}

#[test]
fn a_pump_and_a_tank_may_vary_in_time() {
    // A pump switched on at 0.2 s fills the chamber from then on; a tank
    // whose pressure rises linearly takes the flow at that pressure.
    let run = simulate(
        "model started
import std.hydraulics
Pump pump(Q = 1e-5*step(0.2))
Chamber c(V0 = 1e-3, B = 1.2e9)
bond 1: pump.p -> c.p
output P = c.P
",
        0.5,
    );
    follows(&run, "P", 1e-9, 1e-6, |t| {
        1.2e9 * 1e-5 * (t - 0.2).max(0.0) / 1e-3
    });
    let run = simulate(
        "model rising
import std.hydraulics
param rate = 1e5 [Pa/s]
Pump pump(Q = 2e-4)
Tank tank(Pt = rate*t)
bond 1: pump.p -> tank.p
output P = pump.P
",
        1.0,
    );
    follows(&run, "P", 1e-12, 1e-9, |t| 1e5 * t);
}

#[test]
fn chamber_with_a_moving_wall() {
    // V = V0 + A v t: P = B Q/(A v) ln(1 + A v t / V0).
    let (q, b, v0, a, v) = (1e-5, 1e9, 1e-4, 1e-3, 0.01);
    let run = simulate(
        &format!(
            "model moving_wall
import std.hydraulics
param v = {v} [m/s] \"speed of the wall\"
Pump pump(Q = {q})
Chamber c(V0 = {v0}, B = {b}, A = {a}, x = v*t)
bond 1: pump.p -> c.p
output P = c.P
"
        ),
        1.0,
    );
    follows(&run, "P", 1e-8, 1e-3, |t| {
        b * q / (a * v) * (1.0 + a * v * t / v0).ln()
    });
}

#[test]
fn tank_takes_any_flow_at_its_pressure() {
    let run = simulate(
        "model tank
import std.hydraulics
Pump pump(Q = 2e-4)
Tank tank(Pt = 3e5)
bond 1: pump.p -> tank.p
output Q = tank.Q
output P = pump.P
",
        1.0,
    );
    follows(&run, "Q", 1e-12, 1e-15, |_| 2e-4);
    follows(&run, "P", 1e-12, 1e-9, |_| 3e5);
}

#[test]
fn orifice_holds_the_square_root_law() {
    // Q = Cd A sqrt(2 P / rho) at rest.
    let (q, cd, a) = (1e-4, 0.61, 5e-6);
    let run = simulate(&drained(q, &format!("Orifice part(A = {a})")), 0.5);
    let expected = RHO / 2.0 * (q / (cd * a)).powi(2);
    close("P", run.last("P"), expected, 1e-6, 0.0);
    close("Q", run.last("Q"), q, 1e-6, 0.0);
}

#[test]
fn smooth_orifice_holds_the_regularised_law() {
    // Q = Cd A sqrt(2/rho) P/(P^2 + dp_tr^2)^(1/4), solved for P.
    let (q, cd, a, dp_tr) = (2e-6, 0.61, 1e-6, 1e5);
    let run = simulate(
        &drained(q, &format!("SmoothOrifice part(A = {a}, dp_tr = {dp_tr})")),
        0.5,
    );
    let law = |p: f64| cd * a * (2.0 / RHO).sqrt() * p / (p * p + dp_tr * dp_tr).powf(0.25);
    let expected = bisect(0.0, 1e8, |p| law(p) - q);
    close("P", run.last("P"), expected, 1e-6, 0.0);
    // Far from the transition it is the raw law.
    let raw = RHO / 2.0 * (q / (cd * a)).powi(2);
    assert!(
        (expected - raw).abs() > 1e-3 * raw,
        "the test is near the transition"
    );
}

#[test]
fn laminar_restriction_charges_like_an_rc() {
    // R = 128 mu L / (pi d^4); P = Q R (1 - exp(-t/(R C))), C = V0/B.
    let (q, d, l, mu): (f64, f64, f64, f64) = (1e-5, 2e-3, 0.5, 0.03);
    let r = 128.0 * mu * l / (std::f64::consts::PI * d.powi(4));
    let c = 1e-4 / 1e9;
    let run = simulate(
        &drained(
            q,
            &format!("LaminarRestriction part(d = {d}, L = {l}, mu = {mu})"),
        ),
        5.0 * r * c,
    );
    follows(&run, "P", 1e-7, 1e-3, |t| {
        q * r * (1.0 - (-t / (r * c)).exp())
    });
}

#[test]
fn leakage_is_linear() {
    let (q, k) = (1e-6, 1e-12);
    // Time constant C/k = 0.1 s: settled after 30.
    let run = simulate(&drained(q, &format!("Leakage part(k = {k})")), 3.0);
    close("P", run.last("P"), q / k, 1e-6, 0.0);
}

#[test]
fn metering_port_opens_past_its_overlap() {
    let (q, w, x0, x, cd) = (1e-4, 0.05, 1e-4, 3e-4, 0.61);
    let run = simulate(
        &drained(
            q,
            &format!("MeteringPort part(w = {w}, x0 = {x0}, x = {x})"),
        ),
        0.5,
    );
    let area = w * (x - x0);
    close(
        "P",
        run.last("P"),
        RHO / 2.0 * (q / (cd * area)).powi(2),
        1e-6,
        0.0,
    );
}

#[test]
fn poppet_seat_has_the_conical_area() {
    let (q, d, y, cd) = (1e-4, 6e-3, 2e-4, 0.61);
    let beta = std::f64::consts::FRAC_PI_4;
    let run = simulate(
        &drained(q, &format!("PoppetSeat part(d = {d}, y = {y})")),
        0.5,
    );
    let pi = std::f64::consts::PI;
    let area = pi * d * beta.sin() * y - pi * beta.sin().powi(2) * beta.cos() * y * y;
    close(
        "P",
        run.last("P"),
        RHO / 2.0 * (q / (cd * area)).powi(2),
        1e-6,
        0.0,
    );
}

#[test]
fn check_valve_opens_above_its_cracking_pressure() {
    let (q, a, pc, dp_open, cd) = (1e-4, 2e-5, 3e5, 1e6, 0.61);
    let run = simulate(
        &drained(
            q,
            &format!("CheckValve part(A = {a}, pc = {pc}, dp_open = {dp_open})"),
        ),
        0.5,
    );
    let law = |p: f64| cd * a * ((p - pc) / dp_open).clamp(0.0, 1.0) * (2.0 * p / RHO).sqrt();
    let expected = bisect(pc, 1e8, |p| law(p) - q);
    close("P", run.last("P"), expected, 1e-6, 0.0);
}

#[test]
fn check_valve_blocks_the_reverse_flow() {
    // A charged chamber behind the valve, the tank before it: no flow back.
    let run = simulate(
        "model blocked
import std.hydraulics
Tank tank
0 T
Chamber c(V0 = 1e-4, B = 1e9, P0 = 5e6)
CheckValve valve(A = 1e-5)
bond 1: T -> tank.p
bond 2: T -> valve.a
bond 3: valve.b -> c.p
output P = c.P
output Q = valve.Q
",
        1.0,
    );
    follows(&run, "P", 1e-12, 1e-6, |_| 5e6);
    follows(&run, "Q", 0.0, 0.0, |_| 0.0);
}

#[test]
fn relief_valve_holds_its_pressure() {
    // At rest: (P - 0) Ap = F0 + k y, Q = Cd A(y) sqrt(2 P / rho), with
    // A(y) the poppet seat's area: solved for P by bisection.
    let (q, d, p_crack, k, cd) = (1e-4, 6e-3, 1e7, 2e4, 0.61);
    // (With a line of 0.1 L instead of 1 L this valve chatters: a limit
    // cycle of the poppet and the line's compliance, docs/library.md.)
    let run = simulate(
        &drained(q, &format!("ReliefValve part(p_crack = {p_crack})"))
            .replace("V0 = 1e-4", "V0 = 1e-3"),
        0.5,
    );
    let pi = std::f64::consts::PI;
    let beta = std::f64::consts::FRAC_PI_4;
    let ap = pi * d * d / 4.0;
    let flow = |p: f64| {
        let y: f64 = ((p - p_crack) * ap / k).max(0.0);
        let area = pi * d * beta.sin() * y - pi * beta.sin().powi(2) * beta.cos() * y * y;
        cd * area * (2.0 * p / RHO).sqrt()
    };
    let expected = bisect(p_crack, 1.1 * p_crack, |p| flow(p) - q);
    close("P", run.last("P"), expected, 1e-7, 0.0);
    assert!(expected > p_crack && expected < 1.02 * p_crack);
}

#[test]
fn relief_valve_starts_at_rest_on_its_seat() {
    // No flow, no pressure: the seat holds the preload and the spring
    // ((k + k_seat) y = -F0), so nothing moves. A poppet started off that
    // balance would knock on its seat and push oil into the line.
    let run = simulate(
        "model idle
import std.hydraulics
0 P
Chamber line(V0 = 1e-5, B = 1.5e9)
ReliefValve relief(p_crack = 2e7)
Tank tank
bond 1: P -> line.p
bond 2: P -> relief.a
bond 3: relief.b -> tank.p
init line.oil.e = 0 nominal 2e7
output P = line.P [Pa]
output y = relief.y [m]
",
        0.1,
    );
    let (d, p_crack, k, k_seat) = (6e-3, 2e7, 2e4, 1e7);
    let f0 = p_crack * std::f64::consts::PI * d * d / 4.0;
    follows(&run, "P", 0.0, 1e-6, |_| 0.0);
    follows(&run, "y", 1e-12, 0.0, |_| -f0 / (k + k_seat));
}

// ---------------------------------------------------------------- mechanics

#[test]
fn mass_accelerates_under_a_force() {
    let run = simulate(
        "model push
import std.mechanics
1 v
Force push(F = 3)
Mass body(m = 2, v0 = 0.5)
bond 1: push.p -> v
bond 2: v -> body.p
output v = body.v
",
        2.0,
    );
    follows(&run, "v", 1e-10, 1e-12, |t| 0.5 + 1.5 * t);
}

#[test]
fn spring_and_mass_oscillate() {
    // x = x0 cos(w t), w = sqrt(k/m).
    let (k, m, x0): (f64, f64, f64) = (400.0, 1.0, 0.01);
    let w = (k / m).sqrt();
    let run = simulate(
        &format!(
            "model oscillator
import std.mechanics
1 v
Mass body(m = {m})
Spring spring(k = {k}, x0 = {x0})
bond 1: v -> body.p
bond 2: v -> spring.p
output x = spring.x
output F = spring.F
"
        ),
        1.0,
    );
    follows(&run, "x", 1e-6, 1e-9, |t| x0 * (w * t).cos());
    follows(&run, "F", 1e-6, 1e-7, |t| k * x0 * (w * t).cos());
}

#[test]
fn damper_brings_a_pushed_mass_to_its_terminal_velocity() {
    // v = F/c (1 - exp(-c t/m)).
    let (f, c, m) = (2.0, 4.0, 1.0);
    let run = simulate(
        &format!(
            "model terminal
import std.mechanics
1 v
Force push(F = {f})
Mass body(m = {m})
Damper damper(c = {c})
bond 1: push.p -> v
bond 2: v -> body.p
bond 3: v -> damper.p
output v = body.v
output F = damper.F
"
        ),
        3.0,
    );
    follows(&run, "v", 1e-8, 1e-10, |t| {
        f / c * (1.0 - (-c * t / m).exp())
    });
    follows(&run, "F", 1e-8, 1e-10, |t| f * (1.0 - (-c * t / m).exp()));
}

#[test]
fn position_integrates_the_velocity() {
    let run = simulate(
        "model travel
import std.mechanics
1 v
param a = 2 [m/s^2] \"acceleration of the drive\"
Velocity drive(v = a*t)
Position x(x0 = 1)
Damper load(c = 3)
bond 1: drive.p -> v
bond 2: v -> x.p
bond 3: v -> load.p
output x = x.x
output F = drive.F
",
        1.0,
    );
    follows(&run, "x", 1e-9, 1e-12, |t| 1.0 + t * t);
    // The sensor exerts no force: the drive pushes the damper alone.
    follows(&run, "F", 1e-9, 1e-12, |t| 6.0 * t);
}

#[test]
fn end_stop_holds_a_body_pushed_against_it() {
    // At rest: k1 x + ks (x - x_max) = F.
    let (f, k1, ks, x_max) = (50.0, 1e3, 1e5, 0.01);
    let run = simulate(
        &format!(
            "model stop
import std.mechanics
1 v
Force push(F = {f})
Mass body(m = 0.1)
Spring spring(k = {k1})
Damper damper(c = 20)
EndStop stop(k = {ks}, c = 10, x_max = {x_max}, x_min = -1, x = spring.x)
bond 1: push.p -> v
bond 2: v -> body.p
bond 3: v -> spring.p
bond 4: v -> damper.p
bond 5: v -> stop.p
output x = spring.x
output F = stop.F
"
        ),
        2.0,
    );
    let x = (f + ks * x_max) / (k1 + ks);
    close("x", run.last("x"), x, 1e-6, 0.0);
    close("F", run.last("F"), ks * (x - x_max), 1e-5, 0.0);
}

#[test]
fn coulomb_friction_opposes_the_sliding() {
    // v = (F - Fc) t / m once sliding.
    let run = simulate(
        "model slide
import std.mechanics
1 v
Force push(F = 5)
Mass body(m = 2)
CoulombFriction friction(Fc = 3)
bond 1: push.p -> v
bond 2: v -> body.p
bond 3: v -> friction.p
output v = body.v
",
        1.0,
    );
    follows(&run, "v", 1e-6, 1e-9, |t| t);
}

#[test]
fn stribeck_friction_follows_its_curve() {
    let (fc, fs, vs, v_eps) = (2.0, 5.0, 0.1, 1e-4);
    let run = simulate(
        &format!(
            "model curve
import std.mechanics
1 v
param a = 1 [m/s^2] \"acceleration of the drive\"
Velocity drive(v = a*t)
StribeckFriction friction(Fc = {fc}, Fs = {fs}, vs = {vs}, v_eps = {v_eps})
bond 1: drive.p -> v
bond 2: v -> friction.p
output F = friction.F
"
        ),
        0.5,
    );
    follows(&run, "F", 1e-12, 1e-12, |t| {
        (fc + (fs - fc) * (-(t / vs).powi(2)).exp()) * (t / v_eps).tanh()
    });
}

#[test]
fn spring_damper_couples_two_bodies() {
    // Two equal masses, a spring between them deflected x0: the deflection
    // oscillates at w = sqrt(2 k / m).
    let (k, m, x0): (f64, f64, f64) = (200.0, 0.5, 0.02);
    let w = (2.0 * k / m).sqrt();
    let run = simulate(
        &format!(
            "model pair
import std.mechanics
1 v1
1 v2
Mass left(m = {m})
Mass right(m = {m})
SpringDamper coupling(k = {k}, x0 = {x0})
bond 1: v1 -> left.p
bond 2: v2 -> right.p
bond 3: v1 -> coupling.a
bond 4: coupling.b -> v2
output x = coupling.x
output v1 = left.v
output v2 = right.v
"
        ),
        1.0,
    );
    follows(&run, "x", 1e-6, 1e-9, |t| x0 * (w * t).cos());
    // Momentum is conserved: the bodies move opposite.
    for ((_, a), (_, b)) in run.column("v1").iter().zip(run.column("v2")) {
        close("v1 + v2", a + b, 0.0, 0.0, 1e-9);
    }
}

#[test]
fn lever_scales_force_and_velocity() {
    // F at the short arm la, mass at the long arm lb: m dv_b/dt = (la/lb) F.
    let (f, la, lb, m) = (10.0, 0.1, 0.4, 2.0);
    let run = simulate(
        &format!(
            "model lever
import std.mechanics
1 va
1 vb
Force push(F = {f})
Lever lever(la = {la}, lb = {lb})
Mass body(m = {m})
bond 1: push.p -> va
bond 2: va -> lever.a
bond 3: lever.b -> vb
bond 4: vb -> body.p
output v = body.v
"
        ),
        1.0,
    );
    follows(&run, "v", 1e-10, 1e-12, |t| la / lb * f * t / m);
}

// ---------------------------------------------------------------- electrical

#[test]
fn rc_charges_exponentially() {
    let (v, r, c) = (12.0, 1e3, 1e-4);
    let run = simulate(
        &format!(
            "model rc
import std.electrical
1 loop
VoltageSource battery(V = {v})
Resistor r(R = {r})
Capacitor c(C = {c})
bond 1: battery.p -> loop
bond 2: loop -> r.p
bond 3: loop -> c.p
output v = c.v
output i = r.i
"
        ),
        0.5,
    );
    let tau = r * c;
    follows(&run, "v", 1e-8, 1e-10, |t| v * (1.0 - (-t / tau).exp()));
    follows(&run, "i", 1e-7, 1e-12, |t| v / r * (-t / tau).exp());
}

#[test]
fn rl_current_rises_exponentially() {
    let (v, r, l) = (5.0, 10.0, 0.2);
    let run = simulate(
        &format!(
            "model rl
import std.electrical
1 loop
VoltageSource battery(V = {v})
Resistor r(R = {r})
Inductor l(L = {l})
bond 1: battery.p -> loop
bond 2: loop -> r.p
bond 3: loop -> l.p
output i = l.i
"
        ),
        0.1,
    );
    follows(&run, "i", 1e-8, 1e-10, |t| {
        v / r * (1.0 - (-r * t / l).exp())
    });
}

#[test]
fn current_source_charges_a_capacitor_linearly() {
    let run = simulate(
        "model ramp
import std.electrical
0 node
CurrentSource source(I = 2e-3)
Capacitor c(C = 1e-3, v0 = 1)
bond 1: source.p -> node
bond 2: node -> c.p
output v = c.v
output across = source.v
",
        1.0,
    );
    follows(&run, "v", 1e-10, 1e-12, |t| 1.0 + 2.0 * t);
    follows(&run, "across", 1e-10, 1e-12, |t| 1.0 + 2.0 * t);
}

#[test]
fn dc_motor_reaches_its_no_load_speed() {
    // w = K V / (R b + K^2), i = b V / (R b + K^2).
    let (v, r, l, k, j, b) = (12.0, 1.0, 1e-3, 0.05, 1e-4, 1e-5);
    let run = simulate(
        &format!(
            "model motor
import std.electrical
import std.rotation
VoltageSource battery(V = {v})
DCMotor motor(R = {r}, L = {l}, K = {k}, J = {j}, b = {b})
RotaryDamper load(c = 0)
bond 1: battery.p -> motor.a
bond 2: motor.shaft -> load.p
output w = motor.speed
output i = motor.current
"
        ),
        1.0,
    );
    close("w", run.last("w"), k * v / (r * b + k * k), 1e-6, 0.0);
    close("i", run.last("i"), b * v / (r * b + k * k), 1e-5, 0.0);
}

// ---------------------------------------------------------------- rotation

#[test]
fn torque_spins_an_inertia() {
    let run = simulate(
        "model spin
import std.rotation
1 w
Torque drive(T = 0.3)
Inertia wheel(J = 0.1, w0 = 2)
bond 1: drive.p -> w
bond 2: w -> wheel.p
output w = wheel.w
",
        1.0,
    );
    follows(&run, "w", 1e-10, 1e-12, |t| 2.0 + 3.0 * t);
}

#[test]
fn gear_divides_the_torque_and_multiplies_the_speed() {
    // w_b = ratio w_a, T_b = T_a / ratio: J dw_b/dt = T / ratio.
    let (t_in, ratio, j) = (2.0, 4.0, 0.5);
    let run = simulate(
        &format!(
            "model gear
import std.rotation
1 wa
1 wb
Torque drive(T = {t_in})
Gear gear(ratio = {ratio})
Inertia wheel(J = {j})
bond 1: drive.p -> wa
bond 2: wa -> gear.a
bond 3: gear.b -> wb
bond 4: wb -> wheel.p
output w = wheel.w
"
        ),
        1.0,
    );
    follows(&run, "w", 1e-10, 1e-12, |t| t_in / ratio * t / j);
}

#[test]
fn torsion_spring_and_inertia_oscillate() {
    let (k, j, theta0): (f64, f64, f64) = (50.0, 0.02, 0.1);
    let w = (k / j).sqrt();
    let run = simulate(
        &format!(
            "model torsion
import std.rotation
1 w
Inertia wheel(J = {j})
TorsionSpring shaft(k = {k}, theta0 = {theta0})
bond 1: w -> wheel.p
bond 2: w -> shaft.p
output theta = shaft.theta
"
        ),
        0.5,
    );
    follows(&run, "theta", 1e-6, 1e-9, |t| theta0 * (w * t).cos());
}

#[test]
fn rotary_damper_limits_the_speed() {
    let (torque, c, j) = (1.0, 0.5, 0.2);
    let run = simulate(
        &format!(
            "model drag
import std.rotation
1 w
Torque drive(T = {torque})
Inertia wheel(J = {j})
RotaryDamper drag(c = {c})
bond 1: drive.p -> w
bond 2: w -> wheel.p
bond 3: w -> drag.p
output w = wheel.w
output T = drag.T
"
        ),
        3.0,
    );
    follows(&run, "w", 1e-8, 1e-10, |t| {
        torque / c * (1.0 - (-c * t / j).exp())
    });
    follows(&run, "T", 1e-8, 1e-10, |t| {
        torque * (1.0 - (-c * t / j).exp())
    });
}

#[test]
fn speed_source_drives_a_damper() {
    let run = simulate(
        "model driven
import std.rotation
1 w
Speed drive(w = 3)
RotaryDamper drag(c = 0.25)
bond 1: drive.p -> w
bond 2: w -> drag.p
output T = drive.T
",
        1.0,
    );
    follows(&run, "T", 1e-12, 1e-12, |_| 0.75);
}

#[test]
fn every_part_is_tested() {
    // Each submodel of the library appears in a model of this file.
    let this = include_str!("library.rs");
    for (module, text) in bgc::elaborate::library::MODULES {
        for line in text.lines() {
            let Some(rest) = line.strip_prefix("submodel ") else {
                continue;
            };
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            assert!(
                this.contains(&format!("{name} "))
                    && this.contains(&format!("import std.{module}")),
                "the part {name} of std.{module} has no test"
            );
        }
    }
}

#[test]
fn the_reference_documents_every_part_and_parameter() {
    let page = include_str!("../docs/library.md");
    for (module, text) in bgc::elaborate::library::MODULES {
        assert!(page.contains(&format!("## std.{module}")), "std.{module}");
        let mut part = String::new();
        for line in text.lines().map(str::trim) {
            if let Some(rest) = line.strip_prefix("submodel ") {
                part = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric())
                    .collect();
                assert!(page.contains(&format!("### {part}\n")), "the part {part}");
                continue;
            }
            for keyword in ["param ", "input "] {
                if let Some(rest) = line.strip_prefix(keyword) {
                    let name: String = rest
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    assert!(
                        page.contains(&format!("| `{name}` |")),
                        "the {keyword}{name} of {part}"
                    );
                }
            }
        }
    }
}

#[test]
fn rigidly_coupled_parts_share_a_state() {
    // Two masses on one velocity: derivative causality for the second
    // (W0001), whose default start value is dropped, not an error.
    let derived = bgc::derive(
        "model pair
import std.mechanics
1 v
Force push(F = 6)
Mass first(m = 1)
Mass second(m = 2)
bond 1: push.p -> v
bond 2: v -> first.p
bond 3: v -> second.p
output v = first.v
",
    );
    let codes: Vec<&str> = derived
        .checked
        .diagnostics
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(codes, ["W0001"]);
    let eqs = derived.equations.expect("equations");
    assert_eq!(eqs.n_states(), 1);
}

#[test]
fn cylinder_with_a_locked_rod_is_a_chamber() {
    // The rod held still: dP/dt = B Q / V0, and the force is A P.
    let (q, a, v0, b) = (1e-5, 1.2e-3, 2e-4, 1.2e9);
    let run = simulate(
        &format!(
            "model locked
import std.hydraulics
Pump pump(Q = {q})
Cylinder cylinder(A = {a}, V0 = {v0}, B = {b}, x = 0)
1 rod
Sf hold = 0 \"holds the rod still\"
bond 1: pump.p -> cylinder.p
bond 2: cylinder.rod -> rod
bond 3: rod -> hold
output P = cylinder.P
output F = cylinder.F
"
        ),
        0.2,
    );
    follows(&run, "P", 1e-9, 1e-6, |t| b * q * t / v0);
    follows(&run, "F", 1e-9, 1e-8, |t| a * b * q * t / v0);
}

#[test]
fn cylinder_extends_against_a_spring() {
    // A leak to tank in parallel: at rest P = Q/k_leak, and the spring
    // holds the rod where k x = A P.
    let (q, kl, a, k) = (1e-5, 2e-12, 1.2e-3, 2e5);
    let run = simulate(
        &format!(
            "model press
import std.hydraulics
import std.mechanics
Pump pump(Q = {q})
0 P
Cylinder cylinder(A = {a}, V0 = 1e-4, x = spring.x)
Leakage leak(k = {kl})
Tank tank
1 v
Mass rod(m = 1)
Spring spring(k = {k})
Damper friction(c = 5e3)
bond 1: pump.p -> P
bond 2: P -> cylinder.p
bond 3: P -> leak.a
bond 4: leak.b -> tank.p
bond 5: cylinder.rod -> v
bond 6: v -> rod.p
bond 7: v -> spring.p
bond 8: v -> friction.p
output P = cylinder.P
output x = spring.x
"
        ),
        200.0,
    );
    close("P", run.last("P"), q / kl, 1e-6, 0.0);
    close("x", run.last("x"), a * q / kl / k, 1e-6, 0.0);
}
