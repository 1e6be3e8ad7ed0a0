//! `bgc draw`: structural facts of the drawings of every model, checked on
//! the laid-out geometry, the SVG text and the DOT text.

use bgc::draw::{self, Drawing, Point, Rect};
use bgc::syntax::ast::StrokeEnd;
use std::sync::OnceLock;

fn model_source(name: &str) -> String {
    std::fs::read_to_string(format!("{}/models/{name}.bg", env!("CARGO_MANIFEST_DIR")))
        .expect("the model exists")
}

fn models() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/models"))
        .expect("models/ exists")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "bg").then(|| path.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    names.sort();
    names
}

fn checked(name: &str) -> bgc::Checked {
    let path = format!("{}/models/{name}.bg", env!("CARGO_MANIFEST_DIR"));
    let folder = &mut bgc::files::TableFolder::of(std::path::Path::new(&path));
    let checked = bgc::check_with(&model_source(name), folder);
    assert!(!checked.has_errors(), "{name} has errors");
    checked
}

fn drawing_of(name: &str) -> Drawing {
    let checked = checked(name);
    draw::draw(
        checked.graph.as_ref().expect("a graph"),
        checked.causality.as_ref().expect("a causality"),
    )
}

/// Every model's drawing, made once for all tests.
fn drawings() -> &'static Vec<(String, Drawing)> {
    static DRAWINGS: OnceLock<Vec<(String, Drawing)>> = OnceLock::new();
    DRAWINGS.get_or_init(|| {
        models()
            .into_iter()
            .map(|m| (m.clone(), drawing_of(&m)))
            .collect()
    })
}

fn relief_valve() -> &'static Drawing {
    &drawings()
        .iter()
        .find(|(name, _)| name == "relief_valve")
        .expect("the relief valve is among the models")
        .1
}

fn distance(a: Point, b: Point) -> f64 {
    ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt()
}

fn overlap(a: &Rect, b: &Rect) -> bool {
    a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y
}

/// Whether two segments cross at a point inside both (written here again,
/// independently of the library's own test).
fn cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    let side = |p: Point, q: Point, r: Point| {
        let v = (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
        if v > 1e-9 {
            1
        } else if v < -1e-9 {
            -1
        } else {
            0
        }
    };
    side(a, b, c) * side(a, b, d) < 0 && side(c, d, a) * side(c, d, b) < 0
}

fn crossings(drawing: &Drawing) -> usize {
    let bonds = &drawing.scene.bonds;
    let mut count = 0;
    for i in 0..bonds.len() {
        for j in i + 1..bonds.len() {
            let shared = [bonds[i].tail, bonds[i].head]
                .iter()
                .any(|n| *n == bonds[j].tail || *n == bonds[j].head);
            let (a, b) = (&drawing.bonds[i], &drawing.bonds[j]);
            if !shared && cross(a.start, a.end, b.start, b.end) {
                count += 1;
            }
        }
    }
    count
}

#[test]
fn every_bond_appears_once_with_its_number() {
    let checked = checked("relief_valve");
    let graph = checked.graph.as_ref().expect("a graph");
    let svg = draw::svg::write(relief_valve());
    assert_eq!(graph.bond_count(), 32);
    assert_eq!(svg.matches(r#"<g class="bond"#).count(), 32);
    assert_eq!(svg.matches(r#"class="half-arrow""#).count(), 32);
    for bond in graph.bonds().map(|b| &graph[b]) {
        let group = format!(r#"id="bond-{}""#, bond.name);
        assert_eq!(svg.matches(&group).count(), 1, "bond {}", bond.name);
        let number = format!(">{}</text>", bond.name);
        let labels = svg
            .lines()
            .filter(|l| l.contains(r#"class="bond-label""#) && l.ends_with(&number))
            .count();
        assert_eq!(labels, 1, "the number of bond {}", bond.name);
    }
    // Elements as KIND:name, junctions as 0 or 1 with their name.
    let node_texts: Vec<&str> = svg
        .lines()
        .filter(|l| l.contains("<text") && !l.contains("bond-label"))
        .collect();
    for (label, count) in [
        (">C:C3<", 1),
        (">Sf:SF1<", 1),
        (">MTF:T30<", 1),
        (">R:Rx<", 1),
        (">xdot<", 1),
        (">0<", 3),
        (">1<", 4),
    ] {
        let found = node_texts.iter().filter(|l| l.contains(label)).count();
        assert_eq!(found, count, "{label}");
    }
}

#[test]
fn strokes_are_at_the_end_that_receives_the_effort() {
    let checked = checked("relief_valve");
    let (graph, causality) = (checked.graph.unwrap(), checked.causality.unwrap());
    let drawing = relief_valve();
    for bond in graph.bonds() {
        let name = &graph[bond].name;
        let shape = &drawing.bonds[bond.index()];
        let (p, q) = shape.stroke.expect("every bond has a stroke");
        let middle = Point {
            x: (p.x + q.x) / 2.0,
            y: (p.y + q.y) / 2.0,
        };
        let (tail, head) = graph.ends(bond);
        let (receiver, other, end) = match causality.strokes[bond.index()] {
            Some(StrokeEnd::Head) => (head, tail, shape.end),
            Some(StrokeEnd::Tail) => (tail, head, shape.start),
            None => panic!("bond {name} has no stroke"),
        };
        assert!(
            distance(middle, end) < 1e-9,
            "bond {name}: stroke not at its end"
        );
        let receiver = drawing.nodes[receiver.index()].center;
        let other = drawing.nodes[other.index()].center;
        assert!(
            distance(middle, receiver) < distance(middle, other),
            "bond {name}: stroke nearer the node that does not receive the effort"
        );
        // The stroke is a bar across the bond.
        let (dx, dy) = (shape.end.x - shape.start.x, shape.end.y - shape.start.y);
        let dot = (q.x - p.x) * dx + (q.y - p.y) * dy;
        assert!(dot.abs() < 1e-6, "bond {name}: stroke not perpendicular");
    }
    let svg = draw::svg::write(drawing);
    assert_eq!(svg.matches(r#"class="stroke""#).count(), 32);
}

#[test]
fn half_arrows_point_at_the_head() {
    for (model, drawing) in drawings() {
        for (bond, shape) in drawing.scene.bonds.iter().zip(&drawing.bonds) {
            let head = drawing.nodes[bond.head].center;
            let tail = drawing.nodes[bond.tail].center;
            assert!(
                distance(shape.end, head) < distance(shape.start, head)
                    && distance(shape.start, tail) < distance(shape.end, tail),
                "{model}: bond {} runs the wrong way",
                bond.name
            );
            // One barb, off the line, pointing back along it.
            let (dx, dy) = (shape.end.x - shape.start.x, shape.end.y - shape.start.y);
            let length = (dx * dx + dy * dy).sqrt();
            let (bx, by) = (shape.barb.x - shape.end.x, shape.barb.y - shape.end.y);
            let along = (bx * dx + by * dy) / length;
            let across = (dx * by - dy * bx) / length;
            assert!(
                along < -5.0 && across.abs() > 3.0,
                "{model}: bond {}",
                bond.name
            );
        }
    }
}

#[test]
fn no_two_node_boxes_overlap() {
    for (model, drawing) in drawings() {
        for (i, a) in drawing.nodes.iter().enumerate() {
            for b in &drawing.nodes[i + 1..] {
                assert!(!overlap(&a.bounds, &b.bounds), "{model}: {a:?} and {b:?}");
            }
        }
    }
}

#[test]
fn bond_numbers_hit_no_box_and_no_other_number() {
    for (model, drawing) in drawings() {
        for (i, bond) in drawing.bonds.iter().enumerate() {
            let name = &drawing.scene.bonds[i].name;
            for node in &drawing.nodes {
                assert!(
                    !overlap(&bond.label_box, &node.bounds),
                    "{model}: the number of bond {name} is on a node"
                );
            }
            for other in &drawing.bonds[i + 1..] {
                assert!(
                    !overlap(&bond.label_box, &other.label_box),
                    "{model}: the number of bond {name} is on another number"
                );
            }
        }
    }
}

#[test]
fn bonds_run_through_no_other_node() {
    for (model, drawing) in drawings() {
        for (bond, shape) in drawing.scene.bonds.iter().zip(&drawing.bonds) {
            for (n, node) in drawing.nodes.iter().enumerate() {
                if n == bond.tail || n == bond.head {
                    continue;
                }
                // Sample the segment: no point of it inside the node's box.
                let inside = (0..=50).any(|k| {
                    let t = f64::from(k) / 50.0;
                    let x = shape.start.x + (shape.end.x - shape.start.x) * t;
                    let y = shape.start.y + (shape.end.y - shape.start.y) * t;
                    x > node.bounds.min.x
                        && x < node.bounds.max.x
                        && y > node.bounds.min.y
                        && y < node.bounds.max.y
                });
                assert!(!inside, "{model}: bond {} runs through a node", bond.name);
            }
        }
    }
}

#[test]
fn crossings_are_few() {
    let mut report = Vec::new();
    for (model, drawing) in drawings() {
        let count = crossings(drawing);
        assert_eq!(count, drawing.crossings(), "{model}");
        report.push(format!("{model}: {count}"));
        // Every textbook model is planar and small: no crossing.
        if model != "relief_valve" {
            assert_eq!(count, 0, "{model}");
        }
    }
    let count = crossings(relief_valve());
    println!("crossings: {}", report.join(", "));
    // Measured: 0. The valve's bond graph is planar, and the layout finds a
    // planar drawing of it.
    assert_eq!(count, 0, "the relief valve's drawing has {count} crossings");
}

#[test]
fn elements_hang_next_to_their_junction() {
    // An element with one bond sits in a neighbouring cell of its node, or
    // at most a knight's move away when the node has more than 8 bonds.
    for (model, drawing) in drawings() {
        let cell = 110.0_f64.hypot(80.0);
        for bond in &drawing.scene.bonds {
            for (leaf, hub) in [(bond.tail, bond.head), (bond.head, bond.tail)] {
                let degree = |n: usize| {
                    drawing
                        .scene
                        .bonds
                        .iter()
                        .filter(|b| b.tail == n || b.head == n)
                        .count()
                };
                if degree(leaf) != 1 {
                    continue;
                }
                let d = distance(drawing.nodes[leaf].center, drawing.nodes[hub].center);
                let limit = if degree(hub) > 8 { 2.3 } else { 1.5 };
                assert!(
                    d < limit * cell,
                    "{model}: {} is {d:.0} px from its node",
                    drawing.scene.nodes[leaf].label
                );
            }
        }
    }
}

#[test]
fn dot_has_one_edge_per_bond_with_its_stroke() {
    for model in models() {
        let checked = checked(&model);
        let (graph, causality) = (checked.graph.unwrap(), checked.causality.unwrap());
        let dot = draw::dot::write(&draw::scene(&graph, &causality));
        assert!(dot.starts_with("digraph "), "{model}");
        assert_eq!(
            dot.matches('{').count(),
            dot.matches('}').count(),
            "{model}"
        );
        assert!(dot.trim_end().ends_with('}'), "{model}");
        let edges: Vec<&str> = dot.lines().filter(|l| l.contains(" -> ")).collect();
        assert_eq!(edges.len(), graph.bond_count(), "{model}");
        for bond in graph.bonds() {
            let (tail, head) = graph.ends(bond);
            let start = format!(
                "  \"{}\" -> \"{}\" [label=\"{}\"",
                graph[tail].name, graph[head].name, graph[bond].name
            );
            let line: Vec<&&str> = edges.iter().filter(|l| l.starts_with(&start)).collect();
            assert_eq!(line.len(), 1, "{model}: {start}");
            let stroke = match causality.strokes[bond.index()] {
                Some(StrokeEnd::Head) => "arrowhead=teelvee",
                Some(StrokeEnd::Tail) => "dir=both, arrowtail=tee",
                None => unreachable!(),
            };
            assert!(line[0].contains(stroke), "{model}: {}", line[0]);
        }
        // Every node is declared once, before the edges.
        let nodes = dot
            .lines()
            .filter(|l| l.starts_with("  \"") && !l.contains(" -> "));
        assert_eq!(nodes.count(), graph.node_count(), "{model}");
    }
}

#[test]
fn conflicting_bonds_are_red() {
    let source = "model clash\n0 J\nSe s1 = 1\nSe s2 = 2\nR r = 1\nbond 1: s1 -> J\nbond 2: s2 -> J\nbond 3: J -> r\n";
    let checked = bgc::check(source);
    assert!(checked.has_errors());
    let (graph, causality) = (checked.graph.unwrap(), checked.causality.unwrap());
    let scene = draw::scene(&graph, &causality);
    let red: Vec<&str> = scene
        .bonds
        .iter()
        .filter(|b| b.conflict)
        .map(|b| b.name.as_str())
        .collect();
    assert_eq!(red, ["2"]);
    let svg = draw::svg::write(&draw::layout(scene.clone()));
    assert!(svg.contains(r##"<g class="bond conflict" id="bond-2" stroke="#d62728""##));
    assert_eq!(svg.matches("bond conflict").count(), 1);
    assert!(svg.contains("red: bonds in causal conflict"));
    let dot = draw::dot::write(&scene);
    let line = dot.lines().find(|l| l.contains("label=\"2\"")).unwrap();
    assert!(line.contains("color=red"), "{line}");
}

#[test]
fn two_runs_write_the_same_bytes() {
    let model = format!("{}/models/relief_valve.bg", env!("CARGO_MANIFEST_DIR"));
    let run = |format: &str| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_bgc"))
            .args(["draw", &model, "--format", format])
            .output()
            .expect("bgc runs");
        assert!(output.status.success());
        output.stdout
    };
    let first = run("svg");
    assert!(first.starts_with(b"<?xml"));
    assert_eq!(first, run("svg"));
    assert_eq!(
        String::from_utf8(first).unwrap(),
        draw::svg::write(relief_valve())
    );
    assert_eq!(run("dot"), run("dot"));
}

#[test]
fn the_documented_figure_is_current() {
    let figure = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/relief_valve_graph.svg"
    ))
    .expect("docs/relief_valve_graph.svg exists");
    assert!(
        figure == draw::svg::write(relief_valve()),
        "docs/relief_valve_graph.svg is stale: regenerate it as docs/draw.md says"
    );
}

#[test]
fn every_ui_model_with_a_graph_draws_cleanly() {
    // The golden tests' models, valid or not, as a corpus: whatever has a
    // causality (conflicts included) draws without panicking, every bond
    // once, no two boxes overlapping.
    fn collect(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("readable")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                collect(&path, out);
            } else if path.extension().is_some_and(|e| e == "bg") {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    collect(
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/ui")),
        &mut files,
    );
    let mut drawn = 0;
    for file in files {
        let source = std::fs::read_to_string(&file).expect("readable");
        let checked = bgc::check(&source);
        let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) else {
            continue;
        };
        let drawing = draw::draw(graph, causality);
        let svg = draw::svg::write(&drawing);
        assert_eq!(
            svg.matches(r#"<g class="bond"#).count(),
            graph.bond_count(),
            "{}",
            file.display()
        );
        for (i, a) in drawing.nodes.iter().enumerate() {
            for b in &drawing.nodes[i + 1..] {
                assert!(!overlap(&a.bounds, &b.bounds), "{}", file.display());
            }
        }
        let red = drawing.scene.bonds.iter().any(|b| b.conflict);
        let conflict_reported = checked
            .diagnostics
            .iter()
            .any(|d| ["E0030", "E0031", "E0032", "E0033"].contains(&d.code.as_str()));
        assert_eq!(red, conflict_reported, "{}", file.display());
        drawn += 1;
    }
    assert!(drawn >= 20, "only {drawn} models drawn");
}

/// The word bond graph of the composed relief valve.
fn word_drawing() -> Drawing {
    let checked = checked("relief_valve_composed");
    draw::layout(draw::word::scene(
        checked.flat.as_ref().expect("a flat model"),
        checked.graph.as_ref().expect("a graph"),
        checked.causality.as_ref().expect("a causality"),
    ))
}

#[test]
fn word_bond_graph_of_the_composed_valve() {
    let drawing = word_drawing();
    let scene = &drawing.scene;
    // The five parts of Figs. 4-9, and the seven bonds between them.
    let boxes: Vec<&str> = scene
        .nodes
        .iter()
        .filter(|n| n.instance)
        .map(|n| n.label.as_str())
        .collect();
    assert_eq!(
        boxes,
        [
            "InletCavity:inlet",
            "Piston:piston",
            "FirstCavity:cavity1",
            "SecondCavity:cavity2",
            "Poppet:poppet"
        ]
    );
    assert_eq!(
        scene.nodes.len(),
        5,
        "the valve's top level holds only its parts"
    );
    let mut names: Vec<&str> = scene.bonds.iter().map(|b| b.name.as_str()).collect();
    names.sort_unstable();
    assert_eq!(names, ["21", "27", "31", "32", "4", "7", "8"]);
    // Each bond names its two ports; its stroke is that of the flat bond
    // (the same end: the composed bond and the flat one point the same way).
    let flat = checked("relief_valve");
    let (graph, causality) = (flat.graph.unwrap(), flat.causality.unwrap());
    for bond in &scene.bonds {
        assert!(bond.ports.iter().all(Option::is_some), "bond {}", bond.name);
        let b = graph.bond_by_name(&bond.name).expect("the flat bond");
        assert_eq!(
            bond.stroke,
            causality.strokes[b.index()],
            "bond {}",
            bond.name
        );
    }
    for (i, a) in drawing.nodes.iter().enumerate() {
        for b in &drawing.nodes[i + 1..] {
            assert!(!overlap(&a.bounds, &b.bounds));
        }
    }
    // Port names and numbers hit no box and no other label.
    let mut labels: Vec<(String, Rect)> = Vec::new();
    for (bond, shape) in scene.bonds.iter().zip(&drawing.bonds) {
        labels.push((format!("number {}", bond.name), shape.label_box));
        for (port, label) in bond.ports.iter().zip(&shape.port_labels) {
            let (_, rect) = label.expect("a port label is placed");
            labels.push((
                format!("port {} of {}", port.as_ref().unwrap(), bond.name),
                rect,
            ));
        }
    }
    for (i, (what, rect)) in labels.iter().enumerate() {
        for node in &drawing.nodes {
            assert!(!overlap(rect, &node.bounds), "{what} is on a box");
        }
        for (other, r) in &labels[i + 1..] {
            assert!(!overlap(rect, r), "{what} is on {other}");
        }
    }
    let svg = draw::svg::write(&drawing);
    assert_eq!(svg.matches(r#"class="port""#).count(), 14);
    assert_eq!(svg.matches("<rect x=").count(), 5);
    let dot = draw::dot::write(scene);
    assert!(dot.contains(
        r#""inlet" -> "piston" [label="8", taillabel="to_piston", headlabel="p", arrowhead=teelvee];"#
    ));
}

#[test]
fn the_documented_word_bond_graph_is_current() {
    let figure = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/relief_valve_word.svg"
    ))
    .expect("docs/relief_valve_word.svg exists");
    assert!(
        figure == draw::svg::write(&word_drawing()),
        "docs/relief_valve_word.svg is stale: regenerate it as docs/draw.md says"
    );
}

/// The PNG of a word bond graph outlines each instance's box: the middle of
/// every edge of every box is dark (with the outline missing, it is white).
#[test]
fn the_png_outlines_the_instances() {
    let drawing = word_drawing();
    let bytes = draw::png::write(&drawing).expect("a PNG");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).expect("a frame");
    let (width, channels) = (info.width as usize, info.color_type.samples());
    // The darkest pixel within one pixel of (x, y) of the SVG (twice in the PNG).
    let dark = |x: f64, y: f64| {
        let (cx, cy) = ((x * 2.0).round() as usize, (y * 2.0).round() as usize);
        (cy - 1..=cy + 1)
            .flat_map(|py| (cx - 1..=cx + 1).map(move |px| (px, py)))
            .map(|(px, py)| pixels[(py * width + px) * channels] as u32)
            .min()
            .unwrap()
            < 100
    };
    let mut boxes = 0;
    for (node, shape) in drawing.scene.nodes.iter().zip(&drawing.nodes) {
        if !node.instance {
            continue;
        }
        boxes += 1;
        let b = shape.body;
        let (mx, my) = ((b.min.x + b.max.x) / 2.0, (b.min.y + b.max.y) / 2.0);
        for (x, y) in [(mx, b.min.y), (mx, b.max.y), (b.min.x, my), (b.max.x, my)] {
            assert!(
                dark(x, y),
                "the box of {} has no edge at ({x}, {y})",
                node.name
            );
        }
    }
    assert_eq!(boxes, 5, "the five parts of the valve");
}

/// A drawing wider than an image may be (a chain of 120 parts is about
/// 28000 SVG pixels wide) is drawn whole at a smaller scale, not cut off at
/// 16384 pixels: the image keeps the page's proportions, and the box of the
/// last part has its right edge where the scale puts it.
#[test]
fn a_png_too_wide_for_an_image_is_drawn_whole_smaller() {
    let source = "model chain
submodel Cell(a, b) {
    1 v
    I mass = 1
    0 f
    C spring = 1
    bond in: a -> v
    bond 1: v -> mass
    bond 2: v -> f
    bond 3: f -> spring
    bond out: f -> b
}
Se push = 1
Sf wall = 0
Cell c[1..120]
bond first: push -> c[1].a
for i in 1..119 {
    bond link[i]: c[i].b -> c[i+1].a
}
bond last: c[120].b -> wall
";
    let checked = bgc::check(source);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let drawing = draw::layout(draw::word::scene(
        checked.flat.as_ref().expect("a flat model"),
        checked.graph.as_ref().expect("a graph"),
        checked.causality.as_ref().expect("a causality"),
    ));
    let svg = draw::svg::write(&drawing);
    let attribute = |name: &str| -> f64 {
        let rest = svg.split(&format!(" {name}=\"")).nth(1).expect(name);
        rest[..rest.find('"').unwrap()].parse().unwrap()
    };
    let (page_w, page_h) = (attribute("width"), attribute("height"));
    assert!(page_w * 2.0 > 16384.0, "the page is {page_w} wide");
    let bytes = draw::png::write(&drawing).expect("a PNG");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).expect("a frame");
    let (width, height) = (info.width as f64, info.height as f64);
    let channels = info.color_type.samples();
    assert!(width <= 16384.0, "{width} pixels wide");
    let scale = width / page_w;
    assert!(
        (height / page_h - scale).abs() < 0.01 * scale,
        "the image ({width} x {height}) keeps the page's proportions ({page_w} x {page_h})"
    );
    let (node, shape) = drawing
        .scene
        .nodes
        .iter()
        .zip(&drawing.nodes)
        .filter(|(n, _)| n.instance)
        .max_by(|a, b| a.1.body.max.x.total_cmp(&b.1.body.max.x))
        .expect("the parts");
    assert_eq!(node.name, "c[120]");
    let b = shape.body;
    let (x, y) = (b.max.x * scale, (b.min.y + b.max.y) / 2.0 * scale);
    let (cx, cy) = (x.round() as usize, y.round() as usize);
    let darkest = (cy - 1..=cy + 1)
        .flat_map(|py| (cx - 1..=cx + 1).map(move |px| (px, py)))
        .map(|(px, py)| pixels[(py * info.width as usize + px) * channels])
        .min()
        .unwrap();
    assert!(
        darkest < 160,
        "no edge of the last box at ({x}, {y}): {darkest}"
    );
}
