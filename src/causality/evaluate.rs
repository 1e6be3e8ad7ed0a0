//! What a complete assignment costs: its algebraic loops, and whether the
//! equations it leads to can be solved at all.
//!
//! With every stroke placed, each variable is computed by exactly one
//! equation (a junction, a TF or GY, a law, a signal), linearised here with
//! the file's values where they are constants and generic numbers
//! elsewhere ([`edges`]). The strongly connected components of that
//! dependency graph are the algebraic loops; a loop whose linearised matrix
//! `I - A` is singular makes the junction structure singular (a circulating
//! flow or effort that no equation fixes). These components are the blocks
//! of the block-triangular form of the equations, which does not depend on
//! which valid strokes were chosen once the causality of the storage ports
//! is fixed: that is why [`super::search`] evaluates each choice of storage
//! causality once. This module only computes; it reports nothing.

use super::problem::{Computes, Need, NodeRule, Problem, Ref, NONE};
use crate::graph::ElementLaw;

/// One linearised dependency: `to` changes by `coef` per unit of `from`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Edge {
    pub from: u32,
    pub to: u32,
    pub coef: f64,
}

/// The loops of an assignment and which of them are singular.
#[derive(Debug, Clone)]
pub(super) struct Evaluation {
    /// The variables of each loop, sorted; the loops sorted by their first variable.
    pub loops: Vec<Vec<u32>>,
    /// For each loop, whether its linearised equations are singular (`None`
    /// when it is too large to check numerically).
    pub singular: Vec<Option<bool>>,
}

impl Evaluation {
    pub fn is_singular(&self) -> bool {
        self.singular.contains(&Some(true))
    }
}

/// Loops larger than this are not checked numerically (the check is dense).
pub(super) const DENSE_LIMIT: usize = 400;

/// A deterministic generic coefficient for a nonlinear or varying
/// dependency: in `±[1, 2)`, from the pair it belongs to.
fn generic(from: u32, to: u32) -> f64 {
    let mut z = (u64::from(from) << 32 | u64::from(to)).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    let u = (z >> 11) as f64 / (1u64 << 53) as f64;
    if z & 1 == 0 {
        1.0 + u
    } else {
        -1.0 - u
    }
}

/// A stroke of a possibly partial assignment: `-1` open, `1` when the head
/// receives the effort, `0` when the tail does.
pub(super) type Stroke = i8;

/// The stroke of a bond, if placed.
pub(super) fn stroke(values: &[Stroke], bond: u32) -> Option<bool> {
    match values[bond as usize] {
        -1 => None,
        v => Some(v == 1),
    }
}

/// A complete assignment as strokes.
pub(super) fn strokes(values: &[bool]) -> Vec<Stroke> {
    values.iter().map(|&v| Stroke::from(v)).collect()
}

/// The setter of each junction under `values` ([`NONE`] where there is
/// none, or where a bond is still open).
pub(super) fn setters(p: &Problem, values: &[Stroke]) -> Vec<u32> {
    let mut out = vec![NONE; p.rule.len()];
    for (node, rule) in p.rule.iter().enumerate() {
        let NodeRule::ExactlyOne { special } = *rule else {
            continue;
        };
        if p.graph
            .element(crate::graph::NodeIndex::new(node))
            .is_some()
        {
            continue;
        }
        let n = node as u32;
        let bonds = &p.bonds_at[node];
        if bonds.iter().any(|&b| stroke(values, b).is_none()) {
            continue;
        }
        out[node] = bonds
            .iter()
            .copied()
            .find(|&b| stroke(values, b).is_some_and(|v| p.receives(n, b, v) == special))
            .unwrap_or(NONE);
    }
    out
}

/// Whether the port `i` is a storage port in integral causality (`None`
/// for another port, or an open bond).
fn integral(p: &Problem, values: &[Stroke], i: u32) -> Option<bool> {
    let port = &p.ports[i as usize];
    let Need::Storage {
        integral_receives, ..
    } = port.need
    else {
        return None;
    };
    let node = port.node.index() as u32;
    let v = stroke(values, port.bond)?;
    Some(p.receives(node, port.bond, v) == integral_receives)
}

/// The linearised dependencies of an assignment, where it is placed: a
/// node contributes its equations once all its bonds have strokes. A
/// reference to what an unplaced node computes comes from the vertex
/// `n_vars + node` (for [`super::decompose`]); a complete assignment has none.
pub(super) fn edges(p: &Problem, values: &[Stroke]) -> Vec<Edge> {
    let setter = setters(p, values);
    let mut out = Vec::new();
    let push = |out: &mut Vec<Edge>, from: u32, to: u32, coef: f64| {
        out.push(Edge { from, to, coef });
    };
    let var = Problem::var;
    let n_vars = p.n_vars() as u32;
    // Junctions.
    for (node, rule) in p.rule.iter().enumerate() {
        let s = setter[node];
        let NodeRule::ExactlyOne { special } = *rule else {
            continue;
        };
        if s == NONE {
            continue;
        }
        let n = node as u32;
        let inward = |b: u32| p.head[b as usize] == n;
        for &b in &p.bonds_at[node] {
            if b == s {
                continue;
            }
            let sign = if inward(b) != inward(s) { 1.0 } else { -1.0 };
            // 0-junction: the common effort out, the setter's flow from the others.
            let common_effort = special;
            push(&mut out, var(s, common_effort), var(b, common_effort), 1.0);
            push(
                &mut out,
                var(b, !common_effort),
                var(s, !common_effort),
                sign,
            );
        }
    }
    // Elements.
    let resolve = |r: Ref, out: &mut Vec<u32>| match r {
        Ref::Var(v) => out.push(v),
        Ref::Junction(node) => {
            let s = setter[node.index()];
            if s != NONE {
                let zero = matches!(p.rule[node.index()], NodeRule::ExactlyOne { special: true });
                out.push(var(s, zero));
            } else if p.bonds_at[node.index()]
                .iter()
                .any(|&b| stroke(values, b).is_none())
            {
                out.push(n_vars + node.index() as u32);
            }
        }
        Ref::Energy(i) => {
            let port = &p.ports[i as usize];
            if stroke(values, port.bond).is_none() {
                out.push(n_vars + port.node.index() as u32);
            } else if integral(p, values, i) == Some(false) {
                let port = &p.ports[i as usize];
                let is_c = matches!(
                    port.need,
                    Need::Storage {
                        integral_receives: false,
                        ..
                    }
                );
                out.push(var(port.bond, is_c));
            }
        }
    };
    let mut refs = Vec::new();
    for c in &p.computations {
        if !determined(p, values, c) {
            continue;
        }
        refs.clear();
        for &r in &c.refs {
            resolve(r, &mut refs);
        }
        let mut targets: Vec<u32> = Vec::new();
        match c.what {
            Computes::Source(v) | Computes::Signal(v) => targets.push(v),
            Computes::TwoPort => {
                two_port(p, values, c.node, &mut out, &mut targets);
            }
            Computes::Port(i) => {
                port_equation(p, values, i, &mut refs, &mut out, &mut targets);
            }
        }
        for &t in &targets {
            for &r in &refs {
                push(&mut out, r, t, generic(r, t));
            }
        }
    }
    out
}

/// Whether a computation's causality is known: its port's bond (or both of
/// a TF/GY) placed.
pub(super) fn determined(p: &Problem, values: &[Stroke], c: &super::problem::Computation) -> bool {
    match c.what {
        Computes::Source(_) | Computes::Signal(_) => true,
        Computes::Port(i) => stroke(values, p.ports[i as usize].bond).is_some(),
        Computes::TwoPort => p.bonds_at[c.node.index()]
            .iter()
            .all(|&b| stroke(values, b).is_some()),
    }
}

/// A TF or GY: pushes its two dependencies and sets `targets` to its outputs.
fn two_port(
    p: &Problem,
    values: &[Stroke],
    node: crate::graph::NodeIndex,
    out: &mut Vec<Edge>,
    targets: &mut Vec<u32>,
) {
    let element = p.graph.element(node).expect("an element");
    let (Some(b1), Some(b2)) = (element.ports[0].bond, element.ports[1].bond) else {
        return;
    };
    let (b1, b2) = (b1.index() as u32, b2.index() as u32);
    let n = node.index() as u32;
    let (transformer, modulus) = match &element.law {
        ElementLaw::Transformer { modulus } => (true, modulus),
        ElementLaw::Gyrator { modulus } => (false, modulus),
        _ => return,
    };
    let m = p.constant(modulus);
    let Some(v1) = stroke(values, b1) else {
        return;
    };
    let in1 = p.receives(n, b1, v1);
    let var = Problem::var;
    // TF: e1 = m e2, f2 = m f1. GY: e1 = r f2, e2 = r f1.
    let pairs = match (transformer, in1) {
        (true, true) => [
            (var(b1, true), var(b2, true), false),
            (var(b2, false), var(b1, false), false),
        ],
        (true, false) => [
            (var(b2, true), var(b1, true), true),
            (var(b1, false), var(b2, false), true),
        ],
        (false, true) => [
            (var(b1, true), var(b2, false), false),
            (var(b2, true), var(b1, false), false),
        ],
        (false, false) => [
            (var(b2, false), var(b1, true), true),
            (var(b1, false), var(b2, true), true),
        ],
    };
    for (from, to, multiply) in pairs {
        let coef = match m {
            Some(m) if multiply => m,
            Some(m) => 1.0 / m,
            None => generic(from, to),
        };
        out.push(Edge { from, to, coef });
        targets.push(to);
    }
}

/// A one-port's equation: pushes the dependency between its own effort and
/// flow where it has one, adjusts `refs` to what its output depends on, and
/// sets `targets`.
fn port_equation(
    p: &Problem,
    values: &[Stroke],
    i: u32,
    refs: &mut Vec<u32>,
    out: &mut Vec<Edge>,
    targets: &mut Vec<u32>,
) {
    let port = &p.ports[i as usize];
    let node = port.node.index() as u32;
    let b = port.bond;
    let Some(v) = stroke(values, b) else {
        return;
    };
    let receives = p.receives(node, b, v);
    let var = Problem::var;
    // The output: the flow when the port receives the effort, else the effort.
    let (input, output) = if receives {
        (var(b, true), var(b, false))
    } else {
        (var(b, false), var(b, true))
    };
    let element = p.graph.element(port.node).expect("an element");
    match (&port.need, &element.law) {
        (Need::Storage { .. }, _) => {
            // A function of the state in integral causality (the state
            // itself in rate form); in derivative causality, an unknown found
            // from the time derivatives: an input of the instantaneous equations.
            if integral(p, values, i) == Some(true) && !is_rate_law(p, i) {
                targets.push(output);
            } else {
                refs.clear();
            }
        }
        (_, ElementLaw::LinearR { r }) => {
            let coef = match p.constant(r) {
                Some(r) if receives => 1.0 / r,
                Some(r) => r,
                None => generic(input, output),
            };
            if coef != 0.0 {
                out.push(Edge {
                    from: input,
                    to: output,
                    coef,
                });
            }
            targets.push(output);
        }
        (
            Need::Written {
                receives: written, ..
            },
            _,
        ) if *written != receives => {
            // Inverted: the law's input is computed from its target.
            refs.retain(|&r| r != output);
            refs.push(input);
            targets.push(output);
        }
        _ => targets.push(output),
    }
}

/// Whether port `i`'s law is in rate form (its state is the output itself).
fn is_rate_law(p: &Problem, i: u32) -> bool {
    let port = &p.ports[i as usize];
    match p.graph.element(port.node).map(|e| &e.law) {
        Some(ElementLaw::PortLaws(laws)) => laws.iter().any(|l| l.port == port.port && l.rate),
        _ => false,
    }
}

/// The strongly connected components with a cycle, by Tarjan's algorithm
/// (iterative), over the variables `0..n`.
pub(super) fn cycles(n: usize, edges: &[Edge]) -> Vec<Vec<u32>> {
    let mut start = vec![0usize; n + 1];
    for e in edges {
        start[e.from as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut succ = vec![0u32; edges.len()];
    let mut self_loop = vec![false; n];
    for e in edges {
        succ[next[e.from as usize]] = e.to;
        next[e.from as usize] += 1;
        if e.from == e.to {
            self_loop[e.from as usize] = true;
        }
    }
    const UNSEEN: u32 = u32::MAX;
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut out = Vec::new();
    let mut counter = 0u32;
    let mut frames: Vec<(u32, usize)> = Vec::new();
    for root in 0..n as u32 {
        if index[root as usize] != UNSEEN {
            continue;
        }
        frames.push((root, start[root as usize]));
        index[root as usize] = counter;
        low[root as usize] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root as usize] = true;
        while let Some(&mut (v, ref mut at)) = frames.last_mut() {
            let vi = v as usize;
            if *at < start[vi + 1] {
                let w = succ[*at];
                *at += 1;
                let wi = w as usize;
                if index[wi] == UNSEEN {
                    index[wi] = counter;
                    low[wi] = counter;
                    counter += 1;
                    stack.push(w);
                    on_stack[wi] = true;
                    frames.push((w, start[wi]));
                } else if on_stack[wi] {
                    low[vi] = low[vi].min(index[wi]);
                }
                continue;
            }
            frames.pop();
            if let Some(&(u, _)) = frames.last() {
                low[u as usize] = low[u as usize].min(low[vi]);
            }
            if low[vi] == index[vi] {
                let mut component = Vec::new();
                loop {
                    let w = stack.pop().expect("on the stack");
                    on_stack[w as usize] = false;
                    component.push(w);
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 || self_loop[vi] {
                    component.sort_unstable();
                    out.push(component);
                }
            }
        }
    }
    out.sort();
    out
}

/// The matrix `I - A` of the variables `vars`, row-major (`vars.len()` squared).
pub(super) fn block_matrix(vars: &[u32], edges: &[Edge]) -> Vec<f64> {
    let k = vars.len();
    let mut m = vec![0.0; k * k];
    for i in 0..k {
        m[i * k + i] = 1.0;
    }
    let position = |v: u32| vars.binary_search(&v).ok();
    for e in edges {
        if let (Some(i), Some(j)) = (position(e.to), position(e.from)) {
            m[i * k + j] -= e.coef;
        }
    }
    m
}

/// Whether a square matrix is singular, by elimination with partial
/// pivoting and a pivot threshold relative to the largest entry.
pub(super) fn singular(mut m: Vec<f64>, k: usize) -> bool {
    let scale = m.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return true;
    }
    let tolerance = 1e-10 * scale;
    for col in 0..k {
        let (pivot_row, pivot) = (col..k)
            .map(|r| (r, m[r * k + col].abs()))
            .fold((col, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if pivot <= tolerance {
            return true;
        }
        if pivot_row != col {
            for j in 0..k {
                m.swap(col * k + j, pivot_row * k + j);
            }
        }
        for r in col + 1..k {
            let factor = m[r * k + col] / m[col * k + col];
            if factor != 0.0 {
                for j in col..k {
                    m[r * k + j] -= factor * m[col * k + j];
                }
            }
        }
    }
    false
}

/// The loops of a complete assignment and whether each is singular.
pub(super) fn evaluate(p: &Problem, values: &[bool]) -> Evaluation {
    let values = strokes(values);
    let edges = edges(p, &values);
    let loops = cycles(p.n_vars(), &edges);
    let singular = loops
        .iter()
        .map(|vars| {
            (vars.len() <= DENSE_LIMIT).then(|| singular(block_matrix(vars, &edges), vars.len()))
        })
        .collect();
    Evaluation { loops, singular }
}

/// The loops of a region's assignment (others may be open): those through
/// one of the variables `vars` (sorted), and whether each is singular.
pub(super) fn evaluate_region(p: &Problem, values: &[Stroke], vars: &[u32]) -> Evaluation {
    let edges = edges(p, values);
    let mut loops = cycles(p.n_vars() + p.rule.len(), &edges);
    loops.retain(|l| l.iter().any(|v| vars.binary_search(v).is_ok()));
    let singular = loops
        .iter()
        .map(|vars| {
            (vars.len() <= DENSE_LIMIT).then(|| singular(block_matrix(vars, &edges), vars.len()))
        })
        .collect();
    Evaluation { loops, singular }
}

/// Whether a variable is an effort (else a flow or a signal).
pub(super) fn is_effort(p: &Problem, v: u32) -> Option<bool> {
    ((v as usize) < 2 * p.n_bonds).then_some(v.is_multiple_of(2))
}
