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
