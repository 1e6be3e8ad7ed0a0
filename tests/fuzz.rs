//! Property tests of the front end: whatever the input, `bgc::check` does not
//! panic, every label of every diagnostic lies within the source (on char
//! boundaries, in its file), and rendering the diagnostics does not panic; nor do the
//! listings of the graph and the causality (with errors too), nor the
//! teaching commands (`bgc explain`, `bgc equations`) on what it accepts;
//! an input that checks clean is also simulated (a bounded run), without panic.
//!
//! Inputs: random strings, every model in `models/`, `tests/ui/` and the
//! standard library truncated at a random char boundary, and those models
//! mutated (lines and tokens deleted, duplicated or swapped, names replaced,
//! junk inserted). Imports are served from memory (the ui tests' imported
//! files, and the model itself as `self.bg`), and every label must lie in a
//! file of the model. Fixed tests cover what random text rarely reaches:
//! recursive and deeply nested submodels, and a model of 1000 instances.
//! A panic found here is fixed in the front end and its input added under
//! `tests/ui/` so that it stays fixed.

use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn collect_models(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect_models(&path, out);
        } else if path.extension().is_some_and(|e| e == "bg") {
            out.push(path);
        }
    }
}

/// The seed models: `models/*.bg` and the ui tests, read once.
fn seeds() -> &'static [String] {
    static SEEDS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    SEEDS.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let mut paths = Vec::new();
        collect_models(&root.join("models"), &mut paths);
        collect_models(&root.join("tests/ui"), &mut paths);
        collect_models(&root.join("lib/std"), &mut paths);
        paths.sort();
        let seeds: Vec<String> = paths
            .iter()
            .filter_map(|p| std::fs::read_to_string(p).ok())
            .collect();
        assert!(!seeds.is_empty(), "no seed models found");
        seeds
    })
}

/// Files the models may import, from memory: the files of the ui tests'
/// `imported/` folders by their names there, and `self.bg`, the model being
/// checked (so that a mutation can make it import itself).
struct MemoryLoader<'a> {
    this: &'a str,
}

fn imported_files() -> &'static [(String, String)] {
    static FILES: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    FILES.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/ui/submodels/imported");
        let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
            .map(|entries| {
                entries
                    .flatten()
                    .filter_map(|e| {
                        let name = e.file_name().to_string_lossy().into_owned();
                        Some((name, std::fs::read_to_string(e.path()).ok()?))
                    })
                    .collect()
            })
            .unwrap_or_default();
        files.sort();
        files
    })
}

impl bgc::elaborate::Loader for MemoryLoader<'_> {
    fn load(&mut self, _: &str, _: &str, path: &str) -> Result<bgc::elaborate::LoadedFile, String> {
        let name = path.rsplit('/').next().unwrap_or(path);
        let text = if name == "self.bg" {
            Some(self.this.to_string())
        } else {
            imported_files()
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, t)| t.clone())
        };
        text.map(|text| bgc::elaborate::LoadedFile {
            key: name.to_string(),
            name: name.to_string(),
            text,
        })
        .ok_or_else(|| format!("no file {name}"))
    }
}

fn root() -> bgc::elaborate::RootFile {
    bgc::elaborate::RootFile {
        key: "self.bg".to_string(),
        name: "self.bg".to_string(),
    }
}

/// Every label of a diagnostic lies in a file of the model (its span, with
/// the instance's expansion undone, within one file's text and on char
/// boundaries), and the diagnostic renders.
fn labels_in_files(
    sources: &bgc::syntax::SourceMap,
    diagnostic: &bgc::diagnostics::Diagnostic,
) -> Result<(), TestCaseError> {
    for label in &diagnostic.labels {
        let span = sources.original(label.span);
        let file = sources
            .files()
            .iter()
            .rev()
            .find(|f| f.base <= span.start())
            .expect("a file at or before every offset");
        let (start, end) = (
            span.start() - file.base,
            span.end().saturating_sub(file.base),
        );
        prop_assert!(
            start <= end && end <= file.text.len(),
            "{} label {}..{} outside {} ({} bytes): {:?}",
            diagnostic.code,
            start,
            end,
            file.name,
            file.text.len(),
            diagnostic.message
        );
        prop_assert!(
            file.text.is_char_boundary(start) && file.text.is_char_boundary(end),
            "{} label {}..{} not on char boundaries: {:?}",
            diagnostic.code,
            start,
            end,
            diagnostic.message
        );
    }
    prop_assert!(!diagnostic.message.is_empty(), "empty message");
    let _ = bgc::diagnostics::render::render_plain_map(sources, std::slice::from_ref(diagnostic));
    let _ = bgc::diagnostics::render::to_json_map(sources, diagnostic);
    Ok(())
}

/// Runs the front end on `source` and checks the properties.
fn check_source(source: &str) -> Result<(), TestCaseError> {
    let checked = bgc::check_file(
        &root(),
        source,
        &mut MemoryLoader { this: source },
        &mut bgc::graph::NoFiles,
        &bgc::CheckOptions::default(),
    );
    for diagnostic in &checked.diagnostics {
        labels_in_files(&checked.sources, diagnostic)?;
    }
    // The listings of `--dump graph` and `--dump causality` are shown for
    // graphs with errors too.
    if let Some(graph) = &checked.graph {
        let _ = bgc::graph::dump::dump(graph);
    }
    if let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) {
        let _ = bgc::causality::dump::dump(graph, causality);
        let _ = bgc::teach::explain::explain(graph, causality).text();
        if let Some(flat) = &checked.flat {
            let _ = bgc::draw::word::scene(flat, graph, causality);
        }
        if !checked.has_errors() {
            let mut sink = bgc::diagnostics::Sink::new();
            let dimensions = checked.dimensions.as_ref().expect("dimensions");
            let equations = bgc::equations::derive(graph, causality, dimensions, &mut sink);
            if !sink.has_errors() {
                let d = bgc::teach::derivation::derivation(graph, causality, &equations);
                let _ = (bgc::teach::render::text(&d), bgc::teach::render::latex(&d));
            }
        }
    }
    if !checked.has_errors() {
        simulate_source(source)?;
    }
    Ok(())
}

/// A model that checks clean also derives and simulates without panicking
/// (a bounded run), every failure is a diagnostic with spans in the source,
/// and no row carries a non-finite value.
fn simulate_source(source: &str) -> Result<(), TestCaseError> {
    use bgc::sim::run::{self, Overrides, RunError};
    let derived = bgc::derive_file(
        &root(),
        source,
        &mut MemoryLoader { this: source },
        &mut bgc::graph::NoFiles,
        &bgc::CheckOptions::default(),
    );
    let Some(eqs) = &derived.equations else {
        return Ok(());
    };
    let ov = Overrides::from(run::Given {
        max_steps: Some(2_000),
        ..Default::default()
    });
    let Ok(mut plan) = run::plan(eqs, &ov) else {
        return Ok(());
    };
    plan.settings.dt = plan.settings.dt.max(plan.settings.t_end / 200.0);
    let mut finite = true;
    let (_, outcome) = run::simulate(eqs, &plan, &mut |_, v| {
        finite &= v.iter().all(|x| x.is_finite());
        Ok(())
    });
    prop_assert!(finite, "a non-finite value was handed on");
    if let Err(RunError::Model(d)) = outcome {
        labels_in_files(&derived.checked.sources, &d)?;
    }
    Ok(())
}

/// Splits text into words, runs of blanks and single other characters, so
/// that joining the pieces gives the text back.
fn tokens(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let class = |c: char| {
        if c.is_alphanumeric() || c == '_' || c == '.' {
            0
        } else if c.is_whitespace() {
            1
        } else {
            2
        }
    };
    for c in text.chars() {
        match out.last_mut() {
            Some(last) if class(c) != 2 && last.chars().next().map(class) == Some(class(c)) => {
                last.push(c)
            }
            _ => out.push(c.to_string()),
        }
    }
    out
}

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    DeleteToken(usize),
    DuplicateToken(usize),
    SwapTokens(usize, usize),
    ReplaceName(usize, String),
    InsertJunk(usize, String),
}

/// Text that the grammar gives meaning to, to reach deeper than random bytes.
const FRAGMENTS: &[&str] = &[
    "0",
    "1",
    "Se",
    "Sf",
    "MSe",
    "MSf",
    "C",
    "I",
    "R",
    "TF",
    "GY",
    "MTF",
    "MGY",
    "bond",
    "param",
    "let",
    "fn",
    "init",
    "output",
    "sim",
    "model",
    "submodel",
    "use",
    "as",
    "if",
    "else",
    "der",
    "->",
    "|->",
    "->|",
    "<-",
    "=",
    ";",
    ",",
    ".",
    ":",
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    "\"",
    "#",
    "e",
    "f",
    "q",
    "p",
    "t",
    "pi",
    "e[1]",
    "f[x]",
    "1e999",
    "0/0",
    "1/0",
    "-",
    "^",
    "\n",
    "é",
    "→",
    "∞",
    "\u{0}",
    "\t",
    "x.y.z",
    "9999999999999999999999",
    "import",
    "input",
    "for",
    "in",
    "..",
    "[1..3]",
    "[i+1]",
    "[0]",
    "cell[2].left",
    "std.hydraulics",
    "import std.mechanics",
    "import \"self.bg\"",
    "import \"parts.bg\"",
    "Orifice o(A = 1e-6)",
    "Mass m(m = 1)",
    "Volume v",
    "for i in 1..2 {",
    "submodel S(a, b) {",
];

fn name_strategy() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-zA-Z_][a-zA-Z0-9_]{0,6}",
        proptest::sample::select(FRAGMENTS).prop_map(str::to_string),
    ]
}

fn junk_strategy() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::collection::vec(proptest::sample::select(FRAGMENTS), 1..6)
            .prop_map(|parts| parts.join(" ")),
        ".{0,12}",
    ]
}

fn mutation_strategy() -> impl Strategy<Value = Mutation> {
    let index = 0usize..10_000;
    prop_oneof![
        index.clone().prop_map(Mutation::DeleteLine),
        index.clone().prop_map(Mutation::DuplicateLine),
        (index.clone(), index.clone()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        index.clone().prop_map(Mutation::DeleteToken),
        index.clone().prop_map(Mutation::DuplicateToken),
        (index.clone(), index.clone()).prop_map(|(a, b)| Mutation::SwapTokens(a, b)),
        (index.clone(), name_strategy()).prop_map(|(a, n)| Mutation::ReplaceName(a, n)),
        (index, junk_strategy()).prop_map(|(a, j)| Mutation::InsertJunk(a, j)),
    ]
}

fn mutate(source: &str, mutation: &Mutation) -> String {
    let lines = || -> Vec<String> { source.split('\n').map(str::to_string).collect() };
    match mutation {
        Mutation::DeleteLine(i) => {
            let mut l = lines();
            let i = i % l.len();
            l.remove(i);
            l.join("\n")
        }
        Mutation::DuplicateLine(i) => {
            let mut l = lines();
            let i = i % l.len();
            l.insert(i, l[i].clone());
            l.join("\n")
        }
        Mutation::SwapLines(a, b) => {
            let mut l = lines();
            let n = l.len();
            l.swap(a % n, b % n);
            l.join("\n")
        }
        Mutation::DeleteToken(i)
        | Mutation::DuplicateToken(i)
        | Mutation::SwapTokens(i, _)
        | Mutation::ReplaceName(i, _)
        | Mutation::InsertJunk(i, _) => {
            let mut t = tokens(source);
            if t.is_empty() {
                t.push(String::new());
            }
            let n = t.len();
            let i = i % n;
            match mutation {
                Mutation::DeleteToken(_) => {
                    t.remove(i);
                }
                Mutation::DuplicateToken(_) => t.insert(i, t[i].clone()),
                Mutation::SwapTokens(_, b) => t.swap(i, b % n),
                Mutation::ReplaceName(_, name) => {
                    // Prefer a word, so that names are what gets replaced.
                    let word = (0..n)
                        .map(|k| (i + k) % n)
                        .find(|&k| t[k].chars().next().is_some_and(char::is_alphanumeric))
                        .unwrap_or(i);
                    t[word] = name.clone();
                }
                Mutation::InsertJunk(_, junk) => t.insert(i, junk.clone()),
                _ => unreachable!(),
            }
            t.concat()
        }
    }
}

proptest! {
    // Failures are turned into ui tests by hand, not saved beside the test.
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_strings_do_not_panic(source in ".{0,200}") {
        check_source(&source)?;
    }

    #[test]
    fn random_fragments_do_not_panic(
        parts in proptest::collection::vec(proptest::sample::select(FRAGMENTS), 0..40)
    ) {
        check_source(&parts.join(" "))?;
    }

    #[test]
    fn truncated_models_do_not_panic(model in 0usize..10_000, cut in 0usize..1_000_000) {
        let seeds = seeds();
        let source = &seeds[model % seeds.len()];
        let mut cut = cut % (source.len() + 1);
        while !source.is_char_boundary(cut) {
            cut -= 1;
        }
        check_source(&source[..cut])?;
    }

    #[test]
    fn mutated_models_do_not_panic(
        model in 0usize..10_000,
        mutations in proptest::collection::vec(mutation_strategy(), 1..6)
    ) {
        let seeds = seeds();
        let mut source = seeds[model % seeds.len()].clone();
        for mutation in &mutations {
            source = mutate(&source, mutation);
        }
        check_source(&source)?;
    }
}

/// Every truncation of the models at a line end, exhaustively: cheap, and
/// it covers each statement cut off after its last complete line.
#[test]
fn models_cut_at_every_line_do_not_panic() {
    for source in seeds() {
        for (at, _) in source.match_indices('\n') {
            if let Err(error) = check_source(&source[..at]) {
                panic!("{error}");
            }
        }
    }
}

/// A chain of `depth` submodels, each holding an instance of the next, the
/// last a capacitor: a model of one state, `depth` instances deep.
fn nested(depth: usize) -> String {
    let mut s = String::from("model nested\n");
    for level in 1..depth {
        s.push_str(&format!(
            "submodel S{level}(a) {{\n  S{next} inner\n  bond 1: a -> inner.a\n}}\n",
            next = level + 1
        ));
    }
    s.push_str(&format!(
        "submodel S{depth}(a) {{\n  C c = 1\n  bond 1: a -> c\n}}\n"
    ));
    s.push_str("Sf source = 1\nS1 top\nbond 1: source -> top.a\n");
    s
}

#[test]
fn deep_nesting_is_expanded_or_reported() {
    // Within the limit: one bond through every port, named at the top.
    let checked = bgc::check(&nested(60));
    assert!(checked.diagnostics.is_empty(), "{:#?}", checked.diagnostics);
    let graph = checked.graph.expect("a graph");
    assert_eq!(graph.bond_count(), 1);
    assert!(graph.bond_by_name("1").is_some());
    let c = "top.".to_string() + &"inner.".repeat(59) + "c";
    assert!(graph.node_by_name(&c).is_some(), "{c}");
    // Past it: reported once, without a stack overflow.
    let checked = bgc::check(&nested(500));
    let codes: Vec<&str> = checked
        .diagnostics
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(codes, ["E0067"], "{:#?}", checked.diagnostics);
    check_source(&nested(500)).unwrap();
}

#[test]
fn recursive_submodels_are_reported() {
    for source in [
        // Directly, and through another submodel.
        "model r\nsubmodel A(p) {\n  A again\n  bond 1: p -> again.p\n}\nSf s = 1\nA a\nbond 1: s -> a.p\n",
        "model r\nsubmodel A(p) {\n  B b\n  bond 1: p -> b.p\n}\nsubmodel B(p) {\n  A a\n  bond 1: p -> a.p\n}\nSf s = 1\nA a\nbond 1: s -> a.p\n",
        // In an array and a loop.
        "model r\nsubmodel A(p) {\n  A many[1..3]\n  for i in 1..3 {\n    bond b[i]: p -> many[i].p\n  }\n}\nSf s = 1\nA a\nbond 1: s -> a.p\n",
    ] {
        let checked = bgc::check(source);
        let codes: Vec<&str> = checked.diagnostics.iter().map(|d| d.code.as_str()).collect();
        assert!(codes.contains(&"E0067"), "{source}\n{:#?}", checked.diagnostics);
        check_source(source).unwrap();
    }
    // A file that imports itself.
    check_source("model r\nimport \"self.bg\"\nSf s = 1\nR r = 1\nbond 1: s -> r\n").unwrap();
    let checked = bgc::check_file(
        &root(),
        "model r\nimport \"self.bg\"\n",
        &mut MemoryLoader {
            this: "model r\nimport \"self.bg\"\n",
        },
        &mut bgc::graph::NoFiles,
        &bgc::CheckOptions::default(),
    );
    assert_eq!(checked.diagnostics[0].code.as_str(), "E0069");
}

#[test]
fn a_model_of_a_thousand_instances_checks() {
    // The benchmark chain written with an array and a loop: 1000 cells,
    // each a mass, a spring and a damper. (Its check time, against the flat
    // chain's, is in `cargo bench --bench pipeline`.)
    #[path = "../benches/common/mod.rs"]
    mod common;
    let checked = bgc::check(&common::composed_chain(1000));
    assert!(checked.diagnostics.is_empty(), "{:#?}", checked.diagnostics);
    let flat = checked.flat.as_ref().expect("a flat model");
    assert_eq!(flat.instances.len(), 1000);
    let graph = checked.graph.as_ref().expect("a graph");
    assert_eq!(graph.bond_count(), 6001);
    let states = checked
        .causality
        .as_ref()
        .expect("causality")
        .storage
        .iter()
        .filter(|s| s.state.is_some())
        .count();
    assert_eq!(states, 2000);
}
