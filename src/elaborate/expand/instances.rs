//! Instances: an instance's size (one or an array over a range), the
//! values it gives its submodel's parameters and inputs (checked: known,
//! settable, none missing), and its body expanded in a frame of its own.
//!
//! An instance past the depth or the count limit is reported and not
//! expanded, so that a recursive or runaway model stops.

use super::{Expander, Frame, Given};
use crate::diagnostics::Diagnostic;
use crate::elaborate::index::{self, indexed, Bindings};
use crate::elaborate::plan::{self, Plan, Value};
use crate::elaborate::rename::Ctx;
use crate::elaborate::{codes, suggest_name, Instance, MAX_DEPTH, MAX_INSTANCES};
use crate::syntax::ast::{self, InstanceIndex, Item};
use crate::syntax::Span;
use foldhash::{HashMap, HashMapExt};
use std::rc::Rc;

impl<'a> Expander<'a> {
    pub(super) fn instance(
        &mut self,
        frame: &Frame<'a>,
        decl: &ast::InstanceDecl,
        loops: &Bindings,
    ) {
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
            crate::elaborate::unused::check(
                &self.library.definitions[def].decl,
                &child.plan,
                self.sink,
            );
        }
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
