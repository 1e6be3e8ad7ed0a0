//! The model half of the emitted file: the layout constants, `Params`
//! (the model's values as defaults), `Values` (every parameter resolved),
//! and `Model` with its constructor (its evaluation functions are in
//! `functions.rs`).
//!
//! Parameters: `Params` has one field per parameter. A parameter whose
//! value is a plain constant is an `f64` (default: the model's value); a
//! derived one (its expression uses other parameters) is an `Option<f64>`,
//! `None` meaning "computed from its expression", `Some(v)` overriding it
//! as `bgc sim --set` does. `Model::new(params)` resolves them in
//! dependency order ([`crate::equations::Definitions::param_order`]), then
//! computes every constant node of the tapes (the interpreter's parameter
//! fold) into the table `c`, the initial state and the time events, so a
//! changed field changes every quantity that depends on it.
//!
//! Its parts: this file the [`Layout`] every part reads; `constants.rs`
//! the layout constants, name lists, tables and index modules;
//! `params.rs` `Params`, `Values` and their resolution; `constructor.rs`
//! the `Model` struct, `Model::new` and its accessors.

mod constants;
mod constructor;
mod params;

use std::fmt::Write as _;

use crate::equations::ir::{NodeId, Op};
use crate::equations::tape::Tape;
use crate::equations::{Definitions, Equations};

use super::tape::Constants;
use super::writer::{literal, string, Namer};
use super::Input;

pub use constants::emit_layout;
pub use constructor::{emit_constructor, emit_model_struct};
pub use params::emit_params;

/// What the model half needs, computed once.
pub struct Layout<'a> {
    pub input: &'a Input<'a>,
    /// Rust field names of the parameters, by parameter index.
    pub fields: Vec<String>,
    /// Whether parameter `i` is derived from others.
    pub derived: Vec<bool>,
    pub consts: Constants,
    /// The constant nodes stored in `c`, in arena order (`c[k]` is `stored[k]`).
    pub stored: Vec<NodeId>,
    pub rhs: Tape,
    pub jac: Tape,
    pub switches: Tape,
    pub outputs: Tape,
    /// The outputs in frozen modes (`outputs_in`), when the model has
    /// switching functions and outputs.
    pub outputs_frozen: Option<Tape>,
    pub bonds: Tape,
    /// The `stop when` conditions.
    pub stops: Tape,
    /// Whether any tape solves an algebraic loop.
    pub has_loops: bool,
}

impl<'a> Layout<'a> {
    /// Compiles the tapes and assigns every constant node its text.
    pub fn new(input: &'a Input<'a>) -> Layout<'a> {
        let eq = input.equations;
        let params = &eq.definitions.params;
        let mut namer = Namer::new();
        let fields: Vec<String> = params.iter().map(|p| namer.field(&p.name)).collect();
        let derived: Vec<bool> = params.iter().map(|p| p.is_derived()).collect();
        // The instruction lists do not depend on the parameter values (only
        // the folded registers do, and those are emitted as `c`).
        let dummy = vec![0.0; params.len()];
        let jac_roots: Vec<NodeId> = eq.jacobian.entries.iter().map(|e| e.value).collect();
        let switch_roots: Vec<NodeId> = eq.ir.switches.iter().map(|s| s.g).collect();
        let output_roots: Vec<NodeId> = eq.outputs.iter().map(|o| o.value).collect();
        let bond_roots: Vec<NodeId> = eq.bonds.iter().flat_map(|b| [b.effort, b.flow]).collect();
        let rhs = Tape::compile(eq, &dummy, &eq.derivatives, true);
        let jac = Tape::compile(eq, &dummy, &jac_roots, true);
        let switches = Tape::compile(eq, &dummy, &switch_roots, false);
        let outputs = Tape::compile(eq, &dummy, &output_roots, false);
        let outputs_frozen = (!eq.ir.switches.is_empty() && !output_roots.is_empty())
            .then(|| Tape::compile(eq, &dummy, &output_roots, true));
        let bonds = Tape::compile(eq, &dummy, &bond_roots, false);
        let stop_roots: Vec<NodeId> = eq.stops.iter().map(|s| s.condition).collect();
        let stops = Tape::compile(eq, &dummy, &stop_roots, false);
        // Every constant node some tape, the initial state or a time event reads.
        let mut roots: Vec<NodeId> = eq.init.clone();
        roots.extend(eq.scales.iter().flatten().map(|d| d.value));
        roots.extend(eq.time_event_switches().iter().filter_map(|(_, c)| *c));
        roots.extend(eq.time_tables.iter().filter_map(|tt| tt.shift.node()));
        roots.extend(eq.periodic.iter().map(|p| p.rate));
        for tape in [&rhs, &jac, &switches, &outputs, &bonds, &stops] {
            for &id in tape.node_of_reg.iter().skip(1) {
                if eq.ir.node(id).flags.constant {
                    roots.push(id);
                }
            }
        }
        let needed = eq.ir.needed(roots);
        let mut text = vec![None; eq.ir.len()];
        let mut stored = Vec::new();
        for (i, node) in eq.ir.nodes.iter().enumerate() {
            if !needed[i] || !node.flags.constant {
                continue;
            }
            text[i] = Some(match node.op {
                Op::Const(v) => literal(v.get()),
                Op::Param(p) => format!("p.{}", fields[p as usize]),
                _ => {
                    stored.push(NodeId(i as u32));
                    format!("c[{}]", stored.len() - 1)
                }
            });
        }
        let has_loops = [&rhs, &jac, &switches, &outputs, &bonds, &stops]
            .iter()
            .any(|t| !t.loops.is_empty());
        Layout {
            input,
            fields,
            derived,
            consts: Constants { text },
            stored,
            rhs,
            jac,
            switches,
            outputs,
            outputs_frozen,
            bonds,
            stops,
            has_loops,
        }
    }

    /// The model's parameters and settings.
    pub fn defs(&self) -> &Definitions {
        &self.input.equations.definitions
    }

    pub fn eq(&self) -> &Equations {
        self.input.equations
    }

    /// The source text of a span, on one line.
    fn text(&self, span: crate::syntax::Span) -> String {
        let s = self.input.sources.text(span);
        s.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// The tapes with the model fields that keep their loop unknowns.
    pub fn tapes(&self) -> [(&Tape, &'static str); 6] {
        [
            (&self.rhs, "guess_rhs"),
            (&self.jac, "guess_jacobian"),
            (&self.switches, "guess_switches"),
            (&self.outputs, "guess_outputs"),
            (&self.bonds, "guess_bonds"),
            (&self.stops, "guess_stops"),
        ]
    }

    /// Where a state comes from: `the q of the C `C3` (bond 3)`.
    fn state_origin(&self, i: usize) -> String {
        let s = &self.eq().states[i];
        let mut text = format!(
            "`{}`: the {} of the {} `{}` on bond {}",
            s.name,
            var_word(s.var),
            s.kind.keyword(),
            s.element,
            s.bond
        );
        if let Some(d) = &s.description {
            let _ = write!(text, " ({})", doc_text(d));
        }
        text
    }
}

/// The name of a port variable in a sentence.
fn var_word(v: crate::syntax::ast::PortVariable) -> &'static str {
    use crate::syntax::ast::PortVariable::*;
    match v {
        Effort => "effort e (rate form)",
        Flow => "flow f (rate form)",
        Displacement => "displacement q",
        Momentum => "momentum p",
    }
}

/// User text for a doc comment: brackets escaped (units such as `[Pa]`
/// are not links).
pub fn doc_text(s: &str) -> String {
    s.replace('[', "\\[").replace(']', "\\]")
}

/// A list of string literals.
fn names<'s>(items: impl Iterator<Item = &'s str>) -> String {
    items.map(string).collect::<Vec<_>>().join(", ")
}
