//! The notes under a step: the chain of steps that forced a conflict, a
//! storage element into derivative causality or an algebraic loop, and
//! the conflicts themselves.

use super::Teller;
use crate::causality::ChainLink;
use crate::graph::EdgeIndex;
use crate::graph::{ElementLaw, NodeKind};
use crate::syntax::ast::JunctionKind;

impl Teller<'_> {
    /// The chain of steps that led to step `s`, ending with `bond`.
    fn chain(&self, s: usize, bond: EdgeIndex) -> String {
        let mut parts = Vec::new();
        for (i, link) in self.causality.chain(s).into_iter().enumerate() {
            let c = match link {
                ChainLink::Step(c) => c,
                ChainLink::Skipped(n) => {
                    parts.push(format!("... ({n} more steps)"));
                    continue;
                }
            };
            let step = &self.causality.steps[c];
            if i > 0 {
                if let Some(t) = step.trigger {
                    parts.push(format!("bond {}", self.bond(t)));
                }
            }
            parts.push(self.desc(step.node));
        }
        parts.push(format!("bond {}", self.bond(bond)));
        parts.join(" -> ")
    }

    /// What the step did to the element at the far end of each bond it
    /// placed, and the conflicts, derivative causality and loops found there.
    pub(super) fn notes(&self, s: usize) -> Vec<String> {
        let step = &self.causality.steps[s];
        let mut notes: Vec<String> = (step.bonds.iter())
            .filter_map(|&b| self.far_note(s, b))
            .collect();
        if step.conflict {
            for line in self.conflicts(s) {
                if !notes.contains(&line) {
                    notes.push(line);
                }
            }
            if !notes.iter().any(|n| n.starts_with("conflict")) {
                notes.push("conflict: the strokes placed here clash with the causality already assigned around them".to_string());
            }
        }
        for found in &self.causality.loops {
            let last = found
                .bonds
                .iter()
                .filter_map(|b| self.causality.placed_by[b.index()])
                .max();
            if last == Some(s) {
                notes.push(format!(
                    "this closes an algebraic loop: the variables of {} depend on each other at the same instant (through {}); bgc solves them at each evaluation",
                    self.bonds(&found.bonds),
                    self.names(&found.elements)
                ));
            }
        }
        notes
    }

    /// What step `s` did to the element at the far end of bond `b`.
    fn far_note(&self, s: usize, b: EdgeIndex) -> Option<String> {
        let far = self.other_end(b, self.causality.steps[s].node);
        let element = self.graph.element(far)?;
        if element.kind.is_two_port() {
            return None;
        }
        let receives = self.receiver(b) == Some(far);
        let does = if receives { "receives" } else { "imposes" };
        let desc = self.port_desc(far, b);
        let port = self.graph.port_of(far, b);
        if let Some(storage) = self.storage.get(&(far, port)) {
            return Some(if storage.integral {
                let var = storage.state.map_or("", |v| v.letter());
                format!(
                    "{desc} {does} the effort: integral causality, as it prefers (state {}.{var})",
                    self.graph.port_label(far, port)
                )
            } else {
                format!(
                    "{desc} {does} the effort: derivative causality, it has no state of its own (forced along {})",
                    self.chain(s, b)
                )
            });
        }
        if let (None, Some(written)) = (self.fixed_need(far, b), self.written_need(far, b)) {
            return Some(if written == receives {
                format!("{desc} {does} the effort, as its law is written")
            } else {
                format!(
                    "{desc} {does} the effort: its law, written the other way, is solved for {} (W0010)",
                    if receives { "f" } else { "e" }
                )
            });
        }
        if let Some(need) = self.fixed_need(far, b) {
            return Some(if need == receives {
                format!("{desc} {does} the effort, as its law wants")
            } else {
                let must = if need { "receive" } else { "impose" };
                format!(
                    "conflict: {desc} must {must} the effort on bond {}, but the stroke was forced the other way, along {}",
                    self.bond(b),
                    self.chain(s, b)
                )
            });
        }
        matches!(element.law, ElementLaw::LinearR { .. }).then(|| {
            if receives {
                format!(
                    "{desc} receives the effort and gives the flow f = e/R (conductance causality)"
                )
            } else {
                format!(
                    "{desc} receives the flow and gives the effort e = R f (resistance causality)"
                )
            }
        })
    }

    /// The conflicts at the junctions and two-ports touched by step `s`.
    fn conflicts(&self, s: usize) -> Vec<String> {
        let step = &self.causality.steps[s];
        let mut out = Vec::new();
        let mut seen = Vec::new();
        for &b in &step.bonds {
            let (tail, head) = self.graph.ends(b);
            for node in [tail, head] {
                if seen.contains(&node) {
                    continue;
                }
                seen.push(node);
                match &self.graph[node].kind {
                    NodeKind::Junction(kind) => {
                        let zero = *kind == JunctionKind::Zero;
                        let bonds = self.graph.bonds_at(node);
                        let setters: Vec<EdgeIndex> = bonds
                            .iter()
                            .copied()
                            .filter(|&x| {
                                self.causality.strokes[x.index()].is_some()
                                    && (self.receiver(x) == Some(node)) == zero
                            })
                            .collect();
                        let var = if zero { "effort" } else { "flow" };
                        if setters.len() >= 2 {
                            out.push(format!(
                                "conflict: {} all set the {var} of the {}, which can have only one (along {})",
                                self.bonds(&setters),
                                self.desc(node),
                                self.chain(s, b)
                            ));
                        } else if setters.is_empty()
                            && bonds
                                .iter()
                                .all(|x| self.causality.strokes[x.index()].is_some())
                        {
                            out.push(format!(
                                "conflict: no bond sets the {var} of the {}",
                                self.desc(node)
                            ));
                        }
                    }
                    NodeKind::Element(e) if e.kind.is_two_port() => {
                        let (Some(b1), Some(b2)) = (e.ports[0].bond, e.ports[1].bond) else {
                            continue;
                        };
                        let (in1, in2) = (
                            self.receiver(b1) == Some(node),
                            self.receiver(b2) == Some(node),
                        );
                        let transformer = matches!(e.law, ElementLaw::Transformer { .. });
                        let consistent = if transformer { in1 != in2 } else { in1 == in2 };
                        if !consistent {
                            out.push(format!(
                                "conflict: the {} gets {} on bonds {} and {} (along {})",
                                self.desc(node),
                                if transformer {
                                    if in1 {
                                        "the effort from both sides"
                                    } else {
                                        "no effort from either side"
                                    }
                                } else {
                                    "the effort on one side only"
                                },
                                self.bond(b1),
                                self.bond(b2),
                                self.chain(s, b)
                            ));
                        }
                    }
                    NodeKind::Element(_) => {}
                }
            }
        }
        out
    }
}
