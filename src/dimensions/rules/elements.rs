//! The rules of elements: a source's value against its bond, the
//! parameter of a linear one-port as a ratio of its bond's variables, the
//! modulus of a transformer or a gyrator, and each law of a law block.

use super::{word, Rules};
use crate::diagnostics::codes;
use crate::dimensions::bonds::At;
use crate::dimensions::linear::Form;
use crate::graph::NodeIndex;
use crate::graph::{ElementLaw, Expr, NodeKind, PortLaw};
use crate::syntax::ast::PortVariable;
use crate::units::Dim;

impl<'g> Rules<'g> {
    pub(super) fn element(&mut self, node: NodeIndex) {
        let graph = self.graph;
        let NodeKind::Element(element) = &graph[node].kind else {
            return;
        };
        let name = &graph[node].name;
        let bonds: Vec<Option<At>> = (0..element.ports.len())
            .map(|p| self.port_bond(node, p))
            .collect();
        let label = |b: At| graph.bond_label(b.bond);
        let item = self.begin(graph[node].span);
        use PortVariable::{Displacement, Effort, Flow, Momentum};
        match (&element.law, bonds.first().copied().flatten()) {
            (ElementLaw::Source { var, value }, Some(b)) => {
                let w = word(*var);
                let expected = self.bond_var(b, *var);
                let message = format!("the value of `{name}` is not the {w} of its bond");
                let what = format!("the {w} of {} is", label(b));
                let code = codes::ELEMENT_DIMENSION;
                let before = self.rules.len();
                self.whole(item, code, message, value, expected, what, None);
                // `whole` states the value's rule last, if it states one.
                let rule = self.rules.len() - 1;
                if self.rules.len() > before && self.rules[rule].a == Form::known(Dim::NONE) {
                    self.bare_sources.push((rule, name.to_string(), *var));
                }
            }
            (ElementLaw::LinearR { r }, Some(b)) => {
                let noun = ("resistance", "a resistance", "its effort over its flow");
                self.linear(item, name, b, r, (Effort, Flow), noun);
            }
            (ElementLaw::LinearC { c }, Some(b)) => {
                let noun = (
                    "capacitance",
                    "a capacitance",
                    "its displacement over its effort",
                );
                self.linear(item, name, b, c, (Displacement, Effort), noun);
            }
            (ElementLaw::LinearI { i }, Some(b)) => {
                let noun = ("inertance", "an inertance", "its momentum over its flow");
                self.linear(item, name, b, i, (Momentum, Flow), noun);
            }
            (ElementLaw::Transformer { modulus } | ElementLaw::Gyrator { modulus }, Some(b1)) => {
                if let Some(b2) = bonds.get(1).copied().flatten() {
                    let gyrator = matches!(element.law, ElementLaw::Gyrator { .. });
                    self.two_port(item, name, modulus, (b1, b2), gyrator);
                }
            }
            (ElementLaw::PortLaws(laws), _) => self.port_laws(node, laws, &bonds),
            _ => {}
        }
    }

    /// The rule of a linear one-port on bond `b`: its parameter `value` is
    /// the ratio `vars.0 / vars.1` of the bond's variables; `noun` names
    /// it (alone, with its article, and as that ratio).
    fn linear(
        &mut self,
        item: usize,
        name: &str,
        b: At,
        value: &'g Expr,
        vars: (PortVariable, PortVariable),
        noun: (&str, &str, &str),
    ) {
        let expected = self.ratio((b, vars.0), (b, vars.1));
        let message = format!("the {} of `{name}` does not fit its bond", noun.0);
        let label = self.graph.bond_label(b.bond);
        let what = format!("{} on {label}, {}, is", noun.1, noun.2);
        let code = codes::ELEMENT_DIMENSION;
        self.whole(item, code, message, value, expected, what, None);
    }

    /// The two rules of a TF (`e1 = m e2`, `f2 = m f1`) or a GY (`e1 = r
    /// f2`, `e2 = r f1`) on `bonds`: its modulus is each ratio.
    fn two_port(
        &mut self,
        item: usize,
        name: &str,
        modulus: &'g Expr,
        (b1, b2): (At, At),
        gyrator: bool,
    ) {
        use PortVariable::{Effort, Flow};
        let pairs = if gyrator {
            [((b1, Effort), (b2, Flow)), ((b2, Effort), (b1, Flow))]
        } else {
            [((b1, Effort), (b2, Effort)), ((b2, Flow), (b1, Flow))]
        };
        if modulus.is_numbers_only() {
            return;
        }
        let actual = self.dim(item, modulus);
        let label = |b: At| self.graph.bond_label(b.bond);
        for (num, den) in pairs {
            let expected = self.ratio(num, den);
            let what = format!(
                "the {} of {} over the {} of {} is",
                word(num.1),
                label(num.0),
                word(den.1),
                label(den.0)
            );
            let message = format!("the modulus of `{name}` does not fit its bonds");
            let code = codes::ELEMENT_DIMENSION;
            self.whole_of(
                item,
                code,
                message,
                modulus,
                actual.clone(),
                expected,
                what,
                None,
            );
        }
    }

    /// The rules of the laws written at an element's ports: each side of
    /// a law has the dimension of its target (over a time for a rate law).
    fn port_laws(&mut self, node: NodeIndex, laws: &'g [PortLaw], bonds: &[Option<At>]) {
        let graph = self.graph;
        for law in laws {
            let Some(b) = bonds.get(law.port).copied().flatten() else {
                continue;
            };
            let port = graph.port_label(node, law.port);
            let item = self.begin(law.span.to(law.value.span));
            let w = word(law.target);
            let label = graph.bond_label(b.bond);
            let mut expected = self.bond_var(b, law.target);
            let mut what = format!("the {w} of {label} is");
            if law.rate {
                expected = expected.div(&Form::known(Dim::TIME)).unwrap_or(expected);
                what = format!("the rate of change of the {w} of {label} is");
            }
            let message = format!("the two sides of the law of `{port}` have different dimensions");
            self.whole(
                item,
                codes::LAW_DIMENSION,
                message,
                &law.value,
                expected,
                what,
                None,
            );
        }
    }

    /// `num / den` of bond variables.
    fn ratio(&self, num: (At, PortVariable), den: (At, PortVariable)) -> Form {
        let n = self.bond_var(num.0, num.1);
        n.div(&self.bond_var(den.0, den.1)).unwrap_or(n)
    }
}
