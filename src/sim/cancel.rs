//! `W0018` after a run: an output that is a small difference of large
//! states. The solver keeps each state within its tolerance
//! `atol_i + rtol |x_i|`; an output computed from them is then known only
//! to `sum_i |d out / d x_i| (atol_i + rtol |x_i|)`, which for a difference
//! of two pressures of 3e5 times its range is most of that range, while
//! every state is within tolerance and nothing else says so.
//!
//! [`OutputErrors`] measures that bound at the output rows (a difference
//! quotient per state with the state's own tolerance as the step, so it
//! holds across a switching law too), and [`OutputErrors::warnings`] turns
//! each column whose bound is a sizeable part of its range, and whose
//! terms cancel, into a warning naming the states and the `--rtol` (or
//! per-state `atol`) that resolves it. Nothing is allocated per row; the
//! bound is measured on every k-th row only (about [`CHECKED_ROWS`]
//! rows and [`BUDGET`] state perturbations per run).

use super::plan::Plan;
use super::run::{prepare, Prepared};
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::Equations;
use crate::runtime::run;

/// The most state perturbations (one output evaluation each) per run.
pub const BUDGET: usize = 200_000;
/// About how many rows have their bound measured: the bound follows the states'
/// magnitudes, which the output grid samples far more finely than this
/// needs, and a bound at every row of the relief valve's 15 001 costs 31%
/// of its run (measured in instructions).
pub const CHECKED_ROWS: usize = 500;
/// An output whose terms `sum_i |d out / d x_i| |x_i|` stay below this many
/// times its largest magnitude does not cancel: its error is its states'
/// error, which `rtol` already says.
pub const CANCELS: f64 = 10.0;
/// A bound above this fraction of the column's range is warned about.
pub const SIZEABLE: f64 = 0.05;
/// The fraction of its range the help's setting asks of the output.
pub const TARGET: f64 = 1e-3;

/// What one column's error bound is made of, at one row.
#[derive(Debug, Clone, Copy, Default)]
struct Bound {
    /// `sum_i |d out / d x_i| (atol_i + rtol |x_i|)`.
    total: f64,
    /// The part of `total` from `rtol |x_i|`.
    relative: f64,
    /// `sum_i |d out / d x_i| |x_i|`, the magnitude of its terms.
    terms: f64,
    /// The time of the row.
    t: f64,
    /// The two states that contribute most, and their shares of `total`.
    top: [(usize, f64); 2],
}

impl Bound {
    fn add(&mut self, state: usize, total: f64, relative: f64, terms: f64) {
        self.total += total;
        self.relative += relative;
        self.terms += terms;
        if total > self.top[0].1 {
            self.top[1] = self.top[0];
            self.top[0] = (state, total);
        } else if total > self.top[1].1 {
            self.top[1] = (state, total);
        }
    }
}

/// The error the states' tolerances allow in each output column, and the
/// range of each column, gathered row by row during a run.
///
/// Invariants: the per-column vectors have one entry per column and the
/// scratch vectors one per state or column; `worst[c]` is the row of the
/// largest `total` seen in column `c`.
#[derive(Debug, Clone)]
pub struct OutputErrors {
    rtol: f64,
    atol: Vec<f64>,
    stride: usize,
    rows: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    peak: Vec<f64>,
    worst: Vec<Bound>,
    row: Vec<Bound>,
    x: Vec<f64>,
    v: Vec<f64>,
}

impl OutputErrors {
    /// For a run of `rtol` and the absolute tolerances `atol` (one per
    /// state), `columns` outputs and about `rows` rows.
    pub fn new(rtol: f64, atol: &[f64], columns: usize, rows: usize) -> Self {
        let n = atol.len();
        OutputErrors {
            rtol,
            atol: atol.to_vec(),
            stride: (rows.saturating_mul(n) / BUDGET)
                .max(rows / CHECKED_ROWS)
                .max(1),
            rows: 0,
            lo: vec![f64::INFINITY; columns],
            hi: vec![f64::NEG_INFINITY; columns],
            peak: vec![0.0; columns],
            worst: vec![Bound::default(); columns],
            row: vec![Bound::default(); columns],
            x: vec![0.0; n],
            v: vec![0.0; columns],
        }
    }

    /// Records the row `values` = `eval(t, x)`: its range, and on every
    /// k-th row the bound of each column (one `eval` per state).
    pub fn record(&mut self, t: f64, x: &[f64], values: &[f64], eval: run::Columns) {
        for (c, &v) in values.iter().enumerate() {
            self.lo[c] = self.lo[c].min(v);
            self.hi[c] = self.hi[c].max(v);
            self.peak[c] = self.peak[c].max(v.abs());
        }
        self.rows += 1;
        if !(self.rows - 1).is_multiple_of(self.stride) {
            return;
        }
        self.row.fill(Bound {
            t,
            ..Bound::default()
        });
        self.x.copy_from_slice(x);
        for i in 0..x.len() {
            let relative = self.rtol * x[i].abs();
            let step = self.atol[i] + relative;
            self.x[i] = x[i] + step;
            eval(t, &self.x, None, &mut self.v);
            self.x[i] = x[i];
            for (c, b) in self.row.iter_mut().enumerate() {
                let d = (self.v[c] - values[c]).abs();
                if d.is_finite() && d > 0.0 {
                    b.add(i, d, d * relative / step, d * x[i].abs() / step);
                }
            }
        }
        for (w, b) in self.worst.iter_mut().zip(&self.row) {
            if b.total > w.total {
                *w = *b;
            }
        }
    }

    /// The columns of `eqs` whose terms cancel and whose bound is more than
    /// [`SIZEABLE`] of their range, with that range. A column that does not
    /// vary (zero range) is skipped: its error is judged against its
    /// magnitude, as a state's is.
    fn suspects(&self, eqs: &Equations) -> Vec<(usize, f64)> {
        (0..self.worst.len().min(eqs.outputs.len()))
            .filter_map(|c| {
                let (w, range) = (&self.worst[c], self.hi[c] - self.lo[c]);
                let sizeable = range > 0.0
                    && range.is_finite()
                    && w.terms >= CANCELS * self.peak[c]
                    && w.total > SIZEABLE * range;
                sizeable.then_some((c, range))
            })
            .collect()
    }

    /// The `rtol` that brings column `c`'s bound under [`TARGET`] of
    /// `range`, when the relative part of the bound dominates.
    fn rtol_for(&self, c: usize, range: f64) -> Option<f64> {
        let w = &self.worst[c];
        (w.relative >= w.total - w.relative)
            .then(|| power_of_ten_below(self.rtol * TARGET * range / w.relative))
    }
}

/// `W0018` after the run of `eqs` with `plan` whose outputs `errors`
/// measured. A suspect (a column whose terms cancel and whose bound is a
/// sizeable part of its range) is confirmed by running the model again,
/// without output, at its own `rtol` and at the `rtol` that brings the
/// bound under [`TARGET`] of the range (ten times tighter, at most twice,
/// when that run fails): the warning is given when the two differ by more
/// than [`MEASURED`] of the range, and its help is the `rtol` that got
/// through. Only a run with a suspect pays for the extra runs. A suspect
/// whose bound comes from `atol` (or whose check runs all failed) is
/// warned about from its bound alone.
pub fn cancelling_warnings(eqs: &Equations, plan: &Plan, errors: &OutputErrors) -> Vec<Diagnostic> {
    let suspects = errors.suspects(eqs);
    let mut out = Vec::new();
    let mut checked = Vec::new();
    for &(c, range) in &suspects {
        match errors.rtol_for(c, range) {
            Some(rtol) => checked.push((c, range, rtol)),
            None => out.push(errors.warning(eqs, c, range, None, atol_help(eqs, errors, c, range))),
        }
    }
    let Some(mut rtol) = checked.iter().map(|&(.., r)| r).reduce(f64::min) else {
        return out;
    };
    let columns: Vec<usize> = checked.iter().map(|&(c, ..)| c).collect();
    let default = columns_of_run(eqs, plan, plan.settings.rtol, &columns);
    let mut tight = None;
    for _ in 0..3 {
        tight = columns_of_run(eqs, plan, rtol, &columns);
        if tight.is_some() {
            break;
        }
        rtol /= 10.0;
    }
    for (k, &(c, range, _)) in checked.iter().enumerate() {
        let help = rtol_help(rtol);
        let Some((default, tight)) = default.as_ref().zip(tight.as_ref()) else {
            out.push(errors.warning(eqs, c, range, None, help));
            continue;
        };
        let n = columns.len();
        let measured = default
            .chunks(n)
            .zip(tight.chunks(n))
            .map(|(a, b)| (a[k] - b[k]).abs())
            .fold(0.0, f64::max);
        if measured > MEASURED * range {
            out.push(errors.warning(eqs, c, range, Some((measured, rtol)), help));
        }
    }
    out
}

/// A difference from the tighter run above this fraction of the range is
/// warned about.
pub const MEASURED: f64 = 1e-2;

fn rtol_help(rtol: f64) -> String {
    format!(
        "give `--rtol {}` (or `rtol = {}` in the `sim` block): at that tolerance the bound is under {} of its range",
        number(rtol),
        number(rtol),
        percent(TARGET)
    )
}

/// The help of a bound that comes from the absolute tolerances: an `atol`
/// per state that brings it under [`TARGET`] of `range`.
fn atol_help(eqs: &Equations, errors: &OutputErrors, c: usize, range: f64) -> String {
    let w = &errors.worst[c];
    let factor = TARGET * range / (w.total - w.relative);
    let inits: Vec<String> = top_states(w)
        .iter()
        .map(|&i| {
            format!(
                "`init {} = ... atol {}`",
                eqs.states[i].name,
                number(power_of_ten_below(errors.atol[i] * factor))
            )
        })
        .collect();
    format!(
        "declare tighter absolute tolerances, {}: the bound is then under {} of its range",
        inits.join(" and "),
        percent(TARGET)
    )
}

fn top_states(w: &Bound) -> Vec<usize> {
    w.top
        .iter()
        .filter(|(_, share)| *share > 0.0)
        .map(|&(i, _)| i)
        .collect()
}

impl OutputErrors {
    /// The warning on column `c` of `range`: `measured` is its largest
    /// difference from the run at that `rtol`, when one got through.
    fn warning(
        &self,
        eqs: &Equations,
        c: usize,
        range: f64,
        measured: Option<(f64, f64)>,
        help: String,
    ) -> Diagnostic {
        let (w, output) = (&self.worst[c], &eqs.outputs[c]);
        let states = top_states(w);
        let names: Vec<String> = states
            .iter()
            .map(|&i| format!("`{}`", eqs.states[i].name))
            .collect();
        let what = match measured {
            Some((m, rtol)) => format!(
                "it differs by {} ({} of its range, {}) from a run at `rtol = {}`",
                number(round2(m)),
                percent(m / range),
                number(round2(range)),
                number(rtol)
            ),
            None => format!(
                "the states' tolerances allow an error of {} in it ({} of its range, {})",
                number(round2(w.total)),
                percent(w.total / range),
                number(round2(range))
            ),
        };
        let mut d = Diagnostic::warning(
            codes::CANCELLING_OUTPUT,
            format!(
                "`{}` is a small difference of large states: {what}",
                output.name
            ),
        )
        .with_primary(
            output.value_span,
            format!("computed from {}, which cancel here", names.join(" and ")),
        );
        for &i in &states {
            d = d.with_secondary(eqs.states[i].span, format!("`{}`", eqs.states[i].name));
        }
        d.with_note(format!(
            "each state is within its tolerance `atol + rtol*|x|`, but the terms of this output are {} times its largest value: the states' tolerances allow an error of {} in it, {} of its range (largest at t = {})",
            number(round2(w.terms / self.peak[c])),
            number(round2(w.total)),
            percent(w.total / range),
            number(w.t)
        ))
        .with_help(help)
    }
}

/// The values of `columns` at every row of a run of `eqs` with `plan` at
/// `rtol`, row after row; `None` when the run fails.
fn columns_of_run(eqs: &Equations, plan: &Plan, rtol: f64, columns: &[usize]) -> Option<Vec<f64>> {
    let mut plan = plan.clone();
    plan.settings.rtol = rtol;
    let Prepared {
        mut model,
        mut integ,
        mut outputs,
        ..
    } = prepare(eqs, &plan).ok()?;
    let mut eval =
        |t: f64, x: &[f64], modes: Option<&[i8]>, v: &mut [f64]| outputs.eval_in(t, x, modes, v);
    let mut values = vec![0.0; eqs.outputs.len()];
    let mut kept = Vec::new();
    let result = run::run(
        &mut integ,
        &mut model,
        &plan.settings,
        Some(&mut eval as run::Columns),
        &mut values,
        &mut |_, v| {
            kept.extend(columns.iter().map(|&c| v[c]));
            true
        },
    );
    result.ok().map(|()| kept)
}

/// The largest power of ten not above `v` (`v` positive).
fn power_of_ten_below(v: f64) -> f64 {
    10f64.powf(v.log10().floor())
}

fn round2(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor() - 1.0);
    (v / p).round() * p
}

fn percent(fraction: f64) -> String {
    format!("{}%", number(round2(100.0 * fraction)))
}
