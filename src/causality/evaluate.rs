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
        self.singular.iter().any(|s| *s == Some(true))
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

/// The setter of each junction under `values` ([`NONE`] where there is none).
pub(super) fn setters(p: &Problem, values: &[bool]) -> Vec<u32> {
    let mut out = vec![NONE; p.rule.len()];
    for (node, rule) in p.rule.iter().enumerate() {
        let NodeRule::ExactlyOne { special } = *rule else {
            continue;
        };
        if p.graph.element(petgraph::graph::NodeIndex::new(node)).is_some() {
            continue;
        }
        let node = node as u32;
        out[node as usize] = p.bonds_at[node as usize]
            .iter()
            .copied()
            .find(|&b| p.receives(node, b, values[b as usize]) == special)
            .unwrap_or(NONE);
    }
    out
}

/// Whether the port `i` is a storage port in integral causality.
fn integral(p: &Problem, values: &[bool], i: u32) -> Option<bool> {
    let port = &p.ports[i as usize];
    let Need::Storage {
        integral_receives, ..
    } = port.need
    else {
        return None;
    };
    let node = port.node.index() as u32;
    Some(p.receives(node, port.bond, values[port.bond as usize]) == integral_receives)
}

/// The linearised dependencies of a complete assignment.
pub(super) fn edges(p: &Problem, values: &[bool]) -> Vec<Edge> {
    let setter = setters(p, values);
    let mut out = Vec::new();
    let push = |out: &mut Vec<Edge>, from: u32, to: u32, coef: f64| {
        out.push(Edge { from, to, coef });
    };
    let var = Problem::var;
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
            push(&mut out, var(b, !common_effort), var(s, !common_effort), sign);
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
            }
        }
        Ref::Energy(i) => {
            if integral(p, values, i) == Some(false) {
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

/// A TF or GY: pushes its two dependencies and sets `targets` to its outputs.
fn two_port(
    p: &Problem,
    values: &[bool],
    node: petgraph::graph::NodeIndex,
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
    let in1 = p.receives(n, b1, values[b1 as usize]);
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
    values: &[bool],
    i: u32,
    refs: &mut Vec<u32>,
    out: &mut Vec<Edge>,
    targets: &mut Vec<u32>,
) {
    let port = &p.ports[i as usize];
    let node = port.node.index() as u32;
    let b = port.bond;
    let receives = p.receives(node, b, values[b as usize]);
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
        (Need::Written { receives: written, .. }, _) if *written != receives => {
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
    let edges = edges(p, values);
    let loops = cycles(p.n_vars(), &edges);
    let singular = loops
        .iter()
        .map(|vars| {
            (vars.len() <= DENSE_LIMIT)
                .then(|| singular(block_matrix(vars, &edges), vars.len()))
        })
        .collect();
    Evaluation { loops, singular }
}

/// Whether a variable is an effort (else a flow or a signal).
pub(super) fn is_effort(p: &Problem, v: u32) -> Option<bool> {
    ((v as usize) < 2 * p.n_bonds).then_some(v % 2 == 0)
}
