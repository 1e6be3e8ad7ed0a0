//! Tests of the output writers: CSV writing and reading, SVG and PNG plots.
//!
//! These tests only exercise `bgc::sim::{csv, plot}` on hand-made
//! trajectories; they must not run models. Files go to a fresh directory
//! under the system temp dir, removed at the end of each test.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use bgc::sim::csv::{format_number, read_csv, write_csv, CsvWriter};
use bgc::sim::plot::{
    plot, plot_size, plot_with, sweep_plot, PlotError, PlotFormat, PlotOptions, SweepRun,
};
use bgc::sim::trajectory::Trajectory;

/// A directory of its own for one test, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let n = COUNT.fetch_add(1, Ordering::SeqCst);
        let dir =
            std::env::temp_dir().join(format!("bgc-writers-{}-{}-{}", std::process::id(), tag, n));
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::env::var_os("BGC_KEEP_PLOTS").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Pressures around 1e7 Pa and displacements around 1e-3 m, plus a
/// unitless column.
fn two_unit_trajectory() -> Trajectory {
    let mut traj = Trajectory::new(
        vec!["p_C1".into(), "x_M".into(), "p_C2".into(), "ratio".into()],
        vec![Some("Pa".into()), Some("m".into()), Some("Pa".into()), None],
    );
    for i in 0..=200 {
        let t = i as f64 * 0.005;
        let w = 2.0 * std::f64::consts::PI * 3.0 * t;
        traj.push(
            t,
            &[
                1e7 * (1.0 + 0.5 * w.sin() * (-t).exp()),
                2.5e-3 * (1.0 - (-4.0 * t).exp()),
                8e6 * (1.0 - 0.3 * w.cos()),
                t / (1.0 + t),
            ],
        );
    }
    traj
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 24, "PNG too short");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

fn close(a: f64, b: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() && b.is_nan();
    }
    a == b || (a - b).abs() <= 1e-10 * a.abs().max(b.abs())
}

#[test]
fn format_number_examples() {
    assert_eq!(format_number(3.3333333333e-4), "3.3333333333e-4");
    assert_eq!(format_number(1.0 / 3.0 / 1000.0), "3.3333333333e-4");
    assert_eq!(format_number(1.0), "1.0000000000e0");
    assert_eq!(format_number(0.0), "0.0000000000e0");
    assert_eq!(format_number(-2.5e7), "-2.5000000000e7");
    assert_eq!(format_number(1e-300), "1.0000000000e-300");
    assert_eq!(format_number(f64::NAN), "NaN");
    assert_eq!(format_number(f64::INFINITY), "inf");
    assert_eq!(format_number(f64::NEG_INFINITY), "-inf");
}

#[test]
fn csv_header_is_exact() {
    let traj = Trajectory::new(vec!["p_C1".into(), "x_M".into()], vec![None, None]);
    let mut out = Vec::new();
    write_csv(&mut out, &traj).unwrap();
    assert_eq!(String::from_utf8(out).unwrap(), "t [s],p_C1,x_M\n");

    // Units go into the header field, `name [unit]`; dimensionless columns
    // stay bare.
    let traj = Trajectory::new(
        vec!["P".into(), "Q".into(), "r".into()],
        vec![Some("bar".into()), Some("L/min".into()), Some("1".into())],
    );
    let mut out = Vec::new();
    write_csv(&mut out, &traj).unwrap();
    assert_eq!(
        String::from_utf8(out).unwrap(),
        "t [s],P [bar],Q [L/min],r\n"
    );

    let mut traj = Trajectory::new(vec!["a".into()], vec![None]);
    traj.push(0.5, &[-1e-3]);
    let mut out = Vec::new();
    write_csv(&mut out, &traj).unwrap();
    assert_eq!(
        String::from_utf8(out).unwrap(),
        "t [s],a\n5.0000000000e-1,-1.0000000000e-3\n"
    );
}

#[test]
fn csv_round_trip() {
    let mut traj = two_unit_trajectory();
    traj.push(2.0, &[f64::NAN, f64::INFINITY, -1e-300, 1.0 / 7.0]);
    let mut out = Vec::new();
    write_csv(&mut out, &traj).unwrap();
    let text = String::from_utf8(out).unwrap();
    let (header, rows) = read_csv(&text).unwrap();
    assert_eq!(
        header,
        ["t [s]", "p_C1 [Pa]", "x_M [m]", "p_C2 [Pa]", "ratio"]
    );
    assert_eq!(rows.len(), traj.times.len());
    for ((row, t), values) in rows.iter().zip(&traj.times).zip(&traj.rows) {
        assert!(close(row[0], *t), "time {} vs {}", row[0], t);
        assert_eq!(row.len(), values.len() + 1);
        for (a, b) in row[1..].iter().zip(values) {
            assert!(close(*a, *b), "{a} vs {b}");
        }
    }
}

#[test]
fn csv_streaming_writer() {
    let names = vec!["q".to_string(), "p".to_string()];
    let mut csv = CsvWriter::new(Vec::new(), &names).unwrap();
    csv.write_row(0.0, &[1.0, 2.0]).unwrap();
    csv.write_row(0.1, &[3.0, 4.0]).unwrap();
    // A wrong row length is refused without writing anything.
    let err = csv.write_row(0.2, &[5.0]).unwrap_err();
    assert_eq!(err.kind(), std::io::ErrorKind::InvalidInput);
    let text = String::from_utf8(csv.into_inner().unwrap()).unwrap();
    assert_eq!(
        text,
        "t [s],q,p\n\
         0.0000000000e0,1.0000000000e0,2.0000000000e0\n\
         1.0000000000e-1,3.0000000000e0,4.0000000000e0\n"
    );

    // Rows written before a failure are on disk.
    let dir = TempDir::new("stream");
    let path = dir.path("partial.csv");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let mut csv = CsvWriter::new(file, &names).unwrap();
        csv.write_row(0.0, &[1.0, 2.0]).unwrap();
        csv.write_row(0.1, &[3.0, 4.0]).unwrap();
        // The "simulation" fails here; the writer is dropped unfinished.
    }
    let (header, rows) = read_csv(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(header, ["t [s]", "q", "p"]);
    assert_eq!(rows, vec![vec![0.0, 1.0, 2.0], vec![0.1, 3.0, 4.0]]);

    let bad = CsvWriter::new(Vec::new(), &["a,b".to_string()]);
    assert!(bad.is_err());
}

#[test]
fn csv_reader_errors() {
    assert!(read_csv("").is_err());
    assert_eq!(
        read_csv("t,a\n").unwrap(),
        (vec!["t".into(), "a".into()], vec![])
    );
    assert_eq!(
        read_csv("t, a\r\n1, 2\r\n\r\n").unwrap().1,
        vec![vec![1.0, 2.0]]
    );
    let e = read_csv("t,a\n1,2\n3\n").unwrap_err();
    assert!(e.contains("line 3"), "{e}");
    let e = read_csv("t,a\n1,x\n").unwrap_err();
    assert!(e.contains("line 2") && e.contains("\"x\""), "{e}");
}

#[test]
fn svg_and_png_of_two_units() {
    let traj = two_unit_trajectory();
    let text = String::from_utf8(plot(PlotFormat::Svg, &traj, "Two units").unwrap()).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..40.min(text.len())]);
    for needle in [
        "p_C1",
        "x_M",
        "p_C2",
        "ratio",
        "t [s]",
        "p_C1, p_C2 [×1e7 Pa]",
        "x_M [×1e-3 m]",
        "ratio",
        "Two units",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }

    // With what each column measures, the axis names the quantity too.
    let quantities = ["pressure", "length", "pressure"].map(|q| Some(q.to_string()));
    let measured =
        two_unit_trajectory().with_quantities(quantities.into_iter().chain([None]).collect());
    let text = String::from_utf8(plot(PlotFormat::Svg, &measured, "Two units").unwrap()).unwrap();
    for needle in [
        "pressure: p_C1, p_C2 [×1e7 Pa]",
        "length: x_M [×1e-3 m]",
        "ratio",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }

    let bytes = plot(PlotFormat::Png, &traj, "Two units").unwrap();
    assert_eq!(plot_size(3), (1000, 950));
    assert_eq!(png_size(&bytes), plot_size(3));
}

/// A step at t = 0.1 that settles by 0.2, in a run to 1.5.
fn step_response() -> Trajectory {
    let mut traj = Trajectory::new(
        vec!["P".into(), "x".into()],
        vec![Some("Pa".into()), Some("m".into())],
    );
    for i in 0..=1500 {
        let t = i as f64 * 1e-3;
        let s = if t < 0.1 {
            0.0
        } else {
            1.0 - (-(t - 0.1) / 0.02).exp()
        };
        traj.push(t, &[1e7 * s, 1e-3 * s]);
    }
    traj
}

/// The bytes a plot writes into a writer of the caller's (here a `Vec`).
fn in_memory(plot: impl FnOnce(&mut dyn std::io::Write) -> Result<(), PlotError>) -> Vec<u8> {
    let mut bytes = Vec::new();
    plot(&mut bytes).expect("the plot is written");
    bytes
}

/// A writer that refuses every byte.
struct Refusing;

impl std::io::Write for Refusing {
    fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
        Err(std::io::Error::other("the disk is full"))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_writer_that_refuses_the_plot_gives_its_error() {
    let traj = two_unit_trajectory();
    let options = PlotOptions::titled("Two units");
    for format in [PlotFormat::Svg, PlotFormat::Png] {
        let error = plot_with(format, &traj, &options, &mut Refusing).unwrap_err();
        assert_eq!(
            error,
            PlotError::Write(std::io::ErrorKind::Other, "the disk is full".to_string())
        );
        assert_eq!(error.to_string(), "the disk is full");
    }
}

/// The texts of an SVG's `<text>` elements.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>').map(|(_, rest)| rest))
        .filter_map(|t| {
            t.split_once("</text>")
                .map(|(text, _)| text.trim().to_string())
        })
        .collect()
}

#[test]
fn plot_options_select_outputs_describe_them_and_window_the_time() {
    let traj = step_response();
    let svg = |bytes: Vec<u8>| String::from_utf8(bytes).unwrap();
    // A short transient gets a zoomed chart beside the whole run.
    let texts = svg_texts(&svg(plot(PlotFormat::Svg, &traj, "Step").unwrap()));
    assert!(texts.iter().any(|t| t == "t [s], transient"), "{texts:?}");
    assert!(texts.iter().any(|t| t == "t [s], whole run"), "{texts:?}");
    // Outputs by name, with their descriptions; a window, no zoom.
    let options = PlotOptions {
        outputs: vec!["x".into()],
        descriptions: vec![("x".into(), "piston displacement".into())],
        from: Some(0.05),
        to: Some(0.25),
        ..PlotOptions::titled("Step, x only")
    };
    let texts = svg_texts(&svg(in_memory(|out| {
        plot_with(PlotFormat::Svg, &traj, &options, out)
    })));
    assert!(
        texts.iter().any(|t| t == "x: piston displacement"),
        "{texts:?}"
    );
    assert!(texts.iter().any(|t| t == "x [×1e-4 m]"), "{texts:?}");
    assert!(!texts.iter().any(|t| t.contains("Pa")), "{texts:?}");
    assert!(texts.iter().any(|t| t == "t [s]"), "{texts:?}");
    // The time ticks are those of the window.
    for tick in ["0.06", "0.24"] {
        assert!(texts.iter().any(|t| t == tick), "tick {tick}: {texts:?}");
    }
    assert!(!texts.iter().any(|t| t == "1.5"), "{texts:?}");
    assert_eq!(plot_size(1), (1000, 350));
    let png = in_memory(|out| plot_with(PlotFormat::Png, &traj, &options, out));
    assert_eq!(png_size(&png), plot_size(1));
}

#[test]
fn sweep_plots() {
    let mut runs: Vec<SweepRun> = [1.0e-3, 2.5e-3, 4.0e-3]
        .iter()
        .map(|&yo| {
            let mut traj = Trajectory::new(
                vec!["x_M".into(), "p_C1".into()],
                vec![Some("m".into()), Some("Pa".into())],
            );
            for i in 0..50 {
                let t = i as f64 * 0.02;
                traj.push(t, &[yo * (1.0 - (-5.0 * t).exp()), 1e7 * yo * t]);
            }
            SweepRun::complete(format!("yo = {yo:e}"), traj)
        })
        .collect();
    // The last run failed at t = 0.5: its rows stop there.
    runs[2].failed_at = Some(0.5);
    runs[2].trajectory.times.truncate(26);
    runs[2].trajectory.rows.truncate(26);
    let svg = sweep_plot(PlotFormat::Svg, &runs, "Sweep of yo").unwrap();
    let text = String::from_utf8(svg).unwrap();
    for needle in [
        "yo = 1e-3",
        "yo = 2.5e-3",
        "yo = 4e-3 (failed at t = 0.5)",
        "x_M [×1e-3 m]",
        "p_C1",
        "t [s]",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
    let png = sweep_plot(PlotFormat::Png, &runs, "Sweep of yo").unwrap();
    assert_eq!(png_size(&png), plot_size(2));
}

#[test]
fn unsupported_extension_is_an_error() {
    let err = PlotFormat::of_path(Path::new("plot.pdf")).unwrap_err();
    assert_eq!(err, PlotError::UnsupportedExtension("pdf".into()));
    let msg = err.to_string();
    assert!(msg.contains(".svg") && msg.contains(".png"), "{msg}");
    assert!(PlotFormat::of_path(Path::new("plot")).is_err());
    assert_eq!(
        PlotFormat::of_path(Path::new("a/b.PNG")),
        Ok(PlotFormat::Png)
    );
}

/// Control characters in names, units and the title (which names the file)
/// would make the SVG invalid XML: they are replaced, whatever the text.
#[test]
fn control_characters_never_reach_the_svg() {
    let mut traj = Trajectory::new(
        vec!["v\u{1}c".into(), "i\u{7f}".into()],
        vec![Some("V\u{1b}[31m\r".into()), Some("A\u{0}".into())],
    );
    traj.push(0.0, &[1.0, 2.0]);
    traj.push(1.0, &[2.0, 3.0]);
    let runs = vec![SweepRun::complete(
        "R = 1 \u{8}ohm".to_string(),
        traj.clone(),
    )];
    for svg in [
        plot(PlotFormat::Svg, &traj, "m\u{c}\u{1f}.bg").unwrap(),
        sweep_plot(PlotFormat::Svg, &runs, "sweep\u{2}").unwrap(),
    ] {
        let text = String::from_utf8(svg).unwrap();
        let bad = text.chars().find(|&c| c.is_control() && c != '\n');
        assert_eq!(bad, None, "a control character in the SVG");
        assert!(
            text.contains("v\u{fffd}c"),
            "the name is kept, its control replaced"
        );
    }
}

fn degenerate_trajectories() -> Vec<(&'static str, Trajectory)> {
    let one = |unit: Option<&str>| {
        Trajectory::new(
            vec!["y".into(), "z".into()],
            vec![unit.map(Into::into), None],
        )
    };
    let mut cases = vec![
        ("no_columns", Trajectory::default()),
        ("no_rows", one(Some("Pa"))),
    ];
    let mut t = one(Some("Pa"));
    t.push(0.0, &[1.0, 2.0]);
    cases.push(("one_row", t));
    let mut t = one(None);
    let mut nan = one(Some("m"));
    let mut tiny = one(None);
    let mut huge = one(None);
    let mut all_nan = one(None);
    for i in 0..100 {
        let s = i as f64 * 0.01;
        t.push(s, &[3.0, 0.0]);
        let v = if i % 10 == 3 { f64::NAN } else { s };
        let w = if i == 50 { f64::INFINITY } else { -s };
        nan.push(s, &[v, w]);
        tiny.push(s * 1e-12, &[1e-300 * s, 5e-324]);
        huge.push(s * 1e12, &[f64::MAX * (s - 0.5), -f64::MAX]);
        all_nan.push(s, &[f64::NAN, f64::NEG_INFINITY]);
    }
    cases.push(("constant", t));
    cases.push(("nan_inf", nan));
    cases.push(("tiny", tiny));
    cases.push(("huge", huge));
    cases.push(("all_nan", all_nan));
    let mut ragged = one(None);
    ragged.push(0.0, &[1.0]);
    ragged.push(f64::NAN, &[]);
    ragged.push(1.0, &[1.0, 2.0, 3.0]);
    cases.push(("ragged", ragged));
    cases
}

#[test]
fn degenerate_plots_do_not_panic() {
    for (name, traj) in degenerate_trajectories() {
        for format in [PlotFormat::Svg, PlotFormat::Png] {
            let result = plot(format, &traj, name);
            assert!(
                result.as_ref().is_ok_and(|b| !b.is_empty()),
                "{name} {format:?}: {result:?}"
            );
        }
        let runs = vec![
            SweepRun::complete("a = 1", traj.clone()),
            SweepRun {
                failed_at: Some(f64::NAN),
                ..SweepRun::complete("a = 2", traj)
            },
        ];
        let result = sweep_plot(PlotFormat::Svg, &runs, "");
        assert!(result.is_ok(), "{name} sweep: {result:?}");
    }
    assert!(sweep_plot(PlotFormat::Png, &[], "empty").is_ok());
}
