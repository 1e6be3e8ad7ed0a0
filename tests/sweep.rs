//! Parameter sweeps: the spec syntax, the relief valve's pressure against
//! the poppet presetting (Figs. 13-14 of Gad 2013), independence from the
//! number of threads, and the `bgc sweep` command.

use bgc::sim::run::{self, Overrides, SetValue};
use bgc::sim::sweep::{points, run_sweep, SweepAxis};
use std::process::Command;

#[test]
fn sweep_specs() {
    let a = SweepAxis::parse("yo=0..0.005/5").unwrap();
    assert_eq!(a.name, "yo");
    assert_eq!(a.values, [0.0, 0.00125, 0.0025, 0.00375, 0.005]);
    let a = SweepAxis::parse(" k = 1, 2.5 ,1e3").unwrap();
    assert_eq!((a.name.as_str(), a.values), ("k", vec![1.0, 2.5, 1e3]));
    assert_eq!(SweepAxis::parse("x=3..3/1").unwrap().values, [3.0]);
    // The last value is exactly STOP, whatever the rounding of the steps.
    assert_eq!(
        *SweepAxis::parse("x=0..0.3/7")
            .unwrap()
            .values
            .last()
            .unwrap(),
        0.3
    );
    for bad in [
        "yo",
        "=1,2",
        "yo=0..1",
        "yo=0..1/2/3",
        "yo=0..1/2.5",
        "yo=0..1/0",
        "yo=0..1/1",
        "yo=a,b",
        "yo=1,,2",
        "yo=0..inf/3",
        // The colon form of earlier versions reads like MATLAB's
        // start:step:stop; it is refused, whatever its parts.
        "yo=0:0.005:5",
        "yo=0:1",
    ] {
        assert!(SweepAxis::parse(bad).is_err(), "{bad} is refused");
    }
    let grid = points(&[
        SweepAxis::parse("a=1,2").unwrap(),
        SweepAxis::parse("b=10,20,30").unwrap(),
    ]);
    assert_eq!(grid.len(), 6);
    assert_eq!(grid[0], [1.0, 10.0]);
    assert_eq!(grid[1], [1.0, 20.0]);
    assert_eq!(grid[5], [2.0, 30.0]);
}

fn relief_valve() -> bgc::Model {
    let path = format!("{}/models/relief_valve.bg", env!("CARGO_MANIFEST_DIR"));
    bgc::Model::from_file(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn relief_valve_pressures_rise_with_the_presetting() {
    let model = relief_valve();
    let eqs = model.equations();
    // yo is written in mm, so the swept values are millimetres.
    let axes = [SweepAxis::parse("yo=0..5/5").unwrap()];
    let base = Overrides::default();
    let results = run_sweep(eqs, &base, &axes, 2, &|_| {}).unwrap();
    assert_eq!(results.len(), 5);
    let (names, _) = eqs.columns();
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    let (p, p1, p2) = (col("P"), col("P1"), col("P2"));
    let finals: Vec<&Vec<f64>> = results
        .iter()
        .map(|r| {
            assert!(r.error.is_none(), "{:?}", r.error);
            assert_eq!(r.trajectory.times.len(), 15001);
            r.trajectory.rows.last().unwrap()
        })
        .collect();
    for w in finals.windows(2) {
        assert!(w[1][p] > w[0][p], "P rises with yo");
        assert!(w[1][p1] > w[0][p1], "P1 rises with yo");
    }
    for f in &finals {
        assert!(f[p] > f[p1] && f[p1] > f[p2]);
    }
    // PARAMETERS.md D12: at yo = yo_max the valve relieves at about 215 bar
    // (the output P is in bar).
    let top = finals[4][p];
    assert!((200.0..230.0).contains(&top), "P(yo_max) = {top:e}");
    // The same runs on one thread, and one by one with --set, bit for bit.
    let serial = run_sweep(eqs, &base, &axes, 1, &|_| {}).unwrap();
    for (a, b) in results.iter().zip(&serial) {
        assert_eq!(a.trajectory, b.trajectory);
    }
    let single = Overrides {
        set: vec![SetValue::new("yo", 3.75)],
        ..Overrides::default()
    };
    let plan = run::plan(eqs, &single).unwrap();
    let mut rows = Vec::new();
    let (_, outcome) = run::simulate(eqs, &plan, &mut |_, v| {
        rows.push(v.to_vec());
        Ok(())
    });
    assert!(outcome.is_ok());
    assert_eq!(rows, results[3].trajectory.rows);
}

#[test]
fn an_unknown_swept_parameter_is_refused_before_running() {
    let model = relief_valve();
    let eqs = model.equations();
    let axes = [SweepAxis::parse("y0=0,1").unwrap()];
    let errors = run_sweep(eqs, &Overrides::default(), &axes, 2, &|_| {
        panic!("nothing runs")
    })
    .unwrap_err();
    assert_eq!(errors[0].code.as_str(), "E0043");
    assert!(errors[0].help.iter().any(|h| h.contains("`yo`")));
}

#[test]
fn sweep_command_writes_one_csv_and_a_plot() {
    let dir = std::env::temp_dir().join(format!("bgc-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, svg) = (dir.join("sweep.csv"), dir.join("sweep.svg"));
    let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args([
            "sweep",
            "models/rc_circuit.bg",
            "--param",
            "R=1,2",
            "--t-end",
            "1",
        ])
        .args([
            "--dt",
            "0.5",
            "-o",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let (names, rows) = bgc::sim::csv::read_csv(&text).unwrap();
    assert_eq!(&names[..2], ["R [ohm]", "t [s]"]);
    assert_eq!(rows.len(), 6);
    assert_eq!(rows[0][..2], [1.0, 0.0]);
    assert_eq!(rows[5][..2], [2.0, 1.0]);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("R = 1") && svg_text.contains("R = 2"));
    let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["sweep", "models/rc_circuit.bg", "--param", "R=0:1"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "a bad spec is a usage error");
    assert!(String::from_utf8_lossy(&out.stderr).contains("START..STOP/COUNT"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_too_large_to_hold_is_refused_before_running() {
    let model = relief_valve();
    let eqs = model.equations();
    // 15001 rows a point: 700 points exceed the ten million rows of a run.
    let axes = [SweepAxis::parse("yo=0..0.005/700").unwrap()];
    let errors = run_sweep(eqs, &Overrides::default(), &axes, 2, &|_| {
        panic!("nothing runs")
    })
    .unwrap_err();
    assert_eq!(errors[0].code.as_str(), "E0020");
}
