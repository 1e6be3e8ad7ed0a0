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
use crate::equations::{CompileError, Model, Outputs};
use crate::runtime::run::{self, RunError as Stop};
use crate::runtime::solver::recovery::{MethodLog, RecoveryStats};
use crate::runtime::solver::tolerance::StateTolerances;
use crate::runtime::solver::{
    Integrator, Method, SolverError, SolverErrorKind, SolverOptions, Stats,
};

pub use super::plan::{plan, split_unit, Overrides, Plan, SetValue};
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
    /// The last time reached by the solver; for a run stopped by an output
    /// that was not finite, the time of that row (where it failed).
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
    let mut run = match prepare(eqs, plan) {
        Ok(run) => run,
        Err(e) => return (report, Err(RunError::Model(e.diagnostic(eqs, plan)))),
    };
    report.method = Some(run.integ.method());
    report.linear_algebra = run.integ.linear_algebra();
    let mut values = vec![0.0; run.n_columns(eqs)];
    let mut errors = output_errors(eqs, plan, &run.tol);
    let mut handed = Handed::default();
    let result = {
        let Prepared {
            model,
            integ,
            outputs,
            ..
        } = &mut run;
        // The cancellation estimate sees every row once, with the true signs
        // (a side of a row's Filippov blend is not a row; FIXME: it sees a
        // blended row as the law at its true sign, as before the blend).
        // It evaluates through a copy of the evaluator: a loop's solution
        // is the next evaluation's starting guess, and its nudged states
        // must not move the guess the rows start from (a diode bridge with
        // every diode off pins its floating node only to round-off, and the
        // rows then differed from emitted code's in the 8th digit).
        let mut probe = outputs.clone();
        let mut true_row = vec![0.0; values.len()];
        let mut recorded = f64::NAN;
        let mut eval = |t: f64, x: &[f64], modes: Option<&[i8]>, v: &mut [f64]| {
            outputs.eval_in(t, x, modes, v);
            if modes.is_none() {
                errors.record(t, x, v, &mut |t, x, m, w| probe.eval_in(t, x, m, w));
            } else if t != recorded {
                probe.eval(t, x, &mut true_row);
                errors.record(t, x, &true_row, &mut |t, x, m, w| probe.eval_in(t, x, m, w));
            }
            recorded = t;
        };
        run::run(
            integ,
            model,
            settings,
            (!eqs.outputs.is_empty()).then_some(&mut eval as run::Columns),
            &mut values,
            &mut |t, v| handed.hand_on(row(t, v), t),
        )
    };
    report.rows = handed.rows;
    finish_report(&mut report, eqs, plan, &mut run);
    if let Err(Stop::NonFiniteOutput { t, .. }) = &result {
        // The solver may have stepped past the row that failed: the run
        // ended at that row, and nothing after it was written.
        report.t_reached = *t;
    }
    let outcome = match result {
        Ok(()) => {
            report
                .warnings
                .extend(cancelling_warnings(eqs, plan, &errors));
            Ok(())
        }
        Err(stop) => Err(stop_error(
            eqs,
            plan,
            &mut run,
            stop,
            &values,
            &report,
            handed.io_error,
        )),
    };
    (
        report,
        outcome.map_err(|e| kept_rows(e, handed.rows, handed.last_t)),
    )
}

/// A run ready for its first step ([`prepare`]): the model compiled for
/// the plan's parameters, its per-state tolerances, the solver options
/// built from them, the integrator started at `t_start` and the model's
/// output evaluator.
pub(crate) struct Prepared {
    pub model: Model,
    pub tol: StateTolerances,
    pub opts: SolverOptions,
    pub integ: Integrator,
    pub outputs: Outputs,
}

/// Why [`prepare`] could not get a run to its first step.
pub(crate) enum Unprepared {
    /// The model does not compile for the plan's parameters.
    Compile(CompileError),
    /// The integrator cannot start (with the model and options it was given).
    Start(Box<(Model, SolverOptions, SolverError)>),
}

/// The one setup of a run, shared by [`simulate`] and `W0018`'s confirming
/// runs: compile, tolerances, options, start. Nothing is integrated yet.
pub(crate) fn prepare(eqs: &Equations, plan: &Plan) -> Result<Prepared, Unprepared> {
    let mut model = eqs.compile(&plan.params).map_err(Unprepared::Compile)?;
    let x0 = model.x0.clone();
    let tol = plan.tolerances(&mut model);
    let opts = plan.options_with(&tol);
    let integ = match run::start(&mut model, &plan.settings, &x0, &opts) {
        Ok(integ) => integ,
        Err(e) => return Err(Unprepared::Start(Box::new((model, opts, e)))),
    };
    let outputs = model.output_evaluator();
    Ok(Prepared {
        model,
        tol,
        opts,
        integ,
        outputs,
    })
}

impl Unprepared {
    /// The diagnostic of the failure: the compile error's, or the
    /// solver's failure at the start (no method has run yet).
    fn diagnostic(self, eqs: &Equations, plan: &Plan) -> Diagnostic {
        match self {
            Unprepared::Compile(e) => e.to_diagnostic(),
            Unprepared::Start(start) => {
                let (mut model, opts, e) = *start;
                let methods = MethodLog::default();
                solver_failure(eqs, &mut model, &opts, &e, &[], &context(plan, &methods))
            }
        }
    }
}

impl Prepared {
    /// The number of values in a row: the outputs, or the states when the
    /// model declares no output.
    fn n_columns(&self, eqs: &Equations) -> usize {
        if eqs.outputs.is_empty() {
            self.model.x0.len()
        } else {
            eqs.outputs.len()
        }
    }
}

/// The failure context of a run of `plan` that used `methods`.
fn context<'a>(plan: &Plan, methods: &'a MethodLog) -> Context<'a> {
    Context {
        span: plan.settings.t_end - plan.settings.t_start,
        methods,
    }
}

/// The bookkeeping of `W0018` for a run of `plan` with the tolerances `tol`.
fn output_errors(eqs: &Equations, plan: &Plan, tol: &StateTolerances) -> OutputErrors {
    let settings = &plan.settings;
    // About the grid's length, for the stride of the checked rows only
    // (`run::run` builds the grid itself; no second copy of it here).
    let span_rows = ((settings.t_end - settings.t_start) / settings.dt).ceil() as usize;
    OutputErrors::new(
        settings.rtol,
        &tol.atol,
        eqs.outputs.len(),
        span_rows.saturating_add(1),
    )
}

/// What the row function made of the rows handed to it.
#[derive(Default)]
struct Handed {
    /// Rows it accepted.
    rows: usize,
    /// The time of the last of them (0 before the first).
    last_t: f64,
    /// Its error, which stopped the run.
    io_error: Option<io::Error>,
}

impl Handed {
    /// Counts a row at `t` that the row function took, or keeps its error;
    /// `false` stops the run.
    fn hand_on(&mut self, taken: io::Result<()>, t: f64) -> bool {
        match taken {
            Ok(()) => {
                self.rows += 1;
                self.last_t = t;
                true
            }
            Err(e) => {
                self.io_error = Some(e);
                false
            }
        }
    }
}

/// Fills the report from the integrator after the run: its work, where it
/// got to, its methods and recoveries, `W0016`, `W0017`, and the `stop
/// when` condition that ended it.
fn finish_report(report: &mut Report, eqs: &Equations, plan: &Plan, run: &mut Prepared) {
    let integ = &run.integ;
    report.stats = integ.stats().clone();
    report.t_reached = integ.t();
    report.methods = integ.method_log().clone();
    report.recovery = integ.recovery_stats();
    report.warnings = uncontrolled_warnings(eqs, &run.tol, integ.peak(), plan.settings.rtol);
    report.stiff = integ.stiff_found();
    report.warnings.extend(stiffness_warning(
        eqs,
        plan,
        report.stiff,
        report.stats.steps,
    ));
    if integ.stopped() {
        report.stopped_by = run.model.stop_reason(integ.t(), integ.x());
    }
}

/// The error of a run that `stop`ped early: the output that was not
/// finite, the row function's own error, or the solver's failure.
fn stop_error(
    eqs: &Equations,
    plan: &Plan,
    run: &mut Prepared,
    stop: Stop,
    values: &[f64],
    report: &Report,
    io_error: Option<io::Error>,
) -> RunError {
    match stop {
        Stop::NonFiniteOutput { t, x, .. } => {
            RunError::Model(output_failure(eqs, &mut run.outputs, t, &x, values))
        }
        Stop::Solver(e) if e.kind == SolverErrorKind::Stopped => {
            RunError::Io(io_error.unwrap_or_else(|| io::Error::other("stopped")))
        }
        Stop::Solver(e) => {
            let modes = run.integ.modes().to_vec();
            let cx = context(plan, &report.methods);
            RunError::Model(solver_failure(
                eqs,
                &mut run.model,
                &run.opts,
                &e,
                &modes,
                &cx,
            ))
        }
    }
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
