//! Labels placed where they hit nothing else: the names of junctions, the
//! port names of instances and the bond numbers, each tried at candidate
//! positions in a fixed order (so a drawing is deterministic).

use super::{Point, Rect, BOND_FONT, END_GAP, LABEL_PADDING, NAME_FONT, PORT_FONT};
use crate::draw::{text, BondShape, NodeShape, Scene};

/// Sets each junction's name beside its `0` or `1`, in the first place
/// (below right, like a subscript, then the other corners and sides) that no
/// bond, body or other name runs through.
///
/// Returns the junctions where every place was in the way of something,
/// each with the ring radius that would leave room for the nearest place.
pub(super) fn place_names(
    scene: &Scene,
    nodes: &mut [NodeShape],
    bonds: &[BondShape],
    search: bool,
) -> Vec<(usize, f64)> {
    let mut names: Vec<Rect> = Vec::new();
    let mut crowded = Vec::new();
    for i in 0..nodes.len() {
        if !scene.nodes[i].junction {
            continue;
        }
        let (hw, hh) = (
            text::width(&scene.nodes[i].name, NAME_FONT) / 2.0 + 1.0,
            NAME_FONT * 0.5,
        );
        let body = nodes[i].body;
        let c = nodes[i].center;
        let (right, left) = (body.max.x + hw, body.min.x - hw);
        let (low, high) = (c.y + 7.0, c.y - 8.0);
        // The corners first (like a subscript), then the sides, each a
        // little farther out if it is in the way of a bond.
        let places = [
            ((right, low), (1.0, 1.0)),
            ((right, high), (1.0, -1.0)),
            ((left, low), (-1.0, 1.0)),
            ((left, high), (-1.0, -1.0)),
            ((c.x, body.max.y + hh + 1.0), (0.0, 1.0)),
            ((c.x, body.min.y - hh - 1.0), (0.0, -1.0)),
            ((right + 4.0, c.y), (1.0, 0.0)),
            ((left - 4.0, c.y), (-1.0, 0.0)),
        ];
        let candidates = [0.0, 4.0, 8.0].into_iter().flat_map(|push| {
            places
                .iter()
                .map(move |&((x, y), (dx, dy))| (x + dx * push, y + dy * push))
        });
        let mut best: Option<(usize, Point, Rect)> = None;
        for (x, y) in candidates {
            let at = Point { x, y };
            let rect = Rect::around(at, hw, hh);
            if !search {
                best = Some((0, at, rect));
                break;
            }
            let room = rect.grow(LABEL_PADDING);
            let hits = bonds
                .iter()
                .filter(|b| {
                    room.hits_segment(b.start, b.end)
                        || room.hits_segment(b.end, b.barb)
                        || b.stroke.is_some_and(|(p, q)| room.hits_segment(p, q))
                })
                .count()
                + nodes.iter().filter(|n| n.body.overlaps(&rect)).count()
                + names.iter().filter(|r| r.overlaps(&room)).count();
            if best.as_ref().is_none_or(|(h, _, _)| hits < *h) {
                best = Some((hits, at, rect));
            }
            if hits == 0 {
                break;
            }
        }
        if let Some((hits, at, rect)) = best {
            nodes[i].name_at = Some(at);
            nodes[i].bounds = nodes[i].body.union(&rect);
            names.push(rect);
            if hits > 0 {
                // The place nearest the glyph: the ring must clear its far corner.
                let reach = places
                    .iter()
                    .map(|&((x, y), _)| ((x - c.x).abs() + hw).hypot((y - c.y).abs() + hh))
                    .fold(f64::INFINITY, f64::min);
                crowded.push((i, reach + LABEL_PADDING + END_GAP));
            }
        }
    }
    crowded
}

/// Puts the name of each instance port beside the end of its bond, near
/// the box, where it hits no box, number or line (in a large drawing, in
/// its first place: see [`LARGE`](super::LARGE)).
pub(super) fn place_ports(
    scene: &Scene,
    nodes: &[NodeShape],
    bonds: &mut [BondShape],
    search: bool,
) {
    let mut placed: Vec<Rect> = bonds.iter().map(|b| b.label_box).collect();
    for i in 0..bonds.len() {
        for (side, port) in scene.bonds[i].ports.iter().enumerate() {
            let Some(port) = port else { continue };
            let (hw, hh) = (text::width(port, PORT_FONT) / 2.0 + 1.0, PORT_FONT * 0.5);
            // From the port's end of the bond towards the other end.
            let (from, to) = if side == 0 {
                (bonds[i].start, bonds[i].end)
            } else {
                (bonds[i].end, bonds[i].start)
            };
            let length = ((to.x - from.x).powi(2) + (to.y - from.y).powi(2))
                .sqrt()
                .max(1e-9);
            let dir = Point {
                x: (to.x - from.x) / length,
                y: (to.y - from.y) / length,
            };
            let normal = Point {
                x: -dir.y,
                y: dir.x,
            };
            let mut best: Option<(usize, Rect, Point)> = None;
            'search: for along in [hw + 2.0, hw + 8.0, hw + 16.0, hw + 26.0] {
                for (sign, extra) in [(-1.0, 0.0), (1.0, 0.0), (-1.0, 8.0), (1.0, 8.0)] {
                    let reach = (normal.x.abs() * hw + normal.y.abs() * hh + 2.0 + extra) * sign;
                    let center = from.add(dir, along.min(length / 2.0)).add(normal, reach);
                    let rect = Rect::around(center, hw, hh);
                    if !search {
                        best = Some((0, rect, center));
                        break 'search;
                    }
                    let hits = label_hits(&rect.grow(LABEL_PADDING), nodes, bonds, &placed, i);
                    if best.as_ref().is_none_or(|(h, _, _)| hits < *h) {
                        best = Some((hits, rect, center));
                    }
                    if hits == 0 {
                        break 'search;
                    }
                }
            }
            if let Some((_, rect, center)) = best {
                bonds[i].port_labels[side] = Some((center, rect));
                placed.push(rect);
            }
        }
    }
}

/// Puts each bond's number beside its line, on the side away from the
/// barb if there is room, where it hits no box, number or line.
pub(super) fn place_labels(
    scene: &Scene,
    nodes: &[NodeShape],
    bonds: &mut [BondShape],
    search: bool,
) {
    let mut placed: Vec<Rect> = Vec::new();
    for i in 0..bonds.len() {
        let name = &scene.bonds[i].name;
        let (hw, hh) = (text::width(name, BOND_FONT) / 2.0 + 1.0, BOND_FONT * 0.5);
        let (start, end) = (bonds[i].start, bonds[i].end);
        let length = ((end.x - start.x).powi(2) + (end.y - start.y).powi(2))
            .sqrt()
            .max(1e-9);
        let dir = Point {
            x: (end.x - start.x) / length,
            y: (end.y - start.y) / length,
        };
        let right = Point {
            x: -dir.y,
            y: dir.x,
        };
        let mut best: Option<(usize, Rect, Point)> = None;
        'search: for (t, extra) in [0.5, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8]
            .into_iter()
            .map(|t| (t, 0.0))
            .chain(
                [8.0, 16.0, 28.0]
                    .into_iter()
                    .flat_map(|extra| [0.5, 0.35, 0.65, 0.2, 0.8].map(|t| (t, extra))),
            )
        {
            for side in [1.0, -1.0] {
                let normal = Point {
                    x: right.x * side,
                    y: right.y * side,
                };
                let reach = normal.x.abs() * hw + normal.y.abs() * hh + 2.0 + extra;
                let base = Point {
                    x: start.x + (end.x - start.x) * t,
                    y: start.y + (end.y - start.y) * t,
                };
                let center = base.add(normal, reach);
                let rect = Rect::around(center, hw, hh);
                if !search {
                    best = Some((0, rect, center));
                    break 'search;
                }
                let hits = label_hits(&rect.grow(LABEL_PADDING), nodes, bonds, &placed, i);
                if best.as_ref().is_none_or(|(h, _, _)| hits < *h) {
                    best = Some((hits, rect, center));
                }
                if hits == 0 {
                    break 'search;
                }
            }
        }
        if let Some((_, rect, center)) = best {
            bonds[i].label_box = rect;
            bonds[i].label_at = center;
            placed.push(rect);
        }
    }
}

/// How many boxes, numbers and lines the box of bond `own`'s number would hit.
fn label_hits(
    rect: &Rect,
    nodes: &[NodeShape],
    bonds: &[BondShape],
    placed: &[Rect],
    own: usize,
) -> usize {
    let boxes = nodes.iter().filter(|n| n.bounds.overlaps(rect)).count();
    let numbers = placed.iter().filter(|r| r.overlaps(rect)).count();
    let lines = bonds
        .iter()
        .enumerate()
        .filter(|(j, b)| {
            let mut hit = rect.hits_segment(b.end, b.barb);
            if *j != own {
                hit |= rect.hits_segment(b.start, b.end);
            }
            if let Some((p, q)) = b.stroke {
                hit |= rect.hits_segment(p, q);
            }
            hit
        })
        .count();
    boxes + numbers + lines
}
