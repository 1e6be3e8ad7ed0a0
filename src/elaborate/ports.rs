//! Ports: the bonds that meet at a port joined into one flat bond.
//!
//! A port is a point of a submodel's boundary where one bond outside (in
//! the body that holds the instance) and one bond inside (in the
//! submodel's body) meet. Power goes through: one of the two bonds points
//! at the port and the other away from it. The two, and any further bonds
//! joined through nested ports, are one bond of the flat graph, from the
//! node at the far tail to the node at the far head. It takes the name of
//! its bond in the outermost body (the first along the power if several
//! are), and its place in the flat model is that of the first of its bonds
//! met when expanding (so the bonds at each junction keep the order in
//! which they are written).

use super::codes;
use super::{BondParts, Crossing, Instance, TopBond, TopEnd};
use crate::diagnostics::{Diagnostic, Sink};
use crate::syntax::ast::{self, Endpoint, Ident, Item};
use crate::syntax::Span;
use foldhash::{HashMap, HashMapExt, HashSet, HashSetExt};

/// Which end of a bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    Tail,
    Head,
}

/// One end of a bond as written.
#[derive(Debug, Clone)]
pub(super) enum End {
    /// A junction or an element (with its port), by its flat name.
    Node { name: String, endpoint: Endpoint },
    /// A port point (index into the points).
    Port(usize),
    /// An end already reported as wrong.
    Bad,
}

/// A bond as written in some body, with its flat name.
#[derive(Debug, Clone)]
pub(super) struct BondRecord {
    pub name: String,
    pub decl: ast::BondDecl,
    pub tail: End,
    pub head: End,
    /// How deep the body that writes it is (0: the model).
    pub depth: usize,
    /// The order in which expansion met it.
    pub seq: usize,
    /// Written in the model's own body.
    pub top: bool,
}

/// A port of one instance, and the bonds that reach it.
#[derive(Debug, Clone)]
pub(super) struct PortPoint {
    /// The instance, once expanded.
    pub instance: Option<usize>,
    /// The submodel's definition.
    pub def: Option<usize>,
    pub port: String,
    /// The port's name in the submodel's port list.
    pub definition: Span,
    /// Bonds of the submodel's body at the port: (record, which end, span).
    pub inner: Vec<(usize, Side, Span)>,
    /// Bonds of the body holding the instance at the port.
    pub outer: Vec<(usize, Side, Span)>,
}

/// The flat bonds, and what the model's drawing needs of them.
pub(super) struct Joined {
    pub bonds: Vec<Item>,
    /// The name each bond as written has in the flat model, where it differs.
    pub aliases: HashMap<String, String>,
    pub top: Vec<TopBond>,
    /// Nodes at the ends of bonds left out for errors already reported.
    pub incomplete: HashSet<String>,
    /// The parts of the flat bonds that cross ports.
    pub parts: HashMap<String, BondParts>,
}

/// Checks every port and joins the bonds that meet at ports.
pub(super) fn join(
    records: &[BondRecord],
    points: &[PortPoint],
    instances: &[Instance],
    tried: &HashSet<String>,
    sink: &mut Sink,
) -> Joined {
    let good = check_points(points, instances, records, tried, sink);
    let mut joined = Joined {
        bonds: Vec::new(),
        aliases: HashMap::new(),
        top: Vec::new(),
        incomplete: HashSet::new(),
        parts: HashMap::new(),
    };
    let mut chain_of = vec![usize::MAX; records.len()];
    let mut chains: Vec<(usize, Item)> = Vec::new();
    let mut flat_names: Vec<String> = Vec::new();
    for start in 0..records.len() {
        if chain_of[start] != usize::MAX {
            continue;
        }
        let members = chain(start, records, points, &good);
        let id = flat_names.len();
        for &m in &members.bonds {
            chain_of[m] = id;
        }
        match members.ends {
            Some((tail, head)) => {
                let (seq, item, name) = flat_bond(&members.bonds, tail, head, records, sink);
                if members.bonds.len() > 1 {
                    let parts = parts(&members.bonds, records, points, instances);
                    joined.parts.insert(name.clone(), parts);
                }
                for &m in &members.bonds {
                    if records[m].name != name {
                        joined.aliases.insert(records[m].name.clone(), name.clone());
                    }
                }
                flat_names.push(name);
                chains.push((seq, item));
            }
            None => {
                flat_names.push(String::new());
                for &m in &members.bonds {
                    for end in [&records[m].tail, &records[m].head] {
                        if let End::Node { name, .. } = end {
                            joined.incomplete.insert(name.clone());
                        }
                    }
                }
            }
        }
    }
    chains.sort_by_key(|(seq, _)| *seq);
    joined.bonds = chains.into_iter().map(|(_, item)| item).collect();
    for (r, record) in records.iter().enumerate() {
        if !record.top || flat_names[chain_of[r]].is_empty() {
            continue;
        }
        let end = |e: &End| match e {
            End::Node { name, .. } => Some(TopEnd::Node(name.clone())),
            End::Port(p) => points[*p].instance.map(|instance| TopEnd::Port {
                instance,
                port: points[*p].port.clone(),
            }),
            End::Bad => None,
        };
        if let (Some(tail), Some(head)) = (end(&record.tail), end(&record.head)) {
            joined.top.push(TopBond {
                name: record.name.clone(),
                tail,
                head,
                flat: flat_names[chain_of[r]].clone(),
            });
        }
    }
    joined
}

/// Reports the ports connected wrongly; which points join their bonds.
fn check_points(
    points: &[PortPoint],
    instances: &[Instance],
    records: &[BondRecord],
    tried: &HashSet<String>,
    sink: &mut Sink,
) -> Vec<bool> {
    let mut reported_inside: HashSet<(usize, String)> = HashSet::new();
    let mut good = vec![true; points.len()];
    for (p, point) in points.iter().enumerate() {
        let Some(instance) = point.instance else {
            // The instance was never expanded: its error is reported.
            good[p] = false;
            continue;
        };
        let instance = &instances[instance];
        let inside = inner_port(point, instance, &mut reported_inside, sink);
        let outside = outer_port(point, instance, tried, sink);
        good[p] = inside && outside && same_direction(points, p, instance, records, sink);
    }
    good
}

/// Whether the port has one bond inside its submodel; reports it (once
/// per definition) otherwise.
fn inner_port(
    point: &PortPoint,
    instance: &Instance,
    reported: &mut HashSet<(usize, String)>,
    sink: &mut Sink,
) -> bool {
    let inside_key = (point.def.unwrap_or(usize::MAX), point.port.clone());
    let reported_inside = reported;
    match point.inner.len() {
        1 => true,
        0 => {
            if reported_inside.insert(inside_key.clone()) {
                sink.push(
                    Diagnostic::error(
                        codes::INNER_PORT,
                        format!(
                            "the port `{}` of `{}` is not connected inside it",
                            point.port, instance.submodel
                        ),
                    )
                    .with_primary(point.definition, "no bond of the submodel reaches it")
                    .with_note("a port is where a bond outside meets a bond inside")
                    .with_help(format!(
                        "add a bond from the port to the part it belongs to: `bond 1: {} -> ...`",
                        point.port
                    )),
                );
            }
            false
        }
        _ => {
            if reported_inside.insert(inside_key.clone()) {
                sink.push(
                    Diagnostic::error(codes::INNER_PORT, format!("the port `{}` of `{}` is connected twice inside it", point.port, instance.submodel))
                        .with_primary(point.inner[1].2, "second bond at the port")
                        .with_secondary(point.inner[0].2, "first bond at the port")
                        .with_secondary(point.definition, "the port")
                        .with_help("a port takes one bond on each side: join the bonds inside at a junction, and connect the junction to the port"),
                );
            }
            false
        }
    }
}

/// Whether the port of an instance has one bond outside; reports it
/// otherwise (not for an instance whose expansion failed: `tried`).
fn outer_port(
    point: &PortPoint,
    instance: &Instance,
    tried: &HashSet<String>,
    sink: &mut Sink,
) -> bool {
    match point.outer.len() {
        1 => true,
        0 if tried.contains(&instance.path) => false,
        0 => {
            sink.push(
                Diagnostic::error(
                    codes::PORT_CONNECTION,
                    format!(
                        "the port `{}` of `{}` is not connected",
                        point.port, instance.path
                    ),
                )
                .with_primary(
                    instance.name_span,
                    format!("`{}.{}` has no bond", instance.path, point.port),
                )
                .with_secondary(
                    point.definition,
                    format!("the port of `{}`", instance.submodel),
                )
                .with_help(
                    // A port whose bond inside leaves it takes power in.
                    if point.inner.first().is_some_and(|i| i.1 == Side::Head) {
                        format!(
                            "connect it: `bond N: {}.{} -> ...`",
                            instance.path, point.port
                        )
                    } else {
                        format!(
                            "connect it: `bond N: ... -> {}.{}`",
                            instance.path, point.port
                        )
                    },
                ),
            );
            false
        }
        _ => {
            sink.push(
                Diagnostic::error(
                    codes::PORT_CONNECTION,
                    format!(
                        "the port `{}.{}` is connected twice",
                        instance.path, point.port
                    ),
                )
                .with_primary(point.outer[1].2, "second bond on the port")
                .with_secondary(point.outer[0].2, "first bond on the port")
                .with_secondary(
                    point.definition,
                    format!("the port of `{}`", instance.submodel),
                )
                .with_note("a port takes exactly one bond from outside")
                .with_help("put a junction in between to share the port"),
            );
            false
        }
    }
}

/// Whether the bonds inside and outside the port point the same way
/// through it (one into it, one away); reports it otherwise.
fn same_direction(
    points: &[PortPoint],
    p: usize,
    instance: &Instance,
    records: &[BondRecord],
    sink: &mut Sink,
) -> bool {
    let point = &points[p];
    if point.inner[0].1 != point.outer[0].1 {
        return true;
    }
    let (inner, outer) = (&point.inner[0], &point.outer[0]);
    let into = outer.1 == Side::Head;
    let outer_bond = &records[outer.0].decl;
    // Turning the bond round mends this port; it breaks the other
    // end when that is a port taking power the same way.
    let (far, far_side) = match outer.1 {
        Side::Head => (&records[outer.0].tail, Side::Tail),
        Side::Tail => (&records[outer.0].head, Side::Head),
    };
    let far_blocks = matches!(far, End::Port(q)
        if points[*q].inner.len() == 1 && points[*q].inner[0].1 != far_side);
    let help = if far_blocks {
        let takes_in = inner.1 == Side::Tail;
        format!(
            "both ends of bond {} are ports that {} power: join them at a junction, `0 j`, with a bond {} each",
            outer_bond.id.name,
            if takes_in { "take in" } else { "give out" },
            if takes_in { "from `j` to" } else { "to `j` from" }
        )
    } else {
        format!(
            "reverse bond {}: write it `{} -> {}`",
            outer_bond.id.name,
            endpoint_text(&outer_bond.head),
            endpoint_text(&outer_bond.tail)
        )
    };
    sink.push(
        Diagnostic::error(
            codes::PORT_DIRECTION,
            format!(
                "the power direction reverses at the port `{}.{}`",
                instance.path, point.port
            ),
        )
        .with_primary(
            outer.2,
            if into {
                "this bond points into the port"
            } else {
                "this bond points out of the port"
            },
        )
        .with_secondary(inner.2, "and so does the bond inside")
        .with_note(format!(
            "inside `{}`, power flows {} the port `{}`: a bond from outside must point {} it",
            instance.submodel,
            if into { "out through" } else { "in through" },
            point.port,
            if into { "away from" } else { "into" }
        ))
        .with_help(help),
    );
    false
}

fn endpoint_text(e: &Endpoint) -> String {
    let mut s = e.node.name.clone();
    if e.index().is_some() {
        s.push_str("[..]");
    }
    if let Some(p) = e.port() {
        s.push('.');
        s.push_str(&p.name);
    }
    s
}

struct Chain {
    /// The members from tail to head.
    bonds: Vec<usize>,
    /// The first member's tail and the last one's head, when both are nodes.
    ends: Option<(usize, usize)>,
}

/// The bonds joined with `start` through good ports, in power order.
fn chain(start: usize, records: &[BondRecord], points: &[PortPoint], good: &[bool]) -> Chain {
    let partner = |bond: usize, point: usize| -> Option<usize> {
        let p = &points[point];
        if !good[point] {
            return None;
        }
        if p.inner[0].0 == bond {
            Some(p.outer[0].0)
        } else {
            Some(p.inner[0].0)
        }
    };
    // Walk to the tail-most member.
    let mut first = start;
    let mut seen = HashSet::from_iter([start]);
    let mut broken = false;
    while let End::Port(point) = records[first].tail {
        match partner(first, point) {
            Some(next) if seen.insert(next) => first = next,
            _ => {
                broken = true;
                break;
            }
        }
    }
    let mut bonds = vec![first];
    let mut last = first;
    let mut seen = HashSet::from_iter([first]);
    if !broken {
        while let End::Port(point) = records[last].head {
            match partner(last, point) {
                Some(next) if seen.insert(next) => {
                    bonds.push(next);
                    last = next;
                }
                _ => {
                    broken = true;
                    break;
                }
            }
        }
    }
    if broken {
        // Keep every bond reached, so that none is visited again.
        for b in seen {
            if !bonds.contains(&b) {
                bonds.push(b);
            }
        }
        if !bonds.contains(&start) {
            bonds.push(start);
        }
    }
    let ends = match (&records[first].tail, &records[last].head, broken) {
        (End::Node { .. }, End::Node { .. }, false) => Some((first, last)),
        _ => None,
    };
    Chain { bonds, ends }
}

/// The parts of a chain of bonds (from tail to head) and the ports between.
fn parts(
    members: &[usize],
    records: &[BondRecord],
    points: &[PortPoint],
    instances: &[Instance],
) -> BondParts {
    let mut crossings = Vec::with_capacity(members.len() - 1);
    for pair in members.windows(2) {
        let End::Port(p) = records[pair[0]].head else {
            unreachable!("the members of a chain meet at ports")
        };
        let point = &points[p];
        let instance = &instances[point.instance.expect("a joined port is expanded")];
        crossings.push(Crossing {
            port: format!("{}.{}", instance.path, point.port),
            submodel: instance.submodel.clone(),
            definition: point.definition,
            outer: point.outer[0].2,
            inner: point.inner[0].2,
            outer_first: point.outer[0].0 == pair[0],
            depth: instance.depth,
        });
    }
    let named = members
        .iter()
        .enumerate()
        .min_by_key(|(_, &m)| records[m].depth)
        .map_or(0, |(i, _)| i);
    BondParts {
        crossings,
        units: members
            .iter()
            .map(|&m| records[m].decl.unit().cloned())
            .collect(),
        named,
    }
}

/// The flat bond of a chain: its place (seq), its statement and its name.
fn flat_bond(
    members: &[usize],
    tail: usize,
    head: usize,
    records: &[BondRecord],
    sink: &mut Sink,
) -> (usize, Item, String) {
    let representative = members
        .iter()
        .copied()
        .min_by_key(|&m| records[m].depth)
        .expect("a chain has a bond");
    let rep = &records[representative];
    let seq = members
        .iter()
        .map(|&m| records[m].seq)
        .min()
        .unwrap_or(rep.seq);
    let endpoint = |record: &BondRecord, side: Side| match (side, &record.tail, &record.head) {
        (Side::Tail, End::Node { name, endpoint }, _)
        | (Side::Head, _, End::Node { name, endpoint }) => Endpoint::new(
            Ident {
                name: name.clone(),
                span: endpoint.node.span,
            },
            None,
            endpoint.port().cloned(),
            endpoint.span(),
        ),
        _ => unreachable!("the ends of a chain are nodes"),
    };
    let mut stroke = None;
    let mut stroke_at: Option<&BondRecord> = None;
    for &m in members {
        let record = &records[m];
        let Some(s) = record.decl.stroke else {
            continue;
        };
        match (stroke, stroke_at) {
            (Some(first), Some(at)) if first != s => {
                sink.push(
                    Diagnostic::error(
                        codes::STROKE_DISAGREEMENT,
                        format!(
                            "the causal strokes of bonds {} and {} disagree",
                            at.name, record.name
                        ),
                    )
                    .with_primary(record.decl.arrow_span, "a stroke here")
                    .with_secondary(at.decl.arrow_span, "and another here")
                    .with_note(format!(
                        "bonds {} and {} meet at a port: they are one bond, with one causal stroke",
                        at.name, record.name
                    ))
                    .with_help("write the stroke on one of them only, or leave it out"),
                );
            }
            (None, _) => {
                stroke = Some(s);
                stroke_at = Some(record);
            }
            _ => {}
        }
    }
    let description = rep.decl.description().cloned().or_else(|| {
        members
            .iter()
            .find_map(|&m| records[m].decl.description().cloned())
    });
    // The bonds joined are one bond: the first units written on any of
    // them are its units (the dimension check compares them with its ends).
    let unit = rep.decl.unit().cloned().or_else(|| {
        members
            .iter()
            .find_map(|&m| records[m].decl.unit().cloned())
    });
    let item = Item::Bond(ast::BondDecl {
        id: Ident {
            name: rep.name.clone(),
            span: rep.decl.id.span,
        },
        tail: endpoint(&records[tail], Side::Tail),
        head: endpoint(&records[head], Side::Head),
        stroke,
        arrow_span: rep.decl.arrow_span,
        more: ast::BondMore::boxed(None, unit, description),
        span: rep.decl.span,
    });
    (seq, item, rep.name.clone())
}
