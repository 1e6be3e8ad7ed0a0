//! Inputs from outside the model, against analytic solutions: a linear
//! table reproduces its data exactly at the knots and linearly between, and
//! its integral is exact because the steps land on the breakpoints; a
//! table of a state switches where the state crosses a breakpoint; the
//! monotone cubic's slopes are the hand-computed PCHIP ones; `t_start`
//! shifts the run in time; `stop when` ends it at the crossing; the relief
//! valve driven by its tabulated xv(t) is the valve of D9.
//! (The emitted Rust of models with tables, `t_start` and `stop when` is
//! compared with `bgc sim` in `tests/codegen.rs`.)

use bgc::graph::{DataFiles, NoFiles};
use bgc::runtime::solver::Method;
use bgc::sim::run::{Given, Overrides, Report};
use bgc::Model;

struct Run {
    names: Vec<String>,
    rows: Vec<(f64, Vec<f64>)>,
    report: Report,
}

impl Run {
    fn column(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).expect("a column")
    }

    fn values(&self, name: &str) -> Vec<(f64, f64)> {
        let c = self.column(name);
        self.rows.iter().map(|(t, v)| (*t, v[c])).collect()
    }
}

/// The model of `source`, its tables' files read through `files`; panics
/// with the rendered diagnostics on an error.
fn model_of(source: &str, files: &mut dyn DataFiles) -> Model {
    Model::from_source_with(source, files).unwrap_or_else(|e| panic!("{source}\n{e}"))
}

fn simulate_with(source: &str, files: &mut dyn DataFiles, overrides: &Overrides) -> Run {
    let model = model_of(source, files);
    let run = model
        .simulate(overrides)
        .unwrap_or_else(|e| panic!("{}", model.render_error(&e)));
    let trajectory = run.trajectory;
    Run {
        names: trajectory.names,
        rows: trajectory.times.into_iter().zip(trajectory.rows).collect(),
        report: run.report,
    }
}

fn simulate(source: &str, overrides: &Overrides) -> Run {
    simulate_with(source, &mut NoFiles, overrides)
}

/// `sin` sampled every 0.25 s on [0, 3]: the knots of the linear table.
fn knots() -> Vec<(f64, f64)> {
    (0..=12)
        .map(|k| (0.25 * k as f64, (0.25 * k as f64 * 1.7).sin()))
        .collect()
}

/// `der(q) = u(t)`: a flow source driven by the table into a capacitor.
fn integrator(settings: &str) -> String {
    let points: Vec<String> = knots().iter().map(|(x, y)| format!("{x}, {y}")).collect();
    format!(
        "model integrate\n\
         table u = [{}] [m^3/s]\n\
         0 j\n\
         Sf source = u(t)\n\
         C cap = 1\n\
         bond 1: source -> j\n\
         bond 2: j -> cap\n\
         output u = u(t)\n\
         output q = cap.q\n\
         sim {{ {settings} }}\n",
        points.join("; ")
    )
}

/// The exact integral of the piecewise-linear table from 0 to `t`.
fn integral(t: f64) -> f64 {
    let k = knots();
    let mut sum = 0.0;
    for w in k.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if t <= x0 {
            break;
        }
        let b = t.min(x1);
        let yb = y0 + (y1 - y0) * (b - x0) / (x1 - x0);
        sum += 0.5 * (y0 + yb) * (b - x0);
    }
    sum
}

#[test]
fn a_linear_table_is_its_data_at_the_knots_and_linear_between() {
    // Rows every 0.125 s: every knot and every midpoint, all exact binary fractions.
    let run = simulate(&integrator("t_end = 3; dt = 0.125"), &Overrides::default());
    let k = knots();
    let u = run.values("u");
    assert_eq!(u.len(), 25);
    for (i, &(t, value)) in u.iter().enumerate() {
        if i % 2 == 0 {
            let (x, y) = k[i / 2];
            assert_eq!(t, x);
            assert_eq!(value, y, "at the knot t = {t}");
        } else {
            let (y0, y1) = (k[i / 2].1, k[i / 2 + 1].1);
            let linear = y0 + (y1 - y0) * 0.5;
            assert!(
                (value - linear).abs() <= 1e-15,
                "at t = {t}: {value} vs {linear}"
            );
        }
    }
}

#[test]
fn the_steps_land_on_the_breakpoints_so_the_integral_is_exact() {
    // A loose tolerance: a step across a corner would be off by about
    // rtol; landing on every breakpoint, a fifth-order method integrates
    // each linear piece exactly, and so does its dense output (Rodas4's
    // third-order interpolant is not exact between steps).
    for method in [Method::Dopri5, Method::Radau5] {
        let overrides = Overrides {
            method: Some(method),
            ..Overrides::default()
        };
        let run = simulate(
            &integrator("t_end = 3; dt = 0.125; rtol = 1e-5; atol = 1e-7"),
            &overrides,
        );
        for (t, q) in run.values("q") {
            assert!(
                (q - integral(t)).abs() <= 1e-12,
                "{method:?} at t = {t}: {q} vs {}",
                integral(t)
            );
        }
    }
    // The breakpoints are the model's time events (t = 0 is the start).
    let model = model_of(&integrator("t_end = 3"), &mut NoFiles);
    let plan = model.plan(&Overrides::default()).expect("a plan");
    let model = model.equations().compile(&plan.params).expect("a model");
    let breakpoints: Vec<f64> = knots().iter().map(|k| k.0).collect();
    assert_eq!(
        bgc::runtime::solver::OdeSystem::time_events(&model),
        &breakpoints[..]
    );
}

#[test]
fn t_start_shifts_the_run_and_the_table_reads_absolute_time() {
    let run = simulate(
        &integrator("t_start = 1; t_end = 3; dt = 0.125; rtol = 1e-5; atol = 1e-7"),
        &Overrides::default(),
    );
    let q = run.values("q");
    assert_eq!(
        q.first(),
        Some(&(1.0, 0.0)),
        "the initial state is at t_start"
    );
    assert_eq!(q.len(), 17);
    for (t, value) in q {
        let want = integral(t) - integral(1.0);
        assert!(
            (value - want).abs() <= 1e-12,
            "at t = {t}: {value} vs {want}"
        );
    }
    // The command line's --t-start replaces the model's.
    let run = simulate(
        &integrator("t_start = 1; t_end = 3; dt = 0.125"),
        &Overrides::from(Given {
            t_start: Some(2.5),
            ..Given::default()
        }),
    );
    assert_eq!(run.rows.first().map(|r| r.0), Some(2.5));
    assert_eq!(run.rows.len(), 5);
}

/// `der(q) = rate(q)`: a flow source driven by a table of the state.
const STATE_TABLE: &str = "model self_driven
table rate = [0, 1; 1, 1; 2, 0.5]
let q = cap.q
0 j
MSf source = rate(q)
C cap = 1
bond 1: source -> j
bond 2: j -> cap
output q = q
sim { t_end = 4; dt = 0.05; rtol = 1e-10; atol = 1e-12 }
";

#[test]
fn a_table_of_a_state_switches_where_the_state_crosses_a_breakpoint() {
    // q = t up to q = 1 (t = 1); then q' = 1 - (q - 1)/2, so
    // q = 1 + 2 (1 - exp(-(t - 1)/2)) up to q = 2 (t = 1 + 2 ln 2); then
    // the last value, 0.5, is held.
    let t2 = 1.0 + 2.0 * std::f64::consts::LN_2;
    let exact = |t: f64| {
        if t <= 1.0 {
            t
        } else if t <= t2 {
            1.0 + 2.0 * (1.0 - (-(t - 1.0) / 2.0).exp())
        } else {
            2.0 + 0.5 * (t - t2)
        }
    };
    for method in [Method::Dopri5, Method::Radau5] {
        let run = simulate(
            STATE_TABLE,
            &Overrides {
                method: Some(method),
                ..Overrides::default()
            },
        );
        for (t, q) in run.values("q") {
            assert!(
                (q - exact(t)).abs() <= 1e-8,
                "{method:?} at t = {t}: {q} vs {}",
                exact(t)
            );
        }
        // The crossings of q = 1 and q = 2 are events.
        assert!(run.report.stats.events >= 2, "{:?}", run.report.stats);
    }
}

#[test]
fn the_monotone_cubic_has_the_pchip_slopes_and_passes_through_the_data() {
    let checked = bgc::check(
        "model m\n\
         table a = [0, 0; 1, 1; 3, 5] cubic\n\
         table b = [0, 0; 1, 1; 2, 1; 3, 0] cubic\n\
         0 j\nSf s = a(t) + b(t)\nC c = 1\nbond 1: s -> j\nbond 2: j -> c\n",
    );
    let graph = checked.graph.expect("a graph");
    let (a, b) = (&graph.tables[0], &graph.tables[1]);
    // By hand: interior slope the weighted harmonic mean
    // (w1 + w2)/(w1/d0 + w2/d1), w1 = 2 h1 + h0 = 5, w2 = h1 + 2 h0 = 4,
    // d = (1, 2): 9/7; the ends ((2 h0 + h1) d0 - h0 d1)/(h0 + h1).
    let want = [2.0 / 3.0, 9.0 / 7.0, 8.0 / 3.0];
    for (got, want) in a.slopes.iter().zip(want) {
        assert!((got - want).abs() <= 1e-15, "{:?}", a.slopes);
    }
    // A local extremum gets slope 0: the curve never overshoots the data.
    assert_eq!(b.slopes, vec![1.5, 0.0, 0.0, -1.5]);
    assert!((b.eval(0.5, 0) - 0.6875).abs() <= 1e-15);
    for i in 0..=300 {
        let u = 1.0 + i as f64 / 300.0;
        assert!(
            (b.eval(u, 0) - 1.0).abs() <= 1e-15,
            "flat between equal values at {u}"
        );
    }
    // Through the data, with a continuous first derivative at the knots.
    for table in [a, b] {
        for (k, (&x, &y)) in table.x.iter().zip(&table.y).enumerate() {
            assert_eq!(table.eval(x, 0), y);
            let eps = 1e-7;
            let left = table.eval(x - eps, 1);
            let right = table.eval(x + eps, 1);
            if k > 0 && k + 1 < table.x.len() {
                assert!(
                    (left - right).abs() < 1e-5,
                    "{} at {x}: {left} vs {right}",
                    table.name
                );
            }
            assert!((table.eval(x, 1) - table.slopes[k]).abs() < 1e-12 || k + 1 == table.x.len());
        }
        // The end values are held outside the data.
        assert_eq!(table.eval(-1.0, 0), table.y[0]);
        assert_eq!(table.eval(10.0, 0), *table.y.last().unwrap());
        assert_eq!(table.eval(10.0, 1), 0.0);
    }
}

/// `q = 1 - exp(-t)`: a unit effort source charging a unit capacitor
/// through a unit resistor.
fn charging(stops: &str) -> String {
    format!(
        "model charge\n\
         1 j\nSe source = 1\nR r = 1\nC cap = 1\n\
         bond 1: source -> j\nbond 2: j -> r\nbond 3: j -> cap\n\
         let q = cap.q\n\
         output q = q\n\
         {stops}\n\
         sim {{ t_end = 5; dt = 0.1; rtol = 1e-10; atol = 1e-12 }}\n"
    )
}

#[test]
fn stop_when_ends_the_run_at_the_crossing() {
    let run = simulate(&charging("stop when q > 0.5"), &Overrides::default());
    let ln2 = std::f64::consts::LN_2;
    let (t, values) = run.rows.last().expect("rows");
    assert!((t - ln2).abs() <= 1e-9, "stopped at {t}, not ln 2");
    assert!((values[0] - 0.5).abs() <= 1e-9, "q = {} there", values[0]);
    assert_eq!(run.report.t_reached, *t);
    assert_eq!(run.report.stopped_by, Some(0));
    // The rows before are the grid's: 0, 0.1, ..., 0.6, then the stop.
    assert_eq!(run.rows.len(), 8);
    for (i, (t, values)) in run.rows[..7].iter().enumerate() {
        assert!((t - 0.1 * i as f64).abs() < 1e-12);
        assert!((values[0] - (1.0 - (-t).exp())).abs() <= 1e-9);
    }
}

#[test]
fn the_first_stop_condition_to_hold_ends_the_run() {
    let run = simulate(
        &charging("stop when q > 0.9\nstop when t >= 0.25"),
        &Overrides::default(),
    );
    assert_eq!(run.report.stopped_by, Some(1));
    assert!(
        (run.report.t_reached - 0.25).abs() <= 1e-11,
        "{}",
        run.report.t_reached
    );
    // A condition that holds at the start ends the run there, with one row.
    let run = simulate(&charging("stop when q >= 0"), &Overrides::default());
    assert_eq!(run.rows.len(), 1);
    assert_eq!(run.report.stopped_by, Some(0));
    assert_eq!(run.report.t_reached, 0.0);
    // A condition that never holds: the run goes to t_end.
    let run = simulate(&charging("stop when q > 2"), &Overrides::default());
    assert_eq!(run.report.stopped_by, None);
    assert_eq!(run.report.t_reached, 5.0);
}

/// A model of `models/` with the reader of the files beside it.
fn model(name: &str) -> (String, bgc::files::TableFolder) {
    let path = format!("{}/models/{name}.bg", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(&path).expect("the model");
    (
        source,
        bgc::files::TableFolder::of(std::path::Path::new(&path)),
    )
}

#[test]
fn the_valve_driven_by_its_tabulated_spool_is_the_valve_of_d9() {
    let (ramp, mut folder) = model("relief_valve");
    let a = simulate_with(&ramp, &mut folder, &Overrides::default());
    let (table, mut folder) = model("relief_valve_table");
    let b = simulate_with(&table, &mut folder, &Overrides::default());
    assert_eq!(a.names, b.names);
    assert_eq!(a.rows.len(), b.rows.len());
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        assert_eq!(ra.0, rb.0);
        for (c, (&x, &y)) in ra.1.iter().zip(&rb.1).enumerate() {
            let scale = a.rows.iter().map(|r| r.1[c].abs()).fold(0.0, f64::max);
            assert!(
                (x - y).abs() <= 1e-6 * scale,
                "{} at t = {}: {x} vs {y}",
                a.names[c],
                ra.0
            );
        }
    }
}
