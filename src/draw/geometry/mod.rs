//! From a scene to a drawing: text boxes, grid placement, clipped bonds with
//! their half-arrows and strokes, and the bond numbers placed where they
//! hit nothing else.
//!
//! Sizes are in pixels; the font sizes here are the ones `svg` writes.
//!
//! `mod.rs` holds the sizes and the scene's placement on the grid
//! (`build`); `shapes.rs` points, boxes and clipping; `bonds.rs` a bond's
//! line, half-arrow and stroke (parallel bonds side by side); `labels.rs`
//! the names, ports and bond numbers, each placed where it hits nothing.

use super::layout::{self, Cell, Problem};
use super::{text, BondShape, Drawing, NodeShape, Scene};

mod bonds;
mod labels;
mod shapes;

use bonds::{bond_shape, parallel_ranks};
use labels::{place_labels, place_names, place_ports};
use shapes::body_half;
pub(super) use shapes::segments_cross;
pub use shapes::{Point, Rect};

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
