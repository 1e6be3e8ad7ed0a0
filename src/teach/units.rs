//! The units of a derivation's symbols, for `bgc equations --units`: the
//! dimension of every state, bond variable and parameter, as the dimension
//! check found it, in the model's own units and in SI base form.
//!
//! Every value of the derivation is SI; a parameter written in a scaled
//! unit (`[mm]`) says so beside its SI dimension. [`units`] only reads the
//! graph, the dimensions and the equations.

use super::derivation::state_symbols;
use super::names;
use crate::dimensions::{Dimensions, Found, UnitBook};
use crate::equations::Equations;
use crate::graph::BondGraph;
use std::fmt::Write;

/// One symbol and its unit, as shown.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitRow {
    /// The symbol as text: `q_C3`, or `e1, f1` for a bond.
    pub symbol: String,
    /// The unit as shown (`Pa`), or why none is known.
    pub unit: String,
}

/// The units of a model's symbols.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    /// False when the model writes no unit and was not checked.
    pub checked: bool,
    /// One row per state, in the state order.
    pub states: Vec<UnitRow>,
    /// One row per bond: `e1, f1` and the two units.
    pub bonds: Vec<UnitRow>,
    /// One row per parameter, in declaration order.
    pub params: Vec<UnitRow>,
}

/// The units of the states, bonds and parameters of a checked model.
pub fn units(graph: &BondGraph, dimensions: &Dimensions, equations: &Equations) -> Units {
    let book = UnitBook::of(graph);
    let show = |found: Option<Found>| match found {
        Some(f) if f.determined => book.show(&f.dim),
        _ => "dimensionless (nothing fixes it)".to_string(),
    };
    let nodes: std::collections::HashMap<&str, _> =
        graph.nodes().map(|n| (&*graph[n].name, n)).collect();
    let states = state_symbols(graph, equations)
        .into_iter()
        .zip(&equations.states)
        .map(|(symbol, s)| {
            let found = nodes
                .get(&*s.element)
                .and_then(|&n| dimensions.of_port(graph, n, s.port, s.var));
            UnitRow {
                symbol: symbol.text,
                unit: show(found),
            }
        })
        .collect();
    let bonds = graph
        .bonds()
        .map(|b| {
            let name = &graph[b].name;
            let (e, f) = dimensions.bond(b).unzip();
            let pseudo = dimensions.pseudo.get(b.index()).copied().unwrap_or(false);
            UnitRow {
                symbol: format!(
                    "{}, {}",
                    names::bond_var(name, true).text,
                    names::bond_var(name, false).text
                ),
                unit: format!(
                    "{}; {}{}",
                    show(e),
                    show(f),
                    if pseudo { " (pseudo bond graph)" } else { "" }
                ),
            }
        })
        .collect();
    let params = graph
        .params
        .iter()
        .zip(&dimensions.params)
        .map(|(p, found)| {
            let mut unit = show(Some(*found));
            if let Some(w) = p.unit.as_ref().filter(|w| !w.unit.is_coherent()) {
                let _ = write!(unit, ", written in {}", w.unit.text);
            }
            UnitRow {
                symbol: p.name.clone(),
                unit,
            }
        })
        .collect();
    Units {
        checked: dimensions.params.iter().any(|f| f.determined)
            || dimensions
                .bonds()
                .any(|(e, f)| e.determined || f.determined),
        states,
        bonds,
        params,
    }
}

/// The units as the last section of `bgc equations`.
pub fn text(u: &Units) -> String {
    let mut out = String::from("\n(e) Units (every value of the equations is SI)\n");
    if !u.checked {
        out.push_str("  the model writes no units: its values are taken as SI and not checked\n");
        return out;
    }
    let width = u
        .states
        .iter()
        .chain(&u.bonds)
        .chain(&u.params)
        .map(|r| r.symbol.chars().count())
        .max()
        .unwrap_or(0);
    for (title, rows) in [
        ("states", &u.states),
        ("bonds (effort; flow)", &u.bonds),
        ("parameters", &u.params),
    ] {
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(out, "  {title}");
        for r in rows {
            let _ = writeln!(out, "    {:width$}  {}", r.symbol, r.unit);
        }
    }
    out
}
