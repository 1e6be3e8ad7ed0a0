//! The units a model writes, by dimension: how a dimension is shown in a
//! message, in the model's own units and then in SI base form.

use crate::graph::BondGraph;
use crate::units::{quantity, si_name, Dim};
use std::collections::HashMap;

/// The units a model writes, by dimension: the names its author uses.
#[derive(Debug, Clone, Default)]
pub struct UnitBook {
    names: HashMap<Dim, String>,
    /// The first scaled unit (`mm`, `bar`) the model writes for a dimension.
    pub scaled: HashMap<Dim, String>,
    /// Whether the model writes a unit on a parameter, a signal or a bond
    /// (units on outputs alone only choose how they are shown).
    pub any: bool,
}

impl UnitBook {
    /// The coherent units of a model (those whose values are SI, `Pa`,
    /// `N s/m`), first written first.
    pub fn of(graph: &BondGraph) -> UnitBook {
        let mut book = UnitBook::default();
        let written = graph
            .params
            .iter()
            .map(|p| &p.unit)
            .chain(graph.signals.iter().map(|s| &s.unit))
            .flatten()
            .map(|w| &w.unit);
        let bonds: Vec<&crate::units::Unit> = graph
            .bonds()
            .filter_map(|b| graph[b].units.as_ref())
            .flat_map(|u| [&u.effort.unit, &u.flow.unit])
            .collect();
        let outputs = graph
            .outputs
            .iter()
            .filter_map(|o| o.unit.as_ref())
            .map(|w| &w.unit);
        book.any = written.clone().next().is_some() || !bonds.is_empty();
        let n_values = written.clone().count() + bonds.len();
        for (i, unit) in written.chain(bonds).chain(outputs).enumerate() {
            if unit.dim.is_none() {
                continue;
            }
            // An output's unit only shows a value: it says nothing of the
            // units the model's numbers are in.
            let names = match unit.is_coherent() {
                true => &mut book.names,
                false if i < n_values => &mut book.scaled,
                false => continue,
            };
            names.entry(unit.dim).or_insert_with(|| unit.text.clone());
        }
        book
    }

    /// The name of a dimension: the model's unit, or the named SI unit, or
    /// the SI base form, followed by the base form when it differs.
    pub fn show(&self, dim: &Dim) -> String {
        if dim.is_none() {
            return "dimensionless".to_string();
        }
        let base = dim.to_string();
        let name = self
            .names
            .get(dim)
            .map(String::as_str)
            .or_else(|| si_name(dim));
        match name {
            Some(n) if n != base => format!("{n} ({base})"),
            _ => base,
        }
    }

    /// What a dimension is, for a sentence: `length`, `pressure`, or
    /// `values in m^2/s`.
    pub fn what(&self, dim: &Dim) -> String {
        match quantity(dim, None) {
            Some(q) => q.to_string(),
            None => format!("values in {}", self.unit_text(dim)),
        }
    }

    /// The model's own name for a dimension, or its SI name, for examples
    /// in help lines (`[mm]`-style suggestions use this unit).
    pub fn unit_text(&self, dim: &Dim) -> String {
        if dim.is_none() {
            return "1".to_string();
        }
        self.names
            .get(dim)
            .cloned()
            .or_else(|| si_name(dim).map(str::to_string))
            .unwrap_or_else(|| dim.to_string())
    }
}
