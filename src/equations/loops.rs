//! Loops: grouping the unknowns found during derivation into systems
//! solved together at each evaluation.
//!
//! Derivation tears each algebraic loop where its depth-first walk closes a
//! cycle, and gives storage in derivative causality an unknown; each unknown
//! comes with a residual. Unknown `a` feeds unknown `b` when `b`'s residual
//! uses `a`; the strongly connected components of that graph
//! (`petgraph::algo::tarjan_scc`, internal to this module) are the loops, in
//! dependency order. For each loop this module builds the exact matrix
//! `d residual / d unknown` and decides whether the loop is linear (the
//! matrix does not depend on the loop's own unknowns: one Newton step is
//! exact). It builds nodes only.

use super::derive::PendingTear;
use super::ir::{Ir, NodeId, Op};
use super::{jacobian, Loop, TearKind, TearVar};
use crate::diagnostics::{codes, shortened, Diagnostic};
use petgraph::graph::DiGraph;

/// The most unknowns one loop solves together (and that one residual may
/// use): a loop's matrix is dense, built once with `k^2` entries and
/// factored at every evaluation in `k^3 / 3` operations.
pub const MAX_LOOP: usize = 200;

/// Groups the unknowns into loops; returns the unknowns with their loop
/// index, and the loops in the order they must be solved.
///
/// A loop of more than [`MAX_LOOP`] unknowns (or a residual that uses more)
/// is pushed into `errors` (`E0051`) and left without its matrix.
pub(super) fn group(
    ir: &mut Ir,
    pending: Vec<PendingTear>,
    notes: &mut Vec<String>,
    errors: &mut Vec<Diagnostic>,
) -> (Vec<TearVar>, Vec<Loop>) {
    let n = pending.len();
    let residuals: Vec<NodeId> = pending
        .iter()
        .map(|p| p.residual.unwrap_or_else(|| ir.num(f64::NAN)))
        .collect();
    let (deps, wide) = dependencies(ir, &residuals);
    if let Some(k) = wide {
        errors.push(too_large(&pending, k));
    }
    let mut in_loop = vec![false; n];
    let mut components = petgraph::algo::tarjan_scc(&deps);
    components.reverse();
    let mut loop_of = vec![0; n];
    let mut loops = Vec::new();
    for component in components {
        let mut tears: Vec<usize> = component.iter().map(|&c| deps[c]).collect();
        tears.sort_unstable();
        let index = loops.len();
        for &t in &tears {
            loop_of[t] = index;
        }
        let loop_residuals: Vec<NodeId> = tears.iter().map(|&t| residuals[t]).collect();
        if tears.len() > MAX_LOOP || wide.is_some() {
            if tears.len() > MAX_LOOP && wide.is_none() {
                errors.push(too_large(&pending, tears[0]));
            }
            let span = pending[tears[0]].span;
            loops.push(Loop {
                tears,
                residuals: loop_residuals,
                jac: Vec::new(),
                linear: false,
                elements: Vec::new(),
                span,
                sens: Vec::new(),
            });
            continue;
        }
        let solved = solved_loop(ir, &pending, tears, loop_residuals, &mut in_loop);
        notes.push(loop_note(&pending, &solved));
        loops.push(solved);
    }
    let tears = pending
        .into_iter()
        .enumerate()
        .map(|(k, p)| TearVar {
            name: p.name,
            kind: p.kind,
            residual: residuals[k],
            loop_index: loop_of[k],
            element: p.element,
            span: p.span,
            rate_of: p.rate_of,
        })
        .collect();
    (tears, loops)
}

/// The graph "unknown `a` feeds unknown `b`" (an edge from `a` to `b` when
/// `b`'s residual uses `a`; node weights are the unknowns' indices), and the
/// first unknown whose residual uses more than [`MAX_LOOP`] unknowns, whose
/// edges are left out.
fn dependencies(ir: &Ir, residuals: &[NodeId]) -> (DiGraph<usize, ()>, Option<usize>) {
    let mut deps = DiGraph::<usize, ()>::new();
    let nodes: Vec<_> = (0..residuals.len()).map(|k| deps.add_node(k)).collect();
    let mut wide = None;
    for (k, &r) in residuals.iter().enumerate() {
        match tears_used(ir, r, MAX_LOOP) {
            Some(used) => {
                for used in used {
                    deps.add_edge(nodes[used], nodes[k], ());
                }
            }
            None => wide = wide.or(Some(k)),
        }
    }
    (deps, wide)
}

/// The loop of the unknowns `tears` (sorted) with their `residuals`: its
/// exact matrix, whether it is linear (no entry depends on the loop's own
/// unknowns) and the elements its residuals go through. `in_loop` is all
/// `false` before and after; in between it marks the loop's unknowns.
fn solved_loop(
    ir: &mut Ir,
    pending: &[PendingTear],
    tears: Vec<usize>,
    residuals: Vec<NodeId>,
    in_loop: &mut [bool],
) -> Loop {
    for &t in &tears {
        in_loop[t] = true;
    }
    let jac = jacobian::loop_matrix(ir, &residuals, &tears);
    let own = |op: &Op| matches!(op, Op::Tear(t) if in_loop[*t as usize]);
    let linear = !jac.iter().any(|&a| depends_on(ir, a, &own));
    let elements = loop_elements(ir, &residuals, &own);
    for &t in &tears {
        in_loop[t] = false;
    }
    let span = pending[tears[0]].span;
    Loop {
        tears,
        residuals,
        jac,
        linear,
        elements,
        span,
        sens: Vec::new(),
    }
}

/// The note that says what a solved loop is and how it is solved, by the
/// kind of its first unknown.
fn loop_note(pending: &[PendingTear], solved: &Loop) -> String {
    let first = &pending[solved.tears[0]];
    let names: Vec<String> = solved
        .tears
        .iter()
        .map(|&t| format!("`{}`", pending[t].name))
        .collect();
    let names = shortened(&names);
    let how = if solved.linear {
        "linear, solved exactly at each evaluation"
    } else {
        "nonlinear, solved by Newton iteration at each evaluation"
    };
    let elements: Vec<String> = solved.elements.iter().map(|e| format!("`{e}`")).collect();
    match first.kind {
        TearKind::Algebraic => format!(
            "algebraic loop through {}: torn at {names}; {how}",
            shortened(&elements)
        ),
        TearKind::Derivative => format!(
            "derivative causality: {names} follows from the time derivatives of the states; {how}"
        ),
        TearKind::Law if solved.tears.len() == 1 => format!(
            "the law of `{}` solved for {names} by Newton iteration at each evaluation",
            first.element
        ),
        TearKind::Law => format!(
            "laws used in the other causal form, solved together for {names} with {}; {how}",
            shortened(&elements)
        ),
    }
}

/// The unknowns an expression uses (walking only nodes that use some), or
/// `None` when it uses more than `most`.
fn tears_used(ir: &Ir, root: NodeId, most: usize) -> Option<Vec<usize>> {
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if !ir.node(id).flags.uses_tear || !seen.insert(id) {
            continue;
        }
        if let Op::Tear(t) = ir.op(id) {
            out.push(t as usize);
            if out.len() > most {
                return None;
            }
        }
        stack.extend(ir.op(id).args());
    }
    out.sort_unstable();
    out.dedup();
    Some(out)
}

/// The error of a loop too large to solve (`E0051`), at unknown `k`.
fn too_large(pending: &[PendingTear], k: usize) -> Diagnostic {
    let tear = &pending[k];
    let derivative = tear.kind == TearKind::Derivative;
    let what = if derivative {
        "storage elements in derivative causality couple"
    } else {
        "an algebraic loop couples"
    };
    let d = Diagnostic::error(
        codes::LOOP_TOO_LARGE,
        format!("{what} more than {MAX_LOOP} unknowns, solved together at each evaluation"),
    )
    .with_primary(tear.span, format!("`{}` is one of them", tear.name))
    .with_note(format!(
        "bgc solves the unknowns of one loop as one dense system: at most {MAX_LOOP} of them"
    ));
    if derivative {
        d.with_help("storage elements on one junction share its effort (or flow): merge them into one element, whose capacitance (inertia) is their sum")
    } else {
        d.with_help(
            "add a small storage element (a C or an I) that gives the loop a state and breaks it",
        )
    }
}

/// Whether `root` depends on a leaf `is_leaf` accepts (tear leaves only).
fn depends_on(ir: &Ir, root: NodeId, is_leaf: &dyn Fn(&Op) -> bool) -> bool {
    let mut seen = std::collections::HashSet::new();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if !ir.node(id).flags.uses_tear || !seen.insert(id) {
            continue;
        }
        if is_leaf(&ir.op(id)) {
            return true;
        }
        stack.extend(ir.op(id).args());
    }
    false
}

/// The names of the elements whose computations lie on the loop: the
/// origins of the residuals' nodes that depend on the loop's unknowns.
fn loop_elements(ir: &Ir, residuals: &[NodeId], own: &dyn Fn(&Op) -> bool) -> Vec<String> {
    let mut names = Vec::new();
    for &r in residuals {
        let mut stack = vec![r];
        let mut seen = std::collections::HashSet::new();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) || !depends_on(ir, id, own) {
                continue;
            }
            if let Some(o) = ir.node(id).origin {
                let name = &ir.origins[o as usize].name;
                if !names.iter().any(|n: &String| **n == **name) {
                    names.push(name.to_string());
                }
            }
            stack.extend(ir.op(id).args());
        }
    }
    names.sort();
    names
}
