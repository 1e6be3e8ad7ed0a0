//! Independent regions: the parts of a graph whose causality can be
//! searched one at a time.
//!
//! Once the forced strokes are placed, the bonds still open form connected
//! regions (joined through the nodes they share), and a choice in one
//! region propagates only within it. Their costs add up, except where an
//! algebraic loop could pass through two of them (through forced bonds
//! between them): such regions are merged. To find them, every node of a
//! region is taken to connect all its variables both ways (whatever the
//! strokes it gets), the placed nodes keep their real dependencies, and
//! regions in one strongly connected component of that graph become one.
//! Searching regions separately keeps the search linear in their number
//! where it would be exponential (ten shorted capacitors, each needing one
//! choice undone). This module only groups; it searches nothing.

use super::evaluate::{self, Edge, Stroke};
use super::problem::Problem;

/// One region: its choice points, nodes and the variables of their bonds.
#[derive(Debug, Clone)]
pub(super) struct Region {
    /// Indices into [`Problem::choices`], in canonical order, of the choices still open.
    pub choices: Vec<usize>,
    /// The nodes with an open bond.
    pub nodes: Vec<u32>,
    /// The open bonds.
    pub bonds: Vec<u32>,
    /// The variables of every bond at its nodes, sorted.
    pub vars: Vec<u32>,
}

fn find(parent: &mut [u32], mut v: u32) -> u32 {
    while parent[v as usize] != v {
        let up = parent[parent[v as usize] as usize];
        parent[v as usize] = up;
        v = up;
    }
    v
}

fn join(parent: &mut [u32], a: u32, b: u32) {
    let (a, b) = (find(parent, a), find(parent, b));
    if a != b {
        parent[a.max(b) as usize] = a.min(b);
    }
}

/// The independent regions of what `values` leaves open, ordered by their
/// first choice point. Every region holds at least one open choice point,
/// and every open choice point is in one region (that of its bond's tail).
pub(super) fn regions(p: &Problem, values: &[Stroke]) -> Vec<Region> {
    let n_nodes = p.rule.len();
    let open = |b: u32| evaluate::stroke(values, b).is_none();
    // Nodes joined by open bonds.
    let mut parent: Vec<u32> = (0..n_nodes as u32).collect();
    for b in 0..p.n_bonds as u32 {
        if open(b) {
            join(&mut parent, p.tail[b as usize], p.head[b as usize]);
        }
    }
    let active: Vec<bool> = (0..n_nodes)
        .map(|n| p.bonds_at[n].iter().any(|&b| open(b)))
        .collect();
    let edges = loop_graph(p, values, &active, &mut parent);
    let mut merged = merged_by_loops(p, &edges);
    let mut region_of = |node: u32| {
        let root = find(&mut parent, node);
        find(&mut merged, root)
    };
    let mut out = gather(p, &active, &open, &mut region_of);
    for region in &mut out {
        region.vars.sort_unstable();
        region.vars.dedup();
    }
    out.retain(|r| !r.choices.is_empty());
    out.sort_by_key(|r| r.choices[0]);
    out
}

/// The graph through which an algebraic loop could join regions: vertices
/// are the variables, then one per node (what an unplaced node computes),
/// then one per region (by the root of its nodes in `parent`). Placed
/// nodes keep their real dependencies ([`evaluate::edges`]); every
/// variable of an active node and the node itself connect both ways to its
/// region, and the references of a computation still open feed its region.
fn loop_graph(p: &Problem, values: &[Stroke], active: &[bool], parent: &mut [u32]) -> Vec<Edge> {
    let n_nodes = p.rule.len();
    let n_vars = p.n_vars();
    let region_vertex = |root: u32| (n_vars + n_nodes) as u32 + root;
    let mut edges: Vec<Edge> = evaluate::edges(p, values);
    let both = |edges: &mut Vec<Edge>, a: u32, b: u32| {
        edges.push(Edge {
            from: a,
            to: b,
            coef: 1.0,
        });
        edges.push(Edge {
            from: b,
            to: a,
            coef: 1.0,
        });
    };
    for node in 0..n_nodes as u32 {
        if !active[node as usize] {
            continue;
        }
        let r = region_vertex(find(parent, node));
        both(&mut edges, (n_vars as u32) + node, r);
        for &b in &p.bonds_at[node as usize] {
            both(&mut edges, Problem::var(b, true), r);
            both(&mut edges, Problem::var(b, false), r);
        }
    }
    for c in &p.computations {
        if evaluate::determined(p, values, c) {
            continue;
        }
        let r = region_vertex(find(parent, c.node.index() as u32));
        for &reference in &c.refs {
            if let super::problem::Ref::Var(v) = reference {
                edges.push(Edge {
                    from: v,
                    to: r,
                    coef: 1.0,
                });
            }
        }
    }
    edges
}

/// A union-find over the region roots of [`loop_graph`] in which the
/// regions of one strongly connected component are joined.
fn merged_by_loops(p: &Problem, edges: &[Edge]) -> Vec<u32> {
    let n_nodes = p.rule.len();
    let n_vars = p.n_vars();
    let total = n_vars + 2 * n_nodes;
    let mut merged: Vec<u32> = (0..n_nodes as u32).collect();
    for component in evaluate::cycles(total, edges) {
        let roots: Vec<u32> = component
            .iter()
            .filter(|&&v| v as usize >= n_vars + n_nodes)
            .map(|&v| v - (n_vars + n_nodes) as u32)
            .collect();
        for pair in roots.windows(2) {
            join(&mut merged, pair[0], pair[1]);
        }
    }
    merged
}

/// The regions by `region_of` (a node's final root), in the order of
/// their first active node: each active node with its bonds' variables
/// (unsorted, with repeats), each open bond and open choice point in the
/// region of its tail.
fn gather(
    p: &Problem,
    active: &[bool],
    open: &dyn Fn(u32) -> bool,
    region_of: &mut dyn FnMut(u32) -> u32,
) -> Vec<Region> {
    let mut index: Vec<u32> = vec![u32::MAX; p.rule.len()];
    let mut out: Vec<Region> = Vec::new();
    for node in 0..p.rule.len() as u32 {
        if !active[node as usize] {
            continue;
        }
        let key = region_of(node) as usize;
        if index[key] == u32::MAX {
            index[key] = out.len() as u32;
            out.push(Region {
                choices: Vec::new(),
                nodes: Vec::new(),
                bonds: Vec::new(),
                vars: Vec::new(),
            });
        }
        let region = &mut out[index[key] as usize];
        region.nodes.push(node);
        for &b in &p.bonds_at[node as usize] {
            region.vars.push(Problem::var(b, true));
            region.vars.push(Problem::var(b, false));
        }
    }
    for b in 0..p.n_bonds as u32 {
        if open(b) {
            let key = region_of(p.tail[b as usize]) as usize;
            out[index[key] as usize].bonds.push(b);
        }
    }
    for (k, choice) in p.choices.iter().enumerate() {
        if open(choice.bond) {
            let key = region_of(p.tail[choice.bond as usize]) as usize;
            out[index[key] as usize].choices.push(k);
        }
    }
    out
}
