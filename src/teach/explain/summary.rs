//! The end of an explanation: every bond's stroke, the states (and the
//! storage elements in derivative causality) and the loops left.

use super::{list, Teller};
use crate::graph::NodeIndex;
use crate::syntax::ast::StrokeEnd;

impl Teller<'_> {
    pub(super) fn strokes(&self) -> Vec<String> {
        self.graph
            .bonds()
            .map(|b| {
                let (tail, head) = self.graph.ends(b);
                let arrow = match self.causality.strokes[b.index()] {
                    Some(StrokeEnd::Tail) => "|->",
                    Some(StrokeEnd::Head) => "->|",
                    None => "->",
                };
                let label = |n: NodeIndex| self.graph.port_label(n, self.graph.port_of(n, b));
                format!(
                    "bond {}: {} {arrow} {}",
                    self.bond(b),
                    label(tail),
                    label(head)
                )
            })
            .collect()
    }

    pub(super) fn summary(&self) -> Vec<String> {
        let mut out = self.states_lines();
        let derivative: Vec<String> = self
            .causality
            .storage
            .iter()
            .filter(|s| !s.integral)
            .map(|s| self.graph.port_label(s.node, s.port))
            .collect();
        if !derivative.is_empty() {
            out.push(format!(
                "Derivative causality: {} (no state of its own: it follows the other storage elements)",
                list(&derivative)
            ));
        }
        if self.causality.loops.is_empty() {
            out.push("Algebraic loops: none".to_string());
        } else {
            out.push(format!("Algebraic loops: {}", self.causality.loops.len()));
            for found in &self.causality.loops {
                out.push(format!(
                    "  {} (through {})",
                    self.bonds(&found.bonds),
                    self.names(&found.elements)
                ));
            }
        }
        let inverted: Vec<String> = self
            .causality
            .inverted
            .iter()
            .map(|l| {
                format!(
                    "{} (solved for {} {})",
                    self.graph.port_label(l.node, l.port),
                    l.solve_for.letter(),
                    match l.inverse {
                        crate::causality::Inverse::Symbolic(_) => "in closed form",
                        crate::causality::Inverse::Newton => "by Newton iteration",
                    }
                )
            })
            .collect();
        if !inverted.is_empty() {
            out.push(format!(
                "Laws used in the other causal form: {}",
                list(&inverted)
            ));
        }
        let undone = self
            .causality
            .steps
            .iter()
            .filter(|s| s.undone.is_some())
            .count();
        if undone > 0 {
            out.push(format!(
                "Choices undone: {undone} (the procedure's first choice led to a conflict or to a costlier assignment)"
            ));
        }
        let conflicts = self.causality.steps.iter().filter(|s| s.conflict).count();
        if conflicts > 0 {
            out.push(format!(
                "Conflicts: {conflicts} (the diagnostics say how to fix them)"
            ));
        }
        out
    }

    /// The summary's lines of the states: how many, and each with its
    /// element and bond.
    fn states_lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        let states: Vec<String> = self
            .causality
            .storage
            .iter()
            .filter_map(|s| {
                let var = s.state?;
                let bond = self.graph.element(s.node)?.ports[s.port].bond?;
                Some(format!(
                    "{}.{} ({}, bond {})",
                    self.graph.port_label(s.node, s.port),
                    var.letter(),
                    self.desc(s.node),
                    self.bond(bond)
                ))
            })
            .collect();
        let n = states.len();
        out.push(format!(
            "States: {n} ({} in integral causality){}",
            if n == 1 {
                "one storage port"
            } else {
                "storage ports"
            },
            if n == 0 { "" } else { ":" }
        ));
        for s in states {
            out.push(format!("  {s}"));
        }
        out
    }
}
