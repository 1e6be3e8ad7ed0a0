//! The library's face: a [`Model`] loaded from a file or a string, checked
//! and derived, with its diagnostics; then simulated (a whole trajectory,
//! or row by row), swept or emitted as Rust, each with settings that
//! override the model's ([`Overrides`], what `--set` and `--t-end` do).
//!
//! `bgc sim`, `bgc sweep` and `bgc emit-rust` are built on these calls, so
//! that a model runs the same from the command line and from a program (the crate's page has an
//! example).
//!
//! Invariant: a `Model` had no error in any stage up to the equations;
//! its [`Model::warnings`] are what those stages said.

use crate::causality::Causality;
use crate::codegen::{self, Options};
use crate::diagnostics::codes;
use crate::diagnostics::render::{render_plain_map, summary_line};
use crate::diagnostics::{Diagnostic, SourceMap};
use crate::equations::Equations;
use crate::files::ReadError;
use crate::graph::{BondGraph, DataFiles};
use crate::sim::exact;
use crate::sim::run::{self, Plan, Report, RunError};
use crate::sim::sweep::{run_sweep, PointResult, SweepAxis};
use crate::sim::trajectory::Trajectory;
use crate::teach::linear::{check_lti, NotLinear};
use crate::{CheckOptions, Derived};
use std::fmt;
use std::path::Path;

pub use crate::sim::run::Overrides;

/// A model ready to run: its sources, bond graph, causality and state
/// equations, and the warnings of the stages that made them.
#[derive(Debug)]
pub struct Model {
    sources: SourceMap,
    graph: BondGraph,
    causality: Causality,
    equations: Equations,
    warnings: Vec<Diagnostic>,
}

/// Why a model could not be loaded.
#[derive(Debug)]
pub enum LoadError {
    /// The model file cannot be read.
    Read(ReadError),
    /// A stage reported errors: the checked model holds every diagnostic
    /// (warnings too) and the sources to render them against.
    Invalid(Box<Derived>),
}

impl fmt::Display for LoadError {
    /// The diagnostics rendered as `bgc` prints them without colour, then
    /// its closing line (`error: aborting: 2 errors`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Read(error) => write!(f, "{error}"),
            LoadError::Invalid(derived) => {
                let checked = &derived.checked;
                let text = render_plain_map(&checked.sources, &checked.diagnostics);
                write!(f, "{text}")?;
                match summary_line(&checked.diagnostics) {
                    Some(line) => write!(f, "error: {line}"),
                    None => write!(f, "error: the model has no equations"),
                }
            }
        }
    }
}

impl std::error::Error for LoadError {}

impl Model {
    /// Reads, checks and derives the model in the file `path`: its imports
    /// are read relative to the file that imports them, its tables' files
    /// relative to the file that declares the table.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Model, LoadError> {
        let path = path.as_ref();
        let derived = crate::files::derive_path(path, &CheckOptions::default());
        Model::from_derived(derived.map_err(LoadError::Read)?.value)
    }

    /// Checks and derives a model given as text, named `model.bg` in its
    /// diagnostics. It can import the `std.*` modules but no file, and a
    /// table's file cannot be read (`E0097`): see [`Model::from_source_with`].
    ///
    /// ```
    /// let source = "model decay
    /// param R = 2 [ohm]
    /// param C = 1 [F]
    /// C c = C
    /// R r = R
    /// bond 1: c -> r
    /// init c.q = 1
    /// output q = c.q [C]";
    /// let model = bgc::Model::from_source(source)?;
    /// assert_eq!(model.equations().states.len(), 1);
    /// // The model runs, but a stage had a word to say.
    /// assert_eq!(model.warnings()[0].code.as_str(), "W0004");
    /// assert!(model.render(model.warnings()).contains("join the two at a 0-junction"));
    /// # Ok::<(), bgc::LoadError>(())
    /// ```
    pub fn from_source(source: &str) -> Result<Model, LoadError> {
        Model::from_derived(crate::derive(source))
    }

    /// [`Model::from_source`], reading the files of tables through `files`
    /// (for instance a [`crate::files::TableFolder`]).
    pub fn from_source_with(source: &str, files: &mut dyn DataFiles) -> Result<Model, LoadError> {
        Model::from_derived(crate::derive_with(source, files))
    }

    /// The model of stages that ran ([`crate::derive_file`] and its
    /// siblings), or [`LoadError::Invalid`] when one reported errors.
    pub fn from_derived(derived: Derived) -> Result<Model, LoadError> {
        if derived.checked.has_errors() || derived.equations.is_none() {
            return Err(LoadError::Invalid(Box::new(derived)));
        }
        let Derived { checked, equations } = derived;
        match (checked.graph, checked.causality, equations) {
            (Some(graph), Some(causality), Some(equations)) => Ok(Model {
                sources: checked.sources,
                graph,
                causality,
                equations,
                warnings: checked.diagnostics,
            }),
            (graph, causality, equations) => {
                let checked = crate::Checked {
                    graph,
                    causality,
                    ..checked
                };
                Err(LoadError::Invalid(Box::new(Derived { checked, equations })))
            }
        }
    }

    /// The model file as named in diagnostics (`models/rlc_series.bg`).
    pub fn name(&self) -> &str {
        self.sources
            .files()
            .first()
            .map_or("model.bg", |f| f.name.as_str())
    }

    /// The warnings of the stages that made the model, in source order.
    pub fn warnings(&self) -> &[Diagnostic] {
        &self.warnings
    }

    /// The files of the model and its imports: where every span lies.
    pub fn sources(&self) -> &SourceMap {
        &self.sources
    }

    /// The bond graph.
    pub fn graph(&self) -> &BondGraph {
        &self.graph
    }

    /// The causality of every bond.
    pub fn causality(&self) -> &Causality {
        &self.causality
    }

    /// The state equations, with the parameters and the `sim` block.
    pub fn equations(&self) -> &Equations {
        &self.equations
    }

    /// Diagnostics of this model rendered as `bgc` prints them without
    /// colour (source excerpts, labels, notes and help).
    pub fn render(&self, diagnostics: &[Diagnostic]) -> String {
        render_plain_map(&self.sources, diagnostics)
    }

    /// A failed [`Model::simulate`] rendered as `bgc sim` prints its
    /// errors without colour.
    pub fn render_error(&self, error: &SimError) -> String {
        match error {
            SimError::Settings(errors) => self.render(errors),
            SimError::Failed { error, .. } => self.render(std::slice::from_ref(&**error)),
        }
    }

    /// The settings of a run: the model's `sim` block and parameters with
    /// `overrides` applied, checked. The plan's warnings include those of
    /// its tolerances (`W0015`, `W0016`); `Err` holds every error.
    pub fn plan(&self, overrides: &Overrides) -> Result<Plan, Vec<Diagnostic>> {
        let mut plan = run::plan(&self.equations, overrides)?;
        let tolerances = run::tolerance_warnings(&self.equations, &plan);
        plan.warnings.extend(tolerances);
        Ok(plan)
    }

    /// Simulates the model with `overrides`: the whole trajectory of its
    /// outputs (its states when it declares no output), and the report of
    /// the run (solver work, warnings). A failed run keeps its rows.
    pub fn simulate(&self, overrides: &Overrides) -> Result<Run, SimError> {
        let plan = self.plan(overrides).map_err(SimError::Settings)?;
        let mut trajectory = self.trajectory();
        let (report, outcome) = self.simulate_rows(&plan, |t, values| {
            trajectory.push(t, values);
            Ok(())
        });
        let run = Run {
            trajectory,
            report,
            warnings: plan.warnings,
        };
        match outcome {
            Ok(()) => Ok(run),
            Err(RunError::Model(error)) => Err(SimError::Failed {
                error: Box::new(error),
                run: Box::new(run),
            }),
            Err(RunError::Io(_)) => unreachable!("the row function above never fails"),
        }
    }

    /// Runs the model on `plan` (from [`Model::plan`]), calling `row(t,
    /// values)` for every output time, in order, as soon as it is computed
    /// (the values are the [`Model::trajectory`]'s columns, all finite). An
    /// error of `row` stops the run ([`RunError::Io`]); on any failure, the
    /// rows handed on stay handed on.
    ///
    /// ```
    /// use bgc::{Model, Overrides};
    ///
    /// let model = Model::from_file("models/rlc_series.bg")?;
    /// let plan = model.plan(&Overrides::default()).map_err(|e| model.render(&e))?;
    /// let mut peak = 0.0_f64;
    /// let (report, outcome) = model.simulate_rows(&plan, |_t, values| {
    ///     peak = peak.max(values[0].abs());
    ///     Ok(())
    /// });
    /// assert!(outcome.is_ok() && report.rows > 1 && peak > 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn simulate_rows(
        &self,
        plan: &Plan,
        mut row: impl FnMut(f64, &[f64]) -> std::io::Result<()>,
    ) -> (Report, Result<(), RunError>) {
        run::simulate(&self.equations, plan, &mut row)
    }

    /// Runs `plan` by the exact solution of a linear time-invariant model
    /// (`bgc sim --solver exact`): the matrix exponential of `x' = A x + B u`
    /// over each output interval, with each input constant between times
    /// known in advance. `row` is called as by [`Model::simulate_rows`]
    /// (the plan's method and tolerances are not used). A model that is
    /// not linear time-invariant, or too large, gives its diagnostic
    /// before any row.
    ///
    /// ```
    /// use bgc::{Model, Overrides};
    ///
    /// let model = Model::from_file("models/rlc_series.bg")?;
    /// let plan = model.plan(&Overrides::default()).map_err(|e| model.render(&e))?;
    /// let mut rows = 0;
    /// let (_, outcome) = model
    ///     .simulate_exact_rows(&plan, |_t, _values| {
    ///         rows += 1;
    ///         Ok(())
    ///     })
    ///     .map_err(|e| model.render(&e))?;
    /// assert!(outcome.is_ok() && rows > 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn simulate_exact_rows(
        &self,
        plan: &Plan,
        mut row: impl FnMut(f64, &[f64]) -> std::io::Result<()>,
    ) -> Result<(Report, Result<(), RunError>), Vec<Diagnostic>> {
        self.check_exact()?;
        Ok(exact::simulate_exact(&self.equations, plan, &mut row))
    }

    /// Whether the model can be run exactly ([`Model::simulate_exact_rows`]):
    /// linear time-invariant, with piecewise-constant inputs, and small
    /// enough for the matrix exponential; its diagnostic if not.
    pub fn check_exact(&self) -> Result<(), Vec<Diagnostic>> {
        if let Some(d) = exact::too_large(&self.equations) {
            return Err(vec![d]);
        }
        check_lti(&self.graph, &self.causality, &self.equations).map_err(|why| vec![not_lti(why)])
    }

    /// An empty trajectory with the columns of a run: the outputs (or the
    /// states), their units and what each measures.
    pub fn trajectory(&self) -> Trajectory {
        let (names, units) = self.equations.columns();
        Trajectory::new(names, units).with_quantities(self.equations.quantities())
    }

    /// Runs the model for every combination of the values of `axes`, on
    /// `threads` threads, each point with `overrides` and its values as
    /// `--set`s; `done(k)` is called after each point with the count done.
    /// Settings errors are returned before anything runs; a point's
    /// failure is in its [`PointResult`].
    ///
    /// ```
    /// use bgc::{Model, Overrides, SweepAxis};
    ///
    /// let model = Model::from_file("models/rlc_series.bg")?;
    /// let axes = [SweepAxis::parse("R=0.5..2/4")?];
    /// let points = model
    ///     .sweep(&Overrides::default(), &axes, 2, &|_done| {})
    ///     .map_err(|e| model.render(&e))?;
    /// assert_eq!(points.len(), 4);
    /// assert!(points.iter().all(|p| p.error.is_none()));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn sweep(
        &self,
        overrides: &Overrides,
        axes: &[SweepAxis],
        threads: usize,
        done: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<PointResult>, Vec<Diagnostic>> {
        run_sweep(&self.equations, overrides, axes, threads, done)
    }

    /// The model as one std-only Rust file (`bgc emit-rust`), with the
    /// model's own settings. `Err` when its equations cannot be compiled
    /// for the parameter values of `plan` (a non-finite value, `E0014`).
    ///
    /// ```
    /// use bgc::{Model, Overrides};
    ///
    /// let model = Model::from_file("models/rlc_series.bg")?;
    /// let plan = model.plan(&Overrides::default()).map_err(|e| model.render(&e))?;
    /// let rust = model.emit_rust(&plan, &bgc::codegen::Options::default())
    ///     .map_err(|e| model.render(&e))?;
    /// assert!(rust.contains("pub fn simulate"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn emit_rust(&self, plan: &Plan, options: &Options) -> Result<String, Vec<Diagnostic>> {
        if let Err(e) = self.equations.compile(&plan.params) {
            return Err(vec![e.to_diagnostic()]);
        }
        let input = codegen::Input {
            file: self.name(),
            sources: &self.sources,
            equations: &self.equations,
        };
        Ok(codegen::emit_rust(&input, options).code)
    }
}

/// A finished (or failed) run: the rows computed and the report.
#[derive(Debug)]
pub struct Run {
    /// The rows computed: all of them, or those before a failure.
    pub trajectory: Trajectory,
    /// The solver's work, the method, and the warnings of the run.
    pub report: Report,
    /// What the settings said before the run ([`Plan::warnings`]).
    pub warnings: Vec<Diagnostic>,
}

/// Why [`Model::simulate`] did not reach the end.
#[derive(Debug)]
pub enum SimError {
    /// The settings are invalid (an unknown parameter, a bad `t_end`):
    /// nothing ran.
    Settings(Vec<Diagnostic>),
    /// The run failed: why (when, which state, which law), and the rows
    /// before the failure.
    Failed {
        /// The diagnostic of the failure.
        error: Box<Diagnostic>,
        /// The rows computed before it.
        run: Box<Run>,
    },
}

impl fmt::Display for SimError {
    /// Each error's code and message (render them with source excerpts
    /// through [`Model::render`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let errors: Vec<&Diagnostic> = match self {
            SimError::Settings(errors) => errors.iter().collect(),
            SimError::Failed { error, .. } => vec![error],
        };
        for (i, d) in errors.iter().enumerate() {
            let sep = if i == 0 { "" } else { "\n" };
            write!(f, "{sep}error[{}]: {}", d.code, d.message)?;
        }
        Ok(())
    }
}

impl std::error::Error for SimError {}

/// The diagnostic of `--solver exact` on a model that is not linear
/// time-invariant: what is not, where.
fn not_lti(why: NotLinear) -> Diagnostic {
    let d = Diagnostic::error(
        codes::NOT_LTI,
        "`--solver exact` needs a linear time-invariant model with piecewise-constant inputs",
    );
    let d = match why.span {
        Some(span) => d.with_primary(span, why.why),
        None => d.with_note(why.why),
    };
    d.with_note("the exact solution is the matrix exponential of `x' = A x + B u`, with A and B constant and each input constant between times known in advance")
        .with_help("any other solver (`--solver auto`) handles this model")
}
