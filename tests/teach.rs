//! Tests of the teaching commands (`bgc::teach`, `bgc explain model.bg`,
//! `bgc equations`): the printed A, B, C, D of textbook models against the
//! matrices derived by hand; every printed relation (junction equations,
//! laws, state equations, outputs) evaluated at a point against the
//! compiled model; the symbolic matrices against the numeric ones; the
//! structure of the step tree; balanced LaTeX; and the transcripts of
//! `docs/teaching.md`.

use bgc::diagnostics::Sink;
use bgc::equations::{derive, Equations, Model};
use bgc::graph::BondGraph;
use bgc::runtime::solver::OdeSystem;
use bgc::teach::derivation::{derivation, state_symbols, Derivation, Relation};
use bgc::teach::term::{Symbol, Term};
use bgc::teach::{explain, render};
use std::collections::HashMap;
use std::process::Command;

const MODELS: &[&str] = &[
    "models/rlc_series.bg",
    "models/mass_spring_damper.bg",
    "models/dc_motor.bg",
    "models/hydraulic_cylinder.bg",
    "models/lc_oscillator.bg",
    "models/rc_circuit.bg",
    "models/two_mass.bg",
    "models/orifice_tank.bg",
    "models/relief_valve.bg",
    "tests/ui/teach/loop_equations.bg",
    "tests/ui/teach/derivative_equations.bg",
    "tests/ui/teach/motor_gear.bg",
    "docs/exercises/09-derivative-causality/solution.bg",
];

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

struct Loaded {
    graph: BondGraph,
    eq: Equations,
    derivation: Derivation,
    model: Model,
    params: Vec<f64>,
}

fn load(path: &str) -> Loaded {
    let checked = bgc::check(&read(path));
    assert!(!checked.has_errors(), "{path}: {:#?}", checked.diagnostics);
    let graph = checked.graph.expect("a graph");
    let causality = checked.causality.expect("a causality");
    let dimensions = checked.dimensions.expect("dimensions");
    let mut sink = Sink::new();
    let eq = derive(&graph, &causality, &dimensions, &mut sink);
    assert!(!sink.has_errors(), "{path}: {:#?}", sink.diagnostics());
    let derivation = derivation(&graph, &causality, &eq);
    let params = graph.param_values(&[]).expect("parameters evaluate");
    let model = eq.compile(&params).expect("compiles");
    Loaded {
        graph,
        eq,
        derivation,
        model,
        params,
    }
}

/// Runs the binary, returns stdout (and asserts it succeeded).
fn bgc(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("bgc runs");
    assert!(
        output.status.success(),
        "bgc {args:?} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("utf-8")
}

/// The numbers of the matrix `name` as printed by `bgc equations`: the
/// last bracket of each of its lines (the numeric one when the symbolic
/// matrix is printed beside it).
fn printed_matrix(text: &str, name: &str) -> Vec<Vec<f64>> {
    let lines: Vec<&str> = text.lines().collect();
    let head = format!("  {name} = ");
    let start = lines
        .iter()
        .position(|l| l.starts_with(&head))
        .unwrap_or_else(|| panic!("no matrix {name} in\n{text}"));
    let indent = " ".repeat(head.len());
    let mut rows = Vec::new();
    for (i, line) in lines[start..].iter().enumerate() {
        if i > 0 && !(line.starts_with(&indent) && line.trim_start().starts_with('[')) {
            break;
        }
        let open = line.rfind('[').expect("a bracket");
        let close = line.rfind(']').expect("a bracket");
        let row: Vec<f64> = line[open + 1..close]
            .split_whitespace()
            .map(|v| v.parse().unwrap_or_else(|_| panic!("{v} in {line}")))
            .collect();
        if !row.is_empty() {
            rows.push(row);
        }
    }
    rows
}

fn assert_matrix(actual: &[Vec<f64>], expected: &[&[f64]], tolerance: f64, what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}: rows {actual:?}");
    for (a, e) in actual.iter().zip(expected) {
        assert_eq!(a.len(), e.len(), "{what}: columns {actual:?}");
        for (x, y) in a.iter().zip(e.iter()) {
            assert!(
                (x - y).abs() <= tolerance * y.abs().max(1.0),
                "{what}: {actual:?} != {expected:?}"
            );
        }
    }
}

/// Checks the printed and the computed matrices of a model against the expected ones.
fn check_matrices(path: &str, a: &[&[f64]], b: &[&[f64]], c: &[&[f64]], d: &[&[f64]]) {
    let text = bgc(&["equations", path]);
    let ss = load(path).derivation.linear.expect("linear");
    for (name, expected, computed) in [
        ("A", a, &ss.a),
        ("B", b, &ss.b),
        ("C", c, &ss.c),
        ("D", d, &ss.d),
    ] {
        // Printed to 6 significant digits.
        assert_matrix(
            &printed_matrix(&text, name),
            expected,
            1e-6,
            &format!("{path} printed {name}"),
        );
        let computed: Vec<Vec<f64>> = computed.iter().filter(|r| !r.is_empty()).cloned().collect();
        assert_matrix(
            &computed,
            expected,
            1e-12,
            &format!("{path} computed {name}"),
        );
    }
}

#[test]
fn rlc_matrices_are_the_textbook_ones() {
    // x = (p_L, q_C): dp/dt = V - R p/L - q/C, dq/dt = p/L; y = (q, i = p/L).
    check_matrices(
        "models/rlc_series.bg",
        &[&[-1.0, -1.0], &[1.0, 0.0]],
        &[&[1.0], &[0.0]],
        &[&[0.0, 1.0], &[1.0, 0.0]],
        &[&[0.0], &[0.0]],
    );
}

#[test]
fn mass_spring_damper_matrices_are_the_textbook_ones() {
    // x = (p, x): dp/dt = -k x - b p/m, dx/dt = p/m; no input; y = (x, v = p/m).
    check_matrices(
        "models/mass_spring_damper.bg",
        &[&[-0.4, -4.0], &[1.0, 0.0]],
        &[],
        &[&[0.0, 1.0], &[1.0, 0.0]],
        &[],
    );
}

#[test]
fn dc_motor_matrices_follow_the_parameters() {
    // x = (p_L = La i, p_J = J w): La i' = V - Ra i - K w, J w' = K i - b w.
    let (ra, la, k, j, b) = (1.0, 1e-3, 0.05, 1e-4, 1e-5);
    check_matrices(
        "models/dc_motor.bg",
        &[&[-ra / la, -k / j], &[k / la, -b / j]],
        &[&[1.0], &[0.0]],
        &[&[1.0 / la, 0.0], &[0.0, 1.0 / j], &[k / la, 0.0]],
        &[&[0.0], &[0.0], &[0.0]],
    );
}

#[test]
fn loops_are_eliminated_in_the_matrices() {
    // L di/dt = V - (R1 + R2 R3/(R2 + R3)) i with R1 = 1, R2 = R3 = 2, L = 1;
    // i2 = i/2.
    check_matrices(
        "tests/ui/teach/loop_equations.bg",
        &[&[-2.0]],
        &[&[1.0]],
        &[&[1.0], &[0.5]],
        &[&[0.0], &[0.0]],
    );
    // Two tanks on one pressure: dq1/dt = Q C1/(C1 + C2); p = q1/C1, q2 = C2 q1/C1.
    check_matrices(
        "tests/ui/teach/derivative_equations.bg",
        &[&[0.0]],
        &[&[1.0 / 3.0]],
        &[&[1e9], &[2.0]],
        &[&[0.0], &[0.0]],
    );
}

#[test]
fn nonlinear_models_have_no_matrices() {
    for path in ["models/orifice_tank.bg", "models/relief_valve.bg"] {
        let reason = load(path).derivation.linear.expect_err("not linear");
        assert!(reason.contains("not linear"), "{path}: {reason}");
    }
}

#[test]
fn relief_valve_prints_seven_state_equations() {
    let text = bgc(&["equations", "models/relief_valve.bg"]);
    let section: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("(c)"))
        .skip(1)
        .take_while(|l| l.starts_with("  d"))
        .collect();
    let names: Vec<&str> = section
        .iter()
        .map(|l| l.trim().split(" = ").next().unwrap_or(""))
        .collect();
    assert_eq!(
        names,
        [
            "de_C3/dt",
            "dq_C14/dt",
            "df_Ix/dt",
            "de_C23/dt",
            "de_C29/dt",
            "dq_C35/dt",
            "df_Iy/dt"
        ],
        "{text}"
    );
    let latex = bgc(&["equations", "--latex", "models/relief_valve.bg"]);
    assert!(latex.contains("\\dot{e}_{C3} &= "), "{latex}");
}

/// The value of every symbol of a derivation at `(t, x)`: parameters,
/// states, bond variables (from the compiled model), signals, outputs.
fn environment(l: &mut Loaded, t: f64, x: &[f64]) -> HashMap<String, f64> {
    let mut env = HashMap::new();
    for (p, v) in l.graph.params.iter().zip(&l.params) {
        env.insert(p.name.clone(), *v);
    }
    for (s, v) in state_symbols(&l.graph, &l.eq).iter().zip(x) {
        env.insert(s.text.clone(), *v);
    }
    let mut bonds = vec![0.0; 2 * l.eq.bonds.len()];
    l.model.bond_values(t, x, &mut bonds);
    for (k, b) in l.eq.bonds.iter().enumerate() {
        for (effort, v) in [(true, bonds[2 * k]), (false, bonds[2 * k + 1])] {
            env.insert(bgc::teach::names::bond_var(&b.name, effort).text, v);
        }
    }
    for s in &l.derivation.signals {
        let Term::Sym(name) = &s.sides[0] else {
            panic!("a signal is a name")
        };
        let value = s.sides[1].eval(&lookup(&env), t);
        env.insert(name.text.clone(), value);
    }
    env
}

fn lookup(env: &HashMap<String, f64>) -> impl Fn(&Symbol) -> f64 + '_ {
    move |s: &Symbol| {
        *env.get(&s.text)
            .unwrap_or_else(|| panic!("no value for `{}`", s.text))
    }
}

/// Evaluates each side of a relation; `None` for a side that is the
/// derivative of something that is not a state.
fn sides(
    r: &Relation,
    env: &HashMap<String, f64>,
    derivatives: &HashMap<String, f64>,
    t: f64,
) -> Option<Vec<f64>> {
    r.sides
        .iter()
        .map(|side| match side {
            Term::Dot(s) => derivatives.get(&s.text).copied(),
            other => Some(other.eval(&lookup(env), t)),
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300) || (a - b).abs() < 1e-12
}

#[test]
fn every_printed_relation_holds_in_the_compiled_model() {
    for path in MODELS {
        let mut l = load(path);
        let n = l.eq.n_states();
        // A point away from zero so that every term counts.
        let t = 0.123;
        let x: Vec<f64> = l
            .model
            .x0
            .iter()
            .enumerate()
            .map(|(i, v)| v * 1.1 + 1e-3 * (i as f64 + 1.0) * v.abs().max(1e-3))
            .collect();
        let modes = l.model.true_modes(t, &x);
        let mut dx = vec![0.0; n];
        l.model.rhs(t, &x, &modes, &mut dx);
        let env = environment(&mut l, t, &x);
        let derivatives: HashMap<String, f64> = state_symbols(&l.graph, &l.eq)
            .iter()
            .zip(&dx)
            .map(|(s, v)| (s.text.clone(), *v))
            .collect();
        let mut outputs = vec![0.0; l.eq.outputs.len()];
        l.model.outputs(t, &x, &mut outputs);
        let d = &l.derivation;
        let mut checked = 0;
        let groups = d
            .junctions
            .iter()
            .chain(&d.laws)
            .chain(&d.loops)
            .flat_map(|b| &b.relations)
            .chain(&d.states);
        let mut env = env;
        for r in groups {
            // A relation that names something new defines it (`q_C = C*e`
            // of a storage element in derivative causality).
            if let Term::Sym(s) = &r.sides[0] {
                let energy = s.text.starts_with("q_") || s.text.starts_with("p_");
                if energy && !env.contains_key(&s.text) {
                    let value = r.sides[1].eval(&lookup(&env), t);
                    env.insert(s.text.clone(), value);
                    continue;
                }
            }
            let Some(values) = sides(r, &env, &derivatives, t) else {
                continue;
            };
            for v in &values[1..] {
                assert!(
                    close(values[0], *v),
                    "{path}: {} gives {values:?}",
                    r.sides
                        .iter()
                        .map(Term::text)
                        .collect::<Vec<_>>()
                        .join(" = ")
                );
            }
            checked += 1;
        }
        for (r, y) in d.outputs.iter().zip(&outputs) {
            for side in &r.sides[1..] {
                let v = side.eval(&lookup(&env), t);
                assert!(
                    close(v, *y),
                    "{path}: output {} = {} = {v}, model {y}",
                    r.sides[0].text(),
                    side.text()
                );
            }
            checked += 1;
        }
        assert!(checked >= n, "{path}: only {checked} relations checked");
        assert_eq!(d.states.len(), n, "{path}");
    }
}

#[test]
fn symbolic_matrices_equal_the_numeric_ones() {
    let mut seen = 0;
    for path in MODELS {
        let l = load(path);
        let Ok(ss) = &l.derivation.linear else {
            continue;
        };
        let symbolic = ss.symbolic.as_ref().expect("symbolic matrices");
        let mut env: HashMap<String, f64> = l
            .graph
            .params
            .iter()
            .zip(&l.params)
            .map(|(p, v)| (p.name.clone(), *v))
            .collect();
        env.insert("t".to_string(), 0.0);
        for (name, sym, num) in [
            ("A", &symbolic.a, &ss.a),
            ("B", &symbolic.b, &ss.b),
            ("C", &symbolic.c, &ss.c),
            ("D", &symbolic.d, &ss.d),
        ] {
            for (row_s, row_n) in sym.iter().zip(num) {
                for (s, v) in row_s.iter().zip(row_n) {
                    let value = s.eval(&lookup(&env), 0.0);
                    assert!(
                        close(value, *v),
                        "{path}: {name} entry {} = {value}, not {v}",
                        s.text()
                    );
                }
            }
        }
        seen += 1;
    }
    assert!(seen >= 7, "only {seen} linear models");
}

#[test]
fn the_step_tree_follows_the_parents() {
    for path in MODELS.iter().chain(&["tests/ui/teach/conflict_explain.bg"]) {
        let checked = bgc::check(&read(path));
        let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) else {
            panic!("{path} has a causality");
        };
        let e = explain::explain(graph, causality);
        assert_eq!(e.steps.len(), causality.steps.len(), "{path}");
        let number: HashMap<usize, &str> = e
            .steps
            .iter()
            .map(|s| (s.step, s.number.as_str()))
            .collect();
        assert_eq!(
            number.len(),
            causality.steps.len(),
            "{path}: each step once"
        );
        for s in &e.steps {
            match causality.steps[s.step].parent {
                Some(p) => {
                    let parent = number[&p].trim_end_matches('.');
                    assert!(
                        s.number.starts_with(&format!("{parent}.")),
                        "{path}: {} under {parent}",
                        s.number
                    );
                    assert_eq!(
                        s.depth,
                        parent.matches('.').count() + 1,
                        "{path}: {}",
                        s.number
                    );
                }
                None => assert_eq!(s.depth, 0, "{path}"),
            }
            if causality.steps[s.step].conflict {
                assert!(
                    s.notes.iter().any(|n| n.starts_with("conflict")),
                    "{path}: {s:?}"
                );
            }
        }
        let text = e.text();
        let states = causality.storage.iter().filter(|s| s.integral).count();
        assert!(
            text.contains(&format!("States: {states} ")),
            "{path}:\n{text}"
        );
    }
}

/// Every `{` has its `}` and every `\begin{x}` its `\end{x}`, in order.
fn balanced_latex(text: &str) -> Result<(), String> {
    let mut depth = 0i32;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                chars.next();
            }
            '%' => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth < 0 {
                    return Err("a `}` too many".to_string());
                }
            }
            _ => {}
        }
    }
    if depth != 0 {
        return Err(format!("{depth} unclosed `{{`"));
    }
    let mut stack = Vec::new();
    for part in text.split("\\").skip(1) {
        for (kind, open) in [("begin{", true), ("end{", false)] {
            if let Some(rest) = part.strip_prefix(kind) {
                let name = rest.split('}').next().unwrap_or("");
                if open {
                    stack.push(name.to_string());
                } else if stack.pop().as_deref() != Some(name) {
                    return Err(format!("\\end{{{name}}} without its \\begin"));
                }
            }
        }
    }
    if let Some(open) = stack.pop() {
        return Err(format!("\\begin{{{open}}} not closed"));
    }
    Ok(())
}

#[test]
fn latex_is_balanced() {
    for path in MODELS {
        let l = load(path);
        let latex = render::latex(&l.derivation);
        if let Err(e) = balanced_latex(&latex) {
            panic!("{path}: {e}\n{latex}");
        }
        assert!(!latex.contains("NaN"), "{path}");
        let text = render::text(&l.derivation);
        assert!(!text.contains("NaN"), "{path}:\n{text}");
    }
}

/// Runs the binary in `dir`, returns stdout whatever the exit code.
fn bgc_stdout(dir: &std::path::Path, args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("bgc runs");
    String::from_utf8(output.stdout).expect("utf-8")
}

/// Each `$ bgc ...` line of the guide, up to the end of its block, is what
/// the command prints. A model file `NAME.bg` the repository does not have
/// is the guide's ```bg block of `model NAME`, written to a scratch directory.
#[test]
fn teaching_guide_transcripts_are_real() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scratch = std::env::temp_dir().join(format!("bgc-teach-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).expect("scratch directory");
    let guide = read("docs/teaching.md");
    let mut found = 0;
    let mut models: HashMap<String, String> = HashMap::new();
    let mut lines = guide.lines();
    while let Some(line) = lines.next() {
        if line.starts_with("```bg") {
            let mut model = String::new();
            for l in lines.by_ref() {
                if l.starts_with("```") {
                    break;
                }
                model.push_str(l);
                model.push('\n');
            }
            let name = model
                .lines()
                .find_map(|l| l.strip_prefix("model "))
                .and_then(|l| l.split_whitespace().next())
                .expect("a model name");
            models.insert(format!("{name}.bg"), model);
            continue;
        }
        let Some(command) = line.strip_prefix("$ bgc ") else {
            continue;
        };
        let args: Vec<&str> = command.split_whitespace().collect();
        let file = args.last().copied().unwrap_or_default();
        let dir = if root.join(file).exists() {
            root.clone()
        } else {
            let model = models
                .get(file)
                .unwrap_or_else(|| panic!("no model {file}"));
            std::fs::write(scratch.join(file), model).expect("scratch model");
            scratch.clone()
        };
        let mut expected = String::new();
        for l in lines.by_ref() {
            if l.starts_with("```") {
                break;
            }
            expected.push_str(l);
            expected.push('\n');
        }
        assert_eq!(
            bgc_stdout(&dir, &args),
            expected,
            "docs/teaching.md: `bgc {command}`"
        );
        found += 1;
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(found >= 4, "the guide shows the commands");
}

/// A chain of `n` masses, springs and dampers (as in `benches/pipeline.rs`).
fn chain(n: usize) -> String {
    let mut s =
        String::from("model chain\nparam m = 1\nparam k = 100\nparam b = 0.5\nparam F = 1\n");
    s.push_str("Se force = F\nbond f: force -> v1\n");
    for i in 1..=n {
        s.push_str(&format!("1 v{i}\nI m{i} = m\nbond m{i}: v{i} -> m{i}\n"));
        s.push_str(&format!(
            "0 s{i}\nC k{i} = 1/k\nR b{i} = b\nbond ks{i}: s{i} -> k{i}\n"
        ));
        s.push_str(&format!(
            "1 d{i}\nbond bd{i}: d{i} -> b{i}\nbond sd{i}: s{i} -> d{i}\n"
        ));
        s.push_str(&format!("bond vs{i}: v{i} -> s{i}\n"));
        if i < n {
            s.push_str(&format!("bond sv{i}: s{i} -> v{}\n", i + 1));
        } else {
            s.push_str(&format!("Sf wall = 0\nbond w: s{i} -> wall\n"));
        }
    }
    s
}

#[test]
fn large_models_get_equations_but_no_dense_matrices() {
    for (n, linear) in [(20, true), (21, false)] {
        let checked = bgc::check(&chain(n));
        assert!(!checked.has_errors(), "{:#?}", checked.diagnostics);
        let (graph, causality) = (checked.graph.unwrap(), checked.causality.unwrap());
        let dimensions = checked.dimensions.unwrap();
        let eq = derive(&graph, &causality, &dimensions, &mut Sink::new());
        let d = derivation(&graph, &causality, &eq);
        assert_eq!(d.states.len(), 2 * n);
        match (&d.linear, linear) {
            (Ok(ss), true) => assert_eq!(ss.a.len(), 2 * n),
            (Err(why), false) => assert!(why.contains("more than the 40"), "{why}"),
            (other, _) => panic!("chain of {n}: {other:?}"),
        }
    }
}

/// The poles of `A` (nalgebra's eigenvalues) read as a student would.
#[test]
fn poles_of_the_textbook_models() {
    use bgc::teach::poles::{poles, Pole};
    // RLC, R = L = C = 1: s^2 + s + 1, wn = 1, zeta = 0.5.
    let p = poles(&[vec![-1.0, -1.0], vec![1.0, 0.0]]).unwrap();
    assert_eq!(p.len(), 1);
    assert!((p[0].natural_frequency() - 1.0).abs() < 1e-12);
    assert!((p[0].damping_ratio() - 0.5).abs() < 1e-12);
    // Mass-spring-damper m = 1, k = 4, b = 0.4: wn = 2, zeta = 0.1.
    let p = poles(&[vec![-0.4, -4.0], vec![1.0, 0.0]]).unwrap();
    assert!((p[0].natural_frequency() - 2.0).abs() < 1e-12);
    assert!((p[0].damping_ratio() - 0.1).abs() < 1e-12);
    // Real poles, slowest first, with their time constants.
    let p = poles(&[
        vec![-1.0, 0.0, 0.0],
        vec![0.0, -10.0, 0.0],
        vec![0.0, 0.0, 0.0],
    ])
    .unwrap();
    assert_eq!(
        p,
        [
            Pole { re: 0.0, im: 0.0 },
            Pole { re: -1.0, im: 0.0 },
            Pole { re: -10.0, im: 0.0 }
        ]
    );
    assert!(p[0].meaning().contains("integrator"));
    assert!(
        p[1].meaning().contains("time constant 1 s"),
        "{}",
        p[1].meaning()
    );
    assert!(poles(&[vec![1.0, f64::NAN], vec![0.0, 1.0]]).is_none());
    // The command prints them for the RLC.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["equations", "models/rlc_series.bg"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("natural frequency 1 rad/s, damping ratio 0.5"),
        "{text}"
    );
}

/// A diode law that a loop solves by iteration, in each written form:
/// part (b) shows it with the residual the loop drives to zero and the
/// unknown it iterates on, and that unknown is one of the loop's in part
/// (c). At the loop's solution, as the compiled model finds it at t = 4
/// ms and 14 ms, the residual is zero to round-off: part (b) says what
/// `bgc sim` solves.
#[test]
fn a_law_solved_on_a_loop_shows_its_residual_and_unknown() {
    for (path, expected) in [
        ("tests/loops/series_exp.bg", 1),
        ("tests/loops/series_ln.bg", 2),
        ("tests/loops/oring_mix.bg", 1),
        ("tests/loops/oring_pow.bg", 1),
    ] {
        let mut l = load(path);
        let solved_for: Vec<String> = l
            .derivation
            .loops
            .iter()
            .flat_map(|b| &b.relations)
            .filter_map(|r| r.note.as_deref()?.strip_prefix("solved for "))
            .map(str::to_string)
            .collect();
        for t in [4e-3, 14e-3] {
            let env = environment(&mut l, t, &[]);
            let amps = env
                .iter()
                .filter(|(k, _)| k.starts_with('f'))
                .map(|(_, v)| v.abs())
                .fold(0.0, f64::max);
            let mut found = 0;
            for r in l.derivation.laws.iter().flat_map(|b| &b.relations) {
                let Some(unknown) = r.note.as_deref().and_then(|n| {
                    n.strip_prefix("iterated on ")?
                        .strip_suffix(": driven to zero")
                }) else {
                    continue;
                };
                found += 1;
                assert!(
                    solved_for.iter().any(|s| s == unknown),
                    "{path}: {unknown} is not an unknown of the loop ({solved_for:?})"
                );
                assert_eq!(r.sides[0].text(), "0", "{path}");
                let residual = r.sides[1].eval(&lookup(&env), t);
                assert!(
                    residual.abs() <= 1e-9 * amps + 1e-15,
                    "{path}, t = {t}: {} = {residual} (currents up to {amps} A)",
                    r.sides[1].text()
                );
            }
            assert_eq!(found, expected, "{path}: laws iterated on");
        }
    }
}
