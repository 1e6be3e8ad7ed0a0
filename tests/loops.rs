//! Algebraic loops through steep laws: a Shockley diode and a switch that
//! meet at a node with no storage (`tests/loops/buck.bg`, a buck converter).
//! When the switch opens, the node's voltage must jump from the supply to a
//! diode drop below ground; from that far guess the damped Newton of the
//! loop overflowed `exp` at every trial point and the run stopped (E0040 at
//! t = 1e-5). Now it halves further while a trial is not finite and goes on
//! while the residual falls. The oracle: at every row, the node's current
//! balance (Kirchhoff's law at the loop's node, with the laws as written)
//! holds to round-off, whichever side the switch is on.

use bgc::{Model, Overrides};

#[test]
fn a_diode_and_a_switch_in_a_loop_are_solved_at_every_row() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/loops/buck.bg");
    let model = Model::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    let run = model
        .simulate(&Overrides::default())
        .unwrap_or_else(|e| panic!("{e:?}"));
    let tr = &run.trajectory;
    assert_eq!(*tr.times.last().unwrap(), 5e-3, "the run reaches t_end");
    let col = |name: &str| tr.names.iter().position(|n| n == name).unwrap();
    let (il, vn) = (col("il"), col("vn"));
    let (vin, ws, th) = (
        24.0,
        2.0 * std::f64::consts::PI * 20e3,
        (std::f64::consts::PI * 0.4).cos(),
    );
    let (ron, roff, is, vt) = (0.05, 1e6, 1e-12, 25.85e-3);
    let (mut on, mut off) = (0, 0);
    for (t, row) in tr.times.iter().zip(&tr.rows) {
        let closed = (ws * t).cos() > th;
        // Rows at a switching instant may be on either side of it.
        if ((ws * t).cos() - th).abs() < 1e-6 {
            continue;
        }
        let rsw = if closed { ron } else { roff };
        let (e, i_coil) = (row[vn], row[il]);
        let switch = (vin - e) / rsw;
        let diode = -is * ((-e / vt).exp() - 1.0);
        let balance = switch - diode - i_coil;
        let scale = switch.abs() + diode.abs() + i_coil.abs();
        assert!(
            balance.abs() <= 1e-8 * scale.max(1e-6),
            "t = {t}: {switch} A in, {diode} A + {i_coil} A out"
        );
        if closed {
            on += 1;
        } else {
            off += 1;
        }
    }
    assert!(on > 100 && off > 100, "{on} rows closed, {off} open");
    // The output settles near the duty cycle's share of the supply, less
    // the diode's drop while the switch is open: 9.0 V.
    let last = tr.rows.last().unwrap()[col("vout")];
    assert!((8.5..9.6).contains(&last), "vout = {last} V");
}
