//! The warnings about state scales and tolerances: before a run, an
//! absolute tolerance that is not far below the scale of its state
//! (`W0015`); after it, a state that never rose well above its absolute
//! tolerance, so that the solver controlled nothing of it (`W0016`). Both
//! name the state and the fix (`init X = ... nominal V`).

use super::plan::Plan;
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::{Equations, StateVar};
use crate::runtime::solver::tolerance::{ScaleSource, StateTolerances};
use crate::syntax::ast::ScaleKind;

/// A tolerance above this fraction of the state's scale is not "far below" it.
pub const LOOSE: f64 = 1e-3;
/// A state whose peak stays below this many times its absolute tolerance
/// was not controlled by the solver.
pub const UNCONTROLLED: f64 = 10.0;
/// A state with no found scale whose absolute tolerance at the start is
/// above this many times `rtol` times its peak was held to far less than
/// the relative accuracy asked for.
pub const DOMINATED: f64 = 100.0;
/// Peaks below this fraction of the tolerance are round-off, not a state
/// too small for its tolerance.
pub const NOISE: f64 = 1e-6;

/// `W0015` before the run of `plan`: the base `atol` when it is not far below
/// 1 (every state's error may then be that fraction of its scale), and each
/// declared `atol` that is not far below what the run knows of its state's
/// magnitude. Compiles the model; nothing when it cannot be compiled (the
/// run reports that).
pub fn tolerance_warnings(eqs: &Equations, plan: &Plan) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if plan.settings.atol > LOOSE {
        let mut d = Diagnostic::warning(
            codes::LOOSE_TOLERANCE,
            format!(
                "`atol = {}` is not far below the scale of the states: each may be off by {} of its magnitude",
                number(plan.settings.atol),
                percent(plan.settings.atol)
            ),
        );
        if let Some(expr) = &eqs.definitions.settings.atol {
            d = d.with_primary(expr.span, "a fraction of each state's scale");
        }
        out.push(
            d.with_note("a state's absolute tolerance is `atol` times its scale (its nominal value, initial value or the magnitude it reaches)")
                .with_help("give `atol` of 1e-6 or less (the default is 1e-8)"),
        );
    }
    let Ok(mut model) = eqs.compile(&plan.params) else {
        return out;
    };
    let tol = plan.tolerances(&mut model);
    for (i, decl) in eqs.scales.iter().enumerate() {
        let Some(decl) = decl else { continue };
        if decl.kind != ScaleKind::Atol || tol.magnitude_source[i] == ScaleSource::Default {
            continue;
        }
        let (a, m) = (tol.atol[i], tol.magnitude[i]);
        if a > LOOSE * m {
            let name = &eqs.states[i].name;
            let from = match tol.magnitude_source[i] {
                ScaleSource::Initial => "its initial value",
                _ => "its response at the start",
            };
            out.push(
                Diagnostic::warning(
                    codes::LOOSE_TOLERANCE,
                    format!(
                        "the absolute tolerance of `{name}` ({}) is not far below its magnitude ({}, from {from})",
                        number(a),
                        number(m)
                    ),
                )
                .with_primary(decl.span, "too loose for this state")
                .with_note("the solver accepts an error of the absolute tolerance in this state")
                .with_help(format!(
                    "give `atol {}` or less, or `nominal {}` to let bgc choose",
                    number(1e-6 * m),
                    number(m)
                )),
            );
        }
    }
    out
}

/// `W0016` after a run: every state whose scale was not declared and whose
/// largest magnitude stayed below [`UNCONTROLLED`] times its absolute
/// tolerance at the start (and above round-off), and every state for which
/// no scale was found (1 in its unit) whose tolerance dominated its control:
/// above [`DOMINATED`] times `rtol` times its largest magnitude.
///
/// The states of one element of the instances of an array (`s[1].comp.q`,
/// `s[2].comp.q`, ...) share one warning, which names the first and how
/// many more: a line of 100 segments gives one warning, not 100.
pub fn uncontrolled_warnings(
    eqs: &Equations,
    tol: &StateTolerances,
    peak: &[f64],
    rtol: f64,
) -> Vec<Diagnostic> {
    // (dominated, the name without array indices) -> the states, in order.
    let mut groups: Vec<((bool, String), Vec<usize>)> = Vec::new();
    let mut group_of: std::collections::HashMap<(bool, String), usize> = Default::default();
    for (i, s) in eqs.states.iter().enumerate() {
        let (a, p) = (tol.atol[i], peak.get(i).copied().unwrap_or(0.0));
        let noise = p.is_nan() || p <= NOISE * a;
        if tol.source[i] == ScaleSource::Declared || noise {
            continue;
        }
        let kind = if p < UNCONTROLLED * a {
            false
        } else if tol.source[i] == ScaleSource::Default && a > DOMINATED * rtol * p {
            true
        } else {
            continue;
        };
        let key = (kind, without_indices(&s.name));
        match group_of.get(&key) {
            Some(&g) => groups[g].1.push(i),
            None => {
                group_of.insert(key.clone(), groups.len());
                groups.push((key, vec![i]));
            }
        }
    }
    let peak_of = |i: usize| peak.get(i).copied().unwrap_or(0.0);
    groups
        .into_iter()
        .map(|((dominated_kind, _), members)| {
            let i = members[0];
            let (s, a, p) = (&eqs.states[i], tol.atol[i], peak_of(i));
            let d = if dominated_kind {
                dominated(s, a, p, rtol)
            } else {
                uncontrolled(s, a, p)
            };
            match members.len() {
                1 => d,
                _ => shared(d, dominated_kind, eqs, tol, &members, peak_of),
            }
        })
        .collect()
}

/// The warning `d` of the first of `members` (states of one element of an
/// array's instances) said of them all: how many, the range of their peaks
/// and tolerances, and the one declaration that gives them a magnitude.
fn shared(
    d: Diagnostic,
    dominated_kind: bool,
    eqs: &Equations,
    tol: &StateTolerances,
    members: &[usize],
    peak_of: impl Fn(usize) -> f64,
) -> Diagnostic {
    let names: Vec<&str> = members
        .iter()
        .map(|&i| eqs.states[i].name.as_str())
        .collect();
    let range = |f: &dyn Fn(usize) -> f64| {
        let (lo, hi) = members
            .iter()
            .map(|&i| f(i))
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        if lo == hi {
            number(lo)
        } else {
            format!("{} to {}", number(lo), number(hi))
        }
    };
    let (peaks, atols) = (range(&peak_of), range(&|i| tol.atol[i]));
    let subject = format!("`{}` and {} more states like it", names[0], names.len() - 1);
    let mut d = d;
    d.message = if dominated_kind {
        format!(
            "{subject} were held only to their absolute tolerance ({atols}, largest magnitudes {peaks}), far looser than `rtol`"
        )
    } else {
        format!(
            "{subject} never rose well above their absolute tolerance (largest magnitudes {peaks}, tolerance {atols}): their errors were not controlled"
        )
    };
    // The help of one state names its full path; one line covers them all.
    d.help.clear();
    d.with_note(format!(
        "the {} states are {}, ..., {}",
        names.len(),
        names[0],
        names[names.len() - 1]
    ))
    .with_help(format!(
        "declare the magnitude they reach once, beside the element's declaration (in its submodel, for every instance): `init {} = 0 nominal V`, with V their typical size",
        common_suffix(&names)
    ))
}

/// A state's name with the indices of arrays taken out: `s[].comp.q` for
/// `s[12].comp.q`.
fn without_indices(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut inside = false;
    for c in name.chars() {
        match c {
            '[' => {
                inside = true;
                out.push(c);
            }
            ']' => {
                inside = false;
                out.push(c);
            }
            _ if inside => {}
            _ => out.push(c),
        }
    }
    out
}

/// The longest dot-separated ending the names share (`comp.q` of
/// `s[1].comp.q` and `s[2].comp.q`): the state's name inside its part.
fn common_suffix(names: &[&str]) -> String {
    let split: Vec<Vec<&str>> = names.iter().map(|n| n.split('.').rev().collect()).collect();
    let mut shared = Vec::new();
    for k in 0.. {
        let Some(part) = split[0].get(k) else { break };
        if split.iter().all(|s| s.get(k) == Some(part)) {
            shared.push(*part);
        } else {
            break;
        }
    }
    shared.reverse();
    shared.join(".")
}

/// `W0016` for a state whose peak `p` stayed below ten times its tolerance `a`.
fn uncontrolled(s: &StateVar, a: f64, p: f64) -> Diagnostic {
    Diagnostic::warning(
        codes::UNCONTROLLED_STATE,
        format!(
            "`{}` never rose well above its absolute tolerance (largest |{}| = {}, tolerance {}): its error was not controlled",
            s.name,
            s.name,
            number(p),
            number(a)
        ),
    )
    .with_primary(s.span, "this state")
    .with_note("bgc found no scale for it before the run: not declared, zero at the start, and at rest there")
    .with_note("the values written for it, and for what is computed from it, may be wrong in every digit")
    .with_help(format!(
        "declare the magnitude it reaches: `init {} = 0 nominal V`, with V its typical size (in its own unit, or with one: `nominal 2 [bar]`); this run's values cannot tell it",
        s.name
    ))
}

/// `W0016` for a state with no found scale whose tolerance `a` was far
/// above `rtol` times its peak `p`.
fn dominated(s: &StateVar, a: f64, p: f64, rtol: f64) -> Diagnostic {
    Diagnostic::warning(
        codes::UNCONTROLLED_STATE,
        format!(
            "`{}` was held only to its absolute tolerance ({}, {} of its largest magnitude {}), far looser than `rtol = {}`",
            s.name,
            number(a),
            number(a / p),
            number(p),
            number(rtol)
        ),
    )
    .with_primary(s.span, "this state")
    .with_note("bgc found no scale for it before the run (not declared, zero at the start, and no response at the initial state over the run), so its tolerance was `atol` in its own unit")
    .with_note("the values written for it, and for what is computed from it, may be off by that fraction")
    .with_help(format!(
        "declare the magnitude it reaches: `init {} = 0 nominal {}`",
        s.name,
        number(p)
    ))
}

fn percent(fraction: f64) -> String {
    format!("{}%", number(100.0 * fraction))
}
