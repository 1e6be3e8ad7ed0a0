//! The `bgc sim` command as a user runs it: files written, exit codes,
//! `--stats`, and agreement of the CSV with the library's run.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bgc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("bgc runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bgc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn sim_writes_csv_plot_and_stats() {
    let csv = temp("rv.csv");
    let svg = temp("rv.svg");
    let png = temp("rv.png");
    let out = bgc(&[
        "sim",
        "models/relief_valve.bg",
        "-o",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--stats",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "the CSV went to the file");
    let stats = String::from_utf8_lossy(&out.stderr);
    for key in [
        "solver",
        "steps",
        "rhs evals",
        "jacobians",
        "LU",
        "wall time",
    ] {
        assert!(stats.contains(key), "--stats shows {key}:\n{stats}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let (names, rows) = bgc::sim::csv::read_csv(&text).unwrap();
    assert_eq!(
        names,
        ["t [s]", "P [bar]", "P1 [bar]", "P2 [bar]", "x [mm]", "y [mm]"]
    );
    assert_eq!(rows.len(), 15001, "t_end 1.5 s every 1e-4 s");
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows.last().unwrap()[0], 1.5);
    assert!(!text.contains("NaN") && !text.contains("inf"));
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") || svg_text.contains("<svg"));
    for label in [
        "P1",
        "P2",
        "pressure: P, P1, P2 [bar]",
        "length: x, y [mm]",
        "t [s]",
    ] {
        assert!(svg_text.contains(label), "the plot shows {label}");
    }
    let out = bgc(&[
        "sim",
        "models/rc_circuit.bg",
        "-o",
        "/dev/null",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn sim_csv_on_stdout_matches_the_library() {
    let out = bgc(&["sim", "models/mass_spring_damper.bg", "--dt", "0.5"]);
    assert_eq!(out.status.code(), Some(0));
    let (names, rows) = bgc::sim::csv::read_csv(&String::from_utf8_lossy(&out.stdout)).unwrap();
    assert_eq!(names, ["t [s]", "x [m]", "v [m/s]"]);
    let source = std::fs::read_to_string(format!(
        "{}/models/mass_spring_damper.bg",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let derived = bgc::derive(&source);
    let eqs = derived.equations.unwrap();
    let ov = bgc::sim::run::Overrides::from(bgc::sim::run::Given {
        dt: Some(0.5),
        ..Default::default()
    });
    let plan = bgc::sim::run::plan(&eqs, &ov).unwrap();
    let mut lib = Vec::new();
    let (_, outcome) = bgc::sim::run::simulate(&eqs, &plan, &mut |t, v| {
        let mut row = vec![t];
        row.extend_from_slice(v);
        lib.push(row);
        Ok(())
    });
    outcome.map_err(|_| "runs").unwrap();
    assert_eq!(rows.len(), lib.len());
    for (a, b) in rows.iter().zip(&lib) {
        for (x, y) in a.iter().zip(b) {
            // The CSV prints 11 significant digits.
            assert!((x - y).abs() <= 1e-10 * y.abs().max(1e-300), "{x} vs {y}");
        }
    }
}

#[test]
fn usage_and_io_errors_exit_with_2() {
    for args in [
        &["sim", "models/no_such_model.bg"][..],
        &["sim", "models/rc_circuit.bg", "--set", "R"],
        &["sim", "models/rc_circuit.bg", "--set", "R=abc"],
        &["sim", "models/rc_circuit.bg", "--dt", "-1"],
        &["sim", "models/rc_circuit.bg", "--t-end", "0"],
        &["sim", "models/rc_circuit.bg", "--solver", "euler"],
        &["sim", "models/rc_circuit.bg", "-o", "/no/such/dir/out.csv"],
        &[
            "sim",
            "models/rc_circuit.bg",
            "-o",
            "/dev/null",
            "--plot",
            "out.pdf",
        ],
    ] {
        let out = bgc(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!out.stderr.is_empty(), "{args:?} says why");
    }
}

#[test]
fn model_errors_exit_with_1_and_write_no_rows() {
    let bad = temp("bad.bg");
    std::fs::write(&bad, "model bad\n0 J\nC c = 1\nbond 1: J -> missing\n").unwrap();
    let out = bgc(&["sim", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("error[E0"));
}

/// Runs bgc with `args`, reads the first `n` bytes of its stdout, closes the
/// pipe, and gives those bytes with the exit code and stderr.
fn read_head_then_close(args: &[&str], n: usize) -> (Vec<u8>, Option<i32>, String) {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut head = vec![0u8; n];
    stdout.read_exact(&mut head).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (head, out.status.code(), stderr)
}

#[test]
fn a_closed_pipe_is_not_an_error() {
    let (head, code, stderr) = read_head_then_close(&["sim", "models/relief_valve.bg"], 64);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(head.starts_with(b"t [s],P [bar],P1 [bar],P2 [bar],x [mm],y [mm]\n"));
}

#[test]
fn a_closed_pipe_after_check_is_not_an_error() {
    let (_, code, stderr) =
        read_head_then_close(&["check", "--dump", "ast", "models/relief_valve.bg"], 16);
    assert_eq!(code, Some(0), "{stderr}");
}

/// A closed stderr (`bgc sim bad.bg 2>&1 | head -1`) is no reason to panic:
/// the command still ends with its own exit code.
#[test]
fn a_closed_stderr_is_not_a_panic() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["sim", "models/relief_valve.bg", "--t-end", "1e300"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(writer)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
}

/// A run ended by `stop when`: the CSV's last row at the crossing, and
/// `--stats` names the condition and the time; a model with a table read
/// from a file beside it, run from another directory.
#[test]
fn stats_name_the_stop_and_tables_are_read_beside_the_model() {
    let out = bgc(&["sim", "tests/ui/tables/stop_when.bg", "--stats"]);
    assert_eq!(out.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("stopped       at t = 0.69314718")
            && stderr.contains("by `stop when cap.q > 0.5`"),
        "{stderr}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().expect("rows");
    assert!(last.starts_with("6.931471805"), "{last}");
    let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["check", "relief_valve_table.bg"])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/models"))
        .output()
        .expect("bgc runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = bgc(&["check", "models/relief_valve_table.bg"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A `--set` or `--param` value may carry its unit: `--set yo=0.1 [in]`
/// is converted to the parameter's unit (`yo` is written in mm), so the
/// run is the one of `--set yo=2.54`, and a sweep's column is in the
/// parameter's unit whatever unit its range was given in; a unit of
/// another dimension is `E0085` at the parameter, and a unit bgc does not
/// know is a usage error that names the unit.
#[test]
fn set_and_param_values_may_carry_their_unit() {
    let run = |set: &str, name: &str| {
        let csv = temp(name);
        let out = bgc(&[
            "sim",
            "models/relief_valve.bg",
            "--t-end",
            "0.05",
            "--set",
            set,
            "-o",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{set}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(csv).expect("the CSV")
    };
    assert_eq!(run("yo=0.1 [in]", "in.csv"), run("yo=2.54", "mm.csv"));
    assert_eq!(run("B = 1.2e9 [Pa]", "pa.csv"), run("B=1.2", "gpa.csv"));

    let out = bgc(&[
        "sim",
        "models/relief_valve.bg",
        "--set",
        "yo=2 [bar]",
        "-o",
        "-",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("error[E0085]: `--set yo=2 [bar]`: `bar` is not of the dimension of `yo`"),
        "{err}"
    );
    assert!(err.contains("`yo` is in `mm`"), "{err}");
    assert!(out.stdout.is_empty(), "no rows for a refused value");

    let out = bgc(&[
        "sim",
        "models/relief_valve.bg",
        "--set",
        "yo=2 [mmm]",
        "-o",
        "-",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("`mmm` is not a unit bgc knows"), "{err}");

    let sweep = |param: &str, name: &str| {
        let csv = temp(name);
        let out = bgc(&[
            "sweep",
            "models/relief_valve.bg",
            "--t-end",
            "0.02",
            "--param",
            param,
            "-o",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{param}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(csv).expect("the CSV")
    };
    let (inches, mm) = (
        sweep("yo=0.1,0.11 [in]", "sw-in.csv"),
        sweep("yo=2.54,2.794", "sw-mm.csv"),
    );
    assert!(mm.starts_with("yo [mm],"), "{}", &mm[..40]);
    let column = |csv: &str| -> Vec<f64> {
        csv.lines()
            .skip(1)
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect()
    };
    let (a, b) = (column(&inches), column(&mm));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * y, "{x} mm against {y} mm");
    }
}
