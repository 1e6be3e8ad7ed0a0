//! The plan of a body (a submodel's, or the model's own): its statements
//! with `for` loops unrolled, and the names it declares.
//!
//! A plan depends on the definition alone, never on an instance (loop
//! bounds are integers), so it is made once per submodel and the errors it
//! finds are reported once, at the definition.

use super::index::{self, Bindings};
use super::load::Library;
use super::{codes, library, suggest_name};
use crate::diagnostics::{Diagnostic, Sink};
use crate::syntax::ast::{self, InstanceIndex, Item};
use crate::syntax::Span;
use foldhash::{HashMap, HashSet, HashSetExt};
use std::rc::Rc;

/// What a value name of a body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Value {
    /// A parameter; `default` when it has a value of its own.
    Param {
        default: bool,
    },
    /// An input signal; `default` when it has a value of its own.
    Input {
        default: bool,
    },
    Signal,
    Function,
    Table,
}

/// An instance name of a body: one instance, or an array of them.
#[derive(Debug, Clone)]
pub(super) struct InstanceEntry {
    /// The submodel, when it exists.
    pub def: Option<usize>,
    /// `None` for one instance; the indices declared for an array.
    pub indices: Option<HashSet<i64>>,
    /// Where the name is first declared.
    pub span: Span,
}

/// The names a body declares.
#[derive(Debug, Default)]
pub(super) struct Locals {
    pub values: HashMap<String, (Value, Span)>,
    /// Junctions and elements.
    pub nodes: HashMap<String, Span>,
    pub instances: HashMap<String, InstanceEntry>,
    /// The body's own power ports (a submodel's), with their declarations.
    pub ports: HashMap<String, Span>,
}

/// A statement with the values of the loop variables around it.
pub(super) type Statement<'a> = (&'a Item, Rc<Vec<(String, i64)>>);

/// A body's statements, loops unrolled: each with the values of the loop
/// variables around it.
#[derive(Debug)]
pub(super) struct Plan<'a> {
    pub items: Vec<Statement<'a>>,
    pub locals: Locals,
}

/// How many statements all unrolled loops of one body may give.
const MAX_UNROLLED: usize = 500_000;

/// Makes the plan of a body in `scope` with the given ports.
pub(super) fn plan<'a>(
    library: &Library,
    scope: usize,
    items: &'a [Item],
    ports: &[ast::Ident],
    sink: &mut Sink,
) -> Plan<'a> {
    let mut plan = Plan {
        items: Vec::new(),
        locals: Locals::default(),
    };
    for port in ports {
        if let Some(&first) = plan.locals.ports.get(&port.name) {
            duplicate(sink, "port", &port.name, port.span, first);
        } else {
            plan.locals.ports.insert(port.name.clone(), port.span);
        }
    }
    let mut loops = Vec::new();
    let mut reported = HashSet::new();
    unroll(
        items,
        &mut loops,
        &mut plan.items,
        false,
        &mut reported,
        sink,
    );
    for (item, loops) in &plan.items {
        declare(library, scope, &mut plan.locals, item, loops, sink);
    }
    plan
}

fn duplicate(sink: &mut Sink, what: &str, name: &str, again: Span, first: Span) {
    sink.push(
        Diagnostic::error(
            codes::DUPLICATE_NAME,
            format!("the {what} `{name}` is defined twice"),
        )
        .with_primary(again, "defined again here")
        .with_secondary(first, "first defined here")
        .with_help("rename one of them"),
    );
}

/// Unrolls `for` loops; `in_loop` when inside one (only instances, bonds
/// and loops may stand there). `reported` keeps a misplaced statement from
/// being reported once per iteration. `false` when the body was found too
/// large (reported once): every enclosing loop stops too.
fn unroll<'a>(
    items: &'a [Item],
    loops: &mut Vec<(String, i64)>,
    out: &mut Vec<Statement<'a>>,
    in_loop: bool,
    reported: &mut HashSet<Span>,
    sink: &mut Sink,
) -> bool {
    let bindings = Rc::new(loops.clone());
    for item in items {
        match item {
            Item::For(decl) => {
                if loops.iter().any(|(v, _)| *v == decl.var.name) {
                    if reported.insert(decl.var.span) {
                        sink.push(
                            Diagnostic::error(
                                codes::DUPLICATE_NAME,
                                format!("the loop variable `{}` is already in use", decl.var.name),
                            )
                            .with_primary(decl.var.span, "used by an enclosing loop")
                            .with_help("give the inner loop another variable"),
                        );
                    }
                    continue;
                }
                let bounds = (index::eval(&decl.from, loops), index::eval(&decl.to, loops));
                let (from, to) = match bounds {
                    (Ok(from), Ok(to)) => (from, to),
                    (Err(d), _) | (_, Err(d)) => {
                        if reported.insert(decl.span) {
                            sink.push(*d);
                        }
                        continue;
                    }
                };
                let count = usize::try_from(to.saturating_sub(from).saturating_add(1)).unwrap_or(0);
                if out
                    .len()
                    .saturating_add(count.saturating_mul(decl.items.len()))
                    > MAX_UNROLLED
                {
                    too_large(sink, decl.span, count);
                    return false;
                }
                for value in from..=to {
                    loops.push((decl.var.name.clone(), value));
                    let complete = unroll(&decl.items, loops, out, true, reported, sink);
                    loops.pop();
                    if !complete {
                        return false;
                    }
                    if out.len() > MAX_UNROLLED {
                        too_large(sink, decl.span, count);
                        return false;
                    }
                }
            }
            Item::Instance(_) | Item::Bond(_) => out.push((item, bindings.clone())),
            other if in_loop => {
                let span = super::load::item_span(other);
                if reported.insert(span) {
                    sink.push(
                        Diagnostic::error(codes::MISPLACED, "only instances, bonds and loops may stand in a `for` loop")
                            .with_primary(span, "not allowed in a loop")
                            .with_note("a loop repeats instances of submodels and the bonds between them")
                            .with_help("put the elements and junctions into a submodel and repeat its instances"),
                    );
                }
            }
            _ => out.push((item, bindings.clone())),
        }
    }
    true
}

/// Reports a model too large to expand.
pub(super) fn too_large(sink: &mut Sink, span: Span, count: usize) {
    sink.push(
        Diagnostic::error(codes::TOO_LARGE, "the model is too large to expand")
            .with_primary(span, format!("gives {count} copies here"))
            .with_note(format!(
                "a model expands to at most {MAX_UNROLLED} statements and {} instances",
                super::MAX_INSTANCES
            )),
    );
}

/// Records the names one statement declares.
fn declare(
    library: &Library,
    scope: usize,
    locals: &mut Locals,
    item: &Item,
    loops: &Bindings,
    sink: &mut Sink,
) {
    let mut value = |name: &ast::Ident, kind: Value| {
        locals
            .values
            .entry(name.name.clone())
            .or_insert((kind, name.span));
    };
    match item {
        Item::Param(d) => value(
            &d.name,
            Value::Param {
                default: d.value.is_some(),
            },
        ),
        Item::Input(d) => value(
            &d.name,
            Value::Input {
                default: d.default.is_some(),
            },
        ),
        Item::Let(d) => value(&d.name, Value::Signal),
        Item::Function(d) => value(&d.name, Value::Function),
        Item::Table(d) => value(&d.name, Value::Table),
        Item::Junction(ast::JunctionDecl { name, .. })
        | Item::Element(ast::ElementDecl { name, .. }) => {
            if let Some(&first) = locals.ports.get(&name.name) {
                duplicate(sink, "name", &name.name, name.span, first);
            } else if let Some(entry) = locals.instances.get(&name.name) {
                duplicate(sink, "name", &name.name, name.span, entry.span);
            } else {
                locals.nodes.entry(name.name.clone()).or_insert(name.span);
            }
        }
        Item::Instance(d) => declare_instance(library, scope, locals, d, loops, sink),
        _ => {}
    }
}

/// Declares an instance (or instances of an array) in `locals`: its name
/// must be new among nodes and ports, its index or range must evaluate
/// (the declaration is recorded as failed otherwise), and its submodel is
/// looked up in scope `scope`.
fn declare_instance(
    library: &Library,
    scope: usize,
    locals: &mut Locals,
    decl: &ast::InstanceDecl,
    loops: &Bindings,
    sink: &mut Sink,
) {
    let name = &decl.name;
    if let Some(&first) = locals
        .nodes
        .get(&name.name)
        .or(locals.ports.get(&name.name))
    {
        duplicate(sink, "name", &name.name, name.span, first);
        return;
    }
    let Some(indices) = instance_indices(decl, loops, sink) else {
        return failed(locals, decl);
    };
    let def = library.scopes[scope]
        .visible
        .get(&decl.submodel.name)
        .copied();
    if def.is_none() && !locals.instances.contains_key(&name.name) {
        unknown_submodel(library, scope, &decl.submodel, sink);
    }
    add_instance(locals, decl, def, indices, sink);
}

/// The indices an instance declaration gives: `Some(None)` for one
/// instance, `Some(Some(..))` for an index or an inclusive range, `None`
/// (reported) when one does not evaluate, or a range is empty or larger
/// than [`super::MAX_INSTANCES`].
fn instance_indices(
    decl: &ast::InstanceDecl,
    loops: &Bindings,
    sink: &mut Sink,
) -> Option<Option<Vec<i64>>> {
    match &decl.index {
        None => Some(None),
        Some(InstanceIndex::One(i)) => match index::eval(i, loops) {
            Ok(v) => Some(Some(vec![v])),
            Err(d) => {
                sink.push(*d);
                None
            }
        },
        Some(InstanceIndex::Range(a, b)) => match (index::eval(a, loops), index::eval(b, loops)) {
            (Ok(a), Ok(b)) => {
                if b < a {
                    sink.push(
                        Diagnostic::error(codes::BAD_INDEX, format!("the range {a}..{b} is empty"))
                            .with_primary(decl.name.span, "no instance")
                            .with_help("write the smaller index first: both ends are included"),
                    );
                    return None;
                }
                if b - a >= super::MAX_INSTANCES as i64 {
                    too_large(
                        sink,
                        decl.span,
                        usize::try_from(b - a + 1).unwrap_or(usize::MAX),
                    );
                    return None;
                }
                Some(Some((a..=b).collect()))
            }
            (Err(d), _) | (_, Err(d)) => {
                sink.push(*d);
                None
            }
        },
    }
}

/// Records the instance `decl` of submodel `def` with `indices` in
/// `locals`: a new name, or more indices of an array declared before (each
/// new, of the same submodel); any other repeat is a duplicate.
fn add_instance(
    locals: &mut Locals,
    decl: &ast::InstanceDecl,
    def: Option<usize>,
    indices: Option<Vec<i64>>,
    sink: &mut Sink,
) {
    let name = &decl.name;
    match (locals.instances.get_mut(&name.name), indices) {
        (None, indices) => {
            locals.instances.insert(
                name.name.clone(),
                InstanceEntry {
                    def,
                    indices: indices.map(|v| v.into_iter().collect()),
                    span: name.span,
                },
            );
        }
        (Some(entry), Some(new)) if entry.indices.is_some() => {
            let set = entry.indices.as_mut().expect("an array");
            for i in new {
                if !set.insert(i) {
                    duplicate(
                        sink,
                        "instance",
                        &format!("{}[{i}]", name.name),
                        name.span,
                        entry.span,
                    );
                }
            }
            if entry.def != def {
                sink.push(
                    Diagnostic::error(
                        codes::DUPLICATE_NAME,
                        format!(
                            "the instances of `{}` are of different submodels",
                            name.name
                        ),
                    )
                    .with_primary(decl.submodel.span, "another submodel")
                    .with_secondary(entry.span, "first declared here")
                    .with_note("the instances of one array are of one submodel"),
                );
            }
        }
        (Some(entry), _) => duplicate(sink, "instance", &name.name, name.span, entry.span),
    }
}

/// Declares an instance whose declaration was reported as wrong, so that
/// what names it is not reported again.
fn failed(locals: &mut Locals, decl: &ast::InstanceDecl) {
    locals
        .instances
        .entry(decl.name.name.clone())
        .or_insert(InstanceEntry {
            def: None,
            indices: None,
            span: decl.name.span,
        });
}

/// Reports an instance of a submodel that no file in sight defines.
fn unknown_submodel(library: &Library, scope: usize, name: &ast::Ident, sink: &mut Sink) {
    let mut d = Diagnostic::error(
        codes::UNKNOWN_SUBMODEL,
        format!("there is no submodel `{}`", name.name),
    )
    .with_primary(name.span, "not defined or imported");
    let needle = format!("submodel {}(", name.name);
    let needle_bare = format!("submodel {} ", name.name);
    if let Some((module, _)) = library::MODULES
        .iter()
        .find(|(_, text)| text.contains(&needle) || text.contains(&needle_bare))
    {
        d = d.with_help(format!(
            "it is a part of the library: add `import std.{module}`"
        ));
    } else if let Some(s) = suggest_name(&name.name, library.scopes[scope].visible.keys()) {
        d = d.with_help(format!("did you mean `{s}`?"));
    } else {
        d = d.with_help(format!(
            "define it with `submodel {}(ports) {{ ... }}`, or import the file that does",
            name.name
        ));
    }
    sink.push(d);
}
