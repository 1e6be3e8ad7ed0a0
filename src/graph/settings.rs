//! The check of a run's settings: the one copy of each rule and each
//! message (`E0020`). Building the graph checks the model's `sim` block
//! with the model's parameter values (`check_model`), so `bgc check`
//! reports every error of the model's own settings; a run checks the
//! command line's values and the `sim` block again with the `--set`
//! parameter values ([`resolve`], called by `sim::plan`); the command
//! line's parser refuses a bad value with [`setting_error`].
//!
//! The defaults and the grid are the runtime's
//! ([`crate::runtime::settings`]), the same code emitted programs run.

use super::expr::{eval_constant, EvalError, Expr, ExprKind};
use super::Settings;
use crate::diagnostics::{codes, number, Diagnostic, Sink};
use crate::runtime::settings::{
    Given, Settings as RunSettings, ATOL_RANGE, DEFAULT_INTERVALS, MAX_ROWS, RTOL_RANGE,
};

/// Why `value` cannot be the setting `key` (`t_end`, `dt`, `rtol`, `atol`,
/// `max_step`) on its own, if it cannot. Times must be positive normal
/// numbers (below `f64::MIN_POSITIVE`, `k * dt` repeats values and the
/// output times are not distinct), tolerances in their range. The command
/// line refuses such a value as a usage error; the model's `sim` block
/// gets `E0020`.
pub fn setting_error(key: &str, value: f64) -> Option<String> {
    let range = match key {
        "rtol" => Some(RTOL_RANGE),
        "atol" => Some(ATOL_RANGE),
        _ => None,
    };
    if value.is_nan() || value <= 0.0 {
        return Some(format!("must be a positive number, not {}", number(value)));
    }
    if value.is_infinite() && key != "max_step" {
        return Some(format!("must be finite, not {value}"));
    }
    match range {
        Some((lo, hi)) if !(lo..=hi).contains(&value) => Some(format!(
            "must be between {} and {}, not {}",
            number(lo),
            number(hi),
            number(value)
        )),
        None if value < f64::MIN_POSITIVE => Some(format!(
            "must be at least 2.2e-308, the smallest normal number (below, the \
             output times would not be distinct), not {}",
            number(value)
        )),
        _ => None,
    }
}

/// Who checks the settings, with which values.
#[derive(Debug, Clone, Copy)]
pub enum Asker<'a> {
    /// Building the graph: the `sim` block alone, with the model's own
    /// parameter values. A value that is not a number because a parameter
    /// it uses is not (or because of an earlier error) is that error's
    /// consequence and not reported again.
    Model,
    /// A run: the command line's values (`given`, each replacing the
    /// model's) and the parameter values with `--set` (`set`: whether any
    /// was given).
    Run {
        /// The command line's settings.
        given: &'a Given,
        /// Whether any `--set` was given.
        set: bool,
    },
}

impl Asker<'_> {
    fn given(&self) -> Given {
        match self {
            Asker::Model => Given::default(),
            Asker::Run { given, .. } => **given,
        }
    }

    /// The hint of a fix on the command line, where one helps: a run whose
    /// `--set` values make the model's setting wrong. A model's own wrong
    /// setting is an error whatever the command line gives.
    fn flag_hint(&self, key: &str) -> Option<String> {
        matches!(self, Asker::Run { set: true, .. }).then(|| format!("`--{}`", flag(key)))
    }

    /// ` (`--KEY`)` after the fix of a run's times, where the command line
    /// can give it: in a run, not in the model's check.
    fn run_hint(&self, key: &str) -> String {
        match self {
            Asker::Model => String::new(),
            Asker::Run { .. } => format!(" (`--{}`)", flag(key)),
        }
    }
}

/// `E0020` (and `E0013`) for the model's `sim` block with the parameter
/// values `params` (the model's own), into `sink`.
pub(super) fn check_model(settings: &Settings, params: &[f64], sink: &mut Sink) {
    if let Err(errors) = resolve(settings, params, Asker::Model) {
        for d in errors {
            sink.push(d);
        }
    }
}

/// The settings of a run: the command line's values, else the `sim`
/// block's evaluated with `params`, else the defaults; each checked, and
/// then the times together (a default `dt` too small, a run that ends
/// before it starts, too many output rows). The errors are every wrong
/// setting's.
pub fn resolve(
    settings: &Settings,
    params: &[f64],
    asker: Asker,
) -> Result<RunSettings, Vec<Diagnostic>> {
    let mut check = Check {
        params,
        asker,
        errors: Vec::new(),
        quiet: false,
    };
    let given = check.given(settings);
    let resolved = given.resolve();
    // A value left out as the consequence of another error stands for
    // nothing: the times are not compared with the default in its place.
    if !check.quiet {
        check.times(settings, &resolved);
    }
    match check.errors.is_empty() {
        true => Ok(resolved),
        false => Err(check.errors),
    }
}

/// The state of one check of the settings.
struct Check<'a> {
    params: &'a [f64],
    asker: Asker<'a>,
    errors: Vec<Diagnostic>,
    /// Whether a value was left out silently, as the consequence of an
    /// error reported elsewhere.
    quiet: bool,
}

impl Check<'_> {
    /// The settings given: a bad one is reported and left out (the run's
    /// default stands in for it, so that later checks still have a value).
    fn given(&mut self, s: &Settings) -> Given {
        let cli = self.asker.given();
        Given {
            t_start: Some(self.start_time(cli.t_start, s.t_start.as_ref())),
            t_end: self.setting("t_end", cli.t_end, s.t_end.as_ref()),
            dt: self.setting("dt", cli.dt, s.dt.as_ref()),
            rtol: self.setting("rtol", cli.rtol, s.rtol.as_ref()),
            atol: self.setting("atol", cli.atol, s.atol.as_ref()),
            max_step: self.setting("max_step", cli.max_step, s.max_step.as_ref()),
            max_steps: cli.max_steps,
        }
    }

    /// Whether the value `v` of `expr` is not a number because of an error
    /// reported elsewhere (a parameter it uses is not a number, or an
    /// earlier error left a placeholder): then the model's check says
    /// nothing more.
    fn consequence(&mut self, expr: &Expr, v: f64) -> bool {
        let quiet = matches!(self.asker, Asker::Model)
            && v.is_nan()
            && (!param_inputs_finite(expr, self.params) || has_nan_literal(expr));
        self.quiet |= quiet;
        quiet
    }

    /// The setting `key`: the command line's value `given`, else the
    /// model's `expr`, checked by [`setting_error`]; `None` when neither
    /// gives one or the value is refused.
    fn setting(&mut self, key: &str, given: Option<f64>, expr: Option<&Expr>) -> Option<f64> {
        if let Some(v) = given {
            if let Some(why) = setting_error(key, v) {
                self.errors.push(Diagnostic::error(
                    codes::BAD_SETTING,
                    format!("`--{}` {why}", flag(key)),
                ));
                return None;
            }
            return Some(v);
        }
        let expr = expr?;
        let d = match eval_constant(expr, self.params) {
            Ok(v) if self.consequence(expr, v) => return None,
            Ok(v) => {
                let Some(why) = setting_error(key, v) else {
                    return Some(v);
                };
                let label = if v > 0.0 {
                    "out of range"
                } else {
                    "not positive"
                };
                let d = Diagnostic::error(codes::BAD_SETTING, format!("`{key}` {why}"))
                    .with_primary(expr.span, label);
                match self.asker.flag_hint(key) {
                    Some(hint) => d
                        .with_note("with the parameter values given by --set")
                        .with_help(format!("give {hint} on the command line")),
                    None => d,
                }
            }
            Err(e) => self.eval_error(key, e)?,
        };
        self.errors.push(d);
        None
    }

    /// `t_start`: the command line's, the model's (a finite constant of
    /// any sign) or 0.
    fn start_time(&mut self, given: Option<f64>, expr: Option<&Expr>) -> f64 {
        if let Some(v) = given {
            return v;
        }
        let Some(expr) = expr else { return 0.0 };
        let d = match eval_constant(expr, self.params) {
            Ok(v) if v.is_finite() => return v,
            Ok(v) if self.consequence(expr, v) => return 0.0,
            Ok(v) => Diagnostic::error(codes::BAD_SETTING, format!("`t_start` is {v}"))
                .with_primary(expr.span, "not a finite number"),
            Err(e) => match self.eval_error("t_start", e) {
                Some(d) => d,
                None => return 0.0,
            },
        };
        self.errors.push(d);
        0.0
    }

    /// The error of a setting `key` that cannot be evaluated. An
    /// expression that is not constant is refused where it is resolved;
    /// the model's check does not report it again.
    fn eval_error(&mut self, key: &str, e: EvalError) -> Option<Diagnostic> {
        Some(match e {
            EvalError::DivisionByZero(span) => Diagnostic::error(
                codes::DIVISION_BY_ZERO,
                format!("the setting `{key}` divides by zero"),
            )
            .with_primary(span, "this is zero"),
            EvalError::NotConstant(_) if matches!(self.asker, Asker::Model) => {
                self.quiet = true;
                return None;
            }
            EvalError::NotConstant(span) => {
                Diagnostic::error(codes::BAD_SETTING, format!("`{key}` is not a constant"))
                    .with_primary(span, "not constant")
            }
        })
    }

    /// The checks of the resolved times: a default `dt` that is too small,
    /// a run that ends before it starts, too many output rows.
    fn times(&mut self, s: &Settings, settings: &RunSettings) {
        let cli = self.asker.given();
        let (t_start, t_end, dt) = (settings.t_start, settings.t_end, settings.dt);
        // The default interval of a run that ends before it starts is no
        // error of its own: the order of the times is (below).
        let default_dt = cli.dt.is_none() && s.dt.is_none() && t_end > t_start;
        if let (true, Some(why)) = (default_dt, setting_error("dt", dt)) {
            let mut d = Diagnostic::error(
                codes::BAD_SETTING,
                format!("the default `dt = (t_end - t_start)/{DEFAULT_INTERVALS}` {why}"),
            );
            if let (None, Some(expr)) = (cli.t_end, &s.t_end) {
                d = d.with_primary(
                    expr.span,
                    "the default `dt` is a thousandth of the run to here",
                );
            }
            if let (None, Some(expr)) = (cli.t_start, &s.t_start) {
                d = d.with_secondary(expr.span, "the start");
            }
            self.errors.push(d.with_help(format!(
                "give a larger `t_end`, or a `dt`{}",
                self.asker.run_hint("dt")
            )));
        }
        if self.errors.is_empty() && t_end <= t_start {
            let mut d = Diagnostic::error(
                codes::BAD_SETTING,
                format!(
                    "the run ends at t_end = {} but starts at t_start = {}",
                    number(t_end),
                    number(t_start)
                ),
            );
            if let (None, Some(expr)) = (cli.t_end, &s.t_end) {
                d = d.with_primary(expr.span, "not after t_start");
            }
            if let (None, Some(expr)) = (cli.t_start, &s.t_start) {
                d = d.with_secondary(expr.span, "the start");
            }
            self.errors.push(d.with_help(format!(
                "`t_end` is a time, not a duration: make it larger than `t_start`{}",
                self.asker.run_hint("t_end")
            )));
        }
        if self.errors.is_empty() && (t_end - t_start) / dt > MAX_ROWS {
            let mut d = Diagnostic::error(
                codes::BAD_SETTING,
                format!(
                    "`dt = {}` gives {} output rows up to t_end = {}; at most {MAX_ROWS:e} are written",
                    number(dt),
                    row_count((t_end - t_start) / dt + 1.0),
                    number(t_end)
                ),
            );
            if let (None, Some(expr)) = (cli.dt, &s.dt) {
                d = d.with_primary(expr.span, "too small for this t_end");
            }
            self.errors.push(d.with_help(format!(
                "choose `dt` of at least {}{}",
                number((t_end - t_start) / MAX_ROWS),
                self.asker.run_hint("dt")
            )));
        }
    }
}

/// The command-line flag of the setting `key`: `t_end` -> `t-end`.
fn flag(key: &str) -> String {
    key.replace('_', "-")
}

/// Whether the expression holds a number literal that is not a number
/// (the placeholder an earlier error leaves).
pub(super) fn has_nan_literal(expr: &Expr) -> bool {
    let mut found = false;
    expr.walk(&mut |e| {
        if let ExprKind::Number(v) = e.kind {
            if v.is_nan() {
                found = true;
            }
        }
    });
    found
}

/// Whether every parameter the expression uses has a finite value, so that
/// a non-finite result is this expression's own fault.
pub(super) fn param_inputs_finite(expr: &Expr, values: &[f64]) -> bool {
    let mut finite = true;
    expr.walk(&mut |e| {
        if let ExprKind::Param(id) = e.kind {
            if !values[id.0].is_finite() {
                finite = false;
            }
        }
    });
    finite
}

/// A count of rows for a message: `1.235e9`, or "more than 1e308" when it
/// does not fit a float.
fn row_count(rows: f64) -> String {
    if rows.is_finite() {
        format!("{rows:.3e}")
    } else {
        "more than 1e308".to_string()
    }
}
