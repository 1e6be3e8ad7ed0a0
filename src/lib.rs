//! bgc, a bond-graph compiler.
//!
//! The pipeline, one stage per module, one type per stage:
//!
//! ```text
//! &str --syntax::parse--> ast::Model --graph::build--> BondGraph
//!      --dimensions::check--> Dimensions (beside) --causality::assign--> Causality
//!      --equations::derive--> Equations
//!      --> sim (Trajectory) | codegen (Rust source)
//! ```
//!
//! This file only chains the stages; it does no I/O.

pub mod causality;
pub mod cli;
pub mod codegen;
pub mod diagnostics;
pub mod dimensions;
pub mod draw;
pub mod equations;
pub mod graph;
pub mod sim;
pub mod stack;
pub mod syntax;
pub mod teach;
pub mod units;

use diagnostics::{Diagnostic, Sink};

/// Everything `bgc check` learns about a model.
#[derive(Debug)]
pub struct Checked {
    pub model: syntax::ast::Model,
    /// The graph, when the model parsed (it may still carry errors).
    pub graph: Option<graph::BondGraph>,
    /// The dimensions, when the graph was built without errors.
    pub dimensions: Option<dimensions::Dimensions>,
    /// The causality, when the graph was built without errors.
    pub causality: Option<causality::Causality>,
    /// Every diagnostic of every stage that ran, in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    /// Whether any stage reported an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// A checked model and, when it had no errors, its state equations.
#[derive(Debug)]
pub struct Derived {
    pub checked: Checked,
    /// The equations, when every stage up to causality had no errors.
    pub equations: Option<equations::Equations>,
}

/// Options of the checking stages.
#[derive(Debug, Clone, Copy, Default)]
pub struct CheckOptions {
    /// The causality search's work limit, instead of its default.
    pub search_limit: Option<u64>,
}

/// Checks a model and derives its state equations (the front half of
/// `bgc sim` and `bgc emit-rust`). The equations stage's diagnostics are
/// added to `checked.diagnostics`.
pub fn derive(source: &str) -> Derived {
    derive_with(source, &mut graph::NoFiles)
}

/// [`derive`], reading the files of tables through `files`.
pub fn derive_with(source: &str, files: &mut dyn graph::DataFiles) -> Derived {
    derive_options(source, files, &CheckOptions::default())
}

/// [`derive_with`] with options of the checking stages.
pub fn derive_options(
    source: &str,
    files: &mut dyn graph::DataFiles,
    options: &CheckOptions,
) -> Derived {
    let mut checked = check_options(source, files, options);
    let equations = match (&checked.graph, &checked.dimensions, &checked.causality) {
        (Some(graph), Some(dimensions), Some(causality)) if !checked.has_errors() => {
            let mut sink = Sink::new();
            let eqs = equations::derive(graph, causality, dimensions, &mut sink);
            let failed = sink.has_errors();
            checked.diagnostics.extend(sink.into_sorted());
            (!failed).then_some(eqs)
        }
        _ => None,
    };
    Derived { checked, equations }
}

/// Parses, builds, checks dimensions and assigns causality, stopping after
/// the first stage that reports errors (each stage reports all of its own;
/// the dimension check and causality are one stage, two side tables).
pub fn check(source: &str) -> Checked {
    check_with(source, &mut graph::NoFiles)
}

/// [`check`], reading the files of tables through `files` (the command
/// line's reads them relative to the model's folder).
pub fn check_with(source: &str, files: &mut dyn graph::DataFiles) -> Checked {
    check_options(source, files, &CheckOptions::default())
}

/// [`check_with`] with options of the checking stages.
pub fn check_options(
    source: &str,
    files: &mut dyn graph::DataFiles,
    options: &CheckOptions,
) -> Checked {
    let mut sink = Sink::new();
    let model = syntax::parse(source, &mut sink);
    if sink.has_errors() {
        return Checked {
            model,
            graph: None,
            dimensions: None,
            causality: None,
            diagnostics: sink.into_sorted(),
        };
    }
    let graph = graph::build_with(&model, files, &mut sink);
    if sink.has_errors() {
        return Checked {
            model,
            graph: Some(graph),
            dimensions: None,
            causality: None,
            diagnostics: sink.into_sorted(),
        };
    }
    // The dimension check and causality both read the graph alone: both
    // run, so that a model's unit slips and causal conflicts show at once.
    let dimensions = dimensions::check(&graph, &mut sink);
    let causality = causality::assign_with(&graph, options.search_limit, &mut sink);
    Checked {
        model,
        graph: Some(graph),
        dimensions: Some(dimensions),
        causality: Some(causality),
        diagnostics: sink.into_sorted(),
    }
}
