//! One simulation run: the settings resolved from the model and the command
//! line ([`Plan`]), the model compiled for its parameter values, integrated
//! on the output grid, and each row of outputs handed on as soon as it is
//! computed.
//!
//! A run never writes a non-finite value: a row whose outputs are not all
//! finite stops the run with `E0042` naming the law, and every failure of
//! the solver becomes a diagnostic with the time, the state and the element
//! involved. The rows before the failure have been handed on already.

use std::io;

use super::cancel::{cancelling_warnings, OutputErrors};
use super::failure::{output_failure, solver_failure, Context};
pub use super::scales::tolerance_warnings;
use super::scales::uncontrolled_warnings;
use super::stiff::stiffness_warning;
use crate::diagnostics::{number, Diagnostic};
use crate::equations::Equations;
use crate::runtime::run::{self, RunError as Stop};
use crate::runtime::solver::recovery::{MethodLog, RecoveryStats};
use crate::runtime::solver::{Method, SolverErrorKind, Stats};

pub use super::plan::{plan, Overrides, Plan};
pub use crate::runtime::settings::Given;

/// What a run did, whether it reached the end or not.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// The method used (never `Auto`), when the integrator could start.
    pub method: Option<Method>,
    /// Its linear algebra (`dense`, `banded`, `sparse`, `none`; `-` before a start).
    pub linear_algebra: &'static str,
    /// The solver's work: steps, rejections, evaluations, factorisations.
    pub stats: Stats,
    /// Rows handed on.
    pub rows: usize,
    /// The last time reached by the solver.
    pub t_reached: f64,
    /// Which method covered which span of time.
    pub methods: MethodLog,
    /// What the solver did to recover from failures.
    pub recovery: RecoveryStats,
    /// Warnings about the run (`W0016`: a state the solver did not
    /// control; `W0017`: an explicit method chosen for a stiff model;
    /// `W0018`: an output that cancels its states beyond their tolerances).
    pub warnings: Vec<Diagnostic>,
    /// Where a run of a DOPRI5 that the user chose was first found stiff:
    /// the time and the state (`Integrator::stiff_found`).
    pub stiff: Option<(f64, usize)>,
    /// The `stop when` condition that ended the run at `t_reached` (its
    /// index in [`Equations::stops`]).
    pub stopped_by: Option<usize>,
}

/// Why a run stopped early.
#[derive(Debug)]
pub enum RunError {
    /// The model could not be compiled or integrated; the diagnostic says
    /// why (`E0014`, `E0040`, `E0041`, `E0042`).
    Model(Diagnostic),
    /// The row function failed (e.g. writing to a closed pipe).
    Io(io::Error),
}

/// Compiles `eqs` for the plan's parameters and integrates it, calling
/// `row(t, values)` for every output time, in order (values are the
/// [`Equations::columns`], all finite). On failure the rows handed on so far stay
/// handed on. The run itself is the runtime's ([`run::run`]), the one
/// emitted code runs; this function adds the diagnostics and the report.
pub fn simulate(
    eqs: &Equations,
    plan: &Plan,
    row: &mut dyn FnMut(f64, &[f64]) -> io::Result<()>,
) -> (Report, Result<(), RunError>) {
    let settings = &plan.settings;
    let mut report = Report {
        linear_algebra: "-",
        t_reached: settings.t_start,
        ..Report::default()
    };
    let mut model = match eqs.compile(&plan.params) {
        Ok(model) => model,
        Err(e) => return (report, Err(RunError::Model(e.to_diagnostic()))),
    };
    let x0 = model.x0.clone();
    let tol = plan.tolerances(&mut model);
    let opts = plan.options_with(&tol);
    let cx = |methods| Context {
        span: settings.t_end - settings.t_start,
        methods,
    };
    let mut integ = match run::start(&mut model, settings, &x0, &opts) {
        Ok(integ) => integ,
        Err(e) => {
            let d = solver_failure(eqs, &mut model, &opts, &e, &[], &cx(&report.methods));
            return (report, Err(RunError::Model(d)));
        }
    };
    report.method = Some(integ.method());
    report.linear_algebra = integ.linear_algebra();
    let mut outputs = model.output_evaluator();
    let columns = if eqs.outputs.is_empty() {
        x0.len()
    } else {
        eqs.outputs.len()
    };
    let mut values = vec![0.0; columns];
    let mut io_error = None;
    let mut rows = 0usize;
    let mut last_t = f64::NAN;
    // About the grid's length, for the stride of the checked rows only
    // (`run::run` builds the grid itself; no second copy of it here).
    let span_rows = ((settings.t_end - settings.t_start) / settings.dt).ceil() as usize;
    let mut errors = OutputErrors::new(
        settings.rtol,
        &tol.atol,
        eqs.outputs.len(),
        span_rows.saturating_add(1),
    );
    let mut eval = |t: f64, x: &[f64], v: &mut [f64]| {
        outputs.eval(t, x, v);
        errors.record(t, x, v, &mut |t, x, w| outputs.eval(t, x, w));
    };
    let result = run::run(
        &mut integ,
        &mut model,
        settings,
        (!eqs.outputs.is_empty()).then_some(&mut eval as run::Columns),
        &mut values,
        &mut |t, v| match row(t, v) {
            Ok(()) => {
                rows += 1;
                last_t = t;
                true
            }
            Err(e) => {
                io_error = Some(e);
                false
            }
        },
    );
    report.rows = rows;
    report.stats = integ.stats().clone();
    report.t_reached = integ.t();
    report.methods = integ.method_log().clone();
    report.recovery = integ.recovery_stats();
    report.warnings = uncontrolled_warnings(eqs, &tol, integ.peak());
    report.stiff = integ.stiff_found();
    report.warnings.extend(stiffness_warning(
        eqs,
        plan,
        report.stiff,
        report.stats.steps,
    ));
    if integ.stopped() {
        report.stopped_by = model.stop_reason(integ.t(), integ.x());
    }
    let outcome = match result {
        Ok(()) => {
            report
                .warnings
                .extend(cancelling_warnings(eqs, plan, &errors));
            Ok(())
        }
        Err(Stop::NonFiniteOutput { t, x, .. }) => Err(RunError::Model(output_failure(
            eqs,
            &mut outputs,
            t,
            &x,
            &values,
        ))),
        Err(Stop::Solver(e)) if e.kind == SolverErrorKind::Stopped => Err(RunError::Io(
            io_error.unwrap_or_else(|| io::Error::other("stopped")),
        )),
        Err(Stop::Solver(e)) => {
            let modes = integ.modes().to_vec();
            Err(RunError::Model(solver_failure(
                eqs,
                &mut model,
                &opts,
                &e,
                &modes,
                &cx(&report.methods),
            )))
        }
    };
    (report, outcome.map_err(|e| kept_rows(e, rows, last_t)))
}

/// A failure after `rows` rows, the last at `last_t`, says that they are kept.
pub(crate) fn kept_rows(error: RunError, rows: usize, last_t: f64) -> RunError {
    match error {
        RunError::Model(d) if rows > 0 => RunError::Model(d.with_note(format!(
            "the {rows} row{} up to t = {} {} kept; nothing later was written",
            if rows == 1 { "" } else { "s" },
            number(last_t),
            if rows == 1 { "is" } else { "are" },
        ))),
        e => e,
    }
}
