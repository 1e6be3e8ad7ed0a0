//! The exercises of `docs/exercises/` are real: every `.bg` file gives
//! exactly the diagnostics its first line announces, every solution
//! simulates over its `sim` block's `t_end` with finite values, and every
//! solution passes a physical check of its own (the table `CHECKS`).
//!
//! Convention (documented in `docs/exercises/README.md`): the first line of
//! every `.bg` file under `docs/exercises/` is `# expect: clean` (no
//! diagnostic at all) or `# expect: CODE CODE ...`, the set of codes that
//! `bgc check` reports for the file (each code at least once, no other).
//! A file is a solution when its name contains `solution`; a solution may
//! expect warnings but no error.

use bgc::diagnostics::Sink;
use bgc::equations::derive;

use bgc::runtime::solver::integrate;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/exercises")
}

/// The exercise folders, `NN-name`, in order.
fn exercises() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root())
        .expect("docs/exercises exists")
        .map(|e| e.expect("readable").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    dirs
}

/// Every `.bg` file of every exercise, as `NN-name/file.bg`.
fn bg_files() -> Vec<String> {
    let mut files = Vec::new();
    for dir in exercises() {
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .expect("readable")
            .map(|e| {
                e.expect("readable")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .filter(|n| n.ends_with(".bg"))
            .collect();
        names.sort();
        let folder = dir
            .file_name()
            .expect("a name")
            .to_string_lossy()
            .into_owned();
        files.extend(names.into_iter().map(|n| format!("{folder}/{n}")));
    }
    files
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The codes announced by the first line, `# expect: ...`.
fn expected_codes(rel: &str, source: &str) -> BTreeSet<String> {
    let first = source.lines().next().unwrap_or_default();
    let list = first
        .strip_prefix("# expect:")
        .unwrap_or_else(|| panic!("{rel}: the first line must be `# expect: ...`, not {first:?}"))
        .trim();
    if list == "clean" {
        return BTreeSet::new();
    }
    let codes: BTreeSet<String> = list.split_whitespace().map(str::to_string).collect();
    for code in &codes {
        assert!(
            bgc::diagnostics::codes::ALL
                .iter()
                .any(|info| info.code.as_str() == code),
            "{rel}: `{code}` is not a code of bgc"
        );
    }
    assert!(!codes.is_empty(), "{rel}: `# expect:` lists nothing");
    codes
}

#[test]
fn every_exercise_has_a_statement_a_starter_and_a_solution() {
    let dirs = exercises();
    assert!(dirs.len() >= 12, "only {} exercises", dirs.len());
    let index = read("README.md");
    for (i, dir) in dirs.iter().enumerate() {
        let folder = dir.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            folder.starts_with(&format!("{:02}-", i + 1)),
            "exercise folders are numbered 01-, 02-, ... in order: {folder}"
        );
        for file in ["README.md", "starter.bg", "solution.bg"] {
            assert!(dir.join(file).is_file(), "{folder} has no {file}");
        }
        assert!(
            index.contains(&format!("({folder}/)")),
            "docs/exercises/README.md does not link {folder}/"
        );
        let statement = read(&format!("{folder}/README.md"));
        assert!(
            statement.contains("bgc check"),
            "{folder}/README.md says what `bgc check` shows"
        );
    }
}

#[test]
fn every_file_gives_the_codes_its_first_line_expects() {
    let files = bg_files();
    assert!(files.len() >= 24, "{files:?}");
    let mut failures = Vec::new();
    for rel in &files {
        let source = read(rel);
        let want = expected_codes(rel, &source);
        if rel.contains("solution") {
            assert!(
                want.iter().all(|c| !c.starts_with('E')),
                "{rel}: a solution may not expect an error ({want:?})"
            );
        }
        let checked = bgc::check(&source);
        let got: BTreeSet<String> = checked
            .diagnostics
            .iter()
            .map(|d| d.code.as_str().to_string())
            .collect();
        if got != want {
            failures.push(format!(
                "{rel}: expected {want:?}, bgc check gives {got:?}:\n{:#?}",
                checked
                    .diagnostics
                    .iter()
                    .map(|d| &d.message)
                    .collect::<Vec<_>>()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

// ------------------------------------------------------------ simulation

/// A simulated solution: the output grid, the states and outputs on it,
/// and the parameter values, all in SI.
struct Run {
    rel: String,
    t: Vec<f64>,
    state_names: Vec<String>,
    states: Vec<Vec<f64>>,
    output_names: Vec<String>,
    outputs: Vec<Vec<f64>>,
    params: Vec<(String, f64)>,
}

impl Run {
    /// A parameter by name, or else the first of an instance's by that
    /// name (`Qp` is `inlet.Qp` in the composed valve).
    fn param(&self, name: &str) -> f64 {
        let suffix = format!(".{name}");
        self.params
            .iter()
            .find(|(n, _)| n == name)
            .or_else(|| self.params.iter().find(|(n, _)| n.ends_with(&suffix)))
            .unwrap_or_else(|| panic!("{}: no parameter {name}", self.rel))
            .1
    }
    /// The time series of an output, or else of a state.
    fn series(&self, name: &str) -> Vec<f64> {
        if let Some(k) = self.output_names.iter().position(|n| n == name) {
            return self.outputs.iter().map(|row| row[k]).collect();
        }
        if let Some(k) = self.state_names.iter().position(|n| n == name) {
            return self.states.iter().map(|row| row[k]).collect();
        }
        panic!(
            "{}: no output or state {name} (outputs {:?}, states {:?})",
            self.rel, self.output_names, self.state_names
        )
    }
    fn last(&self, name: &str) -> f64 {
        *self.series(name).last().expect("at least one row")
    }
    /// The value at the output time `t`, which must be on the output grid.
    fn at(&self, name: &str, t: f64) -> f64 {
        let (k, tk) = self
            .t
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
            .expect("rows");
        assert!(
            (tk - t).abs() <= 1e-9 * self.t_end(),
            "{}: t = {t} is not an output time (nearest {tk})",
            self.rel
        );
        self.series(name)[k]
    }
    fn max(&self, name: &str) -> f64 {
        self.series(name)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max)
    }
    fn min(&self, name: &str) -> f64 {
        self.series(name).into_iter().fold(f64::INFINITY, f64::min)
    }
    fn t_end(&self) -> f64 {
        *self.t.last().expect("rows")
    }
}

/// Checks, derives, compiles and integrates a solution with the settings,
/// tolerances and output grid `bgc sim` uses (`sim::run::plan`).
fn simulate(rel: &str) -> Run {
    let source = read(rel);
    let checked = bgc::check(&source);
    assert!(!checked.has_errors(), "{rel}: {:#?}", checked.diagnostics);
    let graph = checked.graph.expect("a graph");
    let causality = checked.causality.expect("a causality");
    let dimensions = checked.dimensions.expect("dimensions");
    let mut sink = Sink::new();
    let eq = derive(&graph, &causality, &dimensions, &mut sink);
    assert!(!sink.has_errors(), "{rel}: {:#?}", sink.diagnostics());
    // The settings, tolerances and output grid of `bgc sim`.
    let plan =
        bgc::sim::run::plan(&eq, &Default::default()).unwrap_or_else(|e| panic!("{rel}: {e:#?}"));
    let params = plan.params.clone();
    let mut model = eq
        .compile(&params)
        .unwrap_or_else(|e| panic!("{rel}: {e:?}"));
    let t_out = plan.grid();
    assert!(t_out.len() > 10, "{rel}: fewer than 10 output rows");
    let x0 = model.x0.clone();
    let opts = plan.solver_options(&mut model);
    let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
    integrate(&mut model, 0.0, &x0, &t_out, &opts, &mut |t, x| {
        rows.push((t, x.to_vec()));
        true
    })
    .unwrap_or_else(|e| panic!("{rel}: the solver failed: {e:?}"));
    assert_eq!(rows.len(), t_out.len(), "{rel}: one row per output time");
    // The outputs back in SI from the units they are shown in (`[bar]`,
    // `[mm]`), so that every check computes in SI.
    let mut outputs = Vec::new();
    for (t, x) in &rows {
        let mut out = vec![0.0; model.output_names.len()];
        model.outputs(*t, x, &mut out);
        for (v, o) in out.iter_mut().zip(&graph.outputs) {
            if let Some(w) = &o.unit {
                *v = w.unit.to_si(*v);
            }
        }
        outputs.push(out);
    }
    for ((t, x), out) in rows.iter().zip(&outputs) {
        assert!(
            x.iter().chain(out).all(|v| v.is_finite()),
            "{rel}: a value is not finite at t = {t}: {x:?} {out:?}"
        );
    }
    Run {
        rel: rel.to_string(),
        t: rows.iter().map(|r| r.0).collect(),
        state_names: model.state_names.clone(),
        states: rows.into_iter().map(|r| r.1).collect(),
        output_names: model.output_names.clone(),
        outputs,
        params: graph
            .params
            .iter()
            .map(|p| p.name.clone())
            .zip(params.iter().copied())
            .collect(),
    }
}

fn assert_close(run: &Run, what: &str, got: f64, want: f64, rel_tol: f64) {
    let err = (got - want).abs();
    assert!(
        err <= rel_tol * want.abs().max(f64::MIN_POSITIVE),
        "{}: {what}: got {got:.9e}, want {want:.9e} (relative error {:.2e} > {rel_tol:.0e})",
        run.rel,
        err / want.abs()
    );
}

// --------------------------------------------------------- the checks

type Check = fn(&Run);

/// One physical check per solution file. A solution without an entry fails
/// `every_solution_simulates_and_passes_its_check`.
const CHECKS: &[(&str, Check)] = &[
    ("01-rc-circuit/solution.bg", rc),
    ("02-rlc-circuit/solution.bg", rlc),
    ("03-mass-spring-damper/solution.bg", msd),
    ("04-lever/solution.bg", lever),
    ("05-dc-motor/solution.bg", motor),
    ("06-hydraulic-cylinder/solution.bg", cylinder),
    ("07-two-mass/solution.bg", quarter_car),
    ("08-causal-conflict/solution.bg", filter),
    ("09-derivative-causality/solution.bg", winch_rigid),
    ("09-derivative-causality/solution_shaft.bg", winch_shaft),
    ("10-algebraic-loop/solution.bg", relay),
    ("10-algebraic-loop/solution_thevenin.bg", relay),
    ("11-valve-inlet-cavity/solution.bg", inlet_cavity),
    ("12-valve-main-stage/solution.bg", main_stage),
    ("13-valve-pilot-poppet/solution.bg", pilot),
    ("14-valve-assembly/solution.bg", valve),
    ("15-hydraulic-press/solution.bg", press),
];

/// Starters whose statement says what they simulate to.
const STARTER_CHECKS: &[(&str, Check)] = &[
    ("04-lever/starter.bg", lever_starter),
    ("11-valve-inlet-cavity/starter.bg", dcv_closed),
];

/// RC: `v_C = V (1 - exp(-t/RC))`; at `t >> RC` the capacitor voltage is the
/// battery's.
fn rc(run: &Run) {
    let (v, r, c) = (run.param("V"), run.param("R"), run.param("C"));
    let tau = r * c;
    assert!(run.t_end() >= 5.0 * tau);
    for t in [0.5 * tau, tau, 2.0 * tau, run.t_end()] {
        let want = v * (1.0 - (-t / tau).exp());
        assert_close(run, &format!("vc({t})"), run.at("vc", t), want, 1e-6);
    }
    assert_close(run, "i(0)", run.at("i", 0.0), v / r, 1e-9);
    assert!((run.last("vc") - v).abs() < 0.01 * v, "vc -> V");
}

/// Series RLC from rest: `q -> C V`, first overshoot
/// `C V (1 + exp(-sigma pi/wd))` at `t = pi/wd`.
fn rlc(run: &Run) {
    let (v, r, l, c) = (
        run.param("V"),
        run.param("R"),
        run.param("L"),
        run.param("C"),
    );
    let sigma = r / (2.0 * l);
    let wd = (1.0 / (l * c) - sigma * sigma).sqrt();
    assert_close(run, "q(t_end)", run.last("q"), c * v, 1e-4);
    let q_max = c * v * (1.0 + (-sigma * std::f64::consts::PI / wd).exp());
    assert_close(run, "max q", run.max("q"), q_max, 1e-5);
    let q = run.series("q");
    let k_max = (0..q.len())
        .max_by(|&a, &b| q[a].total_cmp(&q[b]))
        .expect("rows");
    let t_max = std::f64::consts::PI / wd;
    assert!(
        (run.t[k_max] - t_max).abs() <= 1e-3,
        "the peak is at pi/wd = {t_max}"
    );
    assert!(run.last("i").abs() < 1e-4 * v / r, "the current dies out");
}

/// Mass-spring-damper pushed by F from rest: `x -> F/k`, first overshoot
/// `F/k (1 + exp(-sigma pi/wd))`.
fn msd(run: &Run) {
    let (m, k, b, f) = (
        run.param("m"),
        run.param("k"),
        run.param("b"),
        run.param("F"),
    );
    let sigma = b / (2.0 * m);
    let wd = (k / m - sigma * sigma).sqrt();
    assert_close(run, "x(t_end)", run.last("x"), f / k, 1e-4);
    let x_max = f / k * (1.0 + (-sigma * std::f64::consts::PI / wd).exp());
    assert_close(run, "max x", run.max("x"), x_max, 1e-5);
    assert_close(run, "spring force", run.last("spring_force"), f, 1e-4);
}

/// Lever: the load settles at `F_in L_in/(L_out k)`; the force ratio is
/// `L_out/L_in` and the power is the same on both sides at every instant.
fn lever(run: &Run) {
    let (f, a, b, k) = (
        run.param("F_in"),
        run.param("L_in"),
        run.param("L_out"),
        run.param("k"),
    );
    assert_close(
        run,
        "x_out(t_end)",
        run.last("x_out"),
        f * a / (b * k),
        1e-5,
    );
    assert_close(
        run,
        "x_in(t_end)",
        run.last("x_in"),
        f * a * a / (b * b * k),
        1e-5,
    );
    assert_close(
        run,
        "F_lever_out(t_end)",
        run.last("F_lever_out"),
        f * a / b,
        1e-5,
    );
    let (fin, fout) = (run.series("F_lever_in"), run.series("F_lever_out"));
    let (pin, pout) = (run.series("P_in"), run.series("P_out"));
    for i in 0..run.t.len() {
        assert_close(run, "force ratio", fin[i] / fout[i], b / a, 1e-9);
        assert!(
            (pin[i] - pout[i]).abs() <= 1e-9 * pin[i].abs().max(1e-12),
            "power at row {i}"
        );
    }
}

/// The starter's lever is the wrong way round: the load settles 9 times
/// too far, at `F_in L_out/(L_in k)`.
fn lever_starter(run: &Run) {
    let (f, a, b, k) = (
        run.param("F_in"),
        run.param("L_in"),
        run.param("L_out"),
        run.param("k"),
    );
    assert_close(
        run,
        "x_out(t_end)",
        run.last("x_out"),
        f * b / (a * k),
        1e-5,
    );
}

/// DC motor: the no-load speed before `t_L`, the loaded steady speed and
/// current after.
fn motor(run: &Run) {
    let p = |n| run.param(n);
    let (v, ra, k, b, tl) = (p("V"), p("Ra"), p("K"), p("b"), p("tau_L"));
    let w_nl = k * v / (ra * b + k * k);
    // Just before t_L the slow mode (-27.3 1/s) has decayed to about 1e-3.
    assert_close(
        run,
        "no-load speed",
        run.at("speed", p("t_L") - 1e-3),
        w_nl,
        2e-3,
    );
    let w = (v - ra * tl / k) / (k + ra * b / k);
    assert_close(run, "loaded speed", run.last("speed"), w, 1e-5);
    assert_close(
        run,
        "loaded current",
        run.last("current"),
        (b * w + tl) / k,
        1e-5,
    );
    assert_close(run, "torque", run.last("torque"), b * w + tl, 1e-5);
    assert_close(run, "back-emf", run.last("back_emf"), k * w, 1e-5);
    let peak = run.max("current");
    assert!(
        (10.4..10.6).contains(&peak),
        "peak current {peak}, about 10.5 A"
    );
}

/// Hydraulic cylinder against a viscous load: `v -> Q/A`, `P -> b Q/A^2`.
fn cylinder(run: &Run) {
    let (q, a, b) = (run.param("Q"), run.param("A"), run.param("b"));
    // At t_end = 0.1 s the transient has decayed by exp(-12.5) = 4e-6.
    assert_close(run, "velocity", run.last("velocity"), q / a, 1e-4);
    assert_close(run, "pressure", run.last("pressure"), b * q / (a * a), 1e-4);
    assert_close(run, "force", run.last("force"), b * q / a, 1e-4);
    // Lightly damped: the first velocity peak overshoots Q/A.
    assert!(
        run.max("velocity") > 1.5 * q / a,
        "overshoot {}",
        run.max("velocity")
    );
}

/// Quarter car lowered onto its wheel: static deflections `ms g/ks` and
/// `(ms + mu) g/kt`, velocities back to zero.
fn quarter_car(run: &Run) {
    let (g, ms, mu) = (run.param("g"), run.param("ms"), run.param("mu"));
    let (ks, kt) = (run.param("ks"), run.param("kt"));
    assert_close(
        run,
        "suspension",
        run.last("suspension_compression"),
        ms * g / ks,
        1e-6,
    );
    assert_close(
        run,
        "tyre",
        run.last("tyre_compression"),
        (ms + mu) * g / kt,
        1e-6,
    );
    assert_close(
        run,
        "body position",
        run.last("body_position"),
        ms * g / ks + (ms + mu) * g / kt,
        1e-6,
    );
    assert!(run.last("body_velocity").abs() < 1e-6);
    assert!(run.last("wheel_velocity").abs() < 1e-6);
}

/// Pump, filter, hose: `P -> r Q`, the filter drops `dp_nom (Q/Q_nom)^2`,
/// the pump works against the sum; the hose fills with `tau = V r/B`.
fn filter(run: &Run) {
    let (q, r) = (run.param("Q"), run.param("r"));
    let dp = run.param("dp_nom") * (q / run.param("Q_nom")).powi(2);
    let tau = run.param("V") * r / run.param("B");
    for t in [tau, 3.0 * tau, run.t_end()] {
        let want = r * q * (1.0 - (-t / tau).exp());
        assert_close(
            run,
            &format!("P({t})"),
            run.at("hose_pressure", t),
            want,
            1e-6,
        );
    }
    assert_close(run, "filter drop", run.min("filter_drop"), dp, 1e-9);
    assert_close(run, "filter drop", run.max("filter_drop"), dp, 1e-9);
    assert_close(
        run,
        "pump pressure",
        run.last("pump_pressure"),
        r * q + dp,
        1e-4,
    );
}

/// The rigid winch: one body of inertia `J1 + J2/N^2` on the motor shaft,
/// `w1 = (T/b_eq)(1 - exp(-t/tau))`.
fn winch_rigid(run: &Run) {
    let p = |n| run.param(n);
    let (t_m, n, j1, j2, b2) = (p("T"), p("N"), p("J1"), p("J2"), p("b2"));
    let (j_eq, b_eq) = (j1 + j2 / (n * n), b2 / (n * n));
    let tau = j_eq / b_eq;
    for t in [0.5, tau, 10.0, run.t_end()] {
        let w1 = t_m / b_eq * (1.0 - (-t / tau).exp());
        assert_close(run, &format!("w1({t})"), run.at("motor_speed", t), w1, 1e-6);
        assert_close(
            run,
            &format!("w2({t})"),
            run.at("drum_speed", t),
            w1 / n,
            1e-6,
        );
    }
    let torque0 = n * t_m * j2 / (n * n * j1 + j2);
    assert_close(
        run,
        "gear torque at t = 0",
        run.at("gear_torque", 0.0),
        torque0,
        1e-6,
    );
    assert_close(run, "one state", run.states[0].len() as f64, 1.0, 0.0);
}

/// The winch with an elastic shaft: the same spin-up once the torsional
/// vibration has died out, the shaft twisted by `b2 w2/ks` at the end.
fn winch_shaft(run: &Run) {
    let p = |n| run.param(n);
    let (t_m, n, j1, j2, b2) = (p("T"), p("N"), p("J1"), p("J2"), p("b2"));
    let (j_eq, b_eq) = (j1 + j2 / (n * n), b2 / (n * n));
    let tau = j_eq / b_eq;
    for t in [tau, 10.0, run.t_end()] {
        let w2 = t_m / b_eq * (1.0 - (-t / tau).exp()) / n;
        assert_close(run, &format!("w2({t})"), run.at("drum_speed", t), w2, 1e-3);
    }
    // The shaft carries the drum's bearing torque and its (slow) acceleration.
    let w2 = run.last("drum_speed");
    let dw2 = t_m / b_eq / n / tau * (-run.t_end() / tau).exp();
    let twist = (b2 * w2 + j2 * dw2) / p("ks");
    assert_close(run, "twist", run.last("twist_angle"), twist, 1e-5);
    assert_close(run, "three states", run.states[0].len() as f64, 3.0, 0.0);
}

/// The relay coil behind the divider, with or without the loop: the
/// Thevenin equivalent `V_th = V R2/(R1 + R2)`, `R_th = R1 R2/(R1 + R2)`.
fn relay(run: &Run) {
    let (v, r1, r2, l) = (
        run.param("V"),
        run.param("R1"),
        run.param("R2"),
        run.param("L"),
    );
    let (v_th, r_th) = (v * r2 / (r1 + r2), r1 * r2 / (r1 + r2));
    let tau = l / r_th;
    let (i, u, i1) = (
        run.series("coil_current"),
        run.series("coil_voltage"),
        run.series("supply_current"),
    );
    for (k, &t) in run.t.iter().enumerate() {
        let want_i = v / r1 * (1.0 - (-t / tau).exp());
        let want_u = v_th * (-t / tau).exp();
        assert!((i[k] - want_i).abs() < 1e-7 * v / r1, "{}: i({t})", run.rel);
        assert!((u[k] - want_u).abs() < 1e-7 * v, "{}: u({t})", run.rel);
        assert!(
            (i1[k] - (v - want_u) / r1).abs() < 1e-7 * v / r1,
            "{}: i1({t})",
            run.rel
        );
    }
}

/// The inlet cavity behind a DCV that closes to `1 - closing` of its area:
/// the open equilibrium `P0` until `t0`, then `P0/(1 - closing)^2`; the
/// first cavity lags while P rises and joins it at steady state.
fn inlet_cavity(run: &Run) {
    let p0 = run.param("P0");
    let want = p0 / (1.0 - run.param("closing")).powi(2);
    assert_close(run, "P0", p0, 2.8600e5, 1e-4);
    assert_close(run, "P(t0)", run.at("P", run.param("t0")), p0, 1e-6);
    assert_close(run, "P(t_end)", run.last("P"), want, 1e-6);
    assert_close(run, "P1(t_end)", run.last("P1"), run.last("P"), 1e-9);
    assert_close(run, "Qv(t_end)", run.last("Qv"), run.param("Qp"), 1e-6);
    let lag = run.at("P", 0.03) - run.at("P1", 0.03);
    assert!(
        lag > 10.0 && lag < 300.0,
        "P1 lags P by {lag} Pa while P rises"
    );
    assert!(run.max("P") <= want * (1.0 + 1e-6), "no overshoot");
}

/// The starter has no DCV yet: with nowhere to go, the pump's flow
/// compresses the oil, `P = P0 + Qp B/V t`.
fn dcv_closed(run: &Run) {
    let rate = run.param("Qp") * run.param("B") / run.param("V");
    let want = run.param("P0") + rate * run.t_end();
    assert_close(run, "P(t_end)", run.last("P"), want, 1e-9);
}

/// Finds the root of `f` in `[lo, hi]` by bisection (`f(lo)` and `f(hi)`
/// of opposite signs).
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let f_lo = f(lo);
    assert!(f_lo * f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The main stage as a direct-acting valve: at steady state the port
/// passes the pump flow (Eq. 4) and the forces balance (Eq. 7 with P1 = 0);
/// the overlap makes the pressure overshoot to about 18.7 bar first.
fn main_stage(run: &Run) {
    let p = |n| run.param(n);
    let (rho, qp, ds, kx, xoo, xo) = (p("rho"), p("Qp"), p("ds"), p("kx"), p("xoo"), p("xo"));
    let (cds, a_s, gjx) = (p("Cds"), p("As"), p("gjx"));
    let area = |x: f64| std::f64::consts::PI * ds * (x - xo);
    let pressure = |x: f64| rho / 2.0 * (qp / (cds * area(x))).powi(2);
    let force = |x: f64| pressure(x) * a_s - kx * (x + xoo) - gjx * area(x) * pressure(x);
    let x = bisect(xo * 1.0001, p("xmax"), force);
    assert_close(run, "x steady", run.last("x"), x, 1e-6);
    assert_close(run, "P steady", run.last("P"), pressure(x), 1e-6);
    assert_close(run, "Qts steady", run.last("Qts"), qp, 1e-6);
    let peak = run.max("P");
    assert!((18.0e5..19.5e5).contains(&peak), "pressure peak {peak}");
    assert!(run.at("P", 0.0066) > 18.0e5, "the peak is near 6.6 ms");
    assert!(
        run.at("P", 0.0165) < 1.9e5,
        "the undershoot is near 16.5 ms"
    );
    assert!(
        (run.at("P", 0.04) / pressure(x) - 1.0).abs() < 0.01,
        "within 1 % at 40 ms"
    );
    assert!(
        run.min("x") < 0.0 && run.at("x", 0.0) < 0.0,
        "starts on the seat"
    );
}

/// The pilot stage: closed (and `P2` following `P1`) below the cracking
/// pressure `ky yo/ap(0)`; at steady state one flow through orifice 2 and
/// the poppet (Eqs. 15, 17) and a force balance on the poppet (Eq. 18).
fn pilot(run: &Run) {
    use std::f64::consts::PI;
    let p = |n| run.param(n);
    let (rho, p1s, dp, beta, ky, yo) = (p("rho"), p("P1s"), p("dp"), p("beta"), p("ky"), p("yo"));
    let (cd2, a2, cdp, gjy) = (p("Cd2"), p("A2"), p("Cdp"), p("gjy"));
    let app = |y: f64| PI * dp * beta.sin() * y - PI * beta.sin().powi(2) * beta.cos() * y * y;
    let ap = |y: f64| PI / 4.0 * (dp - y * (2.0 * beta).sin()).powi(2);
    let k = (cd2 * a2).powi(2);
    let p2 = |y: f64| p1s * k / (k + (cdp * app(y)).powi(2));
    let force = |y: f64| p2(y) * ap(y) - ky * (y + yo) - gjy * app(y) * p2(y);
    let y = bisect(1e-9, 1e-3, force);
    assert_close(run, "y steady", run.last("y"), y, 1e-6);
    assert_close(run, "P2 steady", run.last("P2"), p2(y), 1e-6);
    let q = cdp * app(y) * (2.0 * p2(y) / rho).sqrt();
    assert_close(run, "Qtp steady", run.last("Qtp"), q, 1e-6);
    assert_close(run, "Q2 steady", run.last("Q2"), q, 1e-6);
    // Closed below the cracking pressure, which P2 reaches at t_crack.
    let crack = ky * yo / ap(0.0);
    assert_close(run, "cracking pressure", crack, 99.47e5, 1e-4);
    let t_crack = crack / p1s * p("T_r");
    let (ts, ys, p2s) = (&run.t, run.series("y"), run.series("P2"));
    for k in 0..ts.len() {
        let p1 = p1s * (ts[k] / p("T_r")).min(1.0);
        if ts[k] < t_crack - 2e-4 {
            assert!(ys[k] < 0.0, "{}: closed at t = {}", run.rel, ts[k]);
            assert!(
                (p1 - p2s[k]).abs() < 100.0,
                "{}: P2 follows P1 at t = {}",
                run.rel,
                ts[k]
            );
        }
        if ts[k] > t_crack + 2e-4 {
            assert!(ys[k] > 0.0, "{}: open at t = {}", run.rel, ts[k]);
        }
        if ts[k] >= 0.021 {
            assert!(
                (ys[k] - y).abs() < 1e-6,
                "{}: settled at t = {}",
                run.rel,
                ts[k]
            );
        }
    }
}

/// The assembled valve after the DCV has closed: the pilot opens before the
/// main stage, and the steady state solves the five equations of
/// PARAMETERS.md at rest (one flow through orifices 1, 2 and the poppet;
/// the pump's flow shared by the poppet and the piston port; the piston's
/// and the poppet's force balances).
fn valve(run: &Run) {
    use std::f64::consts::PI;
    let p = |n| run.param(n);
    let (rho, qp, ds, kx, xoo, xo) = (p("rho"), p("Qp"), p("ds"), p("kx"), p("xoo"), p("xo"));
    let (cds, a_s, gjx, cdp, gjy) = (p("Cds"), p("As"), p("gjx"), p("Cdp"), p("gjy"));
    let (dp, beta, ky, yo) = (p("dp"), p("beta"), p("ky"), p("yo"));
    let (g1, g2) = (p("Cd1") * p("A1"), p("Cd2") * p("A2"));
    let app = |y: f64| PI * dp * beta.sin() * y - PI * beta.sin().powi(2) * beta.cos() * y * y;
    let ap = |y: f64| PI / 4.0 * (dp - y * (2.0 * beta).sin()).powi(2);
    // Given the poppet's opening y, everything else follows; the piston's
    // force balance is the residual.
    let state = |y: f64| {
        let p2 = ky * (y + yo) / (ap(y) - gjy * app(y));
        let q = cdp * app(y) * (2.0 * p2 / rho).sqrt();
        let p1 = p2 + rho / 2.0 * (q / g2).powi(2);
        let p0 = p1 + rho / 2.0 * (q / g1).powi(2);
        let area = (qp - q) / (cds * (2.0 * p0 / rho).sqrt());
        let x = xo + area / (PI * ds);
        let residual = (p0 - p1) * a_s - kx * (x + xoo) - gjx * area * p0;
        (residual, p0, p1, p2, x)
    };
    let y = bisect(1e-7, 1e-4, |y| state(y).0);
    let (_, p0, p1, p2, x) = state(y);
    assert_close(run, "y steady", run.last("y"), y, 1e-6);
    assert_close(run, "x steady", run.last("x"), x, 1e-6);
    assert_close(run, "P steady", run.last("P"), p0, 1e-6);
    assert_close(run, "P1 steady", run.last("P1"), p1, 1e-6);
    assert_close(run, "P2 steady", run.last("P2"), p2, 1e-6);
    let p_open = p("P0");
    assert_close(run, "P before t0", run.at("P", p("t0")), p_open, 1e-6);
    let first = |name: &str| {
        let v = run.series(name);
        run.t[(0..v.len()).find(|&k| v[k] > 0.0).expect("it opens")]
    };
    let (t_pilot, t_main) = (first("y"), first("x"));
    assert!(
        p("t0") < t_pilot && t_pilot < t_main,
        "the pilot opens first: {t_pilot} < {t_main}"
    );
    let peak = run.max("P");
    assert!((1.3e7..1.45e7).contains(&peak), "pressure peak {peak}");
}

/// The press: the ram extends at nearly Q/A while the relief valve is
/// shut; at rest the relief valve passes the pump's flow (its static
/// balance, solved here) and the spring holds the ram where k x = A P.
fn press(run: &Run) {
    use std::f64::consts::PI;
    let (q, a, pc) = (run.param("Q"), run.param("A"), run.param("p_relief"));
    // The library's relief valve, with its default poppet.
    let (d, k, cd, rho, beta) = (6e-3, 2e4, 0.61, 870.0, PI / 4.0);
    let ap = PI * d * d / 4.0;
    let flow = |p: f64| {
        let y = ((p - pc) * ap / k).clamp(0.0, d / (2.0 * beta).sin());
        let area = PI * d * beta.sin() * y - PI * beta.sin().powi(2) * beta.cos() * y * y;
        cd * area * (2.0 * p / rho).sqrt()
    };
    let p_held = bisect(pc, 1.1 * pc, |p| flow(p) - q);
    assert_close(run, "P at rest", run.last("P"), p_held, 1e-6);
    assert_close(run, "x at rest", run.last("x"), a * p_held / 5e4, 1e-6);
    assert_close(run, "Q_relief at rest", run.last("Q_relief"), q, 1e-6);
    let v = run.at("v", 0.5);
    assert!(
        v < q / a && v > 0.98 * q / a,
        "the ram extends at nearly Q/A: {v}"
    );
    assert_eq!(run.at("Q_relief", 0.5), 0.0, "the relief valve is shut");
}

/// Exercise 14's solution is the project's model of the valve composed
/// from its parts, verbatim (`tests/compose.rs` checks that it is the flat
/// model, bit for bit).
#[test]
fn the_assembled_valve_is_models_relief_valve_composed() {
    let model = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/relief_valve_composed.bg"),
    )
    .expect("models/relief_valve_composed.bg");
    let solution = read("14-valve-assembly/solution.bg");
    assert_eq!(
        solution.strip_prefix("# expect: clean\n"),
        Some(model.as_str()),
        "docs/exercises/14-valve-assembly/solution.bg must be `# expect: clean` \
         followed by models/relief_valve_composed.bg"
    );
}

#[test]
fn starters_that_simulate_do_what_their_statement_says() {
    for (rel, check) in STARTER_CHECKS {
        check(&simulate(rel));
    }
}

#[test]
fn every_solution_simulates_and_passes_its_check() {
    let solutions: Vec<String> = bg_files()
        .into_iter()
        .filter(|f| f.contains("solution"))
        .collect();
    for rel in &solutions {
        let check = CHECKS
            .iter()
            .find(|(name, _)| name == rel)
            .unwrap_or_else(|| panic!("{rel} has no entry in CHECKS"))
            .1;
        let run = simulate(rel);
        check(&run);
    }
    for (name, _) in CHECKS {
        assert!(
            solutions.iter().any(|s| s == name),
            "CHECKS names {name}, which is not a solution file"
        );
    }
}
