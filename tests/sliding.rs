//! Outputs on a sliding surface (issue 11, "nothing silently wrong"): while
//! the solver holds a switching function on its surface and follows
//! Filippov's sliding motion, a row reads the switched law as the same
//! Filippov combination of its two sides, not the law at the sign of a
//! round-off residue. Dry friction at rest reads the force that holds the
//! body (against the spring force), a relay that slides carries the
//! equivalent flow (against the analytic solution). The emitted program's
//! CSV for the friction model is compared with `bgc sim`'s in
//! `tests/codegen.rs` (`tests/codegen/models/stick.bg`).

#[path = "robust/family.rs"]
mod family;

use bgc::sim::run::Overrides;
use family::*;

/// `tests/codegen/models/stick.bg` with the spring force as an output too.
fn stick() -> String {
    let path = format!(
        "{}/tests/codegen/models/stick.bg",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).expect("model file");
    text.replace(
        "output F = friction.F [N]",
        "output F = friction.F [N]\noutput Fs = spring.F [N]",
    )
}

/// A body on a spring (k = 100 N/m) released from 2 cm with Coulomb friction
/// `F = Fc sign(v)`, `Fc = 1.5 N`: it slides to `x = 1 cm` (at `t = pi/10`)
/// and sticks there, the spring pulling with 1 N, less than `Fc`. While it
/// is stuck the friction force is the one that holds it, `-k x` (1 N, not
/// the law's 1.5 N at the sign of a velocity of `1e-12`).
#[test]
fn dry_friction_at_rest_reads_the_force_that_holds_the_body() {
    let m = load_source(&stick());
    let (_, rows) = simulate(&m, &Overrides::default());
    let rows = rows.expect("the default run succeeds");
    let (fc, k) = (1.5, 100.0);
    let mut stuck = 0;
    for (t, v) in &rows {
        let (x, vel, f, fs) = (v[0], v[1], v[2], v[3]);
        assert!((fs - k * x).abs() <= 1e-9, "t = {t}: spring force {fs}");
        if *t > 0.0 && *t < 0.3 {
            // Sliding towards the rest point: the full friction force.
            assert!(vel < 0.0 && f == -fc, "t = {t}: v = {vel}, F = {f}");
        }
        if *t >= 0.33 {
            stuck += 1;
            assert!((x - 0.01).abs() <= 1e-6, "t = {t}: x = {x}");
            assert!(vel.abs() <= 1e-9, "t = {t}: v = {vel}");
            assert!(
                (f + fs).abs() <= 1e-6 * fc,
                "t = {t}: friction {f} N against a spring force {fs} N"
            );
        }
    }
    assert!(stuck > 800, "{stuck} rows at rest");
}

/// The stuck body stays held for its 1.7 s at rest: a hold placed on
/// chattering that ends while the function still slides is renewed, not
/// released into a chatter of about 21 events until the next hold (852
/// holds and 17,893 events before; one hold and 22 events now).
#[test]
fn a_body_at_rest_is_held_once_not_at_every_hold_end() {
    let (report, rows) = simulate(&load_source(&stick()), &Overrides::default());
    assert!(rows.is_ok(), "the default run succeeds");
    let stats = &report.stats;
    assert_eq!(stats.zeno_holds, 1, "one hold for the whole stick");
    assert!(stats.events <= 40, "{} events", stats.events);
}

/// A body on a spring (k = 100 N/m) released from 10 cm against Coulomb
/// friction `Fc`: it swings about `+-Fc/k`, losing `4 Fc/k` of amplitude
/// per cycle, and sticks where the spring force is below `Fc`. For `Fc`
/// near 2 N it comes to rest after two half cycles at 2 cm, where the
/// spring pulls with 2 N: it sticks only just (2.001 N) or exactly at its
/// breakaway force (2 N), or it slides one more half cycle and sticks with
/// 0.2% to spare (1.99 N). Near breakaway the velocity chattered across
/// zero at steps of 2e-10 s, one event per step, too slowly for the
/// time window of the Zeno guard: `Fc = 2.001` stopped at the step limit
/// (5 million) at t = 0.63 after 28 s, and `Fc = 2` took 3.7 million
/// events. Each run now holds the stick once, and follows the exact
/// piecewise solution within 1e-5 of its range.
#[test]
fn a_body_that_sticks_at_its_breakaway_force_is_held_not_chattered() {
    let (m, k, x0) = (1.0f64, 100.0f64, 0.1f64);
    let w = (k / m).sqrt();
    for fc in [1.99, 1.999999, 2.0, 2.000001, 2.001, 2.1] {
        let source = format!(
            "model stick_slip
import std.mechanics
1 v
Mass body(m = {m})
Spring spring(k = {k}, x0 = {x0})
CoulombFriction fr(Fc = {fc})
bond 1: v -> body.p
bond 2: v -> spring.p
bond 3: v -> fr.p
output x = spring.x [m]
output vel = body.v [m/s]
sim {{ t_end = 3; dt = 1e-3 }}
"
        );
        let (report, rows) = simulate(&load_source(&source), &Overrides::default());
        let rows = rows.unwrap_or_else(|e| panic!("Fc = {fc}: {e}"));
        assert!(
            report.stats.zeno_holds <= 2,
            "Fc = {fc}: {:?}",
            report.stats
        );
        assert!(report.stats.events <= 60, "Fc = {fc}: {:?}", report.stats);
        for (t, v) in &rows {
            let (x, vel) = coulomb_exact(*t, x0, fc / k, w);
            assert!(
                (v[0] - x).abs() <= 1e-5 * x0,
                "Fc = {fc}, t = {t}: x = {}, not {x}",
                v[0]
            );
            assert!(
                (v[1] - vel).abs() <= 1e-5 * x0 * w,
                "Fc = {fc}, t = {t}: v = {}, not {vel}",
                v[1]
            );
        }
    }
}

/// The exact motion of a unit mass on a spring of natural frequency `w`,
/// released from `x0` at rest against dry friction of `d` = Fc/k: half
/// cycles of period `pi/w` about `+-d` (the centre on the side the body
/// starts from), until a half cycle ends within `d` of the origin.
fn coulomb_exact(t: f64, x0: f64, d: f64, w: f64) -> (f64, f64) {
    let half = std::f64::consts::PI / w;
    let (mut x, mut t) = (x0, t);
    loop {
        if x.abs() <= d {
            return (x, 0.0);
        }
        let c = d * x.signum();
        if t <= half {
            return (c + (x - c) * (w * t).cos(), -(x - c) * w * (w * t).sin());
        }
        t -= half;
        x = 2.0 * c - x;
    }
}

/// The relay of the robust family (`f = Imax sign(e)` between two
/// capacitors fed by `F0 sin(w t)`) slides from the start: its flow is the
/// equivalent flow `C2/(C1 + C2) F0 sin(w t)` (the rate of `q2` of
/// [`relay_exact`]), not `+-Imax`.
#[test]
fn a_sliding_relay_carries_the_equivalent_flow() {
    let m =
        load_source(&RELAY.replace("output q2 = c2.q", "output q2 = c2.q\noutput fr = relay.f"));
    let (report, rows) = simulate(&m, &Overrides::default());
    let rows = rows.expect("the default run succeeds");
    assert!(
        report.stats.zeno_holds > 0,
        "the relay is held on its surface"
    );
    assert_eq!(rows.len(), 1001);
    for (t, v) in &rows[1..] {
        let want = 0.75 * (10.0 * t).sin();
        assert!(
            (v[1] - want).abs() <= 1e-6,
            "t = {t}: relay flow {}, not {want}",
            v[1]
        );
        assert!(
            (v[0] - relay_exact(*t)).abs() <= 1e-6,
            "t = {t}: q2 = {}",
            v[0]
        );
    }
}
