//! One step told as a sentence: the rule that fired, the stroke it put and
//! why (or why its preferred stroke was undone), and what it propagated
//! through junctions, TFs and GYs to the elements at the other end.

use super::{list, Teller};
use crate::causality::{describe, Rule, Step, Undone};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::graph::{Element, ElementLaw, NodeKind};
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable};

impl Teller<'_> {
    /// Why a step's preferred stroke was undone, as a clause.
    fn why(&self, undone: &Undone) -> String {
        match undone {
            Undone::Conflict(node) => format!(
                "every assignment that keeps it runs into a conflict, the first at the {}",
                self.desc(*node)
            ),
            Undone::Singular => {
                "every assignment that keeps it leaves a flow or an effort undetermined".to_string()
            }
            Undone::Costlier { preferred } => match self.causality.search.cost {
                Some(chosen) => format!(
                    "the best assignment that keeps it has {}, where the one kept has {}",
                    describe(preferred),
                    describe(&chosen)
                ),
                None => format!(
                    "the best assignment that keeps it has {}",
                    describe(preferred)
                ),
            },
            Undone::NotBetter => {
                "no assignment that keeps it does as well as the one kept".to_string()
            }
        }
    }

    pub(super) fn sentence(&self, s: usize) -> String {
        let step = &self.causality.steps[s];
        let node = step.node;
        let Some(&first) = step.bonds.first() else {
            return format!("{}: no bond placed", self.desc(node));
        };
        let kind = self.graph.element(node).map(|e| e.kind);
        let undone = step.undone.as_ref().map(|u| self.why(u));
        match step.rule {
            Rule::Source => {
                let desc = self.desc(node);
                match kind {
                    Some(ElementKind::Sf | ElementKind::MSf) => format!(
                        "{desc} imposes the flow on bond {}, so the effort comes back to it: stroke at {}",
                        self.bond(first),
                        self.end(first, node)
                    ),
                    _ => format!(
                        "{desc} imposes the effort on bond {} (the effort is its output): stroke at {}",
                        self.bond(first),
                        self.end(first, node)
                    ),
                }
            }
            Rule::FixedPort => self.fixed_port_sentence(node, first, undone),
            Rule::IntegralStorage => {
                let desc = self.port_desc(node, first);
                if let Some(why) = undone {
                    return format!(
                        "{desc} would take integral causality on bond {}, but {why}: bgc undoes that choice and puts it in derivative causality: stroke at {}",
                        self.bond(first),
                        self.end(first, node)
                    );
                }
                let what = if kind == Some(ElementKind::I) {
                    "the effort is its input, the flow its output"
                } else {
                    "the effort is its output"
                };
                format!(
                    "{desc} takes integral causality on bond {} ({what}): stroke at {}",
                    self.bond(first),
                    self.end(first, node)
                )
            }
            Rule::FreeResistor => match undone {
                Some(why) => format!(
                    "{} still has free causality: the procedure would give it the effort, but {why}; so bgc gives it the flow on bond {} (it computes its effort from it): stroke at {}",
                    self.port_desc(node, first),
                    self.bond(first),
                    self.end(first, node)
                ),
                None => format!(
                    "{} still has free causality: bgc chooses to give it the effort on bond {} (it computes its flow from it): stroke at {}",
                    self.port_desc(node, first),
                    self.bond(first),
                    self.end(first, node)
                ),
            },
            Rule::Arbitrary => match undone {
                Some(why) => format!(
                    "bond {} is still open: the procedure would place its stroke at the other end, but {why}; so bgc places it at {}",
                    self.bond(first),
                    self.end(first, node)
                ),
                None => format!(
                    "bond {} is still open: bgc places its stroke arbitrarily, at {}",
                    self.bond(first),
                    self.end(first, node)
                ),
            },
            Rule::Propagation => self.propagation(step),
        }
    }

    fn propagation(&self, step: &Step) -> String {
        match &self.graph[step.node].kind {
            NodeKind::Junction(kind) => self.junction_propagation(step, *kind),
            NodeKind::Element(element) => self.element_propagation(step, element),
        }
    }

    /// A junction passes strokes on: the bonds it placed take the effort
    /// (or flow) that one bond sets.
    fn junction_propagation(&self, step: &Step, kind: JunctionKind) -> String {
        let node = step.node;
        let desc = self.desc(node);
        let placed = self.bonds(&step.bonds);
        let zero = kind == JunctionKind::Zero;
        let (var, setter_receives) = if zero {
            ("effort", true)
        } else {
            ("flow", false)
        };
        let sets = |b: EdgeIndex| (self.receiver(b) == Some(node)) == setter_receives;
        let forced_setter = step.bonds.len() == 1 && sets(step.bonds[0]);
        if forced_setter {
            let b = step.bonds[0];
            return format!(
                "{desc}: every other bond takes the {var} from it, so bond {} must set the {var}: stroke at {}",
                self.bond(b),
                self.end(b, node)
            );
        }
        let setter = self
            .graph
            .bonds_at(node)
            .into_iter()
            .filter(|b| !step.bonds.contains(b) && sets(*b))
            .min_by_key(|b| self.causality.placed_by[b.index()]);
        let by = setter.map_or(String::new(), |s| {
            format!("bond {} sets the {var}; ", self.bond(s))
        });
        let take = if step.bonds.len() == 1 {
            "takes"
        } else {
            "take"
        };
        let strokes = if step.bonds.len() == 1 {
            "stroke"
        } else {
            "strokes"
        };
        if zero {
            let mut ends: Vec<String> = Vec::new();
            for &b in &step.bonds {
                let end = self.end(b, node);
                if !ends.contains(&end) {
                    ends.push(end);
                }
            }
            let ends = if ends.len() > 1
                && step.bonds.iter().all(|&b| {
                    !self.is_junction(self.other_end(b, node)) && self.receiver(b) != Some(node)
                }) {
                "the element ends".to_string()
            } else {
                list(&ends)
            };
            format!("{desc}: {by}{placed} {take} the effort from it: {strokes} at {ends}")
        } else {
            let give = if step.bonds.len() == 1 {
                "gives its effort"
            } else {
                "give their efforts"
            };
            format!(
                "{desc}: {by}{placed} {take} the flow from it and {give} to it: {strokes} at the junction end"
            )
        }
    }

    /// A TF, GY or multiport passes a stroke on from its other bond.
    fn element_propagation(&self, step: &Step, element: &Element) -> String {
        let node = step.node;
        let desc = self.desc(node);
        let Some(&b) = step.bonds.first() else {
            return desc;
        };
        let transformer = matches!(element.law, ElementLaw::Transformer { .. });
        let other = element
            .ports
            .iter()
            .filter_map(|p| p.bond)
            .find(|&o| o != b);
        let way = |x: EdgeIndex| {
            if self.receiver(x) == Some(node) {
                format!("comes in on bond {}", self.bond(x))
            } else {
                format!("goes out on bond {}", self.bond(x))
            }
        };
        let what = if transformer {
            "passes the effort through"
        } else {
            "turns flow into effort"
        };
        let also = if transformer { "" } else { " as well" };
        match other {
            Some(o) => format!(
                "{desc} {what}: the effort {}, so it {}{also}: stroke at {}",
                way(o),
                way(b),
                self.end(b, node)
            ),
            None => format!(
                "{desc} {what}: the effort {}: stroke at {}",
                way(b),
                self.end(b, node)
            ),
        }
    }

    /// A port whose law fixes its causality: as written, or solved the
    /// other way when keeping it fails (`undone`), or not invertible.
    fn fixed_port_sentence(
        &self,
        node: NodeIndex,
        first: EdgeIndex,
        undone: Option<String>,
    ) -> String {
        let desc = self.port_desc(node, first);
        let port = self.graph.port_of(node, first);
        let receives = self.receiver(first) == Some(node);
        let inverted = self.causality.inverted_law(node, port).is_some();
        let written_receives = receives != inverted;
        let form = if written_receives {
            "f = g(e)"
        } else {
            "e = g(f)"
        };
        if let Some(why) = undone {
            let does = if receives {
                "receive the effort"
            } else {
                "impose the effort"
            };
            format!(
                "{desc} has its law written as {form}, but {why}; so it must {does} on bond {}, with its law solved for {}: stroke at {}",
                self.bond(first),
                if receives { "f" } else { "e" },
                self.end(first, node)
            )
        } else if let Some(fixed) = self.causality.fixed_law(node, port) {
            let does = if receives {
                "receive the effort"
            } else {
                "impose the effort"
            };
            format!(
                "{desc} has its law written as {form}, which bgc cannot use the other way, because {}: it must {does} on bond {}: stroke at {}",
                fixed.reason,
                self.bond(first),
                self.end(first, node)
            )
        } else {
            let does = if receives {
                "receives the effort"
            } else {
                "imposes the effort"
            };
            format!(
                "{desc} has its law written as {form}: it {does} on bond {}, as written: stroke at {}",
                self.bond(first),
                self.end(first, node)
            )
        }
    }

    /// What a source or a law bgc cannot invert needs: `Some(true)` to
    /// receive the effort.
    pub(super) fn fixed_need(&self, node: NodeIndex, bond: EdgeIndex) -> Option<bool> {
        let element = self.graph.element(node)?;
        let port = self.graph.port_of(node, bond);
        match &element.law {
            ElementLaw::Source { var, .. } => Some(*var == PortVariable::Flow),
            _ => self.causality.fixed_law(node, port).map(|f| f.receives),
        }
    }

    /// For a resistor law that bgc may use either way: whether it is written
    /// to receive the effort.
    pub(super) fn written_need(&self, node: NodeIndex, bond: EdgeIndex) -> Option<bool> {
        let element = self.graph.element(node)?;
        let ElementLaw::PortLaws(laws) = &element.law else {
            return None;
        };
        if element.kind.is_storage() {
            return None;
        }
        let port = self.graph.port_of(node, bond);
        laws.iter()
            .find(|l| l.port == port)
            .map(|l| l.target == PortVariable::Flow)
    }
}
