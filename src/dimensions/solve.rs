//! The rules solved in the order they are trusted; the failures reported.
//!
//! One pass takes the rules in order ([`super::rules`]): a rule that holds
//! (or solves an unknown) is accepted, one that contradicts the rules
//! accepted before it fails. A wrong value can come first and fix a
//! junction's dimension, so that every right value after it fails: when
//! one rule that is not a written unit fixed what two failures expected
//! (or what a written unit expected), it is moved to the end and the rules
//! are solved again; then the wrong value is the one that fails. What no
//! rule fixes is taken as dimensionless, the parameters and signals first.

use super::linear::{Form, Outcome, Solver, Var};
use super::report::{Reporter, UnitBook};
use super::rules::{Rule, RuleKind, Rules};
use super::{Dimensions, Found};
use crate::diagnostics::Sink;
use crate::units::Dim;

/// How many failures are traced back to the rule that fixed what they
/// expected (each trace replays the rules).
const TRACED: usize = 16;

/// The result of one pass over the rules.
pub(super) struct Pass {
    pub solver: Solver,
    /// The rules that held, in the order they were taken.
    pub accepted: Vec<usize>,
    pub failed: Vec<usize>,
    pub overflowed: Vec<usize>,
}

fn pass(rules: &Rules, order: impl Iterator<Item = usize>) -> Pass {
    let mut solver = Solver::with_vars(rules.names.len());
    let mut item_failed = vec![false; rules.items.len()];
    let mut out = Pass {
        solver: Solver::default(),
        accepted: Vec::new(),
        failed: Vec::new(),
        overflowed: Vec::new(),
    };
    for i in order {
        let rule = &rules.rules[i];
        if rule.whole && item_failed[rule.item] {
            continue;
        }
        match solver.unify(&rule.a, &rule.b) {
            Outcome::Holds => out.accepted.push(i),
            Outcome::Conflict => {
                out.failed.push(i);
                item_failed[rule.item] = true;
            }
            Outcome::Overflow => {
                out.overflowed.push(i);
                item_failed[rule.item] = true;
            }
        }
    }
    out.solver = solver;
    out
}

/// The first accepted rule after which `form` is known.
pub(super) fn trace(rules: &Rules, accepted: &[usize], form: &Form) -> Option<usize> {
    if form.terms.is_empty() {
        return None;
    }
    let mut replay = Solver::with_vars(rules.names.len());
    for &i in accepted {
        replay.unify(&rules.rules[i].a, &rules.rules[i].b);
        if replay.known(form).is_some() {
            return Some(i);
        }
    }
    None
}

/// The rules to move to the end: those of a declaration that fixed what
/// several failures (or one written unit) expected, but its written units.
/// A declaration is counted whole: a TF's modulus states two rules, one for
/// its efforts and one for its flows, and a wrong modulus fails one of each.
/// A value whose dimension comes from written units alone (`Sf pump = Q`
/// with `Q` in `[L/min]`) is trusted like a written unit: when many laws
/// disagree with it, the fault is more likely what they share (a function
/// without its square root) than the unit the user wrote.
fn demoted(rules: &Rules, first: &Pass) -> Vec<usize> {
    let mut count = vec![0usize; rules.items.len()];
    for &f in first.failed.iter().take(TRACED) {
        let rule = &rules.rules[f];
        let weight = if rule.kind.is_written() { 2 } else { 1 };
        for side in [&rule.a, &rule.b] {
            if let Some(d) = trace(rules, &first.accepted, side) {
                let fixer = &rules.rules[d];
                if !trusted(fixer) && fixer.item != rule.item {
                    count[fixer.item] += weight;
                }
            }
        }
    }
    (0..rules.rules.len())
        .filter(|&d| count[rules.rules[d].item] >= 2 && !trusted(&rules.rules[d]))
        .collect()
}

/// A written unit, or a whole value of written units alone.
fn trusted(rule: &Rule) -> bool {
    rule.kind.is_written()
        || (matches!(rule.kind, RuleKind::Whole { .. }) && rule.a.terms.is_empty())
}

pub(super) fn solve(rules: Rules, book: &UnitBook, sink: &mut Sink) -> Dimensions {
    for d in &rules.errors {
        sink.push(d.clone());
    }
    let n = rules.rules.len();
    let mut result = pass(&rules, 0..n);
    if !result.failed.is_empty() {
        let late = demoted(&rules, &result);
        if !late.is_empty() {
            let mut is_late = vec![false; n];
            for &d in &late {
                is_late[d] = true;
            }
            let order = (0..n).filter(|&i| !is_late[i]).chain(late.iter().copied());
            result = pass(&rules, order);
        }
    }
    let mut reporter = Reporter::new(&rules, book, &mut result, TRACED);
    reporter.report_failures(sink);
    reporter.unwritten_numbers(sink);
    reporter.adopted_numbers(sink);
    table(&rules, &mut result.solver)
}

/// Takes what nothing determines as dimensionless (the parameters and
/// signals first) and builds the table.
fn table(rules: &Rules, solver: &mut Solver) -> Dimensions {
    let graph = rules.graph;
    let bonds: Vec<_> = graph.bonds().collect();
    let bond_forms: Vec<Form> = bonds
        .iter()
        .flat_map(|&b| {
            [
                rules.bond_var(rules.named(b), crate::syntax::ast::PortVariable::Effort),
                rules.bond_var(rules.named(b), crate::syntax::ast::PortVariable::Flow),
            ]
        })
        .collect();
    let forms: Vec<&Form> = rules
        .params
        .iter()
        .chain(&rules.signals)
        .chain(&rules.outputs)
        .chain(&bond_forms)
        .collect();
    let determined: Vec<bool> = forms.iter().map(|f| solver.known(f).is_some()).collect();
    let none = Form::known(Dim::NONE);
    let first: Vec<Var> = rules.numbers.iter().map(|n| n.2).collect();
    for v in first.into_iter().chain(0..solver.n_vars() as Var) {
        if solver.known(&Form::var(v)).is_none() {
            solver.unify(&Form::var(v), &none);
        }
    }
    let mut found = forms.iter().zip(determined).map(|(f, determined)| Found {
        dim: solver.known(f).unwrap_or(Dim::NONE),
        determined,
    });
    let params = found.by_ref().take(rules.params.len()).collect();
    let signals = found.by_ref().take(rules.signals.len()).collect();
    let outputs = found.by_ref().take(rules.outputs.len()).collect();
    let bond_dims = std::iter::from_fn(|| Some((found.next()?, found.next()?)));
    let pseudo = bonds
        .iter()
        .map(|&b| rules.classes.pseudo[rules.class(rules.named(b))])
        .collect();
    Dimensions::new(params, signals, outputs, bond_dims, pseudo)
}
