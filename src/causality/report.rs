//! The diagnostics of the procedure: conflicts, derivative causality, and
//! the chains of steps behind a stroke.
//!
//! These run while [`super::scap`] replays the procedure without a valid
//! assignment (a conflict that no choice avoids), and for storage in
//! derivative causality; each names the bonds and the chain of steps that
//! forced them.

use super::invert::{Inverse, NotInvertible};
use super::problem::{FixedWhy, Need};
use super::scap::{junction_word, Scap};
use super::{told_chain, ChainLink, Rule};
use crate::diagnostics::{codes, Diagnostic};
use crate::graph::NodeKind;
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{ElementKind, JunctionKind};

impl Scap<'_, '_, '_> {
    /// Whether the chain behind `bond` starts at a stroke the procedure chose.
    fn chosen(&self, bond: EdgeIndex) -> bool {
        let Some(step) = self.placed_by[bond.index()] else {
            return false;
        };
        let first = &self.steps[self.steps[step].origin];
        match first.rule {
            Rule::Source | Rule::Propagation => false,
            Rule::FixedPort => self
                .p
                .ports
                .iter()
                .any(|p| p.node == first.node && matches!(p.need, Need::Written { .. })),
            Rule::IntegralStorage | Rule::FreeResistor | Rule::Arbitrary => true,
        }
    }

    /// Adds what the search tried, when a chosen stroke is part of the conflict.
    pub(super) fn tried_note(&self, d: Diagnostic, bonds: &[EdgeIndex]) -> Diagnostic {
        if !bonds.iter().any(|&b| self.chosen(b)) {
            return d;
        }
        d.with_note(if self.search_complete {
            "bgc tried the other causality of every storage element and law it could choose: none avoids this conflict"
        } else {
            "bgc could not try every other causality of the storage elements and laws here: the search stopped at its work limit"
        })
    }

    pub(super) fn origin_phrase(&self, bond: EdgeIndex) -> String {
        let graph = self.graph;
        let Some(step) = self.placed_by[bond.index()] else {
            return String::new();
        };
        let first = &self.steps[self.steps[step].origin];
        let origin = &graph[first.node].name;
        match first.rule {
            Rule::Source => format!("forced by the source `{origin}`"),
            Rule::FixedPort => format!("forced by the law of `{origin}`"),
            Rule::IntegralStorage => format!("forced by the integral causality of `{origin}`"),
            Rule::FreeResistor => format!("from the causality chosen for `{origin}`"),
            Rule::Arbitrary | Rule::Propagation => "chosen arbitrarily".to_string(),
        }
    }

    /// The chain of bonds and nodes that led to `bond`'s stroke, as text and labels.
    pub(super) fn chain_text(
        &self,
        bond: EdgeIndex,
    ) -> (String, Vec<(crate::syntax::Span, String)>) {
        let graph = self.graph;
        let Some(step) = self.placed_by[bond.index()] else {
            return (String::new(), Vec::new());
        };
        let mut parts = Vec::new();
        let mut labels = Vec::new();
        for (i, link) in told_chain(&self.steps, step).into_iter().enumerate() {
            let s = match link {
                ChainLink::Skipped(n) => {
                    parts.push(format!("... ({n} more steps)"));
                    continue;
                }
                ChainLink::Step(s) => s,
            };
            let data = &self.steps[s];
            if i > 0 {
                if let Some(t) = data.trigger {
                    parts.push(format!("bond {}", graph[t].name));
                }
            }
            let name = &graph[data.node].name;
            let number = data.depth + 1;
            if data.rule == Rule::Propagation {
                let what = match &graph[data.node].kind {
                    NodeKind::Junction(kind) => format!("{} `{name}`", junction_word(*kind)),
                    NodeKind::Element(e) => format!("{} `{name}`", e.kind.keyword()),
                };
                labels.push((
                    graph[data.node].name_span,
                    format!("{number}: the {what} passes it on"),
                ));
                parts.push(what);
            } else {
                labels.push((
                    graph[data.node].name_span,
                    format!("{number}: the chain starts at `{name}`"),
                ));
                parts.push(format!("`{name}`"));
            }
        }
        parts.push(format!("bond {}", graph[bond].name));
        (parts.join(" -> "), labels)
    }

    pub(super) fn fixed_conflict(
        &mut self,
        node: NodeIndex,
        port: usize,
        bond: EdgeIndex,
        receive: bool,
    ) {
        let graph = self.graph;
        self.mark_conflict(Some(bond));
        let element = graph.element(node).expect("an element");
        let name = graph.port_label(node, port);
        let placed_by = self.placed_by[bond.index()];
        // Forced directly by a junction: two parties impose the same variable there.
        if let Some(step) = placed_by {
            let data = &self.steps[step];
            // The junction may instead have made this bond the one that sets
            // its variable, because no other bond could: that is no clash of
            // two parties, and the chain below explains it.
            let forced_setter = |kind: &JunctionKind| {
                self.effort_in(data.node, bond) == Some(*kind == JunctionKind::Zero)
            };
            if let (Rule::Propagation, NodeKind::Junction(kind)) =
                (data.rule, &graph[data.node].kind)
            {
                if forced_setter(kind) {
                    return self.forced_against(node, port, bond, receive);
                }
                let junction = data.node;
                let variable = if *kind == JunctionKind::Zero {
                    "effort"
                } else {
                    "flow"
                };
                let first = data.trigger;
                let mut d = Diagnostic::error(
                    codes::JUNCTION_CONFLICT,
                    format!(
                        "causal conflict: two bonds impose {variable} on the {} `{}`",
                        junction_word(*kind),
                        graph[junction].name
                    ),
                )
                .with_primary(
                    graph[bond].arrow_span,
                    format!("`{name}` also imposes {variable} here"),
                );
                if let Some(first) = first {
                    let origin = self.origin_phrase(first);
                    d = d.with_secondary(
                        graph[first].arrow_span,
                        format!(
                            "{variable} already imposed by bond {} ({origin})",
                            graph[first].name
                        ),
                    );
                }
                d = d
                    .with_secondary(graph[junction].name_span, format!("the {} here", junction_word(*kind)))
                    .with_note(if *kind == JunctionKind::Zero {
                        "all bonds of a 0-junction share one effort, so exactly one of them may set it"
                    } else {
                        "all bonds of a 1-junction share one flow, so exactly one of them may set it"
                    });
                d = self
                    .fixed_note(d, node, port)
                    .with_help(match element.kind {
                        ElementKind::Se | ElementKind::MSe | ElementKind::Sf | ElementKind::MSf => {
                            "two ideal sources cannot drive one junction: remove one, or put a resistor between them"
                        }
                        _ => "change the law of one of them to the other causal form, or put a storage element or resistor in between",
                    });
                let mut involved = vec![bond];
                involved.extend(first);
                d = self.tried_note(d, &involved);
                self.reported.insert(junction);
                self.sink.push(d);
                return;
            }
        }
        self.forced_against(node, port, bond, receive);
    }

    /// A fixed-causality port whose stroke was forced the other way along a chain.
    fn forced_against(&mut self, node: NodeIndex, port: usize, bond: EdgeIndex, receive: bool) {
        let graph = self.graph;
        let element = graph.element(node).expect("an element");
        let name = graph.port_label(node, port);
        let (chain, labels) = self.chain_text(bond);
        let what = if element.kind.is_source() {
            format!("the source `{name}`")
        } else {
            format!("the port `{name}`, whose law fixes its causality,")
        };
        let wanted = if receive {
            "receive the effort"
        } else {
            "impose the effort"
        };
        let mut d = Diagnostic::error(
            codes::SOURCE_CONFLICT,
            format!("causal conflict: {what} is forced against its causality"),
        )
        .with_primary(
            graph[bond].arrow_span,
            format!("`{name}` must {wanted} on this bond"),
        );
        for (span, label) in labels {
            d = d.with_secondary(span, label);
        }
        if !chain.is_empty() {
            d = d.with_note(format!("the stroke was forced along {chain}"));
        }
        d = self.fixed_note(d, node, port);
        d = self.tried_note(d, &[bond]);
        d = d.with_help(if element.kind.is_source() {
            "a source's causality is fixed; check the source kind (Se or Sf) and what it drives"
        } else {
            "write the law in the other causal form (`e = g(f)` instead of `f = g(e)`, or the reverse), as a function that bgc can invert"
        });
        self.sink.push(d);
    }

    /// Adds why a port's causality is fixed, when a law or a zero resistance fixes it.
    fn fixed_note(&self, d: Diagnostic, node: NodeIndex, port: usize) -> Diagnostic {
        let name = self.graph.port_label(node, port);
        match self.fixed_why(node, port) {
            Some(FixedWhy::Law(reason)) => d.with_note(format!(
                "bgc cannot use the law of `{name}` in the other causal form: {}",
                reason.reason
            )),
            Some(FixedWhy::ZeroResistance) => d.with_note(format!(
                "`{name}` has zero resistance: its effort is zero whatever its flow, so it cannot take the effort"
            )),
            Some(FixedWhy::Source) | None => d,
        }
    }

    /// Why a port's causality is fixed, if it is.
    fn fixed_why(&self, node: NodeIndex, port: usize) -> Option<FixedWhy> {
        self.p
            .ports
            .iter()
            .find(|p| p.node == node && p.port == port)
            .and_then(|p| match &p.need {
                Need::Fixed { why, .. } => Some(why.clone()),
                _ => None,
            })
    }

    pub(super) fn junction_conflict(
        &mut self,
        node: NodeIndex,
        kind: JunctionKind,
        special: &[EdgeIndex],
    ) {
        if !self.reported.insert(node) {
            return;
        }
        let graph = self.graph;
        let name = &graph[node].name;
        let variable = if kind == JunctionKind::Zero {
            "effort"
        } else {
            "flow"
        };
        let mut d = if special.is_empty() {
            self.mark_conflict(graph.bonds_at(node).first().copied());
            Diagnostic::error(
                codes::JUNCTION_CONFLICT,
                format!(
                    "causal conflict: no bond sets the {variable} of the {} `{name}`",
                    junction_word(kind)
                ),
            )
            .with_primary(
                graph[node].name_span,
                format!("every bond here expects the junction to give it the {variable}"),
            )
            .with_note(format!(
                "exactly one bond of a {} sets its common {variable}",
                junction_word(kind)
            ))
        } else {
            self.mark_conflict(special.last().copied());
            let mut d = Diagnostic::error(
                codes::JUNCTION_CONFLICT,
                format!(
                    "causal conflict: two bonds impose {variable} on the {} `{name}`",
                    junction_word(kind)
                ),
            )
            .with_primary(
                graph[special[special.len() - 1]].arrow_span,
                format!(
                    "{variable} imposed again here ({})",
                    self.origin_phrase(special[special.len() - 1])
                ),
            );
            for &bond in &special[..special.len() - 1] {
                d = d.with_secondary(
                    graph[bond].arrow_span,
                    format!(
                        "{variable} already imposed here ({})",
                        self.origin_phrase(bond)
                    ),
                );
            }
            d.with_secondary(
                graph[node].name_span,
                format!("the {} here", junction_word(kind)),
            )
            .with_note(format!(
                "all bonds of a {} share one {variable}, so exactly one of them may set it",
                junction_word(kind)
            ))
        };
        d = d.with_help(if special.is_empty() {
            format!("attach what sets the {variable} here (a source or a storage element), or remove the junction if it is left over")
        } else {
            "put a storage element or a resistor between the parties, or change one source to the other kind".to_string()
        });
        let involved = if special.is_empty() {
            self.p.bonds_at[node.index()]
                .iter()
                .map(|&b| EdgeIndex::new(b as usize))
                .collect()
        } else {
            special.to_vec()
        };
        d = self.tried_note(d, &involved);
        self.sink.push(d);
    }

    pub(super) fn two_port_conflict(
        &mut self,
        node: NodeIndex,
        b1: EdgeIndex,
        b2: EdgeIndex,
        transformer: bool,
    ) {
        if !self.reported.insert(node) {
            return;
        }
        self.mark_conflict(Some(b2));
        let graph = self.graph;
        let element = graph.element(node).expect("an element");
        let name = &graph[node].name;
        let d = Diagnostic::error(
            codes::TWO_PORT_CONFLICT,
            format!("causal conflict at the {} `{name}`", element.kind.keyword()),
        )
        .with_primary(graph[b2].arrow_span, format!("bond {} ({})", graph[b2].name, self.origin_phrase(b2)))
        .with_secondary(graph[b1].arrow_span, format!("bond {} ({})", graph[b1].name, self.origin_phrase(b1)))
        .with_secondary(graph[node].name_span, "here")
        .with_note(if transformer {
            "a transformer passes effort through: one of its bonds brings the effort in, the other takes it out"
        } else {
            "a gyrator turns effort into flow: it receives the effort on both bonds or imposes it on both"
        })
        .with_help("the two sides are driven by incompatible elements: change one of them or add a storage element");
        let d = self.tried_note(d, &[b1, b2]);
        self.sink.push(d);
    }

    /// A storage port in derivative causality: a warning when its law can
    /// be used that way, else the error that it cannot.
    pub(super) fn derivative(
        &mut self,
        node: NodeIndex,
        port: usize,
        bond: EdgeIndex,
        law: Result<Option<Inverse>, NotInvertible>,
    ) {
        let graph = self.graph;
        let name = graph.port_label(node, port);
        let kind = graph.element(node).map_or("", |e| e.kind.keyword());
        let (chain, labels) = self.chain_text(bond);
        let mut d = match &law {
            Ok(_) => Diagnostic::warning(
                codes::DERIVATIVE_CAUSALITY,
                format!("the {kind} `{name}` is in derivative causality"),
            ),
            Err(_) => Diagnostic::error(
                codes::NONLINEAR_DERIVATIVE,
                format!("the nonlinear {kind} `{name}` is forced into derivative causality"),
            ),
        };
        d = d.with_primary(
            graph[node].name_span,
            "no state of its own: its energy variable follows the others",
        );
        d = d.with_secondary(
            graph[bond].arrow_span,
            format!("stroke {}", self.origin_phrase(bond)),
        );
        for (span, label) in labels {
            d = d.with_secondary(span, label);
        }
        if !chain.is_empty() {
            d = d.with_note(format!("the stroke was forced along {chain}"));
        }
        let energy = if kind == "I" { "p" } else { "q" };
        d = match law {
            Ok(inverse) => {
                if let Some(inverse) = inverse {
                    d = d.with_note(match inverse {
                        Inverse::Symbolic(_) => format!(
                            "its law is solved for its energy variable `{energy}` in closed form, and differentiated"
                        ),
                        Inverse::Newton => format!(
                            "its law is solved for its energy variable `{energy}` by Newton iteration at each evaluation"
                        ),
                    });
                }
                d.with_note("a storage element in derivative causality depends on another storage element or a source: the model has fewer states than storage elements")
                    .with_help("add the compliance or inertia that decouples them (a small C, or a small I), or merge the dependent elements into one")
            }
            Err(why) => d
                .with_note(format!(
                    "bgc cannot solve its law for its energy variable `{energy}`: {}",
                    why.reason
                ))
                .with_help("write a law that bgc can invert (monotonic in its energy variable), or add a decoupling element"),
        };
        self.sink.push(d);
    }
}
