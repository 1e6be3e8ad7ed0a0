//! The junction equations: at a 0-junction every effort equals the one
//! imposed and the flows sum to zero, at a 1-junction the other way round,
//! each solved for the variable the junction's causality sets.

use super::{Block, Relation};
use crate::causality::loops::junction_setter;
use crate::causality::Causality;
use crate::graph::BondGraph;
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::JunctionKind;
use crate::teach::lower;
use crate::teach::names;
use crate::teach::term::Term;

/// The most terms of a junction's sum written out; a longer sum keeps its
/// first terms and its last, with `...` between.
pub(super) const MAX_SUM: usize = 100;

/// The signed sum of `terms` (`true`: added), at most [`MAX_SUM`] of them
/// written out.
fn sum(terms: impl IntoIterator<Item = (Term, bool)>) -> Term {
    let mut terms: Vec<(Term, bool)> = terms.into_iter().collect();
    if terms.len() > MAX_SUM {
        let last = terms.pop();
        terms.truncate(MAX_SUM - 2);
        terms.push((Term::Sym(lower::ellipsis()), true));
        terms.extend(last);
    }
    let mut total: Option<Term> = None;
    for (t, plus) in terms {
        total = Some(match (total, plus) {
            (None, true) => t,
            (None, false) => Term::neg(t),
            (Some(s), true) => Term::Add(Box::new(s), Box::new(t)),
            (Some(s), false) => Term::sub(s, t),
        });
    }
    total.unwrap_or(Term::num(0.0))
}

pub(super) fn junction(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
    kind: JunctionKind,
) -> Block {
    let zero = kind == JunctionKind::Zero;
    let (common, summed) = if zero {
        ("effort", "flows")
    } else {
        ("flow", "efforts")
    };
    let bonds = graph.bonds_at(node);
    let var = |b: EdgeIndex, effort: bool| Term::Sym(names::bond(graph, b, effort));
    let setter = junction_setter(graph, causality, node);
    let word = if zero { "0-junction" } else { "1-junction" };
    let title = match setter {
        Some(s) => format!(
            "{word} {}: one {common}, set by bond {}",
            graph[node].name, graph[s].name
        ),
        None => format!("{word} {}: one {common}", graph[node].name),
    };
    let mut relations = Vec::new();
    if bonds.len() > 1 {
        relations.push(Relation::new(
            bonds.iter().map(|&b| var(b, zero)).collect(),
            Some(&format!("the common {common}")),
        ));
    }
    let inward: Vec<(Term, bool)> = bonds
        .iter()
        .filter(|&&b| graph.is_inward(node, b))
        .map(|&b| (var(b, !zero), true))
        .collect();
    let outward: Vec<(Term, bool)> = bonds
        .iter()
        .filter(|&&b| !graph.is_inward(node, b))
        .map(|&b| (var(b, !zero), true))
        .collect();
    relations.push(Relation::new(
        vec![sum(inward), sum(outward)],
        Some(&format!("{summed} in = {summed} out")),
    ));
    if let Some(s) = setter {
        if bonds.len() > 1 {
            let setter_in = graph.is_inward(node, s);
            let others = bonds
                .iter()
                .filter(|&&b| b != s)
                .map(|&b| (var(b, !zero), graph.is_inward(node, b) != setter_in));
            relations.push(Relation::new(
                vec![var(s, !zero), sum(others)],
                Some(&format!("solved for bond {}", graph[s].name)),
            ));
        }
    }
    Block { title, relations }
}
