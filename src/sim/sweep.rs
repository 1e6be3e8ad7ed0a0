//! Parameter sweeps: the same model run for every point of a grid of
//! parameter values, the runs spread over threads.
//!
//! A [`SweepAxis`] is one parameter and its values; the points of a sweep
//! are the cartesian product of its axes, the first axis varying slowest.
//! Each run is independent (its own compiled model), so the results do not
//! depend on the number of threads.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::run::{self, Overrides, Report, RunError, SetValue};
use super::trajectory::Trajectory;
use crate::diagnostics::Diagnostic;
use crate::equations::Equations;
use crate::runtime::settings::MAX_ROWS;
use crate::units::Unit;

/// One swept parameter and its values.
///
/// Invariant: `values` is non-empty and every value is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// The swept parameter.
    pub name: String,
    /// Its values, in `unit`, or in the unit the parameter is written in.
    pub values: Vec<f64>,
    /// The unit the values are written in (`--param p=80..120/5 [bar]`),
    /// if they are: [`run_sweep`] converts them to the parameter's unit.
    pub unit: Option<Unit>,
}

impl SweepAxis {
    /// Parses `NAME=START..STOP/COUNT` (COUNT values evenly spaced from
    /// START to STOP, both ends included) or `NAME=V1,V2,...` (the values
    /// listed). The colon form `START:STOP:COUNT` of earlier versions reads
    /// like MATLAB's `start:step:stop`, so it is refused with the new form
    /// of both readings.
    pub fn parse(spec: &str) -> Result<SweepAxis, String> {
        let (spec, unit) = super::plan::split_unit(spec)?;
        let Some((name, values)) = spec.split_once('=') else {
            return Err(format!(
                "`{spec}` is not NAME=START..STOP/COUNT or NAME=V1,V2,... (e.g. R=1..2/5 or R=1,1.5,2)"
            ));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err("the parameter name is empty".into());
        }
        let values = if values.contains(':') {
            return Err(colon_form(name, values));
        } else if let Some((start, rest)) = values.split_once("..") {
            let Some((stop, count)) = rest.split_once('/') else {
                return Err(format!(
                    "`{values}`: a range needs its number of values, e.g. `{name}={}..{}/5` for 5 values from {} to {}",
                    start.trim(),
                    rest.trim(),
                    start.trim(),
                    rest.trim()
                ));
            };
            let count: usize = count.trim().parse().map_err(|_| {
                format!(
                    "`{}`: what follows `/` is the number of values, a whole number",
                    count.trim()
                )
            })?;
            linspace(finite(start)?, finite(stop)?, count)?
        } else {
            values
                .split(',')
                .map(finite)
                .collect::<Result<Vec<_>, _>>()?
        };
        Ok(SweepAxis {
            name: name.to_string(),
            values,
            unit,
        })
    }
}

/// A finite number, or why not.
fn finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{}` is not a finite number", s.trim())),
    }
}

/// `count` values evenly spaced from `start` to `stop`, both included
/// (exactly), every one finite when `start` and `stop` are: each is
/// `start * (1 - f) + stop * f`, which cannot overflow where `stop - start`
/// would (`1e308..-1e308/3`).
pub fn linspace(start: f64, stop: f64, count: usize) -> Result<Vec<f64>, String> {
    if count == 0 || (count == 1 && start != stop) {
        return Err(format!(
            "{count} value{} cannot span {start} to {stop}: give at least 2",
            if count == 1 { "" } else { "s" }
        ));
    }
    if count > 100_000 {
        return Err(format!("{count} values are too many for one sweep axis"));
    }
    Ok((0..count)
        .map(|i| {
            if i == 0 {
                start
            } else if i + 1 == count {
                stop
            } else {
                let f = i as f64 / (count - 1) as f64;
                start * (1.0 - f) + stop * f
            }
        })
        .collect())
}

/// The error for `NAME=A:B:C`: the range is written `START..STOP/COUNT`
/// now; the help gives the new spelling of both readings of the old one.
fn colon_form(name: &str, values: &str) -> String {
    let parts: Vec<&str> = values.split(':').map(str::trim).collect();
    let mut message =
        format!("`{name}={values}`: ranges are written START..STOP/COUNT, not with colons");
    if let [a, b, c] = parts[..] {
        message.push_str(&format!(
            "\n  help: for {c} values from {a} to {b} (the old bgc form), write `{name}={a}..{b}/{c}`"
        ));
        // MATLAB's start:step:stop, when the step divides the span.
        if let (Ok(start), Ok(step), Ok(stop)) = (finite(a), finite(b), finite(c)) {
            let n = (stop - start) / step;
            if step != 0.0 && n >= 1.0 && (n - n.round()).abs() < 1e-9 * n.max(1.0) && n < 1e5 {
                message.push_str(&format!(
                    "\n  help: for steps of {b} from {a} to {c} (MATLAB's start:step:stop), write `{name}={a}..{c}/{}`",
                    n.round() as usize + 1
                ));
            }
        }
    } else {
        message.push_str(&format!(
            "\n  help: write `{name}=START..STOP/COUNT`, e.g. `{name}=0..1/5` for 5 values from 0 to 1"
        ));
    }
    message
}

/// The most points (runs) of one sweep.
pub const MAX_POINTS: usize = 1_000_000;

/// Why the axes cannot make a sweep, if they cannot: a parameter swept
/// twice, a parameter both swept and given by `--set` in `base`, or more
/// than [`MAX_POINTS`] points (counted before anything is built). Each is
/// a mistake of the command line.
pub fn check_axes(axes: &[SweepAxis], base: &Overrides) -> Result<usize, String> {
    for (i, axis) in axes.iter().enumerate() {
        if axes[..i].iter().any(|a| a.name == axis.name) {
            return Err(format!(
                "`{}` is swept twice: give one `--param {}=...` with all its values",
                axis.name, axis.name
            ));
        }
        if base.set.iter().any(|given| given.name == axis.name) {
            return Err(format!(
                "`{}` is both swept (`--param {}=...`) and set (`--set {}=...`): drop one",
                axis.name, axis.name, axis.name
            ));
        }
    }
    let count = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|&n| n <= MAX_POINTS);
    count.ok_or_else(|| {
        let product: f64 = axes.iter().map(|a| a.values.len() as f64).product();
        format!(
            "the sweep has {product:.3e} points ({}); at most {MAX_POINTS:e} are run",
            axes.iter()
                .map(|a| a.values.len().to_string())
                .collect::<Vec<_>>()
                .join(" x ")
        )
    })
}

/// Point `index` of the sweep over `axes` (one value per axis), counting
/// with the first axis varying slowest.
pub fn point(axes: &[SweepAxis], index: usize) -> Vec<f64> {
    let mut rest = index;
    let mut values = vec![0.0; axes.len()];
    for (slot, axis) in values.iter_mut().zip(axes).rev() {
        let n = axis.values.len().max(1);
        *slot = axis.values[rest % n];
        rest /= n;
    }
    values
}

/// The points of the sweep over `axes`: every combination of values, the
/// first axis varying slowest. The caller bounds their number
/// ([`check_axes`]).
pub fn points(axes: &[SweepAxis]) -> Vec<Vec<f64>> {
    let count: usize = axes.iter().map(|a| a.values.len()).product();
    (0..count).map(|i| point(axes, i)).collect()
}

/// The result of one point of a sweep.
#[derive(Debug)]
pub struct PointResult {
    /// One value per axis.
    pub values: Vec<f64>,
    /// The rows computed (all of them, or those before a failure).
    pub trajectory: Trajectory,
    /// The run's solver work and warnings.
    pub report: Report,
    /// Why the run stopped early, if it did.
    pub error: Option<Diagnostic>,
}

/// The axes with their values in the units their parameters are written
/// in (an axis given in a unit of its own, `[bar]`, is converted).
fn in_own_units(eqs: &Equations, axes: &[SweepAxis]) -> Result<Vec<SweepAxis>, Vec<Diagnostic>> {
    let mut out = Vec::with_capacity(axes.len());
    for axis in axes {
        let Some(unit) = &axis.unit else {
            out.push(axis.clone());
            continue;
        };
        let id = eqs
            .definitions
            .param_by_name(&axis.name)
            .expect("checked above");
        let param = &eqs.definitions.params[id.0];
        let flag = format!("--param {}=... [{}]", axis.name, unit.text);
        let values = axis
            .values
            .iter()
            .map(|&v| super::plan::in_own_unit(param, v, Some(unit), &flag))
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|d| vec![*d])?;
        out.push(SweepAxis {
            name: axis.name.clone(),
            values,
            unit: None,
        });
    }
    Ok(out)
}

/// Runs every point of the sweep over `axes` on `threads` threads (at least
/// one), each with `base` plus the point's values as `--set`s (the point's
/// values win). Settings errors (an unknown parameter, a setting made
/// invalid by a value) are returned before anything runs. `done` is called
/// after each point with the number finished so far.
pub fn run_sweep(
    eqs: &Equations,
    base: &Overrides,
    axes: &[SweepAxis],
    threads: usize,
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<PointResult>, Vec<Diagnostic>> {
    let count = check_axes(axes, base).map_err(|message| {
        vec![Diagnostic::error(
            crate::diagnostics::codes::BAD_SETTING,
            message,
        )]
    })?;
    let unknown: Vec<Diagnostic> = axes
        .iter()
        .filter(|a| eqs.definitions.param_by_name(&a.name).is_none())
        .map(|a| super::plan::unknown_parameter(eqs, "--param", &a.name))
        .collect();
    if !unknown.is_empty() {
        return Err(unknown);
    }
    let axes = &in_own_units(eqs, axes)?;
    let plan_of = |i: usize| {
        let mut ov = base.clone();
        let values = point(axes, i);
        for (axis, &v) in axes.iter().zip(&values) {
            ov.set.push(SetValue::new(&axis.name, v));
        }
        run::plan(eqs, &ov).map(|plan| (values, plan))
    };
    let mut rows = 0.0;
    for i in 0..count {
        let (_, plan) = plan_of(i)?;
        rows += (plan.settings.t_end - plan.settings.t_start) / plan.settings.dt + 1.0;
        if rows > MAX_ROWS {
            break;
        }
    }
    if rows > MAX_ROWS {
        return Err(vec![Diagnostic::error(
            crate::diagnostics::codes::BAD_SETTING,
            format!(
                "the sweep of {count} points would write more than {:e} rows",
                MAX_ROWS
            ),
        )
        .with_help("sweep fewer values, or give a larger `--dt`")]);
    }
    let (names, units) = eqs.columns();
    let slots: Vec<Mutex<Option<PointResult>>> = (0..count).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, count.max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= count {
                    break;
                }
                // Checked above: every point has a plan.
                let Ok((values, plan)) = plan_of(i) else {
                    continue;
                };
                let mut trajectory =
                    Trajectory::new(names.clone(), units.clone()).with_quantities(eqs.quantities());
                let (report, outcome) = run::simulate(eqs, &plan, &mut |t, v| {
                    trajectory.push(t, v);
                    Ok(())
                });
                let error = match outcome {
                    Ok(()) => None,
                    Err(RunError::Model(d)) => Some(d),
                    Err(RunError::Io(e)) => Some(Diagnostic::error(
                        crate::diagnostics::codes::SOLVER_FAILED,
                        format!("the run stopped: {e}"),
                    )),
                };
                let result = PointResult {
                    values,
                    trajectory,
                    report,
                    error,
                };
                if let Ok(mut slot) = slots[i].lock() {
                    *slot = Some(result);
                }
                done(finished.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    Ok(slots
        .into_iter()
        .filter_map(|s| s.into_inner().ok().flatten())
        .collect())
}
