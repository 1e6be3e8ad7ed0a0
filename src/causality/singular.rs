//! Singular junction structures: equations that do not determine every
//! variable, and the diagnostic that says which.
//!
//! An assignment is singular when one of its loops (see
//! [`super::evaluate`]) has a singular linearised matrix. What is then
//! undetermined is a direction `x` with `(I - A) x = 0`: it lies in the
//! singular loops and what depends on them, and this module computes a
//! basis of those directions there ([`null_space`]). Each basis direction is
//! one diagnostic: the bonds it moves, and whether it moves their efforts,
//! their flows or both (a loop of 0-junctions lets a flow circulate, a loop
//! of 1-junctions an effort). A direction that moves no variable of a
//! storage bond stays undetermined whatever causality the storage ports
//! get ([`storage_free`]), which ends the search early.

use super::evaluate::{self, Edge, Evaluation};
use super::problem::{Problem, NONE};
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::NodeKind;
use crate::syntax::ast::{ElementKind, JunctionKind};

/// Subsystems larger than this are analysed loop by loop (the analysis is dense).
const SUBSYSTEM_LIMIT: usize = 600;

/// The undetermined directions of an assignment.
struct NullSpace {
    /// The variables the directions are expressed in, sorted.
    vars: Vec<u32>,
    /// Each direction, one entry per variable of `vars`.
    vectors: Vec<Vec<f64>>,
}

/// The variables of the singular loops and of everything that depends on them.
fn subsystem(p: &Problem, eval: &Evaluation, edges: &[Edge]) -> Vec<u32> {
    let n = p.n_vars() + p.rule.len();
    let mut next: Vec<Vec<u32>> = vec![Vec::new(); n];
    for e in edges {
        next[e.from as usize].push(e.to);
    }
    let mut seen = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    for (vars, singular) in eval.loops.iter().zip(&eval.singular) {
        if *singular == Some(true) {
            stack.extend(vars);
        }
    }
    let mut out = Vec::new();
    while let Some(v) = stack.pop() {
        if std::mem::replace(&mut seen[v as usize], true) {
            continue;
        }
        out.push(v);
        stack.extend(next[v as usize].iter().filter(|&&w| !seen[w as usize]));
    }
    // Only variables: the vertices of unplaced nodes stand for nothing here.
    out.retain(|&v| (v as usize) < p.n_vars());
    out.sort_unstable();
    out
}

/// A basis of the null space of a `rows x cols` matrix, by reduction to
/// row echelon form with partial pivoting.
fn kernel(mut m: Vec<f64>, rows: usize, cols: usize) -> Vec<Vec<f64>> {
    let scale = m.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    let tolerance = 1e-10 * scale.max(f64::MIN_POSITIVE);
    let mut pivots: Vec<(usize, usize)> = Vec::new();
    let mut row = 0;
    for col in 0..cols {
        if row == rows {
            break;
        }
        let (best, value) = (row..rows)
            .map(|r| (r, m[r * cols + col].abs()))
            .fold((row, -1.0), |b, x| if x.1 > b.1 { x } else { b });
        if value <= tolerance {
            continue;
        }
        if best != row {
            for j in 0..cols {
                m.swap(row * cols + j, best * cols + j);
            }
        }
        let pivot = m[row * cols + col];
        for j in 0..cols {
            m[row * cols + j] /= pivot;
        }
        for r in 0..rows {
            if r != row {
                let factor = m[r * cols + col];
                if factor != 0.0 {
                    for j in 0..cols {
                        m[r * cols + j] -= factor * m[row * cols + j];
                    }
                }
            }
        }
        pivots.push((row, col));
        row += 1;
    }
    let pivot_cols: Vec<usize> = pivots.iter().map(|&(_, c)| c).collect();
    (0..cols)
        .filter(|c| !pivot_cols.contains(c))
        .map(|free| {
            let mut x = vec![0.0; cols];
            x[free] = 1.0;
            for &(r, c) in &pivots {
                let v = -m[r * cols + free];
                x[c] = if v.abs() <= 1e-12 { 0.0 } else { v };
            }
            x
        })
        .collect()
}

/// The undetermined directions, or `None` when the subsystem is too large.
fn null_space(p: &Problem, eval: &Evaluation, edges: &[Edge]) -> Option<NullSpace> {
    let vars = subsystem(p, eval, edges);
    if vars.len() > SUBSYSTEM_LIMIT {
        return None;
    }
    let k = vars.len();
    let vectors = kernel(evaluate::block_matrix(&vars, edges), k, k);
    Some(NullSpace { vars, vectors })
}

/// Whether a variable belongs to a bond with a storage port at one end.
fn storage_var(p: &Problem, v: u32) -> bool {
    let bond = (v / 2) as usize;
    if bond >= p.n_bonds {
        return false;
    }
    p.port_at[bond].iter().any(|&i| {
        i != NONE
            && matches!(
                p.ports[i as usize].need,
                super::problem::Need::Storage { .. }
            )
    })
}

/// Whether some undetermined direction moves no variable of a storage bond.
pub(super) fn storage_free(p: &Problem, values: &[evaluate::Stroke], eval: &Evaluation) -> bool {
    let edges = evaluate::edges(p, values);
    let Some(space) = null_space(p, eval, &edges) else {
        return false;
    };
    let rows: Vec<usize> = (0..space.vars.len())
        .filter(|&i| storage_var(p, space.vars[i]))
        .collect();
    let k = space.vectors.len();
    if k == 0 {
        return false;
    }
    // Directions `N c` that vanish on the storage variables: the kernel of N_S.
    let mut m = Vec::with_capacity(rows.len() * k);
    for &r in &rows {
        for v in &space.vectors {
            m.push(v[r]);
        }
    }
    !kernel(m, rows.len(), k).is_empty()
}

/// Reports each undetermined direction of a singular assignment.
pub(super) fn report(p: &Problem, values: &[bool], eval: &Evaluation, sink: &mut Sink) {
    let edges = evaluate::edges(p, &evaluate::strokes(values));
    match null_space(p, eval, &edges) {
        Some(space) if !space.vectors.is_empty() => {
            // One diagnostic per loop: directions that move the same bonds
            // (the effort and the flow of one junction loop) are one.
            // Each entry: the bonds, the variables moved, and whether one
            // direction alone moves them all by the same amount (a level
            // that nothing references, as an ungrounded circuit's potential).
            let mut loops: Vec<(Vec<u32>, Vec<u32>, bool)> = Vec::new();
            for x in &space.vectors {
                let largest = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let moved = || {
                    space
                        .vars
                        .iter()
                        .zip(x)
                        .filter(|(_, v)| v.abs() > 1e-9 * largest)
                };
                let support: Vec<u32> = moved().map(|(&var, _)| var).collect();
                let level = moved().all(|(_, v)| (v.abs() - largest).abs() <= 1e-9 * largest);
                let mut bonds: Vec<u32> = support.iter().map(|&v| v / 2).collect();
                bonds.dedup();
                match loops.iter_mut().find(|(b, _, _)| *b == bonds) {
                    Some((_, vars, level)) => {
                        vars.extend(support);
                        *level = false;
                    }
                    None => loops.push((bonds, support, level)),
                }
            }
            for (_, support, level) in loops {
                let floating = if level { floating(p, &support) } else { None };
                sink.push(floating.unwrap_or_else(|| diagnostic(p, &support)));
            }
        }
        _ => {
            for (vars, singular) in eval.loops.iter().zip(&eval.singular) {
                if *singular == Some(true) {
                    sink.push(diagnostic(p, vars));
                }
            }
        }
    }
}

fn list(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        n => format!("{} and {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

/// The diagnostic of a level with no reference: a direction that moves
/// only efforts (or only flows), each by the same amount, and no element's
/// variable but a source's of the other kind (an Sf's effort). Every 0-junction it touches (every 1-junction, for
/// flows) then rises with the others, as the node potentials of a circuit
/// with no ground, or the velocities of a mechanism with no fixed frame.
/// `None` when the direction is of another kind.
fn floating(p: &Problem, support: &[u32]) -> Option<Diagnostic> {
    let graph = p.graph;
    let mut efforts = support.iter().map(|&v| evaluate::is_effort(p, v));
    let effort = efforts.next()??;
    if !efforts.all(|e| e == Some(effort)) {
        return None;
    }
    let (kind, what, junction) = if effort {
        (JunctionKind::Zero, "effort", "0-junction")
    } else {
        (JunctionKind::One, "flow", "1-junction")
    };
    let (free_source, free_modulated) = if effort {
        (ElementKind::Sf, ElementKind::MSf)
    } else {
        (ElementKind::Se, ElementKind::MSe)
    };
    let mut nodes: Vec<u32> = Vec::new();
    for &v in support {
        let b = (v / 2) as usize;
        if b >= p.n_bonds {
            return None;
        }
        for node in [p.tail[b], p.head[b]] {
            match &graph[crate::graph::NodeIndex::new(node as usize)].kind {
                NodeKind::Junction(k) if *k == kind && !nodes.contains(&node) => nodes.push(node),
                NodeKind::Junction(_) => {}
                // Only a source of the other variable lets this one move.
                NodeKind::Element(e) if e.kind == free_source || e.kind == free_modulated => {}
                NodeKind::Element(_) => return None,
            }
        }
    }
    nodes.sort_unstable();
    if nodes.len() < 2 {
        return None;
    }
    let node = |i: u32| &graph[crate::graph::NodeIndex::new(i as usize)];
    let names: Vec<String> = nodes
        .iter()
        .map(|&n| format!("`{}`", node(n).name))
        .collect();
    let mut d = Diagnostic::error(
        codes::SINGULAR_STRUCTURE,
        format!(
            "singular junction structure: the common {what} of the {junction}s {} is undetermined",
            list(&names)
        ),
    );
    for (i, &n) in nodes.iter().enumerate() {
        let span = node(n).name_span;
        d = if i == 0 {
            d.with_primary(
                span,
                format!("the {what} of this {junction} is fixed by no equation"),
            )
        } else {
            d.with_secondary(span, "and rises with it")
        };
    }
    let (level, reference) = if effort {
        (
            "an absolute voltage or pressure",
            "the ground of a circuit, the atmosphere or a tank of a hydraulic net",
        )
    } else {
        (
            "a velocity of the whole mechanism",
            "the fixed frame, at rest",
        )
    };
    Some(
        d.with_note(format!(
            "nothing ties these junctions to a reference: adding the same {what} at all of them ({level}) keeps every equation true, and nothing decides how much"
        ))
        .with_help(format!(
            "choose one {junction} as the reference ({reference}) and remove it with its bonds: the others are then measured from it"
        )),
    )
}

/// The diagnostic of one undetermined direction moving `support`.
fn diagnostic(p: &Problem, support: &[u32]) -> Diagnostic {
    let graph = p.graph;
    let mut bonds: Vec<u32> = support
        .iter()
        .filter(|&&v| (v as usize) < 2 * p.n_bonds)
        .map(|&v| v / 2)
        .collect();
    bonds.sort_unstable();
    bonds.dedup();
    let efforts = support
        .iter()
        .any(|&v| evaluate::is_effort(p, v) == Some(true));
    let flows = support
        .iter()
        .any(|&v| evaluate::is_effort(p, v) == Some(false));
    let (what, is) = match (efforts, flows) {
        (true, false) => ("effort", "is"),
        (false, true) => ("flow", "is"),
        _ => ("effort and flow", "are"),
    };
    let names: Vec<String> = bonds
        .iter()
        .map(|&b| {
            graph[crate::graph::EdgeIndex::new(b as usize)]
                .name
                .to_string()
        })
        .collect();
    let edge = |b: u32| crate::graph::EdgeIndex::new(b as usize);
    let (junctions, elements, kinds) = moving_nodes(p, &bonds);
    let only_junctions = bonds
        .iter()
        .all(|&b| p.port_at[b as usize].iter().all(|&i| i == NONE));
    let word = if names.len() == 1 { "bond" } else { "bonds" };
    let message = if only_junctions {
        format!(
            "singular junction structure: the {what} around the loop of {word} {} {is} undetermined",
            list(&names)
        )
    } else {
        format!(
            "singular junction structure: the {what} of {word} {} {is} undetermined",
            list(&names)
        )
    };
    let mut d = Diagnostic::error(codes::SINGULAR_STRUCTURE, message);
    for (i, &b) in bonds.iter().enumerate() {
        let span = graph[edge(b)].arrow_span;
        d = if i == 0 {
            d.with_primary(
                span,
                format!("the {what} of this bond {is} fixed by no equation"),
            )
        } else {
            d.with_secondary(span, "and of this one")
        };
    }
    let note = if only_junctions {
        loop_note(what, kinds, &junctions)
    } else {
        format!(
            "the equations of {} on these bonds are dependent, with the values in the file: they leave the {what} free",
            list(&[junctions.clone(), elements.clone()].concat())
        )
    };
    d = d.with_note(note);
    d.with_help(if only_junctions {
        "join the junctions of the loop into one junction, or remove one of its bonds".to_string()
    } else {
        "change the structure or the values on the loop (a storage element or a resistor on it fixes what is free)".to_string()
    })
}

/// The junctions (and whether 0- and 1-junctions are among them) and the
/// elements that the moving `bonds` join, as quoted names in bond order.
fn moving_nodes(p: &Problem, bonds: &[u32]) -> (Vec<String>, Vec<String>, (bool, bool)) {
    let graph = p.graph;
    let mut junctions: Vec<String> = Vec::new();
    let mut elements: Vec<String> = Vec::new();
    let mut kinds = (false, false);
    for &b in bonds {
        for node in [p.tail[b as usize], p.head[b as usize]] {
            let n = crate::graph::NodeIndex::new(node as usize);
            let label = format!("`{}`", graph[n].name);
            let list = match &graph[n].kind {
                NodeKind::Junction(JunctionKind::Zero) => {
                    kinds.0 = true;
                    &mut junctions
                }
                NodeKind::Junction(JunctionKind::One) => {
                    kinds.1 = true;
                    &mut junctions
                }
                NodeKind::Element(_) => &mut elements,
            };
            if !list.contains(&label) {
                list.push(label);
            }
        }
    }
    (junctions, elements, kinds)
}

/// The note of a loop of junctions alone whose `what` is undetermined;
/// `kinds` says whether 0- and 1-junctions are on it.
fn loop_note(what: &str, kinds: (bool, bool), junctions: &[String]) -> String {
    match (what, kinds) {
        ("flow", (true, false)) => format!(
            "the 0-junctions {} are joined in a loop: a flow can circulate around it without passing any element, and nothing decides how much",
            list(junctions)
        ),
        ("effort", (false, true)) => format!(
            "the 1-junctions {} are joined in a loop: an effort can act around it without acting on any element, and nothing decides how much",
            list(junctions)
        ),
        ("effort and flow", _) => format!(
            "the junctions {} form a loop with nothing attached: no source or element sets its effort or its flow",
            list(junctions)
        ),
        _ => format!(
            "the junctions {} are joined in a loop whose {what} no element fixes",
            list(junctions)
        ),
    }
}
