//! Name resolution of expressions, with the visibility rules of each context.
//!
//! What an expression may see depends on where it stands: a parameter sees
//! numbers and other parameters; a source value also sees time; a law sees
//! its element's port variables, signals and the graph's variables. A name
//! that is out of sight is `E0012`, an unknown one `E0003`. User functions
//! are inlined here, so later stages only meet built-ins.

use super::expr::{Builtin, Expr, ExprKind, ParamId, SignalId, TableId};
use super::{Bond, Node, NodeKind};
pub use crate::diagnostics::suggest;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::slots::Slots;
use crate::syntax::ast::{self, JunctionKind, PortVariable};
use crate::syntax::Span;
use foldhash::{HashMap, HashMapExt};
use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};

/// What a value name denotes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum ValueDef {
    Param(ParamId),
    Signal(SignalId),
    Function(usize),
    Table(TableId),
}

/// Where an expression stands, which decides what it may see.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Context {
    /// A parameter, an initial value or a setting: numbers and parameters.
    Constant,
    /// The value of an unmodulated element: Se and Sf also see time; TF and
    /// GY see only numbers and parameters.
    Unmodulated { time: bool },
    /// A signal, an output or a modulated value: also signals and graph variables.
    Signal,
    /// A constitutive law of an element: also that element's port variables.
    Law(NodeIndex),
}

impl Context {
    fn sees_time(self) -> bool {
        !matches!(
            self,
            Context::Constant | Context::Unmodulated { time: false }
        )
    }

    fn sees_graph(self) -> bool {
        matches!(self, Context::Signal | Context::Law(_))
    }
}

/// The graph's nodes or its bonds by name: their indices in [`Slots`],
/// the names read from the graph itself (4 bytes a slot, where a map would
/// hold a `&str` and an index, 24 bytes).
#[derive(Debug, Default)]
pub(super) struct ByName(Slots);

impl ByName {
    /// Room for `n` names before the table grows.
    pub fn with_capacity(n: usize) -> ByName {
        ByName(Slots::with_capacity(n))
    }

    /// The node named `name`, of the nodes added.
    pub fn node(&self, graph: &DiGraph<Node, Bond>, name: &str) -> Option<NodeIndex> {
        let node = |i: u32| NodeIndex::new(i as usize);
        self.0
            .find(name, |i| *graph[node(i)].name == *name)
            .map(node)
    }

    /// Adds a node of `graph` (its name is not taken).
    pub fn add_node(&mut self, graph: &DiGraph<Node, Bond>, node: NodeIndex) {
        let name = |i: u32| &*graph[NodeIndex::new(i as usize)].name;
        self.0.insert(node.index() as u32, name);
    }

    /// The bond named `name`, of the bonds added.
    pub fn bond(&self, graph: &DiGraph<Node, Bond>, name: &str) -> Option<EdgeIndex> {
        let bond = |i: u32| EdgeIndex::new(i as usize);
        self.0
            .find(name, |i| *graph[bond(i)].name == *name)
            .map(bond)
    }

    /// Adds a bond of `graph` (its name is not taken).
    pub fn add_bond(&mut self, graph: &DiGraph<Node, Bond>, bond: EdgeIndex) {
        let name = |i: u32| &*graph[EdgeIndex::new(i as usize)].name;
        self.0.insert(bond.index() as u32, name);
    }
}

/// The names of the nodes of `graph`, for suggestions.
pub(super) fn node_names(graph: &DiGraph<Node, Bond>) -> impl Iterator<Item = &str> {
    graph.node_weights().map(|n| &*n.name)
}

/// The names of the bonds of `graph`, for suggestions.
pub(super) fn bond_names(graph: &DiGraph<Node, Bond>) -> impl Iterator<Item = &str> {
    graph.edge_weights().map(|b| &*b.name)
}

/// The names an expression can be resolved against.
pub(super) struct Names<'a> {
    pub values: &'a HashMap<&'a str, ValueDef>,
    /// Every node of `graph`, by name.
    pub nodes: &'a ByName,
    /// Every bond of `graph`, by name.
    pub bonds: &'a ByName,
    pub graph: &'a DiGraph<Node, super::Bond>,
    pub functions: &'a [ast::FnDecl],
    /// The span of each table's name, by [`TableId`].
    pub tables: &'a [Span],
}

/// Resolves expressions, reporting into a sink and recording what was used.
pub(super) struct Resolver<'a, 's> {
    pub names: Names<'a>,
    pub sink: &'s mut Sink,
    /// Value names used by any resolved expression (for unused warnings).
    pub used: foldhash::HashSet<ValueDef>,
    /// Signals used by the expression being resolved (for ordering signals).
    pub signal_deps: Vec<SignalId>,
    /// Parameters used by the expression being resolved (for ordering parameters).
    pub param_deps: Vec<ParamId>,
    /// What the context name says when an error mentions it, e.g. "a parameter".
    pub what: &'static str,
    /// The stack of functions being inlined, to catch recursion.
    inlining: Vec<usize>,
    /// Where each function being inlined was called (parallel to `inlining`).
    call_sites: Vec<Span>,
    /// Argument bindings of the function being inlined, with their sizes.
    bindings: Vec<HashMap<String, (Expr, usize)>>,
    /// The budget of inlining (see [`Expansion`]).
    expansion: Expansion,
}

/// The most nodes inlining may add to one expression.
pub const MAX_INLINED_PER_EXPRESSION: usize = 200_000;

/// The most nodes inlining may add to the whole model.
pub const MAX_INLINED_TOTAL: usize = 2_000_000;

/// What inlining has cost so far. Functions are inlined, so a function
/// that calls another twice doubles the size at every level (30 levels
/// would be a billion nodes): the nodes that inlining adds are counted and
/// bounded, per expression and for the model, and the call that goes past
/// the bound is `E0024`.
#[derive(Debug, Default)]
struct Expansion {
    /// How deep `resolve` is nested: 0 outside, 1 in a top-level expression.
    level: usize,
    /// Nodes added by inlining to the current top-level expression.
    here: usize,
    /// Nodes added by inlining to the whole model.
    total: usize,
    /// The current top-level expression went past the bound: the rest of
    /// it resolves to NaN.
    exhausted: bool,
    /// `E0024` was reported for the whole model's bound.
    reported_total: bool,
}

impl<'a, 's> Resolver<'a, 's> {
    pub fn new(names: Names<'a>, sink: &'s mut Sink) -> Self {
        Resolver {
            names,
            sink,
            used: Default::default(),
            signal_deps: Vec::new(),
            param_deps: Vec::new(),
            what: "an expression",
            inlining: Vec::new(),
            call_sites: Vec::new(),
            bindings: Vec::new(),
            expansion: Expansion::default(),
        }
    }

    /// Resolves `expr` in `context`. Errors are reported; the result then
    /// holds a NaN in place of what failed, so checking can go on.
    pub fn resolve(&mut self, expr: &ast::Expr, context: Context) -> Expr {
        if self.expansion.level == 0 {
            self.expansion.here = 0;
            self.expansion.exhausted = false;
        }
        self.expansion.level += 1;
        let resolved = crate::stack::guard(|| self.resolve_here(expr, context));
        self.expansion.level -= 1;
        resolved
    }

    /// Counts `nodes` added by inlining; false (and `E0024` once) past the bound.
    fn charge(&mut self, nodes: usize) -> bool {
        if self.inlining.is_empty() {
            return true;
        }
        let e = &mut self.expansion;
        if e.exhausted {
            return false;
        }
        e.here += nodes;
        e.total += nodes;
        let whole_model = e.total > MAX_INLINED_TOTAL;
        if e.here <= MAX_INLINED_PER_EXPRESSION && !whole_model {
            return true;
        }
        e.exhausted = true;
        if whole_model && std::mem::replace(&mut e.reported_total, true) {
            return false;
        }
        let function = &self.names.functions[self.inlining[0]];
        let (message, note) = if whole_model {
            (
                format!("inlining functions makes the model larger than {MAX_INLINED_TOTAL} terms"),
                "every call is replaced by the function's body; the calls of the whole model add up past the bound".to_string(),
            )
        } else {
            (
                format!(
                    "inlining `{}` makes this expression larger than {MAX_INLINED_PER_EXPRESSION} terms",
                    function.name.name
                ),
                "every call is replaced by the function's body, so a function that uses an argument or calls another function twice doubles the size at every level".to_string(),
            )
        };
        self.sink.push(
            Diagnostic::error(codes::INLINE_LIMIT, message)
                .with_primary(self.call_sites[0], "this call")
                .with_secondary(function.name.span, "function defined here")
                .with_note(note)
                .with_help(
                    "compute a value once with `let` (a signal) or `param` and use its name",
                ),
        );
        false
    }

    fn resolve_here(&mut self, expr: &ast::Expr, context: Context) -> Expr {
        let span = expr.span;
        if !self.charge(1) {
            return Self::nan(span);
        }
        let kind = match &expr.kind {
            ast::ExprKind::Number(v) => ExprKind::Number(*v),
            ast::ExprKind::Path(path) => return self.path(path, context),
            ast::ExprKind::BondVar { var, bond } => {
                // After elaboration a bond's path is one segment, its full name.
                let name = bond.text();
                if !context.sees_graph() {
                    self.invisible(span, &format!("{}[{}]", var.letter(), name), context);
                    ExprKind::Number(f64::NAN)
                } else if let Some(edge) = self.names.bonds.bond(self.names.graph, &name) {
                    ExprKind::BondVar {
                        bond: edge,
                        var: *var,
                    }
                } else {
                    let mut d = Diagnostic::error(
                        codes::UNDEFINED_NAME,
                        format!("there is no bond `{name}`"),
                    )
                    .with_primary(bond.span, "no bond has this number or name");
                    if let Some(s) = suggest(&name, bond_names(self.names.graph)) {
                        d = d.with_help(format!("did you mean bond `{s}`?"));
                    }
                    self.sink.push(d);
                    ExprKind::Number(f64::NAN)
                }
            }
            ast::ExprKind::Unary(op, a) => ExprKind::Unary(*op, Box::new(self.resolve(a, context))),
            ast::ExprKind::Binary(op, a, b) => ExprKind::Binary(
                *op,
                Box::new(self.resolve(a, context)),
                Box::new(self.resolve(b, context)),
            ),
            ast::ExprKind::If {
                cond,
                then,
                otherwise,
            } => ExprKind::If {
                cond: Box::new(self.resolve(cond, context)),
                then: Box::new(self.resolve(then, context)),
                otherwise: Box::new(self.resolve(otherwise, context)),
            },
            ast::ExprKind::Call { name, args } => return self.call(name, args, span, context),
        };
        Expr { kind, span }
    }

    fn nan(span: Span) -> Expr {
        Expr {
            kind: ExprKind::Number(f64::NAN),
            span,
        }
    }

    /// Resolves the arguments of a call that failed, so that their own
    /// errors are reported and the names they use count as used.
    fn discard_args(&mut self, args: &[ast::Expr], context: Context) {
        for arg in args {
            self.resolve(arg, context);
        }
    }

    /// A call: of a built-in, of a table, or of a `fn` of the model (inlined).
    fn call(
        &mut self,
        name: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
        context: Context,
    ) -> Expr {
        if let Some(builtin) = Builtin::from_name(&name.name) {
            return self.builtin_call(builtin, name, args, span, context);
        }
        match self.names.values.get(name.name.as_str()).copied() {
            Some(ValueDef::Table(id)) => self.table_call(id, name, args, span, context),
            Some(ValueDef::Function(index)) => self.inline_call(index, name, args, span, context),
            _ => {
                self.unknown_function(name);
                self.discard_args(args, context);
                Self::nan(span)
            }
        }
    }

    /// A built-in called with its arity, where it is visible.
    fn builtin_call(
        &mut self,
        builtin: Builtin,
        name: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
        context: Context,
    ) -> Expr {
        let (lo, hi) = builtin.arity();
        if args.len() < lo || args.len() > hi {
            let expected = if lo == hi {
                format!("{lo}")
            } else {
                format!("{lo} or {hi}")
            };
            self.sink.push(
                Diagnostic::error(
                    codes::ARITY,
                    arity_message(&name.name, &expected, hi == 1, args.len()),
                )
                .with_primary(span, format!("expected {expected}")),
            );
            self.discard_args(args, context);
            return Self::nan(span);
        }
        if builtin.is_time_function() && !context.sees_time() {
            self.invisible(
                span,
                &format!("{}(..), a function of time", name.name),
                context,
            );
            self.discard_args(args, context);
            return Self::nan(span);
        }
        let resolved = args.iter().map(|a| self.resolve(a, context)).collect();
        Expr {
            kind: ExprKind::Call(builtin, resolved),
            span,
        }
    }

    /// A call of the model's function `index`, inlined: its body resolved
    /// with its parameters bound to the resolved arguments (`E0011` when it
    /// calls itself, `E0006` for a wrong number of arguments).
    fn inline_call(
        &mut self,
        index: usize,
        name: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
        context: Context,
    ) -> Expr {
        self.used.insert(ValueDef::Function(index));
        let function = &self.names.functions[index];
        if self.inlining.contains(&index) {
            self.sink.push(
                Diagnostic::error(
                    codes::DEFINITION_CYCLE,
                    format!("function `{}` calls itself", function.name.name),
                )
                .with_primary(name.span, "recursive call")
                .with_secondary(function.name.span, "function defined here")
                .with_note("functions are inlined, so they cannot be recursive"),
            );
            return Self::nan(span);
        }
        let n_params = function.params.len();
        if args.len() != n_params {
            self.sink.push(
                Diagnostic::error(
                    codes::ARITY,
                    arity_message(
                        &function.name.name,
                        &n_params.to_string(),
                        n_params == 1,
                        args.len(),
                    ),
                )
                .with_primary(span, format!("expected {n_params}"))
                .with_secondary(function.name.span, "function defined here"),
            );
            self.discard_args(args, context);
            return Self::nan(span);
        }
        let mut binding = HashMap::new();
        for (param, arg) in function.params.iter().zip(args) {
            let value = self.resolve(arg, context);
            let size = node_count(&value);
            binding.insert(param.name.clone(), (value, size));
        }
        let body = function.body.clone();
        self.inlining.push(index);
        self.call_sites.push(span);
        self.bindings.push(binding);
        // Inside a function body, bare port letters are not the caller's ports.
        let body_context = match context {
            Context::Law(_) => Context::Signal,
            other => other,
        };
        let mut result = self.resolve(&body, body_context);
        self.bindings.pop();
        self.call_sites.pop();
        self.inlining.pop();
        result.span = span;
        result
    }

    /// `E0005` for a call of a function that does not exist, with the
    /// nearest name, the built-ins and the model's own functions and tables.
    fn unknown_function(&mut self, name: &ast::Ident) {
        let mut d = Diagnostic::error(
            codes::UNKNOWN_FUNCTION,
            format!("there is no function `{}`", name.name),
        )
        .with_primary(name.span, "not a built-in or a `fn` of this model");
        let own: Vec<String> = self
            .names
            .values
            .iter()
            .filter(|(_, def)| matches!(def, ValueDef::Function(_) | ValueDef::Table(_)))
            .map(|(n, _)| n.to_string())
            .collect();
        let builtins: Vec<String> = Builtin::ALL.iter().map(|b| b.name().to_string()).collect();
        let candidates: Vec<String> = builtins.iter().chain(&own).cloned().collect();
        let lookup_like = ["interp", "interp1", "lookup", "table", "tab", "csv"]
            .contains(&name.name.to_ascii_lowercase().as_str());
        if let Some(s) = suggest(&name.name, candidates.iter()) {
            d = d.with_help(format!("did you mean `{s}`?"));
            self.used.extend(self.names.values.get(s.as_str()).copied());
        } else if lookup_like {
            d = d.with_help("data to interpolate is a table, called like a function: `table xv = [0, 0; 0.1, 1e-3]` or `table xv = csv(\"xv.csv\", \"t\", \"xv\")`, then `xv(t)`");
        }
        d = d.with_note(format!(
            "the built-in functions are {}",
            builtins.join(", ")
        ));
        if !own.is_empty() {
            let mut own = own;
            own.sort();
            d = d.with_note(format!(
                "this model defines {}",
                own.iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        self.sink.push(d);
    }

    /// `xv(u)`: a table at one argument, visible where time is.
    fn table_call(
        &mut self,
        id: TableId,
        name: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
        context: Context,
    ) -> Expr {
        self.used.insert(ValueDef::Table(id));
        if args.len() != 1 {
            self.sink.push(
                Diagnostic::error(
                    codes::ARITY,
                    format!(
                        "the table `{}` takes 1 argument, but {} {} given",
                        name.name,
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .with_primary(span, "expected 1")
                .with_secondary(self.names.tables[id.0], "table defined here")
                .with_help(format!(
                    "a table is a function of one value: `{}(t)`, `{}(x)`",
                    name.name, name.name
                )),
            );
            self.discard_args(args, context);
            return Self::nan(span);
        }
        if !context.sees_time() {
            self.invisible(span, &format!("the table `{}`", name.name), context);
            self.discard_args(args, context);
            return Self::nan(span);
        }
        let arg = self.resolve(&args[0], context);
        Expr {
            kind: ExprKind::Table(id, Box::new(arg)),
            span,
        }
    }

    fn invisible(&mut self, span: Span, what: &str, context: Context) {
        let help = match context {
            Context::Constant => "parameters, initial values and settings may use only numbers and parameters",
            Context::Unmodulated { time: true } => "a value that follows a signal of the graph needs a modulated source: write MSe or MSf",
            Context::Unmodulated { time: false } => "a modulus that varies needs a modulated element: write MTF or MGY",
            Context::Signal => "port variables belong to an element's laws; name them with the element: `C14.q`, `Rx.h.e`",
            Context::Law(_) => "check the name of the port and the variable",
        };
        let code = if matches!(context, Context::Unmodulated { .. }) {
            codes::MODULATED_CONSTANT
        } else {
            codes::INVISIBLE_VARIABLE
        };
        self.sink.push(
            Diagnostic::error(code, format!("{} cannot use {}", self.what, what))
                .with_primary(span, "not visible here")
                .with_help(help),
        );
    }

    /// A path in an expression: a name alone ([`Self::name`]) or dotted
    /// ([`Self::dotted`]).
    fn path(&mut self, path: &ast::Path, context: Context) -> Expr {
        if path.segments.len() == 1 {
            self.name(&path.segments[0], path.span, context)
        } else {
            self.dotted(path, context)
        }
    }

    /// A name alone, looked up in order: a function's argument (inside a
    /// function only arguments, parameters, signals and time are visible),
    /// a port variable of the law's own element (`e`, `f`, `q`, `p`), time
    /// `t`, `pi`, then a parameter or a signal; anything else is an error
    /// (NaN in its place).
    fn name(&mut self, first: &ast::Ident, span: Span, context: Context) -> Expr {
        if let Some(bound) = self.bound(&first.name, span) {
            return bound;
        }
        if self.bindings.is_empty() {
            if let Context::Law(node) = context {
                if let Some(var) = PortVariable::from_letter(&first.name) {
                    return self.own_port_var(node, None, var, span);
                }
            }
        }
        match first.name.as_str() {
            "t" => {
                if context.sees_time() {
                    return Expr {
                        kind: ExprKind::Time,
                        span,
                    };
                }
                self.invisible(span, "time `t`", context);
                return Self::nan(span);
            }
            "pi" => {
                return Expr {
                    kind: ExprKind::Number(std::f64::consts::PI),
                    span,
                }
            }
            _ => {}
        }
        match self.value(first, span, context) {
            Some(expr) => expr,
            None => self.undefined(first, span),
        }
    }

    /// The argument bound to `name` in the innermost function being
    /// inlined that binds it, at `span`, its size charged to the inlining
    /// budget ([`Self::charge`]: NaN past it); `None` if no argument is.
    fn bound(&mut self, name: &str, span: Span) -> Option<Expr> {
        let size = self
            .bindings
            .iter()
            .rev()
            .find_map(|binding| binding.get(name))
            .map(|(_, size)| *size)?;
        if !self.charge(size) {
            return Some(Self::nan(span));
        }
        let (bound, _) = self
            .bindings
            .iter()
            .rev()
            .find_map(|binding| binding.get(name))?;
        let mut bound = bound.clone();
        bound.span = span;
        Some(bound)
    }

    /// A model-level value named `first`: a parameter, or a signal where
    /// the graph is visible. A function or table used as a value is an
    /// error (NaN); `None` when nothing of that name is defined.
    fn value(&mut self, first: &ast::Ident, span: Span, context: Context) -> Option<Expr> {
        let def = self.names.values.get(first.name.as_str()).copied()?;
        self.used.insert(def);
        match def {
            ValueDef::Param(id) => {
                self.param_deps.push(id);
                Some(Expr {
                    kind: ExprKind::Param(id),
                    span,
                })
            }
            ValueDef::Signal(id) => {
                if !context.sees_graph() {
                    self.invisible(span, &format!("the signal `{}`", first.name), context);
                    return Some(Self::nan(span));
                }
                self.signal_deps.push(id);
                Some(Expr {
                    kind: ExprKind::Signal(id),
                    span,
                })
            }
            ValueDef::Function(_) | ValueDef::Table(_) => {
                let what = if matches!(def, ValueDef::Table(_)) {
                    "table"
                } else {
                    "function"
                };
                self.sink.push(
                    Diagnostic::error(
                        codes::UNDEFINED_NAME,
                        format!("`{}` is a {what}, not a value", first.name),
                    )
                    .with_primary(span, "used as a value")
                    .with_help(format!("call it: `{}(...)`", first.name)),
                );
                Some(Self::nan(span))
            }
        }
    }

    /// The error (`E0003`) of a name that is nothing in this model (NaN in
    /// its place): the help names a variable when it is a node, else the
    /// nearest value name, which then counts as used (no `W0005` follows
    /// the typo).
    fn undefined(&mut self, first: &ast::Ident, span: Span) -> Expr {
        let mut d = Diagnostic::error(
            codes::UNDEFINED_NAME,
            format!("cannot find `{}` in this model", first.name),
        )
        .with_primary(span, "not defined");
        if let Some(node) = self.names.nodes.node(self.names.graph, &first.name) {
            let var = match &self.names.graph[node].kind {
                NodeKind::Junction(JunctionKind::Zero) => "e",
                NodeKind::Junction(JunctionKind::One) => "f",
                NodeKind::Element(_) => "e",
            };
            d = d.with_help(format!(
                "`{}` is a node; name one of its variables, such as `{}.{}`",
                first.name, first.name, var
            ));
        } else if let Some(s) = suggest(&first.name, self.names.values.keys()) {
            d = d.with_help(format!("did you mean `{s}`?"));
            self.used.extend(self.names.values.get(s.as_str()).copied());
        }
        self.sink.push(d);
        Self::nan(span)
    }

    /// A dotted path: a port variable of the law's own element (`p.e`,
    /// outside functions), or a variable of a node where the graph is
    /// visible ([`Self::node_var`]).
    fn dotted(&mut self, path: &ast::Path, context: Context) -> Expr {
        let span = path.span;
        let segments = &path.segments;
        let first = &segments[0];
        if let Context::Law(node) = context {
            if self.bindings.is_empty() && segments.len() == 2 {
                if let Some(element) = element_of(self.names.graph, node) {
                    if element.ports.iter().any(|p| p.name == first.name) {
                        if let Some(var) = PortVariable::from_letter(&segments[1].name) {
                            return self.own_port_var(node, Some(first), var, span);
                        }
                    }
                }
            }
        }
        let Some(node) = self.names.nodes.node(self.names.graph, &first.name) else {
            let mut d = Diagnostic::error(
                codes::UNDEFINED_NAME,
                format!("there is no junction or element `{}`", first.name),
            )
            .with_primary(first.span, "not defined");
            if let Some(s) = suggest(&first.name, node_names(self.names.graph)) {
                d = d.with_help(format!("did you mean `{s}`?"));
            }
            self.sink.push(d);
            return Self::nan(span);
        };
        if !context.sees_graph() {
            self.invisible(
                span,
                &format!("the graph variable `{}`", path.text()),
                context,
            );
            return Self::nan(span);
        }
        self.node_var(node, &segments[1..], span, path)
    }

    fn node_var(
        &mut self,
        node: NodeIndex,
        rest: &[ast::Ident],
        span: Span,
        path: &ast::Path,
    ) -> Expr {
        let graph = self.names.graph;
        let name = &graph[node].name;
        let bad = |this: &mut Self, help: String| {
            this.sink.push(
                Diagnostic::error(
                    codes::INVISIBLE_VARIABLE,
                    format!("`{}` is not a variable of `{}`", path.text(), name),
                )
                .with_primary(span, "no such variable")
                .with_help(help),
            );
            Self::nan(span)
        };
        match &graph[node].kind {
            NodeKind::Junction(kind) => {
                let (letter, var) = match kind {
                    JunctionKind::Zero => ("e", PortVariable::Effort),
                    JunctionKind::One => ("f", PortVariable::Flow),
                };
                if rest.len() == 1 && rest[0].name == letter {
                    Expr {
                        kind: ExprKind::JunctionVar { node, var },
                        span,
                    }
                } else {
                    bad(
                        self,
                        format!(
                            "a {}-junction has one common variable, `{}.{}`; name a single bond's variable as `e[N]` or `f[N]`",
                            if *kind == JunctionKind::Zero { 0 } else { 1 },
                            name,
                            letter
                        ),
                    )
                }
            }
            NodeKind::Element(element) => {
                let (port, var_ident) = if element.ports.len() == 1 && rest.len() == 1 {
                    (0, &rest[0])
                } else if rest.len() == 2 {
                    match element.ports.iter().position(|p| p.name == rest[0].name) {
                        Some(port) => (port, &rest[1]),
                        None => {
                            let ports: Vec<&str> =
                                element.ports.iter().map(|p| p.name.as_str()).collect();
                            return bad(
                                self,
                                format!("`{}` has the ports {}", name, ports.join(", ")),
                            );
                        }
                    }
                } else {
                    let ports: Vec<String> = element
                        .ports
                        .iter()
                        .map(|p| match (element.kind.is_two_port(), p.bond) {
                            (true, Some(b)) => format!("`e[{}]`", graph[b].name),
                            _ => format!("`{}.{}.e`", name, p.name),
                        })
                        .collect();
                    return bad(
                        self,
                        if element.ports.len() == 1 {
                            format!("write `{name}.e`, `{name}.f`, or the energy variable `{name}.q` (C) / `{name}.p` (I)")
                        } else {
                            format!("name a port: {}", ports.join(", "))
                        },
                    );
                };
                match PortVariable::from_letter(&var_ident.name) {
                    Some(var) if energy_variable_allowed(element.kind, var) => Expr {
                        kind: ExprKind::PortVar { node, port, var },
                        span,
                    },
                    _ => bad(
                        self,
                        format!(
                            "the variables of {} {} port are {}",
                            article(element.kind),
                            element.kind.keyword(),
                            allowed_letters(element.kind)
                        ),
                    ),
                }
            }
        }
    }

    fn own_port_var(
        &mut self,
        node: NodeIndex,
        port: Option<&ast::Ident>,
        var: PortVariable,
        span: Span,
    ) -> Expr {
        let graph = self.names.graph;
        let Some(element) = element_of(graph, node) else {
            return Self::nan(span);
        };
        let port_index = match port {
            Some(p) => element.ports.iter().position(|q| q.name == p.name),
            None if element.ports.len() == 1 => Some(0),
            None => None,
        };
        let Some(port_index) = port_index else {
            let ports: Vec<String> = element
                .ports
                .iter()
                .map(|p| format!("`{}.{}`", p.name, var.letter()))
                .collect();
            self.sink.push(
                Diagnostic::error(
                    codes::INVISIBLE_VARIABLE,
                    format!(
                        "`{}` is ambiguous on the multiport `{}`",
                        var.letter(),
                        graph[node].name
                    ),
                )
                .with_primary(span, "which port?")
                .with_help(format!("name the port: {}", ports.join(" or "))),
            );
            return Self::nan(span);
        };
        if !energy_variable_allowed(element.kind, var) {
            self.sink.push(
                Diagnostic::error(
                    codes::INVISIBLE_VARIABLE,
                    format!(
                        "a {} has no variable `{}`",
                        element.kind.keyword(),
                        var.letter()
                    ),
                )
                .with_primary(span, "not a variable of this element")
                .with_note(format!(
                    "the variables of {} {} port are {}",
                    article(element.kind),
                    element.kind.keyword(),
                    allowed_letters(element.kind)
                )),
            );
            return Self::nan(span);
        }
        Expr {
            kind: ExprKind::PortVar {
                node,
                port: port_index,
                var,
            },
            span,
        }
    }
}

fn element_of(graph: &DiGraph<Node, super::Bond>, node: NodeIndex) -> Option<&super::Element> {
    match &graph[node].kind {
        NodeKind::Element(e) => Some(e),
        NodeKind::Junction(_) => None,
    }
}

/// Whether an element kind has the given port variable: every element has
/// `e` and `f`; only a C has `q` and only an I has `p`.
pub(super) fn energy_variable_allowed(kind: ast::ElementKind, var: PortVariable) -> bool {
    match var {
        PortVariable::Effort | PortVariable::Flow => true,
        PortVariable::Displacement => kind == ast::ElementKind::C,
        PortVariable::Momentum => kind == ast::ElementKind::I,
    }
}

fn article(kind: ast::ElementKind) -> &'static str {
    if kind == ast::ElementKind::I {
        "an"
    } else {
        "a"
    }
}

fn allowed_letters(kind: ast::ElementKind) -> &'static str {
    match kind {
        ast::ElementKind::C => "`e`, `f` and `q`",
        ast::ElementKind::I => "`e`, `f` and `p`",
        _ => "`e` and `f`",
    }
}
/// The number of nodes of an expression.
fn node_count(expr: &Expr) -> usize {
    let mut n = 0;
    expr.walk(&mut |_| n += 1);
    n
}

/// The message of a call with the wrong number of arguments.
fn arity_message(name: &str, expected: &str, one: bool, given: usize) -> String {
    format!(
        "`{}` takes {} argument{}, but {} {} given",
        name,
        expected,
        if one { "" } else { "s" },
        given,
        if given == 1 { "was" } else { "were" }
    )
}
