//! From a scene to a drawing: text boxes, grid placement, clipped bonds with
//! their half-arrows and strokes, and the bond numbers placed where they
//! hit nothing else.
//!
//! Sizes are in pixels; the font sizes here are the ones `svg` writes.

use super::layout::{self, Cell, Problem};
use super::{text, BondShape, Drawing, NodeShape, Scene};
use crate::syntax::ast::StrokeEnd;
use std::collections::HashMap;

/// Font size of element labels (`C:C3`).
pub(super) const ELEMENT_FONT: f64 = 14.0;
/// Font size of a junction's `0` or `1`.
pub(super) const JUNCTION_FONT: f64 = 17.0;
/// Font size of a junction's name.
pub(super) const NAME_FONT: f64 = 10.0;
/// Font size of bond numbers.
pub(super) const BOND_FONT: f64 = 11.0;
/// Font size of the port names of instances in a word bond graph.
pub(super) const PORT_FONT: f64 = 10.0;
/// Font size of the title.
pub(super) const TITLE_FONT: f64 = 14.0;
/// Where a baseline sits below the vertical centre of a line of text, per
/// pixel of font size (DejaVu Sans capitals and digits are 0.73 em high).
pub(super) const BASELINE: f64 = 0.36;

const MARGIN: f64 = 20.0;
/// Drawings of more bonds than this put names and bond numbers in their
/// first place, without looking for a free one (a linear-time picture).
const LARGE: usize = 1_000;
const TITLE_HEIGHT: f64 = 26.0;
/// The size of a grid cell, unless wide labels widen a column.
const MIN_CELL: (f64, f64) = (110.0, 80.0);
/// Room kept between two boxes of a row.
const CELL_GAP: f64 = 48.0;
/// The cell and the gap of a word bond graph, whose bonds carry the names
/// of ports at both ends besides their numbers.
const WORD_CELL: (f64, f64) = (170.0, 110.0);
const WORD_GAP: f64 = 150.0;
/// Gap between a bond's end and the box it points at.
const END_GAP: f64 = 3.0;
const BARB_LENGTH: f64 = 9.0;
const BARB_WIDTH: f64 = 5.0;
const STROKE_HALF: f64 = 6.0;
/// The radius of the circle where a junction's bonds end: at least
/// `JUNCTION_RADIUS`, and `JUNCTION_RADIUS_PER_BOND` more per bond.
const JUNCTION_RADIUS: f64 = 12.0;
const JUNCTION_RADIUS_BASE: f64 = 5.0;
const JUNCTION_RADIUS_PER_BOND: f64 = 1.8;
/// Room a bond number keeps from other boxes, numbers and lines.
const LABEL_PADDING: f64 = 2.0;
/// Distance between parallel bonds joining the same two nodes.
const PARALLEL_GAP: f64 = 10.0;
/// The same, for the bonds of a word bond graph.
const WORD_PARALLEL_GAP: f64 = 30.0;

/// A point in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Rightwards.
    pub x: f64,
    /// Downwards.
    pub y: f64,
}

impl From<(f64, f64)> for Point {
    fn from((x, y): (f64, f64)) -> Point {
        Point { x, y }
    }
}

impl Point {
    fn add(self, other: Point, scale: f64) -> Point {
        Point {
            x: self.x + other.x * scale,
            y: self.y + other.y * scale,
        }
    }
}

/// An axis-aligned box: `min` is the top-left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// The top-left corner.
    pub min: Point,
    /// The bottom-right corner.
    pub max: Point,
}

impl Rect {
    /// The box of half-size `hx` by `hy` around `center`.
    pub fn around(center: Point, hx: f64, hy: f64) -> Rect {
        Rect {
            min: Point {
                x: center.x - hx,
                y: center.y - hy,
            },
            max: Point {
                x: center.x + hx,
                y: center.y + hy,
            },
        }
    }

    /// Whether the two boxes share interior points.
    pub fn overlaps(&self, other: &Rect) -> bool {
        self.min.x < other.max.x
            && other.min.x < self.max.x
            && self.min.y < other.max.y
            && other.min.y < self.max.y
    }

    /// Whether the segment from `a` to `b` passes through the box.
    pub fn hits_segment(&self, a: Point, b: Point) -> bool {
        clip(self, a, b).is_some_and(|(t0, t1)| t1 - t0 > 1e-9)
    }

    fn grow(&self, by: f64) -> Rect {
        Rect {
            min: Point {
                x: self.min.x - by,
                y: self.min.y - by,
            },
            max: Point {
                x: self.max.x + by,
                y: self.max.y + by,
            },
        }
    }

    fn shift(&self, dx: f64, dy: f64) -> Rect {
        Rect {
            min: Point {
                x: self.min.x + dx,
                y: self.min.y + dy,
            },
            max: Point {
                x: self.max.x + dx,
                y: self.max.y + dy,
            },
        }
    }

    fn union(&self, other: &Rect) -> Rect {
        Rect {
            min: Point {
                x: self.min.x.min(other.min.x),
                y: self.min.y.min(other.min.y),
            },
            max: Point {
                x: self.max.x.max(other.max.x),
                y: self.max.y.max(other.max.y),
            },
        }
    }
}

/// The parameter interval `[t0, t1]` of the segment `a + t (b - a)`,
/// `t` in `[0, 1]`, inside the box (Liang-Barsky), if any.
fn clip(rect: &Rect, a: Point, b: Point) -> Option<(f64, f64)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.x - rect.min.x),
        (dx, rect.max.x - a.x),
        (-dy, a.y - rect.min.y),
        (dy, rect.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Whether the segments `a`-`b` and `c`-`d` cross at a point inside both
/// (touching at an end or running along each other does not count).
pub(super) fn segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    let orient =
        |p: Point, q: Point, r: Point| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    let eps = 1e-9;
    ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps))
        && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))
}

/// The half-size of a node's body: its main label.
fn body_half(scene: &Scene, node: usize) -> (f64, f64) {
    let data = &scene.nodes[node];
    if data.junction {
        let glyph = text::width(&data.label, JUNCTION_FONT);
        (glyph / 2.0 + 2.0, JUNCTION_FONT * 0.5 + 1.0)
    } else if data.instance {
        let width = text::width(&data.label, ELEMENT_FONT) + 16.0;
        (width / 2.0, ELEMENT_FONT * 0.5 + 8.0)
    } else {
        let width = text::width(&data.label, ELEMENT_FONT) + 6.0;
        (width / 2.0, ELEMENT_FONT * 0.5 + 3.0)
    }
}

/// The x of each grid column: at least a cell apart, and far enough apart
/// that the boxes of one row keep `gap` between them.
fn column_positions(
    cells: &[(i32, i32)],
    half: &[(f64, f64)],
    cell: (f64, f64),
    gap: f64,
) -> (i32, Vec<f64>) {
    let min = cells.iter().map(|c| c.0).min().unwrap_or(0);
    let max = cells.iter().map(|c| c.0).max().unwrap_or(0);
    let mut by_column: Vec<Vec<usize>> = vec![Vec::new(); (max - min + 1) as usize];
    for (node, cell) in cells.iter().enumerate() {
        by_column[(cell.0 - min) as usize].push(node);
    }
    let mut x = vec![0.0; by_column.len()];
    // The rightmost node seen so far in each row: (its column, its node).
    let mut last_in_row: std::collections::HashMap<i32, usize> = Default::default();
    for column in 0..by_column.len() {
        let mut position = if column == 0 {
            0.0
        } else {
            x[column - 1] + cell.0
        };
        for &node in &by_column[column] {
            if let Some(&left) = last_in_row.get(&cells[node].1) {
                let left_column = (cells[left].0 - min) as usize;
                position = position.max(x[left_column] + half[left].0 + half[node].0 + gap);
            }
        }
        x[column] = position;
        for &node in &by_column[column] {
            last_in_row.insert(cells[node].1, node);
        }
    }
    (min, x)
}

/// Lays the scene out.
pub(super) fn build(scene: Scene) -> Drawing {
    let n = scene.nodes.len();
    let body: Vec<(f64, f64)> = (0..n).map(|i| body_half(&scene, i)).collect();
    // A junction keeps room for its name.
    let half: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            if scene.nodes[i].junction {
                (body[i].0 + 6.0, body[i].1 + 2.0)
            } else {
                body[i]
            }
        })
        .collect();
    let edges: Vec<(usize, usize)> = scene.bonds.iter().map(|b| (b.tail, b.head)).collect();
    let word = scene
        .bonds
        .iter()
        .any(|b| b.ports.iter().any(Option::is_some));
    let (cell, gap) = if word {
        (WORD_CELL, WORD_GAP)
    } else {
        (MIN_CELL, CELL_GAP)
    };
    let cells = layout::place(&Problem {
        edges: &edges,
        half: &half,
        cell,
    });
    let (min_column, column_x) = column_positions(&cells, &half, cell, gap);
    let mut degree = vec![0usize; n];
    for &(a, b) in &edges {
        degree[a] += 1;
        degree[b] += 1;
    }
    let siblings = parallel_ranks(&scene);
    // A large drawing takes the first place for every name and number
    // instead of searching for a free one (which compares every pair).
    let search = scene.bonds.len() <= LARGE;

    // Nodes, in grid pixels (moved into the canvas at the end).
    let mut nodes = node_shapes(
        &scene,
        &cells,
        &body,
        &degree,
        (min_column, &column_x),
        cell,
    );

    let mut bonds: Vec<BondShape> = scene
        .bonds
        .iter()
        .enumerate()
        .map(|(i, bond)| bond_shape(&scene, &nodes, i, bond.stroke, siblings[i]))
        .collect();
    // A junction crowded with bonds keeps its name inside the ring where
    // its bonds end: the ring grows to make room, and the names are set again.
    let crowded = place_names(&scene, &mut nodes, &bonds, search);
    if !crowded.is_empty() {
        for &(node, radius) in &crowded {
            nodes[node].radius = nodes[node].radius.map(|r| r.max(radius));
        }
        bonds = scene
            .bonds
            .iter()
            .enumerate()
            .map(|(i, bond)| bond_shape(&scene, &nodes, i, bond.stroke, siblings[i]))
            .collect();
        place_names(&scene, &mut nodes, &bonds, search);
    }
    place_labels(&scene, &nodes, &mut bonds, search);
    place_ports(&scene, &nodes, &mut bonds, search);

    let extent = into_canvas(&mut nodes, &mut bonds);
    let title_width = text::width(&scene.title, TITLE_FONT);
    let width = (extent.max.x - extent.min.x + 2.0 * MARGIN).max(title_width + 2.0 * MARGIN);
    let height = extent.max.y - extent.min.y + 2.0 * MARGIN + TITLE_HEIGHT;
    Drawing {
        title_at: Point {
            x: MARGIN,
            y: MARGIN + TITLE_FONT * 0.8,
        },
        scene,
        width: width.ceil(),
        height: height.ceil(),
        nodes,
        bonds,
    }
}

/// The shape of every node at its cell: its body, and a junction's ring
/// sized by its bonds. `columns` is the first column and each column's x.
fn node_shapes(
    scene: &Scene,
    cells: &[Cell],
    body: &[(f64, f64)],
    degree: &[usize],
    (min_column, column_x): (i32, &[f64]),
    cell: (f64, f64),
) -> Vec<NodeShape> {
    let n = scene.nodes.len();
    (0..n)
        .map(|i| {
            let center = Point {
                x: column_x[(cells[i].0 - min_column) as usize],
                y: f64::from(cells[i].1) * cell.1,
            };
            let rect = Rect::around(center, body[i].0, body[i].1);
            let radius = scene.nodes[i].junction.then(|| {
                JUNCTION_RADIUS
                    .max(JUNCTION_RADIUS_BASE + JUNCTION_RADIUS_PER_BOND * degree[i] as f64)
            });
            NodeShape {
                center,
                body: rect,
                radius,
                bounds: rect,
                name_at: None,
            }
        })
        .collect()
}

/// Moves every shape into the canvas (a margin and the title above) and
/// gives the extent they had before.
fn into_canvas(nodes: &mut [NodeShape], bonds: &mut [BondShape]) -> Rect {
    let mut extent = nodes
        .first()
        .map_or(Rect::around((0.0, 0.0).into(), 0.0, 0.0), |n| n.bounds);
    for node in nodes.iter() {
        extent = extent.union(&node.bounds);
    }
    for bond in bonds.iter() {
        extent = extent.union(&bond.label_box);
        for (_, rect) in bond.port_labels.iter().flatten() {
            extent = extent.union(rect);
        }
        for p in [bond.start, bond.end, bond.barb] {
            extent = extent.union(&Rect::around(p, 0.0, 0.0));
        }
    }
    let dx = MARGIN - extent.min.x;
    let dy = MARGIN + TITLE_HEIGHT - extent.min.y;
    let moved = |p: Point| Point {
        x: p.x + dx,
        y: p.y + dy,
    };
    for node in nodes.iter_mut() {
        node.center = moved(node.center);
        node.body = node.body.shift(dx, dy);
        node.bounds = node.bounds.shift(dx, dy);
        node.name_at = node.name_at.map(moved);
    }
    for bond in bonds.iter_mut() {
        bond.start = moved(bond.start);
        bond.end = moved(bond.end);
        bond.barb = moved(bond.barb);
        bond.stroke = bond.stroke.map(|(a, b)| (moved(a), moved(b)));
        bond.label_at = moved(bond.label_at);
        bond.label_box = bond.label_box.shift(dx, dy);
        for label in bond.port_labels.iter_mut().flatten() {
            *label = (moved(label.0), label.1.shift(dx, dy));
        }
    }
    extent
}

/// Sets each junction's name beside its `0` or `1`, in the first place
/// (below right, like a subscript, then the other corners and sides) that no
/// bond, body or other name runs through.
///
/// Returns the junctions where every place was in the way of something,
/// each with the ring radius that would leave room for the nearest place.
fn place_names(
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

/// For each bond, its rank among the bonds between the same two nodes (in
/// bond order) and how many there are.
fn parallel_ranks(scene: &Scene) -> Vec<(usize, usize)> {
    let pair = |b: &super::SceneBond| (b.tail.min(b.head), b.tail.max(b.head));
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
fn bond_shape(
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

/// Puts the name of each instance port beside the end of its bond, near
/// the box, where it hits no box, number or line (in a large drawing, in
/// its first place: see [`LARGE`]).
fn place_ports(scene: &Scene, nodes: &[NodeShape], bonds: &mut [BondShape], search: bool) {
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
fn place_labels(scene: &Scene, nodes: &[NodeShape], bonds: &mut [BondShape], search: bool) {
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
