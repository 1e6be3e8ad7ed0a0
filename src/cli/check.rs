//! `bgc check model.bg`: report every problem, or summarise a valid model.

use super::output::Claims;
use super::report::{print_diagnostics, summary_line};
use super::{derive_model_with, ColorChoice};
use bgc::causality::dump::state_name;
use bgc::diagnostics::render;
use std::path::PathBuf;

/// Output formats of `bgc check`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Human,
    Json,
}

/// Debug dumps of the pipeline's stages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Dump {
    Ast,
    Graph,
    Causality,
}

/// Arguments of `bgc check`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc check models/rlc_series.bg
  bgc check models/relief_valve.bg --format json
  bgc check models/rlc_series.bg --dump causality")]
pub struct CheckArgs {
    /// The model file.
    pub file: PathBuf,
    /// How to print the result.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// Print a stage's internal form (for debugging bgc or a model).
    #[arg(long, value_enum)]
    pub dump: Option<Dump>,
    /// The causality search's work limit (strokes placed; default 30
    /// million, 400 per bond for larger models). When it is reached, bgc
    /// keeps the best assignment found so far and says so (W0012).
    #[arg(long, value_name = "N")]
    pub search_limit: Option<u64>,
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// The grade of the strokes the author wrote: how many agree with the
/// procedure, whether those that differ are consistent (an equal or a
/// costlier alternative, `W0011`) or wrong (`E0033`).
fn stroke_grade(
    graph: &bgc::graph::BondGraph,
    causality: &bgc::causality::Causality,
) -> Option<String> {
    use bgc::causality::StrokeGrade;
    let names = |bonds: &[bgc::graph::EdgeIndex]| -> String {
        let names: Vec<&str> = bonds.iter().map(|&b| &*graph[b].name).collect();
        format!(
            "{} {}",
            if names.len() == 1 { "bond" } else { "bonds" },
            names.join(", ")
        )
    };
    let differing = |written: usize| {
        let differ: Vec<bgc::graph::EdgeIndex> = graph
            .bonds()
            .filter(|&b| {
                graph[b]
                    .stroke
                    .is_some_and(|s| causality.strokes[b.index()] != Some(s))
            })
            .collect();
        (written - differ.len(), differ)
    };
    Some(match &causality.grade {
        StrokeGrade::None => return None,
        StrokeGrade::Agree { written } => format!(
            "strokes: {written} written, {} with the procedure",
            if *written == 1 {
                "it agrees"
            } else {
                "all agree"
            }
        ),
        StrokeGrade::Equivalent { written, differ } => format!(
            "strokes: {written} written, consistent and as good as the procedure's ({} {} from it: an equal alternative)",
            names(differ),
            if differ.len() == 1 { "differs" } else { "differ" }
        ),
        StrokeGrade::Worse {
            written, differ, ..
        } => format!(
            "strokes: {written} written, consistent but not the procedure's choice: {} {} (W0011)",
            names(differ),
            if differ.len() == 1 { "differs" } else { "differ" }
        ),
        StrokeGrade::Invalid { written, wrong } => {
            let (agree, _) = differing(*written);
            format!(
                "strokes: {agree} of {written} written agree with the procedure; {} {} wrong (E0033)",
                names(wrong),
                if wrong.len() == 1 { "is" } else { "are" }
            )
        }
    })
}

pub(crate) fn run(args: &CheckArgs, color: ColorChoice) -> u8 {
    let options = bgc::CheckOptions {
        search_limit: args.search_limit,
    };
    let derived = match derive_model_with(&args.file, &options, &mut Claims::default()) {
        Ok(derived) => derived,
        Err(code) => return code,
    };
    let file = args.file.display().to_string();
    let checked = derived.checked;
    let failed = checked.has_errors();
    if args.format == Format::Json {
        return json_report(file, &checked, failed);
    }
    if let Some(dump) = args.dump {
        print_dump(dump, &checked);
    }
    print_diagnostics(color, &checked.sources, &checked.diagnostics);
    let grade = match (&checked.graph, &checked.causality) {
        (Some(graph), Some(causality)) if args.dump.is_none() => stroke_grade(graph, causality),
        _ => None,
    };
    if failed {
        if let Some(line) = &grade {
            say!("{line}");
        }
    }
    if let Some(line) = summary_line(&checked.diagnostics) {
        if failed {
            eprintln!("error: {line}");
            return 1;
        }
        eprintln!("warning: {line}");
    }
    if args.dump.is_none() {
        if let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) {
            let notes = derived.equations.as_ref().map_or(&[][..], |e| &e.notes[..]);
            print_summary(graph, causality, notes, grade.as_deref());
        }
    }
    u8::from(failed)
}

/// `--format json`: the diagnostics and, for a model without errors, its
/// counts and states, as one JSON document; the exit code.
fn json_report(file: String, checked: &bgc::Checked, failed: bool) -> u8 {
    let diagnostics: Vec<serde_json::Value> = checked
        .diagnostics
        .iter()
        .map(|d| render::to_json_map(&checked.sources, d))
        .collect();
    let summary = match (&checked.graph, &checked.causality) {
        (Some(graph), Some(causality)) if !failed => {
            let (bonds, junctions, elements) = graph.counts();
            let states: Vec<serde_json::Value> = causality
                .storage
                .iter()
                .filter_map(|s| {
                    let var = s.state?;
                    let bond = graph.element(s.node)?.ports[s.port].bond?;
                    Some(serde_json::json!({
                        "name": state_name(graph, s.node, s.port, var),
                        "element": &*graph[s.node].name,
                        "bond": &*graph[bond].name,
                    }))
                })
                .collect();
            serde_json::json!({
                "model": graph.name,
                "bonds": bonds,
                "junctions": junctions,
                "elements": elements,
                "states": states,
            })
        }
        _ => serde_json::Value::Null,
    };
    let value = serde_json::json!({
        "file": file,
        "ok": !failed,
        "diagnostics": diagnostics,
        "summary": summary,
    });
    say!(
        "{}",
        serde_json::to_string_pretty(&value).unwrap_or_default()
    );
    u8::from(failed)
}

/// `--dump`: the listing of one stage.
fn print_dump(dump: Dump, checked: &bgc::Checked) {
    match dump {
        Dump::Ast => {
            // The AST is not kept after elaboration: the file is parsed
            // again (its diagnostics are reported already).
            let text = &checked.sources.files()[0].text;
            let model = bgc::syntax::parse(text, &mut bgc::diagnostics::Sink::new());
            say_part!("{}", bgc::syntax::dump::dump(&model));
        }
        Dump::Graph => {
            if let Some(graph) = &checked.graph {
                say_part!("{}", bgc::graph::dump::dump(graph));
            }
        }
        Dump::Causality => {
            if let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) {
                say_part!("{}", bgc::causality::dump::dump(graph, causality));
            }
        }
    }
}

/// The summary of a model without errors: its counts, then a line per
/// state (name, kind, element, bond), the loops solved, the stroke grade.
fn print_summary(
    graph: &bgc::graph::BondGraph,
    causality: &bgc::causality::Causality,
    notes: &[String],
    grade: Option<&str>,
) {
    let (bonds, junctions, elements) = graph.counts();
    let n_states = causality
        .storage
        .iter()
        .filter(|s| s.state.is_some())
        .count();
    say!(
        "{}: ok, {} bond{}, {} junction{}, {} element{}, {} state{}",
        graph.name,
        bonds,
        plural(bonds),
        junctions,
        plural(junctions),
        elements,
        plural(elements),
        n_states,
        if n_states == 1 { "" } else { "s" }
    );
    // The names column is 12 wide, wider for the paths of instances.
    let width = causality
        .storage
        .iter()
        .filter_map(|s| Some(state_name(graph, s.node, s.port, s.state?).len()))
        .max()
        .unwrap_or(0)
        .max(12);
    for s in &causality.storage {
        let Some(var) = s.state else { continue };
        let bond = graph.element(s.node).and_then(|e| e.ports[s.port].bond);
        let bond = bond.map_or(String::new(), |b| format!("bond {}", graph[b].name));
        let kind = graph.element(s.node).map_or("", |e| e.kind.keyword());
        say!(
            "  {:<width$} {} {} ({})",
            state_name(graph, s.node, s.port, var),
            kind,
            graph[s.node].name,
            bond
        );
    }
    for note in notes {
        say!("  solved: {note}");
    }
    if let Some(line) = grade {
        say!("  {line}");
    }
}
