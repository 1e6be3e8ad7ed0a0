//! The relief valve reproduces Fig. 10 of Gad (2013): bond numbers, junction
//! structure and causality, bond by bond, as `shared/relief-valve/FIG10.md`
//! tabulates them.

use bgc::syntax::ast::{PortVariable, StrokeEnd};

fn checked() -> bgc::Checked {
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/relief_valve.bg"
    ))
    .expect("the model exists");
    let checked = bgc::check(&source);
    assert!(
        checked.diagnostics.is_empty(),
        "diagnostics: {:#?}",
        checked.diagnostics
    );
    checked
}

/// (bond, tail, head, the node that receives the effort) from Fig. 10.
const FIG10: &[(&str, &str, &str, &str)] = &[
    ("1", "SF1", "P", "SF1"), // source of flow
    ("2", "P", "R2", "R2"),   // DCV restriction: effort in, flow out
    ("3", "P", "C3", "P"),    // inlet cavity: integral, state P
    ("4", "P", "Rx", "Rx"),   // piston restriction port 11: effort in
    ("6", "P", "Q1", "Q1"),
    ("7", "Q1", "P1", "Q1"),
    ("8", "P", "T8", "T8"),
    ("9", "T8", "xdot", "xdot"),
    ("12", "xdot", "Rx", "xdot"),   // jet force: effort out
    ("13", "Q1", "R13", "R13"),     // damping orifice 1: effort in
    ("14", "xdot", "C14", "xdot"),  // piston spring: integral
    ("15", "xdot", "R15", "xdot"),  // seat: flow in, effort out
    ("17", "xdot", "R17", "xdot"),  // viscous damping: flow in, effort out
    ("18", "xdot", "SE18", "xdot"), // spring precompression: source of effort
    ("19", "xdot", "R19", "xdot"),  // Coulomb friction: flow in, effort out
    ("20", "xdot", "Ix", "Ix"),     // piston mass: integral
    ("21", "xdot", "T21", "xdot"),
    ("22", "T21", "P1", "T21"),
    ("23", "P1", "C23", "P1"), // first cavity: integral, state P1
    ("25", "P1", "Q2", "Q2"),
    ("26", "Q2", "R26", "R26"), // damping orifice 2: effort in
    ("27", "Q2", "P2", "Q2"),
    ("29", "P2", "C29", "P2"), // second cavity: integral, state P2
    ("30", "P2", "T30", "T30"),
    ("31", "T30", "ydot", "ydot"),
    ("32", "P2", "Ry", "Ry"),       // poppet restriction port 33: effort in
    ("35", "ydot", "C35", "ydot"),  // poppet spring: integral
    ("37", "ydot", "R37", "ydot"),  // poppet damping: flow in, effort out
    ("38", "ydot", "Iy", "Iy"),     // poppet mass: integral
    ("40", "ydot", "SE40", "ydot"), // spring presetting: source of effort
    ("41", "ydot", "Ry", "ydot"),   // poppet jet force: effort out
];

#[test]
fn bonds_and_causality_are_those_of_fig10() {
    let checked = checked();
    let graph = checked.graph.as_ref().unwrap();
    let causality = checked.causality.as_ref().unwrap();
    for &(name, tail, head, receiver) in FIG10 {
        let bond = graph
            .bond_by_name(name)
            .unwrap_or_else(|| panic!("bond {name} is missing"));
        let (t, h) = graph.ends(bond);
        assert_eq!(&*graph[t].name, tail, "tail of bond {name}");
        assert_eq!(&*graph[h].name, head, "head of bond {name}");
        let stroke = causality.strokes[bond.index()].expect("every bond has a stroke");
        let actual = match stroke {
            StrokeEnd::Tail => &*graph[t].name,
            StrokeEnd::Head => &*graph[h].name,
        };
        assert_eq!(
            actual, receiver,
            "the effort of bond {name} goes into {receiver}"
        );
    }
    // The paper's numbers that Fig. 10 does not use stay unused.
    for unused in [
        "5", "10", "11", "16", "24", "28", "33", "34", "36", "39", "42",
    ] {
        assert!(
            graph.bond_by_name(unused).is_none(),
            "bond {unused} should not exist"
        );
    }
    // Only the added poppet seat (D4) is beyond Fig. 10.
    assert_eq!(graph.bond_count(), FIG10.len() + 1);
}

#[test]
fn seven_states_in_integral_causality() {
    let checked = checked();
    let graph = checked.graph.as_ref().unwrap();
    let causality = checked.causality.as_ref().unwrap();
    let states: Vec<(String, PortVariable)> = causality
        .storage
        .iter()
        .map(|s| {
            assert!(
                s.integral,
                "{} is in integral causality",
                graph[s.node].name
            );
            (graph[s.node].name.to_string(), s.state.unwrap())
        })
        .collect();
    use PortVariable::*;
    let expected = [
        ("C3", Effort),        // P, rate form (1)
        ("C14", Displacement), // x
        ("Ix", Flow),          // dx/dt, rate form
        ("C23", Effort),       // P1 (14)
        ("C29", Effort),       // P2 (16)
        ("C35", Displacement), // y
        ("Iy", Flow),          // dy/dt
    ];
    assert_eq!(states.len(), expected.len());
    for (name, var) in expected {
        assert!(
            states.contains(&(name.to_string(), var)),
            "state {name}.{}",
            var.letter()
        );
    }
    assert!(causality.loops.is_empty(), "no algebraic loop in Fig. 10");
}

#[test]
fn junction_structure_is_that_of_fig10() {
    let checked = checked();
    let graph = checked.graph.as_ref().unwrap();
    // (junction, inward bonds, outward bonds) from FIG10.md.
    let junctions: &[(&str, &[&str], &[&str])] = &[
        ("P", &["1"], &["2", "3", "4", "6", "8"]),
        ("Q1", &["6"], &["13", "7"]),
        (
            "xdot",
            &["9"],
            &["12", "14", "15", "17", "18", "19", "20", "21"],
        ),
        ("P1", &["7", "22"], &["23", "25"]),
        ("Q2", &["25"], &["26", "27"]),
        ("P2", &["27"], &["29", "30", "32"]),
        ("ydot", &["31"], &["35", "37", "38", "40", "41", "seat_y"]),
    ];
    for &(name, inward, outward) in junctions {
        let node = graph.node_by_name(name).unwrap();
        let mut ins: Vec<String> = Vec::new();
        let mut outs: Vec<String> = Vec::new();
        for bond in graph.bonds_at(node) {
            let bond_name = graph[bond].name.to_string();
            if graph.is_inward(node, bond) {
                ins.push(bond_name);
            } else {
                outs.push(bond_name);
            }
        }
        let mut want_in: Vec<String> = inward.iter().map(|s| s.to_string()).collect();
        let mut want_out: Vec<String> = outward.iter().map(|s| s.to_string()).collect();
        for list in [&mut ins, &mut outs, &mut want_in, &mut want_out] {
            list.sort();
        }
        assert_eq!(ins, want_in, "inward bonds of {name}");
        assert_eq!(outs, want_out, "outward bonds of {name}");
    }
}
