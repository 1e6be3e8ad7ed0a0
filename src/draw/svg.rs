//! A drawing as SVG text, written by hand.
//!
//! Each bond is a `<g class="bond">` holding its line, its half-arrow, its
//! causal stroke and its number; each node a `<g class="node">` with its
//! label. Bonds in causal conflict are drawn in red, those of storage in
//! derivative causality in orange, each with a legend line.
//! Coordinates have one decimal, so the output is byte-for-byte stable.

use super::geometry::{
    BASELINE, BOND_FONT, ELEMENT_FONT, JUNCTION_FONT, NAME_FONT, PORT_FONT, TITLE_FONT,
};
use super::{text, BondShape, Drawing, NodeShape, Point, SceneBond, SceneNode};
use std::fmt::Write;

pub(super) const INK: &str = "#000000";
pub(super) const CONFLICT: &str = "#d62728";
pub(super) const DERIVATIVE: &str = "#e67e00";
pub(super) const FAINT: &str = "#555555";
pub(super) const LEGEND_HEIGHT: f64 = 22.0;

/// The colour of a bond and its SVG class: red in conflict, orange for
/// storage in derivative causality, else ink.
pub(super) fn bond_style(bond: &SceneBond) -> (&'static str, &'static str) {
    if bond.conflict {
        (CONFLICT, "bond conflict")
    } else if bond.derivative {
        (DERIVATIVE, "bond derivative")
    } else {
        (INK, "bond")
    }
}

/// What a drawing's page holds besides the drawing: the legend lines (each
/// with its colour), and the page's size with them.
pub(super) struct Page {
    pub legend: Vec<(&'static str, &'static str)>,
    pub width: f64,
    pub height: f64,
}

impl Page {
    pub(super) fn of(drawing: &Drawing) -> Page {
        let scene = &drawing.scene;
        let mut legend: Vec<(&str, &str)> = Vec::new();
        if scene.bonds.iter().any(|b| b.conflict) {
            legend.push((CONFLICT, "red: bonds in causal conflict (see bgc check)"));
        }
        if scene.bonds.iter().any(|b| b.derivative && !b.conflict) {
            legend.push((DERIVATIVE, "orange: storage in derivative causality"));
        }
        let height = drawing.height + LEGEND_HEIGHT * legend.len() as f64;
        let width = legend
            .iter()
            .map(|(_, line)| text::width(line, BOND_FONT) + 2.0 * drawing.title_at.x)
            .fold(drawing.width, f64::max)
            .ceil();
        Page {
            legend,
            width,
            height,
        }
    }

    /// The baseline of legend line `row`.
    pub(super) fn legend_y(drawing: &Drawing, row: usize) -> f64 {
        drawing.height + LEGEND_HEIGHT * (row as f64 + 1.0) - 8.0
    }
}

/// Escapes text for XML content and attribute values; a control character
/// (which XML 1.0 does not allow, even escaped) becomes U+FFFD.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() => out.push('\u{fffd}'),
            _ => out.push(c),
        }
    }
    out
}

/// A number with one decimal (`-0.0` written as `0.0`).
fn num(value: f64) -> String {
    let rounded = (value * 10.0).round() / 10.0;
    if rounded == 0.0 {
        "0.0".to_string()
    } else {
        format!("{rounded:.1}")
    }
}

fn pt(p: Point) -> String {
    format!("{},{}", num(p.x), num(p.y))
}

/// The SVG document of a drawing.
pub fn write(drawing: &Drawing) -> String {
    let scene = &drawing.scene;
    let Page {
        legend,
        width,
        height,
    } = Page::of(drawing);
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Verdana, sans-serif">"#,
        w = num(width),
        h = num(height)
    );
    let _ = writeln!(out, "<title>{}</title>", escape(&scene.title));
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        out,
        r#"<text class="title" x="{}" y="{}" font-size="{}" font-weight="bold">{}</text>"#,
        num(drawing.title_at.x),
        num(drawing.title_at.y),
        num(TITLE_FONT),
        escape(&scene.title)
    );
    for (bond, shape) in scene.bonds.iter().zip(&drawing.bonds) {
        write_bond(&mut out, bond, shape);
    }
    for (node, shape) in scene.nodes.iter().zip(&drawing.nodes) {
        write_node(&mut out, node, shape);
    }
    for (row, (colour, line)) in legend.iter().enumerate() {
        let _ = writeln!(
            out,
            r#"<text class="legend" x="{}" y="{}" font-size="{}" fill="{colour}">{line}</text>"#,
            num(drawing.title_at.x),
            num(Page::legend_y(drawing, row)),
            num(BOND_FONT)
        );
    }
    let _ = writeln!(out, "</svg>");
    out
}

/// Writes a bond: its line, half-arrow, causal stroke and labels, in a group.
fn write_bond(out: &mut String, bond: &SceneBond, shape: &BondShape) {
    let (colour, class) = bond_style(bond);
    let _ = writeln!(
        out,
        r#"<g class="{class}" id="bond-{}" stroke="{colour}" stroke-width="1.3" stroke-linecap="round" fill="none">"#,
        escape(&bond.name)
    );
    let _ = writeln!(
        out,
        r#"  <line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
        num(shape.start.x),
        num(shape.start.y),
        num(shape.end.x),
        num(shape.end.y)
    );
    let _ = writeln!(
        out,
        r#"  <polyline class="half-arrow" points="{} {}"/>"#,
        pt(shape.end),
        pt(shape.barb)
    );
    if let Some((a, b)) = shape.stroke {
        let _ = writeln!(
            out,
            r#"  <line class="stroke" x1="{}" y1="{}" x2="{}" y2="{}" stroke-width="1.8"/>"#,
            num(a.x),
            num(a.y),
            num(b.x),
            num(b.y)
        );
    }
    let _ = writeln!(
        out,
        r#"  <text class="bond-label" x="{}" y="{}" font-size="{}" text-anchor="middle" stroke="none" fill="{colour}">{}</text>"#,
        num(shape.label_at.x),
        num(shape.label_at.y + BOND_FONT * BASELINE),
        num(BOND_FONT),
        escape(&bond.name)
    );
    for (port, label) in bond.ports.iter().zip(&shape.port_labels) {
        if let (Some(port), Some((at, _))) = (port, label) {
            let _ = writeln!(
                out,
                r#"  <text class="port" x="{}" y="{}" font-size="{}" font-style="italic" text-anchor="middle" stroke="none" fill="{FAINT}">{}</text>"#,
                num(at.x),
                num(at.y + PORT_FONT * BASELINE),
                num(PORT_FONT),
                escape(port)
            );
        }
    }
    let _ = writeln!(out, "</g>");
}

/// Writes a node: its label (a box around an instance, the name under a
/// junction), in a group.
fn write_node(out: &mut String, node: &SceneNode, shape: &NodeShape) {
    let (class, size) = if node.junction {
        ("node junction", JUNCTION_FONT)
    } else if node.instance {
        ("node instance", ELEMENT_FONT)
    } else {
        ("node element", ELEMENT_FONT)
    };
    let _ = writeln!(
        out,
        r#"<g class="{class}" id="node-{}">"#,
        escape(&node.name)
    );
    if node.instance {
        let body = shape.body;
        let _ = writeln!(
            out,
            r#"  <rect x="{}" y="{}" width="{}" height="{}" rx="3" fill="none" stroke="{INK}" stroke-width="1.2"/>"#,
            num(body.min.x),
            num(body.min.y),
            num(body.max.x - body.min.x),
            num(body.max.y - body.min.y)
        );
    }
    let _ = writeln!(
        out,
        r#"  <text x="{}" y="{}" font-size="{}" text-anchor="middle">{}</text>"#,
        num(shape.center.x),
        num(shape.center.y + size * BASELINE),
        num(size),
        escape(&node.label)
    );
    if let Some(at) = shape.name_at {
        let _ = writeln!(
            out,
            r#"  <text class="junction-name" x="{}" y="{}" font-size="{}" font-style="italic" text-anchor="middle" fill="{FAINT}">{}</text>"#,
            num(at.x),
            num(at.y + NAME_FONT * BASELINE),
            num(NAME_FONT),
            escape(&node.name)
        );
    }
    let _ = writeln!(out, "</g>");
}
