//! A bond's shape: the line between its two ends clipped at their boxes,
//! its half-arrow and causal stroke, and the ranks that set parallel bonds
//! between one pair of nodes side by side.

use super::shapes::clip;
use super::{
    Point, Rect, BARB_LENGTH, BARB_WIDTH, END_GAP, PARALLEL_GAP, STROKE_HALF, WORD_PARALLEL_GAP,
};
use crate::draw::{BondShape, NodeShape, Scene};
use crate::syntax::ast::StrokeEnd;
use std::collections::HashMap;

/// For each bond, its rank among the bonds between the same two nodes (in
/// bond order) and how many there are.
pub(super) fn parallel_ranks(scene: &Scene) -> Vec<(usize, usize)> {
    let pair = |b: &crate::draw::SceneBond| (b.tail.min(b.head), b.tail.max(b.head));
    let mut count: HashMap<(usize, usize), usize> = HashMap::new();
    let ranks: Vec<usize> = scene
        .bonds
        .iter()
        .map(|b| {
            let c = count.entry(pair(b)).or_insert(0);
            *c += 1;
            *c - 1
        })
        .collect();
    scene
        .bonds
        .iter()
        .zip(ranks)
        .map(|(b, rank)| (rank, count[&pair(b)]))
        .collect()
}

/// The segment, half-arrow and stroke of one bond.
pub(super) fn bond_shape(
    scene: &Scene,
    nodes: &[NodeShape],
    index: usize,
    stroke: Option<StrokeEnd>,
    (rank, parallel): (usize, usize),
) -> BondShape {
    let bond = &scene.bonds[index];
    let (tail, head) = (&nodes[bond.tail], &nodes[bond.head]);
    let (mut a, mut b) = (tail.center, head.center);
    let length = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt().max(1e-9);
    let dir = Point {
        x: (b.x - a.x) / length,
        y: (b.y - a.y) / length,
    };
    // The left of the direction of travel, on a screen whose y grows down.
    let left = Point {
        x: dir.y,
        y: -dir.x,
    };
    // Parallel bonds between the same two nodes are spread apart; `left`
    // is turned to a direction shared by both orientations.
    if parallel > 1 {
        // A word bond graph's bonds carry port names: room for a line of them.
        let gap = if bond.ports.iter().any(Option::is_some) {
            WORD_PARALLEL_GAP
        } else {
            PARALLEL_GAP
        };
        let offset = (rank as f64 - (parallel - 1) as f64 / 2.0) * gap;
        let common = if bond.tail < bond.head { 1.0 } else { -1.0 };
        a = a.add(left, offset * common);
        b = b.add(left, offset * common);
    }
    let span = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt().max(1e-9);
    let t_start = match tail.radius {
        Some(radius) => radius / span,
        None => clip(&tail.body.grow(END_GAP), a, b).map_or(0.0, |(_, t1)| t1),
    };
    let t_end = match head.radius {
        Some(radius) => 1.0 - radius / span,
        None => clip(&head.body.grow(END_GAP), a, b).map_or(1.0, |(t0, _)| t0),
    };
    let (t_start, t_end) = if t_start < t_end {
        (t_start, t_end)
    } else {
        (0.5, 0.5)
    };
    let at = |t: f64| Point {
        x: a.x + (b.x - a.x) * t,
        y: a.y + (b.y - a.y) * t,
    };
    let start = at(t_start);
    let end = at(t_end);
    let barb = end.add(dir, -BARB_LENGTH).add(left, BARB_WIDTH);
    let stroke = stroke.map(|s| {
        let p = match s {
            StrokeEnd::Tail => start,
            StrokeEnd::Head => end,
        };
        (p.add(left, -STROKE_HALF), p.add(left, STROKE_HALF))
    });
    BondShape {
        start,
        end,
        barb,
        stroke,
        label_at: start,
        label_box: Rect::around(start, 0.0, 0.0),
        port_labels: [None, None],
    }
}
