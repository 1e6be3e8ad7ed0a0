//! Drawing a bond graph as a textbook figure: SVG or PNG, or DOT for Graphviz.
//!
//! Two steps, each with its own type:
//!
//! ```text
//! BondGraph + Causality --scene--> Scene --layout--> Drawing --svg::write--> SVG text
//!                                                             --png::write--> PNG bytes
//!                                  Scene --dot::write--> DOT text
//! ```
//!
//! A [`Scene`] says what is drawn: a label per node (`C:C3`, or `0`/`1`
//! with the junction's name), and per bond its number, its ends in the
//! power direction, its causal stroke and whether it is in conflict. A
//! [`Drawing`] says where: the node boxes, each bond as a clipped segment
//! with its half-arrow, its stroke and the place of its number. The layout
//! ([`layout`]) puts the nodes on a grid and searches for a placement with
//! few crossings, short bonds and elements next to their junctions.
//!
//! Invariants of a `Drawing`: it is a function of the graph alone (the same
//! model gives the same bytes); `nodes` and `bonds` are indexed like the
//! graph's `NodeIndex::index()` and `EdgeIndex::index()`; no two node boxes
//! overlap. Nothing here prints or touches files.

pub mod dot;
mod geometry;
mod layout;
pub mod png;
pub mod svg;
mod text;
pub mod word;

pub use geometry::{Point, Rect};

use crate::causality::Causality;
use crate::graph::{BondGraph, NodeKind};
use crate::syntax::ast::{JunctionKind, StrokeEnd};

/// What is drawn, before any layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The model's name.
    pub title: String,
    /// One per graph node, indexed by `NodeIndex::index()`.
    pub nodes: Vec<SceneNode>,
    /// One per bond, indexed by `EdgeIndex::index()`.
    pub bonds: Vec<SceneBond>,
}

/// A node's text.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneNode {
    /// The node's name (unique in the graph).
    pub name: String,
    /// `KIND:name` for an element (`C:C3`, `Se:pump`), `0` or `1` for a
    /// junction, whose name is drawn small beside it, `Submodel:name` for an
    /// instance of a word bond graph.
    pub label: String,
    /// Whether it is a 0- or 1-junction (drawn as its label alone).
    pub junction: bool,
    /// An instance of a submodel, drawn as a box (a word bond graph).
    pub instance: bool,
}

/// A bond as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneBond {
    /// The bond's number or name as written.
    pub name: String,
    /// The node the half-arrow leaves (index into `Scene::nodes`).
    pub tail: usize,
    /// The node the half-arrow points at.
    pub head: usize,
    /// The end that receives the effort, where the causal stroke goes.
    pub stroke: Option<StrokeEnd>,
    /// Whether the bond breaks a causality rule (drawn in red).
    pub conflict: bool,
    /// Whether the bond is that of a C or I port in derivative causality
    /// (drawn in orange).
    pub derivative: bool,
    /// The port of an instance at the tail and at the head, drawn beside
    /// the box (a word bond graph).
    pub ports: [Option<String>; 2],
}

/// What to draw for a model whose graph was built without errors.
pub fn scene(graph: &BondGraph, causality: &Causality) -> Scene {
    let nodes = graph
        .nodes()
        .map(|n| {
            let node = &graph[n];
            match &node.kind {
                NodeKind::Junction(kind) => SceneNode {
                    label: match kind {
                        JunctionKind::Zero => "0",
                        JunctionKind::One => "1",
                    }
                    .to_string(),
                    name: node.name.to_string(),
                    junction: true,
                    instance: false,
                },
                NodeKind::Element(element) => SceneNode {
                    label: format!("{}:{}", element.kind.keyword(), node.name),
                    name: node.name.to_string(),
                    junction: false,
                    instance: false,
                },
            }
        })
        .collect();
    let conflicts = causality.conflicting_bonds(graph);
    let mut derivative = vec![false; graph.bond_count()];
    for storage in causality.storage.iter().filter(|s| !s.integral) {
        let bond = graph
            .element(storage.node)
            .and_then(|e| e.ports.get(storage.port))
            .and_then(|p| p.bond);
        if let Some(bond) = bond {
            derivative[bond.index()] = true;
        }
    }
    let bonds = graph
        .bonds()
        .map(|b| {
            let (tail, head) = graph.ends(b);
            SceneBond {
                name: graph[b].name.to_string(),
                tail: tail.index(),
                head: head.index(),
                stroke: causality.strokes.get(b.index()).copied().flatten(),
                conflict: conflicts.get(b.index()).copied().unwrap_or(false),
                derivative: derivative[b.index()],
                ports: [None, None],
            }
        })
        .collect();
    Scene {
        title: graph.name.clone(),
        nodes,
        bonds,
    }
}

/// A laid-out scene, in pixels (y grows downwards).
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// The nodes and bonds, placed.
    pub scene: Scene,
    /// The width of the picture.
    pub width: f64,
    /// The height of the picture.
    pub height: f64,
    /// Where the title's baseline starts.
    pub title_at: Point,
    /// One per scene node.
    pub nodes: Vec<NodeShape>,
    /// One per scene bond.
    pub bonds: Vec<BondShape>,
}

/// A node's place and text boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeShape {
    /// The centre of the node's main label (`C:C3`, or the junction's
    /// `0`/`1`), where its bonds aim.
    pub center: Point,
    /// The box of the main label; an element's bonds end at its border.
    pub body: Rect,
    /// For a junction, the radius of the circle around `center` where its
    /// bonds end (larger for more bonds, so their strokes stay apart).
    pub radius: Option<f64>,
    /// The box of everything drawn for the node (the body, and a junction's name).
    pub bounds: Rect,
    /// The centre of a junction's name, set beside its `0` or `1` where no bond runs.
    pub name_at: Option<Point>,
}

/// A bond's strokes and text.
#[derive(Debug, Clone, PartialEq)]
pub struct BondShape {
    /// The line starts at the tail node's box...
    pub start: Point,
    /// ...and ends at the head node's box, where the half-arrow is.
    pub end: Point,
    /// The free end of the half-arrow's barb (the other end is `end`).
    pub barb: Point,
    /// The causal stroke, a short bar across the end that receives the effort.
    pub stroke: Option<(Point, Point)>,
    /// The centre of the bond's number.
    pub label_at: Point,
    /// The box of the bond's number.
    pub label_box: Rect,
    /// The centres and boxes of the port names at the tail and the head.
    pub port_labels: [Option<(Point, Rect)>; 2],
}

/// Lays a scene out.
pub fn layout(scene: Scene) -> Drawing {
    geometry::build(scene)
}

/// The scene of a model, laid out.
pub fn draw(graph: &BondGraph, causality: &Causality) -> Drawing {
    layout(scene(graph, causality))
}

impl Drawing {
    /// The number of pairs of bonds whose lines cross (bonds that share a
    /// node never count).
    pub fn crossings(&self) -> usize {
        let mut count = 0;
        for (i, a) in self.bonds.iter().enumerate() {
            for (j, b) in self.bonds.iter().enumerate().skip(i + 1) {
                let (sa, sb) = (&self.scene.bonds[i], &self.scene.bonds[j]);
                let shared = [sa.tail, sa.head]
                    .iter()
                    .any(|n| *n == sb.tail || *n == sb.head);
                if !shared && geometry::segments_cross(a.start, a.end, b.start, b.end) {
                    count += 1;
                }
            }
        }
        count
    }
}
