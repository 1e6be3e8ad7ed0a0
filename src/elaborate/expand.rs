//! Expansion: the model's body, and in it every instance's copy of its
//! submodel's body, written out as flat statements.
//!
//! Bodies are expanded depth first, in the order written: an instance's
//! statements take its place in the flat model. Each instance gets its own
//! [`Expansion`](crate::diagnostics::source_map::Expansion) of offsets, so that
//! its spans tell which instance they belong to. Bonds are collected, not
//! written: `ports` joins those that meet at ports before they become flat
//! bonds.

use super::index::{self, indexed, Bindings};
use super::load::Library;
use super::plan::{self, Plan, Value};
use super::ports::{BondRecord, End, PortPoint, Side};
use super::rename::Ctx;
use super::{codes, shift, suggest_name, Instance, MAX_DEPTH, MAX_INSTANCES};
use crate::diagnostics::{Diagnostic, Sink};
use crate::syntax::ast::{self, Expr, Ident, InstanceIndex, Item};
use crate::syntax::{SourceMap, Span};
use foldhash::{HashMap, HashMapExt, HashSet, HashSetExt};
use std::rc::Rc;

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
        let ports = d.ports.clone();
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

    fn instance(&mut self, frame: &Frame<'a>, decl: &ast::InstanceDecl, loops: &Bindings) {
        let Some(entry) = frame.plan.locals.instances.get(&decl.name.name) else {
            return;
        };
        let Some(def) = entry.def else { return };
        let indices: Vec<Option<i64>> = match &decl.index {
            None => vec![None],
            Some(InstanceIndex::One(i)) => match index::eval(i, loops) {
                Ok(v) => vec![Some(v)],
                Err(_) => return,
            },
            Some(InstanceIndex::Range(a, b)) => {
                match (index::eval(a, loops), index::eval(b, loops)) {
                    (Ok(a), Ok(b)) => (a..=b).map(Some).collect(),
                    _ => return,
                }
            }
        };
        if self.stack.contains(&def) {
            let definition = self.library.definitions[def].decl.span;
            if self.reported.insert((definition, "recursion")) {
                let name = &self.library.definitions[def].decl.name;
                let chain: Vec<String> = self.stack
                    [self.stack.iter().position(|&d| d == def).unwrap_or(0)..]
                    .iter()
                    .map(|&d| format!("`{}`", self.library.definitions[d].decl.name.name))
                    .chain(std::iter::once(format!("`{}`", name.name)))
                    .collect();
                self.sink.push(
                    Diagnostic::error(codes::RECURSIVE_SUBMODEL, format!("the submodel `{}` contains itself", name.name))
                        .with_primary(decl.submodel.span, "an instance of a submodel being expanded")
                        .with_secondary(name.span, "defined here")
                        .with_note(format!("the chain: {}", chain.join(" contains ")))
                        .with_note("an instance copies its submodel's body, so a submodel cannot contain itself, even through others")
                        .with_help("write a chain of parts as an array of instances: `Cell cell[1..10]`"),
                );
            }
            return;
        }
        if frame.depth + 1 > MAX_DEPTH {
            if self.reported.insert((decl.span, "depth")) {
                self.sink.push(
                    Diagnostic::error(codes::RECURSIVE_SUBMODEL, "submodels are nested too deeply")
                        .with_primary(
                            decl.span,
                            format!("level {} of nested instances", frame.depth + 1),
                        )
                        .with_note(format!("instances nest at most {MAX_DEPTH} levels deep")),
                );
            }
            return;
        }
        let plan = self.plan_of(def);
        // Counted before any is expanded: a submodel holding two of another,
        // 40 levels deep, is 2^40 instances.
        let total = indices.len().saturating_mul(self.size_of(def));
        if !self.full && self.out.instances.len().saturating_add(total) > MAX_INSTANCES {
            self.full = true;
            plan::too_large(self.sink, decl.span, total);
            return;
        }
        let args = self.arguments(frame, decl, def, &plan, loops);
        for index in indices {
            if self.full {
                return;
            }
            if self.out.instances.len() >= MAX_INSTANCES {
                self.full = true;
                plan::too_large(self.sink, decl.span, self.out.instances.len() + 1);
                return;
            }
            let name = indexed(&decl.name.name, index);
            let path = format!("{}{name}", frame.prefix);
            self.expand(frame, decl, def, plan.clone(), path, args.clone());
        }
    }

    /// How many instances one instance of `def` expands to: itself and,
    /// through its plan, every instance it holds (saturating at
    /// `usize::MAX`; a submodel that contains itself counts its own
    /// instances once, the recursion being reported where it is expanded).
    fn size_of(&mut self, def: usize) -> usize {
        if let Some(size) = self.sizes[def] {
            return size;
        }
        self.sizes[def] = Some(1);
        let plan = self.plan_of(def);
        let mut size = 1usize;
        for (item, loops) in &plan.items {
            let Item::Instance(decl) = item else { continue };
            let Some(inner) = plan
                .locals
                .instances
                .get(&decl.name.name)
                .and_then(|e| e.def)
            else {
                continue;
            };
            let copies = match &decl.index {
                None | Some(InstanceIndex::One(_)) => 1,
                Some(InstanceIndex::Range(a, b)) => {
                    match (index::eval(a, loops), index::eval(b, loops)) {
                        (Ok(a), Ok(b)) => {
                            usize::try_from(b.saturating_sub(a).saturating_add(1)).unwrap_or(0)
                        }
                        _ => 0,
                    }
                }
            };
            let each = crate::stack::guard(|| self.size_of(inner));
            size = size.saturating_add(copies.saturating_mul(each));
        }
        self.sizes[def] = Some(size);
        size
    }

    /// The values an instance gives, renamed in the parent's body; the
    /// errors of the arguments are reported once per statement.
    fn arguments(
        &mut self,
        frame: &Frame<'a>,
        decl: &ast::InstanceDecl,
        def: usize,
        plan: &Plan,
        loops: &Bindings,
    ) -> HashMap<String, Given> {
        let definition = &self.library.definitions[def].decl;
        let mut args: HashMap<String, Given> = HashMap::new();
        let mut spans: HashMap<String, Span> = HashMap::new();
        let first_time = self.reported.insert((decl.span, "arguments"));
        for arg in &decl.args {
            match plan.locals.values.get(&arg.name.name) {
                Some((Value::Param { .. } | Value::Input { .. }, _)) => {}
                other => {
                    if first_time {
                        self.sink.push(not_settable(arg, other, definition, plan));
                    }
                    continue;
                }
            }
            if let Some(&first) = spans.get(&arg.name.name) {
                if first_time {
                    self.sink.push(
                        Diagnostic::error(
                            codes::BAD_INSTANCE_ARGUMENT,
                            format!("`{}` is given twice", arg.name.name),
                        )
                        .with_primary(arg.name.span, "given again here")
                        .with_secondary(first, "first given here"),
                    );
                }
                continue;
            }
            let mut value = arg.value.clone();
            self.rename_expr(&mut value, Ctx::new(frame, loops));
            spans.insert(arg.name.name.clone(), arg.name.span);
            args.insert(
                arg.name.name.clone(),
                Given {
                    value,
                    unit: arg.unit.clone(),
                },
            );
        }
        if first_time {
            for d in missing_arguments(decl, definition, plan, &args) {
                self.sink.push(d);
            }
        }
        args
    }

    fn expand(
        &mut self,
        frame: &Frame<'a>,
        decl: &ast::InstanceDecl,
        def: usize,
        plan: Rc<Plan<'a>>,
        path: String,
        args: HashMap<String, Given>,
    ) {
        let definition = &self.library.definitions[def].decl;
        let delta = self.sources.add_expansion(
            definition.span,
            path.clone(),
            definition.name.name.clone(),
            decl.span,
        );
        let instance = self.out.instances.len();
        self.out.instances.push(Instance {
            path: path.clone(),
            submodel: definition.name.name.clone(),
            ports: definition.ports.iter().map(|p| p.name.clone()).collect(),
            parent: frame.instance,
            depth: frame.depth + 1,
            span: decl.span,
            name_span: decl.name.span,
        });
        for port in &definition.ports {
            let point = self.point(&path, &port.name);
            self.out.points[point].instance = Some(instance);
            self.out.points[point].definition = port.span;
            self.out.points[point].def = Some(def);
        }
        let child = Frame {
            prefix: format!("{path}."),
            path,
            plan,
            delta,
            depth: frame.depth + 1,
            args,
            instance: Some(instance),
            scope: self.library.definitions[def].scope,
        };
        self.stack.push(def);
        self.body(&child);
        self.stack.pop();
        if self.checked.insert(def) {
            super::unused::check(&self.library.definitions[def].decl, &child.plan, self.sink);
        }
    }

    /// The port point of an instance's port, made when first named.
    pub(super) fn point(&mut self, instance: &str, port: &str) -> usize {
        let key = (instance.to_string(), port.to_string());
        if let Some(&point) = self.out.point_index.get(&key) {
            return point;
        }
        let point = self.out.points.len();
        self.out.points.push(PortPoint {
            instance: None,
            def: None,
            port: port.to_string(),
            definition: Span::default(),
            inner: Vec::new(),
            outer: Vec::new(),
        });
        self.out.point_index.insert(key, point);
        point
    }

    fn bond(&mut self, frame: &Frame<'a>, decl: ast::BondDecl, loops: &Bindings) {
        let index = match decl.index() {
            Some(i) => match index::eval(i, loops) {
                Ok(v) => Some(v),
                Err(d) => {
                    self.sink.push(*d);
                    return;
                }
            },
            None => None,
        };
        let name = format!("{}{}", frame.prefix, indexed(&decl.id.name, index));
        let record = self.out.bonds.len();
        let tail = self.end(frame, &decl.tail, loops, record, Side::Tail);
        let head = self.end(frame, &decl.head, loops, record, Side::Head);
        self.seq += 1;
        self.out.bonds.push(BondRecord {
            name,
            decl,
            tail,
            head,
            depth: frame.depth,
            seq: self.seq,
            top: frame.instance.is_none(),
        });
    }

    /// Resolves one end of a bond of `frame`: a node, or a port (of the
    /// body's submodel, or of an instance in the body).
    fn end(
        &mut self,
        frame: &Frame<'a>,
        endpoint: &ast::Endpoint,
        loops: &Bindings,
        record: usize,
        side: Side,
    ) -> End {
        let name = &endpoint.node.name;
        let locals = &frame.plan.locals;
        if locals.ports.contains_key(name) {
            return self.own_port(frame, endpoint, record, side);
        }
        if let Some(entry) = locals.instances.get(name).cloned() {
            let Some(def) = entry.def else {
                return End::Bad;
            };
            let Some(index) = self.check_index(
                name,
                entry.indices.as_ref(),
                endpoint.index(),
                endpoint.node.span,
                loops,
            ) else {
                return End::Bad;
            };
            let path = format!("{}{}", frame.prefix, indexed(name, index));
            return self.instance_port(&path, def, endpoint, record, side);
        }
        if let Some(i) = endpoint.index() {
            self.sink.push(
                Diagnostic::error(
                    codes::BAD_INDEX,
                    format!("`{name}` is not an array of instances"),
                )
                .with_primary(i.span, "an index here")
                .with_note("only the instances of an array are indexed"),
            );
            return End::Bad;
        }
        End::Node {
            name: format!("{}{name}", frame.prefix),
            endpoint: endpoint.clone(),
        }
    }

    /// A bond end at a port of the submodel `frame` expands: named alone
    /// (an index or a port on it is an error); the bond joins the port's
    /// point from inside.
    fn own_port(
        &mut self,
        frame: &Frame<'a>,
        endpoint: &ast::Endpoint,
        record: usize,
        side: Side,
    ) -> End {
        let name = &endpoint.node.name;
        if endpoint.index().is_some() || endpoint.port().is_some() {
            self.sink.push(
                Diagnostic::error(
                    codes::BAD_INSTANCE_PORT,
                    format!("`{name}` is a port of this submodel"),
                )
                .with_primary(endpoint.span, "a port of the submodel itself")
                .with_help(format!("name it alone: `{name}`")),
            );
            return End::Bad;
        }
        let point = self.point(&frame.path, name);
        self.out.points[point]
            .inner
            .push((record, side, endpoint.span));
        End::Port(point)
    }

    /// A bond end at the instance `path` of submodel `def`: it must name
    /// one of the submodel's ports (else an error, and the instance counts
    /// as tried); the bond joins that port's point from outside.
    fn instance_port(
        &mut self,
        path: &str,
        def: usize,
        endpoint: &ast::Endpoint,
        record: usize,
        side: Side,
    ) -> End {
        let definition = &self.library.definitions[def].decl;
        let ports: Vec<String> = definition
            .ports
            .iter()
            .map(|p| format!("`{path}.{}`", p.name))
            .collect();
        let Some(port) = endpoint.port() else {
            self.out.tried.insert(path.to_string());
            self.sink.push(
                Diagnostic::error(
                    codes::BAD_INSTANCE_PORT,
                    format!("a bond to the instance `{path}` must name one of its ports"),
                )
                .with_primary(endpoint.span, "which port?")
                .with_help(if ports.is_empty() {
                    format!("`{}` has no ports", definition.name.name)
                } else {
                    format!("write one of {}", ports.join(", "))
                }),
            );
            return End::Bad;
        };
        if !definition.ports.iter().any(|p| p.name == port.name) {
            self.out.tried.insert(path.to_string());
            let mut d = Diagnostic::error(
                codes::BAD_INSTANCE_PORT,
                format!("`{}` has no port `{}`", definition.name.name, port.name),
            )
            .with_primary(port.span, "no such port")
            .with_secondary(
                definition.name.span,
                format!("`{}` defined here", definition.name.name),
            );
            let names: Vec<&String> = definition.ports.iter().map(|p| &p.name).collect();
            d = match suggest_name(&port.name, names.iter().copied()) {
                Some(s) => d.with_help(format!("did you mean `{s}`?")),
                None if ports.is_empty() => {
                    d.with_help(format!("`{}` has no ports", definition.name.name))
                }
                None => d.with_help(format!("its ports are {}", ports.join(", "))),
            };
            self.sink.push(d);
            return End::Bad;
        }
        let point = self.point(path, &port.name);
        self.out.points[point]
            .outer
            .push((record, side, endpoint.span));
        End::Port(point)
    }
}

/// The errors of the parameters and inputs without a default to which an
/// instance gives no value, in the order of the submodel's text.
fn missing_arguments(
    decl: &ast::InstanceDecl,
    definition: &ast::SubmodelDecl,
    plan: &Plan,
    args: &HashMap<String, Given>,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let mut missing: Vec<(&String, Span, &str)> = plan
        .locals
        .values
        .iter()
        .filter_map(|(name, (value, span))| match value {
            Value::Param { default: false } => Some((name, *span, "parameter")),
            Value::Input { default: false } => Some((name, *span, "input")),
            _ => None,
        })
        .filter(|(name, _, _)| !args.contains_key(*name))
        .collect();
    missing.sort_by_key(|(_, span, _)| *span);
    for (name, span, what) in missing {
        out.push(
            Diagnostic::error(
                codes::MISSING_ARGUMENT,
                format!(
                    "the instance `{}` gives no value to the {what} `{name}`",
                    decl.name.name
                ),
            )
            .with_primary(decl.name.span, format!("`{name}` missing"))
            .with_secondary(
                span,
                format!(
                    "the {what} of `{}`, without a default",
                    definition.name.name
                ),
            )
            .with_help(format!(
                "give it a value: `{} {}(..., {name} = ...)`",
                decl.submodel.name, decl.name.name
            )),
        );
    }
    out
}

/// The error of an instance's argument that names no parameter or input
/// of its submodel (`found`: what the name is there, if anything).
fn not_settable(
    arg: &ast::Arg,
    found: Option<&(Value, Span)>,
    definition: &ast::SubmodelDecl,
    plan: &Plan,
) -> Diagnostic {
    let what = match found {
        Some((Value::Signal, _)) => format!(
            "`{}` is a signal of `{}`, not a parameter or input",
            arg.name.name, definition.name.name
        ),
        Some((Value::Function, _)) => format!(
            "`{}` is a function of `{}`, not a parameter or input",
            arg.name.name, definition.name.name
        ),
        Some((Value::Table, _)) => format!(
            "`{}` is a table of `{}`, not a parameter or input",
            arg.name.name, definition.name.name
        ),
        _ => format!(
            "`{}` has no parameter or input `{}`",
            definition.name.name, arg.name.name
        ),
    };
    let settable = plan
        .locals
        .values
        .iter()
        .filter(|(_, (v, _))| matches!(v, Value::Param { .. } | Value::Input { .. }))
        .map(|(n, _)| n);
    let d = Diagnostic::error(codes::BAD_INSTANCE_ARGUMENT, what)
        .with_primary(arg.name.span, "not settable here")
        .with_secondary(
            definition.name.span,
            format!("`{}` defined here", definition.name.name),
        );
    match suggest_name(&arg.name.name, settable) {
        Some(s) => d.with_help(format!("did you mean `{s}`?")),
        None => d,
    }
}
