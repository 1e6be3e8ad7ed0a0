//! Expansion: the model's body, and in it every instance's copy of its
//! submodel's body, written out as flat statements.
//!
//! Bodies are expanded depth first, in the order written: an instance's
//! statements take its place in the flat model. Each instance gets its own
//! [`Expansion`](crate::diagnostics::source_map::Expansion) of offsets, so that
//! its spans tell which instance they belong to. Bonds are collected, not
//! written: `ports` joins those that meet at ports before they become flat
//! bonds.
//!
//! `mod.rs` holds the expander and the statements of a body;
//! `instances.rs` an instance's arguments and its body's expansion
//! (arrays, depth and count limits); `bonds.rs` the bonds, their ends and
//! the port points where bonds of different bodies meet.

use super::index::Bindings;
use super::load::Library;
use super::plan::{self, Plan};
use super::ports::{BondRecord, PortPoint};
use super::rename::Ctx;
use super::{codes, shift, Instance};
use crate::diagnostics::{Diagnostic, Sink};
use crate::syntax::ast::{self, Expr, Ident, Item};
use crate::syntax::{SourceMap, Span};
use foldhash::{HashMap, HashMapExt, HashSet, HashSetExt};
use std::rc::Rc;

mod bonds;
mod instances;
/// A value an instance gives a parameter or input, and the unit written
/// after it (`d = 2.5 [mm]`).
#[derive(Debug, Clone)]
pub(super) struct Given {
    pub value: Expr,
    pub unit: Option<ast::UnitText>,
}

/// One body being expanded: the model's own, or an instance's.
pub(super) struct Frame<'a> {
    /// The instance's path (`pilot.poppet`), empty for the model.
    pub path: String,
    /// The path and a dot, or empty: what the body's names are prefixed with.
    pub prefix: String,
    pub plan: Rc<Plan<'a>>,
    /// The offset from the definition's spans to this instance's.
    pub delta: usize,
    pub depth: usize,
    /// The values the instance gives its parameters and inputs, renamed in
    /// the parent's body, with the units they are written in.
    pub args: HashMap<String, Given>,
    /// The instance's entry in [`Expanded::instances`].
    pub instance: Option<usize>,
    /// The file (scope of the library) the body is written in.
    pub scope: usize,
}

/// What expansion produces, before the bonds are joined at the ports.
#[derive(Default)]
pub(super) struct Expanded {
    pub items: Vec<Item>,
    pub bonds: Vec<BondRecord>,
    pub points: Vec<PortPoint>,
    pub point_index: HashMap<(String, String), usize>,
    pub instances: Vec<Instance>,
    /// The flat names of the values of instances (never warned as unused).
    pub quiet: HashSet<String>,
    /// Instances with a bond to a port that was reported as wrong: their
    /// ports are not reported as unconnected as well.
    pub tried: HashSet<String>,
    /// The spans of the `init` statements of instances.
    pub default_inits: HashSet<Span>,
}

/// Expands bodies; see the module's documentation.
pub(super) struct Expander<'a> {
    pub library: &'a Library,
    pub sources: &'a mut SourceMap,
    pub sink: &'a mut Sink,
    plans: Vec<Option<Rc<Plan<'a>>>>,
    pub out: Expanded,
    /// The definitions being expanded, outermost first.
    stack: Vec<usize>,
    /// Definitions whose unused parameters were checked.
    checked: HashSet<usize>,
    /// Instance errors already reported (an array repeats them).
    reported: HashSet<(Span, &'static str)>,
    /// Whether the model was found too large (expansion stops).
    full: bool,
    /// How many instances one instance of each definition expands to
    /// (itself and all it holds, saturating), once counted.
    sizes: Vec<Option<usize>>,
    seq: usize,
}

impl<'a> Expander<'a> {
    pub fn new(library: &'a Library, sources: &'a mut SourceMap, sink: &'a mut Sink) -> Self {
        Expander {
            plans: (0..library.definitions.len()).map(|_| None).collect(),
            library,
            sources,
            sink,
            out: Expanded::default(),
            stack: Vec::new(),
            checked: HashSet::new(),
            reported: HashSet::new(),
            full: false,
            sizes: vec![None; library.definitions.len()],
            seq: 0,
        }
    }

    /// The plan of a definition, made once.
    pub(super) fn plan_of(&mut self, def: usize) -> Rc<Plan<'a>> {
        if let Some(plan) = &self.plans[def] {
            return plan.clone();
        }
        let definition = &self.library.definitions[def];
        let plan = Rc::new(plan::plan(
            self.library,
            definition.scope,
            &definition.decl.items,
            &definition.decl.ports,
            self.sink,
        ));
        self.plans[def] = Some(plan.clone());
        plan
    }

    /// Expands the model's own body.
    pub fn root(&mut self, items: &'a [Item]) {
        let plan = Rc::new(plan::plan(self.library, 0, items, &[], self.sink));
        let frame = Frame {
            path: String::new(),
            prefix: String::new(),
            plan,
            delta: 0,
            depth: 0,
            args: HashMap::new(),
            instance: None,
            scope: 0,
        };
        self.body(&frame);
    }

    fn body(&mut self, frame: &Frame<'a>) {
        let plan = frame.plan.clone();
        for (item, loops) in &plan.items {
            let mut item = (*item).clone();
            shift::item(&mut item, frame.delta);
            self.statement(frame, item, loops);
        }
    }

    /// Reports a statement that stands where it may not, once per place in
    /// the text (not once per instance).
    fn misplaced(&mut self, span: Span, message: &str, help: &str) {
        if !self
            .reported
            .insert((self.sources.original(span), "misplaced"))
        {
            return;
        }
        self.sink.push(
            Diagnostic::error(codes::MISPLACED, message.to_string())
                .with_primary(span, "not allowed here")
                .with_help(help.to_string()),
        );
    }

    fn statement(&mut self, frame: &Frame<'a>, item: Item, loops: &Bindings) {
        let root = frame.instance.is_none();
        if !self.in_place(&item, root) {
            return;
        }
        let ctx = Ctx::new(frame, loops);
        match item {
            Item::Import(_) | Item::Submodel(_) | Item::Use(_) | Item::For(_) => {}
            Item::Param(d) => self.param(frame, d, ctx),
            Item::Input(d) => self.input(frame, *d, ctx),
            Item::Let(mut d) => {
                self.rename_expr(&mut d.value, ctx);
                self.rename_value(frame, &mut d.name);
                self.out.items.push(Item::Let(d));
            }
            Item::Function(mut d) => {
                let args = d.params.clone();
                let body_ctx = Ctx {
                    fn_args: &args,
                    ..ctx
                };
                self.rename_expr(&mut d.body, body_ctx);
                self.rename_value(frame, &mut d.name);
                self.out.items.push(Item::Function(d));
            }
            Item::Junction(mut d) => {
                d.name.name.insert_str(0, &frame.prefix);
                self.out.items.push(Item::Junction(d));
            }
            Item::Element(d) => self.element(frame, d, ctx),
            Item::Init(mut d) => {
                self.rename_path(&mut d.target, ctx);
                self.rename_expr(&mut d.value, ctx);
                if let Some(sc) = &mut d.scale {
                    self.rename_expr(&mut sc.value, ctx);
                }
                if !root {
                    self.out.default_inits.insert(d.span);
                }
                self.out.items.push(Item::Init(d));
            }
            Item::Output(mut d) => {
                self.rename_expr(&mut d.value, ctx);
                d.name.name.insert_str(0, &frame.prefix);
                self.out.items.push(Item::Output(d));
            }
            Item::Bond(d) => self.bond(frame, d, loops),
            Item::Instance(d) => self.instance(frame, &d, loops),
            Item::Table(mut d) => {
                if let ast::TablePoints::File(file) = &mut d.points {
                    let dir = &self.library.scopes[frame.scope].dir;
                    file.path = super::load::beside(dir, &file.path);
                }
                self.rename_value(frame, &mut d.name);
                self.out.items.push(Item::Table(d));
            }
            Item::Stop(mut d) => {
                self.rename_expr(&mut d.condition, ctx);
                self.out.items.push(Item::Stop(d));
            }
            other @ (Item::Model(_) | Item::Sim(_)) => self.out.items.push(other),
        }
    }

    /// Whether a statement may stand in this body (`root`: the model's own);
    /// reports one that may not, and `use`, which is reserved. `for` loops
    /// are unrolled by the plan, imports and submodels read by the loader:
    /// they are in place, with nothing left to expand.
    fn in_place(&mut self, item: &Item, root: bool) -> bool {
        let (span, message, help) = match item {
            Item::Model(d) if !root => (
                d.span,
                "a submodel has no `model` statement",
                "name the model in the file that uses the submodel",
            ),
            Item::Sim(d) if !root => (
                d.span,
                "simulation settings belong to the model, not to a submodel",
                "move the `sim` block into the model",
            ),
            Item::Import(d) if !root => (
                d.span,
                "imports stand at the top level of a file",
                "move the import out of the submodel",
            ),
            Item::Submodel(d) if !root => (
                d.name.span,
                "a submodel cannot be defined inside another",
                "define it at the top level of the file; the other submodel can still use it",
            ),
            Item::Input(d) if root => (
                d.span,
                "an input belongs to a submodel",
                "a model's own signal is a `let`; a constant is a `param`",
            ),
            Item::Stop(d) if !root => (
                d.span,
                "a stop condition belongs to the model, not to a submodel",
                "move `stop when` into the model; it can read the instance's signals (`stop when valve.y > 1e-4`)",
            ),
            Item::Use(d) => {
                self.sink.push(
                    Diagnostic::error(codes::UNSUPPORTED, "`use` is not how instances are written")
                        .with_primary(d.span, "reserved syntax")
                        .with_note("`use` is reserved; an instance is a statement of its own")
                        .with_help(format!(
                            "write `{} {}(...)`, with the parameters in the parentheses",
                            d.submodel.name, d.instance.name
                        )),
                );
                return false;
            }
            _ => return true,
        };
        self.misplaced(span, message, help);
        false
    }

    /// A parameter: the value an instance gives, or its own default.
    fn param(&mut self, frame: &Frame<'a>, mut d: Box<ast::ParamDecl>, ctx: Ctx) {
        let name = d.name.name.clone();
        if let Some(given) = frame.args.get(&name) {
            d.value = Some(given.value.clone());
            if let Some(unit) = &given.unit {
                d.declared = d.unit.replace(unit.clone());
            }
        } else if let Some(value) = &mut d.value {
            self.rename_expr(value, ctx);
        } else if frame.instance.is_none() {
            self.sink.push(
                Diagnostic::error(
                    codes::MISSING_ARGUMENT,
                    format!("the parameter `{name}` has no value"),
                )
                .with_primary(d.name.span, "no value")
                .with_note(
                    "only a submodel's parameter may go without a value, which its instances give",
                )
                .with_help(format!("give it one: `param {name} = ...`")),
            );
        }
        self.rename_value(frame, &mut d.name);
        self.out.items.push(Item::Param(d));
    }

    /// An input becomes a signal (`let`) of the value its instance gives,
    /// or of its default.
    fn input(&mut self, frame: &Frame<'a>, d: ast::InputDecl, ctx: Ctx) {
        let mut unit = d.unit;
        let mut declared = None;
        let value = match frame.args.get(&d.name.name) {
            Some(given) => {
                if let Some(u) = &given.unit {
                    declared = unit.replace(u.clone());
                }
                given.value.clone()
            }
            None => {
                let mut value = d.default.clone().unwrap_or(Expr {
                    kind: ast::ExprKind::Number(f64::NAN),
                    span: d.name.span,
                });
                self.rename_expr(&mut value, ctx);
                value
            }
        };
        let mut name = d.name.clone();
        self.rename_value(frame, &mut name);
        self.out.items.push(Item::Let(Box::new(ast::LetDecl {
            name,
            value,
            unit,
            declared,
            description: d.description,
            span: d.span,
        })));
    }

    /// An element: its value or laws renamed, its name given the prefix.
    fn element(&mut self, frame: &Frame<'a>, mut d: ast::ElementDecl, ctx: Ctx) {
        let ports = d.ports().to_vec();
        match &mut d.body {
            ast::ElementBody::Value(value) => self.rename_expr(value, ctx),
            ast::ElementBody::Laws(laws) => {
                let law_ctx = Ctx {
                    law_ports: Some(&ports),
                    ..ctx
                };
                for law in laws {
                    self.rename_expr(&mut law.value, law_ctx);
                }
            }
        }
        d.name.name.insert_str(0, &frame.prefix);
        self.out.items.push(Item::Element(d));
    }

    /// Gives a value of the body its full name.
    fn rename_value(&mut self, frame: &Frame, name: &mut Ident) {
        if !frame.prefix.is_empty() {
            name.name.insert_str(0, &frame.prefix);
            self.out.quiet.insert(name.name.clone());
        }
    }
}
