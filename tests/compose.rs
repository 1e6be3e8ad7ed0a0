//! A model composed of submodels is the model written flat: for pairs of
//! models, one composed (submodels, arrays, the standard library) and one
//! written out by hand, the same bonds between the same nodes with the same
//! causal strokes, the same states in the same order, the same right-hand
//! side at random states and the same simulated rows, bit for bit. Names
//! are compared after a renaming (the composed model's paths, `inlet.C3`,
//! to the flat model's names, `C3`).

#[path = "../benches/common/mod.rs"]
mod common;

use bgc::runtime::solver::OdeSystem;
use bgc::sim::run;
use bgc::syntax::ast::StrokeEnd;

/// What must be equal: bonds (name, tail, head, stroke end's node),
/// states and outputs, by name after renaming, in order.
#[derive(Debug, PartialEq)]
struct Description {
    bonds: Vec<String>,
    states: Vec<String>,
    outputs: Vec<String>,
}

fn derive(source: &str) -> bgc::Derived {
    let derived = bgc::derive(source);
    assert!(
        derived.checked.diagnostics.is_empty(),
        "{:#?}",
        derived.checked.diagnostics
    );
    derived
}

fn describe(derived: &bgc::Derived, rename: &dyn Fn(&str) -> String) -> Description {
    let graph = derived.checked.graph.as_ref().expect("a graph");
    let causality = derived.checked.causality.as_ref().expect("causality");
    let eqs = derived.equations.as_ref().expect("equations");
    let mut bonds: Vec<String> = graph
        .bonds()
        .map(|b| {
            let (tail, head) = graph.ends(b);
            let stroke = match causality.strokes[b.index()] {
                Some(StrokeEnd::Tail) => rename(&graph[tail].name),
                Some(StrokeEnd::Head) => rename(&graph[head].name),
                None => "none".to_string(),
            };
            format!(
                "{}: {} -> {} (effort into {stroke})",
                rename(&graph[b].name),
                rename(&graph[tail].name),
                rename(&graph[head].name)
            )
        })
        .collect();
    bonds.sort();
    Description {
        bonds,
        states: eqs.states.iter().map(|s| rename(&s.name)).collect(),
        outputs: eqs.outputs.iter().map(|o| o.name.clone()).collect(),
    }
}

/// Asserts that the two models are the same model (see the module's
/// documentation); `rename` maps the composed model's names to the flat's.
fn same_model(flat: &str, composed: &str, rename: &dyn Fn(&str) -> String) {
    let flat = derive(flat);
    let composed = derive(composed);
    assert_eq!(
        describe(&composed, rename),
        describe(&flat, &|n| n.to_string())
    );
    // The right-hand sides, at the initial state and at random states.
    let (fe, ce) = (
        flat.equations.as_ref().unwrap(),
        composed.equations.as_ref().unwrap(),
    );
    let fp = run::plan(fe, &run::Overrides::default()).expect("a plan");
    let cp = run::plan(ce, &run::Overrides::default()).expect("a plan");
    let mut fm = fe.compile(&fp.params).expect("compiles");
    let mut cm = ce.compile(&cp.params).expect("compiles");
    assert_eq!(fm.x0, cm.x0, "initial states");
    let n = fm.x0.len();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for k in 0..20 {
        let x: Vec<f64> = if k == 0 {
            fm.x0.clone()
        } else {
            (0..n)
                .map(|i| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                    fm.x0[i] * (1.0 + 0.2 * (u - 0.5)) + 1e-3 * (u - 0.5)
                })
                .collect()
        };
        let t = 0.01 * k as f64;
        let (fmodes, cmodes) = (fm.true_modes(t, &x), cm.true_modes(t, &x));
        let (mut fdx, mut cdx) = (vec![0.0; n], vec![0.0; n]);
        fm.rhs(t, &x, &fmodes, &mut fdx);
        cm.rhs(t, &x, &cmodes, &mut cdx);
        assert_eq!(
            fdx.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            cdx.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "the right-hand sides at t = {t}, x = {x:?}"
        );
    }
    // The simulations, row by row.
    let rows = |eqs: &bgc::equations::Equations, plan: &run::Plan| {
        let mut rows: Vec<Vec<u64>> = Vec::new();
        let (_, outcome) = run::simulate(eqs, plan, &mut |t, v| {
            rows.push(
                std::iter::once(t)
                    .chain(v.iter().copied())
                    .map(f64::to_bits)
                    .collect(),
            );
            Ok(())
        });
        assert!(outcome.is_ok(), "the simulation runs");
        rows
    };
    let (fr, cr) = (rows(fe, &fp), rows(ce, &cp));
    assert_eq!(fr.len(), cr.len(), "rows");
    for (i, (a, b)) in fr.iter().zip(&cr).enumerate() {
        assert_eq!(a, b, "row {i}");
    }
}

/// `inlet.C3` -> `C3`: the name without its instance.
fn strip_instance(name: &str) -> String {
    name.split_once('.')
        .map_or(name, |(_, rest)| rest)
        .to_string()
}

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).expect("the file")
}

#[test]
fn relief_valve_composed_is_the_flat_valve() {
    same_model(
        &read("models/relief_valve.bg"),
        &read("models/relief_valve_composed.bg"),
        &strip_instance,
    );
}

#[test]
fn chain_of_cells_is_the_generated_chain() {
    let n = 20;
    // cell[3].mass -> mass3, link[3] -> b3, end -> b20.
    let rename = move |name: &str| -> String {
        if let Some(rest) = name.strip_prefix("link[") {
            return format!("b{}", rest.trim_end_matches(']'));
        }
        if name == "end" {
            return format!("b{n}");
        }
        match name.strip_prefix("cell[").and_then(|r| r.split_once("].")) {
            Some((i, rest)) => {
                let (first, more) = rest.split_once('.').map_or((rest, ""), |(a, b)| (a, b));
                if more.is_empty() {
                    format!("{first}{i}")
                } else {
                    format!("{first}{i}.{more}")
                }
            }
            None => name.to_string(),
        }
    };
    same_model(&common::chain(n), &common::composed_chain(n), &rename);
}

#[test]
fn mass_spring_damper_of_library_parts() {
    let composed = "model mass_spring_damper \"Mass-spring-damper released from x = 1 at rest\"
import std.mechanics
param m = 1 [kg] \"mass\"
param k = 4 [N/m] \"spring stiffness\"
param b = 0.4 [N s/m] \"damping coefficient\"
param x0 = 1 [m] \"initial displacement\"
1 v \"common velocity of mass, spring and damper\"
Mass mass(m = m)
Spring spring(k = k, x0 = x0)
Damper damper(c = b)
bond 1: v -> mass.p
bond 2: v -> spring.p
bond 3: v -> damper.p
output x = spring.x [m] \"displacement\"
output v = mass.v [m/s] \"velocity\"
sim { t_end = 20; dt = 0.01; rtol = 1e-8; atol = 1e-10; solver = auto }
";
    // mass.body -> mass: the library part's element, named after the instance.
    let rename = |name: &str| -> String {
        name.replace("mass.body", "mass")
            .replace("spring.spring", "spring")
            .replace("damper.damper", "damper")
    };
    same_model(&read("models/mass_spring_damper.bg"), composed, &rename);
}

/// An `init` in the model of a state inside a part replaces the part's own
/// `init` of it (the part's default start): `init spring.spring.q = 1` is
/// the model with `Spring spring(x0 = 1)`, in either order of the two
/// statements. Two `init`s of one state in the model stay `E0019`.
#[test]
fn a_model_init_replaces_a_parts_default_start() {
    let body = |spring: &str, init: &str| {
        format!(
            "model msd
import std.mechanics
1 v
{init}Mass mass(m = 1)
Spring spring(k = 4{spring})
Damper damper(c = 0.4)
bond 1: v -> mass.p
bond 2: v -> spring.p
bond 3: v -> damper.p
output x = spring.x [m]
"
        )
    };
    let given = body(", x0 = 1", "");
    let same = |name: &str| name.to_string();
    same_model(&given, &body("", "init spring.spring.q = 1\n"), &same);
    let after = format!("{}init spring.spring.q = 1\n", body("", ""));
    same_model(&given, &after, &same);
    let twice = format!("{after}init spring.spring.q = 2\n");
    let err = bgc::Model::from_source(&twice).expect_err("initialised twice");
    assert!(err.to_string().contains("E0019"), "{err}");
}

#[test]
fn rlc_circuit_of_library_parts() {
    let flat = "model rlc
param V = 1 [V]
1 loop
MSe battery = V
R resistor = 1
I inductor = 0.5
C capacitor = 0.2
bond 1: battery -> loop
bond 2: loop -> resistor
bond 3: loop -> inductor
bond 4: loop -> capacitor
init capacitor.e = 0.1
init inductor.f = 0
output v = capacitor.e [V]
output i = inductor.f [A]
sim { t_end = 10; dt = 0.01; rtol = 1e-8; atol = 1e-10 }
";
    let composed = "model rlc
import std.electrical
param V = 1 [V]
1 loop
VoltageSource battery(V = V)
Resistor resistor(R = 1)
Inductor inductor(L = 0.5)
Capacitor capacitor(C = 0.2, v0 = 0.1)
bond 1: battery.p -> loop
bond 2: loop -> resistor.p
bond 3: loop -> inductor.p
bond 4: loop -> capacitor.p
output v = capacitor.v [V]
output i = inductor.i [A]
sim { t_end = 10; dt = 0.01; rtol = 1e-8; atol = 1e-10 }
";
    let rename = |name: &str| -> String {
        name.replace("battery.source", "battery")
            .replace("resistor.resistor", "resistor")
            .replace("inductor.inductor", "inductor")
            .replace("capacitor.capacitor", "capacitor")
    };
    same_model(flat, composed, &rename);
}

#[test]
fn nested_instances_and_a_port_through_two_levels() {
    // An oscillator whose spring is a submodel inside the oscillator's:
    // bond 1 reaches the spring's element through two ports.
    let flat = "model nested
Se F = 1
1 v
I mass = 2
C c = 1/300
R r = 0.5
bond 1: F -> v
bond 2: v -> mass
bond 3: v -> c
bond 4: v -> r
output x = c.q [m]
sim { t_end = 5; dt = 0.01 }
";
    let composed = "model nested
submodel Spring(a) {
    param k [N/m]
    C c = 1/k
    bond 1: a -> c
    let x = c.q [m]
}
submodel Oscillator(drive, spring_side) {
    param m [kg]
    param k [N/m]
    1 v
    I mass = m
    bond 1: drive -> v
    bond 2: v -> mass
    bond 3: v -> spring.a
    bond 4: v -> spring_side
    let x = spring.x
    # After the bonds: a flat bond takes the place of its first piece met in
    # expanding, so the bonds at `v` keep the order written here.
    Spring spring(k = k)
}
submodel Damper(a) {
    R r = 0.5
    bond 1: a -> r
}
Se F = 1
Oscillator osc(m = 2, k = 300)
Damper d
bond 1: F -> osc.drive
bond 4: osc.spring_side -> d.a
output x = osc.x [m]
sim { t_end = 5; dt = 0.01 }
";
    let rename = |name: &str| -> String {
        match name {
            "osc.v" => "v".into(),
            "osc.mass" => "mass".into(),
            "osc.spring.c" => "c".into(),
            "d.r" => "r".into(),
            "osc.2" => "2".into(),
            "osc.3" => "3".into(),
            "osc.spring.c.q" => "c.q".into(),
            "osc.mass.p" => "mass.p".into(),
            other => other.to_string(),
        }
    };
    same_model(flat, composed, &rename);
}
