//! Property tests of the front end: whatever the input, `bgc::check` does not
//! panic, every label of every diagnostic lies within the source (on char
//! boundaries), and rendering the diagnostics does not panic; nor do the
//! teaching commands (`bgc explain`, `bgc equations`) on what it accepts;
//! an input that checks clean is also simulated (a bounded run), without panic.
//!
//! Inputs: random strings, every model in `models/` and `tests/ui/`
//! truncated at a random char boundary, and those models mutated (lines and
//! tokens deleted, duplicated or swapped, names replaced, junk inserted).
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
        paths.sort();
        let seeds: Vec<String> = paths
            .iter()
            .filter_map(|p| std::fs::read_to_string(p).ok())
            .collect();
        assert!(!seeds.is_empty(), "no seed models found");
        seeds
    })
}

/// Runs the front end on `source` and checks the properties.
fn check_source(source: &str) -> Result<(), TestCaseError> {
    let checked = bgc::check(source);
    for diagnostic in &checked.diagnostics {
        for label in &diagnostic.labels {
            let (start, end) = (label.span.start, label.span.end);
            prop_assert!(
                start <= end && end <= source.len(),
                "{} label {}..{} outside a source of {} bytes: {:?}",
                diagnostic.code,
                start,
                end,
                source.len(),
                diagnostic.message
            );
            prop_assert!(
                source.is_char_boundary(start) && source.is_char_boundary(end),
                "{} label {}..{} not on char boundaries: {:?}",
                diagnostic.code,
                start,
                end,
                diagnostic.message
            );
        }
        prop_assert!(!diagnostic.message.is_empty(), "empty message");
    }
    let _ = bgc::diagnostics::render::render_plain("fuzz.bg", source, &checked.diagnostics);
    if let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) {
        let _ = bgc::teach::explain::explain(graph, causality).text();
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
    let derived = bgc::derive(source);
    let (Some(graph), Some(eqs)) = (&derived.checked.graph, &derived.equations) else {
        return Ok(());
    };
    let ov = Overrides {
        max_steps: Some(2_000),
        ..Overrides::default()
    };
    let Ok(mut plan) = run::plan(graph, &ov) else {
        return Ok(());
    };
    plan.dt = plan.dt.max(plan.t_end / 200.0);
    let mut finite = true;
    let (_, outcome) = run::simulate(eqs, &plan, &mut |_, v| {
        finite &= v.iter().all(|x| x.is_finite());
        Ok(())
    });
    prop_assert!(finite, "a non-finite value was handed on");
    if let Err(RunError::Model(d)) = outcome {
        for label in &d.labels {
            prop_assert!(
                label.span.end <= source.len(),
                "{} label outside the source",
                d.code
            );
        }
        let _ = bgc::diagnostics::render::render_plain("fuzz.bg", source, &[d]);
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
