//! bgc, a bond-graph compiler.
//!
//! The pipeline, one stage per module, one type per stage:
//!
//! ```text
//! &str --syntax::parse--> ast::Model --elaborate--> FlatModel --graph::build--> BondGraph
//!      --dimensions::check--> Dimensions (beside) --causality::assign--> Causality
//!      --equations::derive--> Equations
//!      --> sim (Trajectory) | codegen (Rust source)
//! ```
//!
//! This file only chains the stages; it does no I/O.
//!
//! The short way through is [`Model`]: load a model from a file (with its
//! imports and tables) or a string, with its diagnostics, then simulate it
//! with settings that override the model's ([`Overrides`], what `--set`
//! and `--t-end` do), as a whole trajectory or row by row
//! ([`Model::simulate_rows`]), sweep it ([`Model::sweep`]) or emit it as
//! Rust ([`Model::emit_rust`]). `bgc sim`, `bgc sweep` and `bgc emit-rust`
//! are built on these calls.
//!
//! ```
//! use bgc::{Model, Overrides};
//!
//! let model = Model::from_file("models/rlc_series.bg")?;
//! let run = model.simulate(&Overrides::default().with_param("R", 0.5).t_end(5.0))?;
//! let i = run.trajectory.names.iter().position(|n| n == "i").unwrap();
//! let last = run.trajectory.rows.last().unwrap();
//! assert!(last[i].abs() < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

// Every public item of the library has a doc comment (`missing_docs`,
// an error under clippy's `-D warnings`), the runtime's too: it is pasted
// into emitted programs with its comments.
pub mod causality;
pub mod codegen;
pub mod diagnostics;
pub mod dimensions;
pub mod draw;
pub mod elaborate;
pub mod equations;
pub mod files;
pub mod graph;
mod model;
pub mod raster;
pub mod runtime;
pub mod sim;
pub mod slots;
pub mod stack;
pub mod syntax;
pub mod teach;
pub mod units;

pub use model::{LoadError, Model, Overrides, Run, SimError};
pub use sim::sweep::SweepAxis;

use diagnostics::{Diagnostic, Sink};
use elaborate::{Loader, NoFiles, RootFile};
use syntax::SourceMap;

/// The README's example of the library, run as a doctest (its other
/// blocks are shell, text and `.bg`, which rustdoc does not run).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// Everything `bgc check` learns about a model.
#[derive(Debug)]
pub struct Checked {
    /// The model with its instances expanded, when it parsed; without its
    /// statements once the graph is built ([`elaborate::FlatModel::drop_items`]).
    /// The AST is not kept (`syntax::parse` gives it again: `--dump ast`).
    pub flat: Option<elaborate::FlatModel>,
    /// The graph, when the model parsed (it may still carry errors).
    pub graph: Option<graph::BondGraph>,
    /// The dimensions, when the graph was built without errors.
    pub dimensions: Option<dimensions::Dimensions>,
    /// The causality, when the graph was built without errors.
    pub causality: Option<causality::Causality>,
    /// Every diagnostic of every stage that ran, in source order.
    pub diagnostics: Vec<Diagnostic>,
    /// The files of the model and its imports, and the instances: where
    /// every span is (for rendering the diagnostics).
    pub sources: SourceMap,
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
    /// The model as far as the checking stages took it, with every diagnostic.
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

/// [`derive()`], reading the files of tables through `files`.
pub fn derive_with(source: &str, files: &mut dyn graph::DataFiles) -> Derived {
    derive_options(source, files, &CheckOptions::default())
}

/// [`derive_with`] with options of the checking stages.
pub fn derive_options(
    source: &str,
    files: &mut dyn graph::DataFiles,
    options: &CheckOptions,
) -> Derived {
    derive_file(&text_root(), source, &mut NoFiles, files, options)
}

/// [`derive()`] for the model in the file `root`, whose imports `loader`
/// reads and the files of whose tables `files` reads; the text is taken
/// as [`check_file`] takes it.
pub fn derive_file(
    root: &RootFile,
    source: impl Into<String>,
    loader: &mut dyn Loader,
    files: &mut dyn graph::DataFiles,
    options: &CheckOptions,
) -> Derived {
    let mut checked = check_file(root, source, loader, files, options);
    let equations = match (&checked.graph, &checked.dimensions, &checked.causality) {
        (Some(graph), Some(dimensions), Some(causality)) if !checked.has_errors() => {
            let mut sink = Sink::new();
            let eqs = equations::derive(graph, causality, dimensions, &mut sink);
            let failed = sink.has_errors();
            let found = diagnostics::instances::fold(&checked.sources, sink.into_sorted());
            checked.diagnostics.extend(found);
            (!failed).then_some(eqs)
        }
        _ => None,
    };
    Derived { checked, equations }
}

/// The name of a model given as text: `model.bg`.
fn text_root() -> RootFile {
    RootFile {
        key: "<model>".to_string(),
        name: "model.bg".to_string(),
    }
}

/// Parses, elaborates, builds, checks dimensions and assigns causality,
/// stopping after the first stage that reports errors (each stage reports all
/// of its own; the dimension check and causality are one stage, two side
/// tables). Files cannot be imported (the `std.*` modules can) and a
/// table's file cannot be read (`E0097`): see [`check_with`] and
/// [`check_file`].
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
    check_file(&text_root(), source, &mut NoFiles, files, options)
}

/// [`check`] for the model in the file `root`, whose imports `loader`
/// reads and the files of whose tables `files` reads (a table of an
/// imported file names its file relative to that file: the elaborated
/// model's paths are relative to the model's own). The text is kept in
/// [`Checked::sources`]: a `String` passed in is moved there, not copied.
pub fn check_file(
    root: &RootFile,
    source: impl Into<String>,
    loader: &mut dyn Loader,
    files: &mut dyn graph::DataFiles,
    options: &CheckOptions,
) -> Checked {
    // The source map holds the text (an owned one is moved in, not copied);
    // the AST owns its names, so the text is read from the map.
    let mut sources = SourceMap::single(&root.name, source);
    let mut sink = Sink::new();
    let model = syntax::parse(&sources.files()[0].text, &mut sink);
    let stop = |flat, graph, sink: Sink, sources| Checked {
        flat,
        graph,
        dimensions: None,
        causality: None,
        diagnostics: diagnostics::instances::fold(&sources, sink.into_sorted()),
        sources,
    };
    if sink.has_errors() {
        return stop(None, None, sink, sources);
    }
    let mut flat = elaborate::elaborate(model, root, &mut sources, loader, &mut sink);
    if sink.has_errors() {
        return stop(Some(flat), None, sink, sources);
    }
    let graph = graph::build_with(&flat, files, &mut sink);
    flat.drop_items();
    if sink.has_errors() {
        return stop(Some(flat), Some(graph), sink, sources);
    }
    // The dimension check and causality both read the graph alone: both
    // run, so that a model's unit slips and causal conflicts show at once.
    let dimensions = dimensions::check(&graph, &mut sink);
    let causality = causality::assign_with(&graph, options.search_limit, &mut sink);
    Checked {
        flat: Some(flat),
        graph: Some(graph),
        dimensions: Some(dimensions),
        causality: Some(causality),
        diagnostics: diagnostics::instances::fold(&sources, sink.into_sorted()),
        sources,
    }
}
