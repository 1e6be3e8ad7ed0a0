//! The `init` and `sim` statements: initial values resolved to storage
//! ports, simulation settings checked.

use super::laws::Laws;
use super::resolve::{suggest, ByName, Context, Resolver};
use super::*;
use crate::diagnostics::{codes, Diagnostic};
use crate::syntax::ast;
use foldhash::{HashMap, HashMapExt};

/// The `init` statements resolved to storage ports: each one's value and
/// scale, its target checked (`E0019` for what is not a state), and one
/// value per port (the model's own `init` replaces a part's default start).
pub(super) fn resolve_inits(
    resolver: &mut Resolver,
    graph: &DiGraph<Node, Bond>,
    laws: &Laws,
    nodes: &ByName,
    decls: &[&ast::InitDecl],
    defaults: &foldhash::HashSet<Span>,
) -> Vec<Init> {
    let mut inits: Vec<Init> = Vec::new();
    for decl in decls {
        let (value, scale) = init_value(resolver, decl);
        let Some((node, port, var)) = init_target(resolver, graph, laws, nodes, decl) else {
            continue;
        };
        let init = Init {
            node,
            port,
            var,
            value,
            scale,
            span: decl.span,
            default: defaults.contains(&decl.span),
        };
        place_init(resolver, &mut inits, init, decl);
    }
    inits
}

/// The value of an `init` and its declared scale, in SI.
fn init_value(resolver: &mut Resolver, decl: &ast::InitDecl) -> (Expr, Option<InitScale>) {
    resolver.what = "an initial value";
    let value = resolver.resolve(&decl.value, Context::Constant);
    let scale = decl.scale.as_ref().map(|sc| {
        resolver.what = match sc.kind {
            ast::ScaleKind::Nominal => "a nominal value",
            ast::ScaleKind::Atol => "an absolute tolerance",
        };
        let value = resolver.resolve(&sc.value, Context::Constant);
        let unit = sc
            .unit
            .as_ref()
            .and_then(|u| super::units::read_unit(u, resolver.sink));
        InitScale {
            kind: sc.kind,
            value: super::units::to_si(value, unit.as_ref()),
            unit,
            span: sc.span,
        }
    });
    (value, scale)
}

/// The storage port and state variable an `init` names, or `None` after
/// an `E0019` (no such element, not a storage element, not a state).
fn init_target(
    resolver: &mut Resolver,
    graph: &DiGraph<Node, Bond>,
    laws: &Laws,
    nodes: &ByName,
    decl: &ast::InitDecl,
) -> Option<(NodeIndex, usize, PortVariable)> {
    let segments = &decl.target.segments;
    let Some(node) = nodes.node(graph, &segments[0].name) else {
        let mut d = Diagnostic::error(
            codes::BAD_INIT,
            format!("there is no storage element `{}`", segments[0].name),
        )
        .with_primary(segments[0].span, "not declared");
        if let Some(s) = suggest(&segments[0].name, super::resolve::node_names(graph)) {
            d = d.with_help(format!("did you mean `{s}`?"));
        }
        resolver.sink.push(d);
        return None;
    };
    let element = match &graph[node].kind {
        NodeKind::Element(e) if e.kind.is_storage() => e,
        _ => {
            resolver.sink.push(
                Diagnostic::error(
                    codes::BAD_INIT,
                    format!("`{}` is not a storage element", segments[0].name),
                )
                .with_primary(decl.target.span, "has no state")
                .with_note("only C and I elements carry states")
                .with_help(
                    "give the initial value to a C (`init C1.q = ...`) or an I (`init I1.p = ...`)",
                ),
            );
            return None;
        }
    };
    let (port, letter) = match segments.len() {
        2 if element.ports.len() == 1 => (Some(0), &segments[1]),
        3 => (
            element
                .ports
                .iter()
                .position(|p| p.name == segments[1].name),
            &segments[2],
        ),
        _ => (None, &segments[segments.len() - 1]),
    };
    let var = PortVariable::from_letter(&letter.name);
    let law = laws.get(node).unwrap_or(&element.law);
    let allowed = port.map_or(Vec::new(), |port| init_variables(element, law, port));
    match (port, var.filter(|v| allowed.contains(v))) {
        (Some(port), Some(var)) => Some((node, port, var)),
        _ => {
            resolver.sink.push(not_a_state(decl, element, &allowed));
            None
        }
    }
}

/// `E0019` for an `init` of a storage element's variable that is not its
/// state, with the state to write instead.
fn not_a_state(decl: &ast::InitDecl, element: &Element, allowed: &[PortVariable]) -> Diagnostic {
    let first = allowed
        .first()
        .copied()
        .unwrap_or(if element.kind == ast::ElementKind::C {
            PortVariable::Displacement
        } else {
            PortVariable::Momentum
        });
    let state = first.letter();
    let prefix = if element.ports.len() == 1 {
        decl.target.segments[0].name.clone()
    } else {
        format!("{}.{}", decl.target.segments[0].name, element.ports[0].name)
    };
    Diagnostic::error(
        codes::BAD_INIT,
        format!("`{}` is not a state variable", decl.target.text()),
    )
    .with_primary(decl.target.span, "not a state")
    .with_help(if allowed.len() > 1 {
        format!(
            "write `init {prefix}.{state} = ...` (or `{prefix}.{}` for this linear element)",
            allowed[1].letter()
        )
    } else {
        format!(
            "the state of this element is `{prefix}.{state}`: write `init {prefix}.{state} = ...`"
        )
    })
}

/// Adds `init` to `inits`, one per port: the model's own `init` replaces a
/// part's (its default start) in either order; two of one kind are `E0019`.
fn place_init(resolver: &mut Resolver, inits: &mut Vec<Init>, init: Init, decl: &ast::InitDecl) {
    match inits
        .iter()
        .position(|i| i.node == init.node && i.port == init.port)
    {
        None => inits.push(init),
        Some(i) if inits[i].default && !init.default => inits[i] = init,
        Some(i) if !inits[i].default && init.default => {}
        Some(i) => resolver.sink.push(
            Diagnostic::error(
                codes::BAD_INIT,
                format!("`{}` is initialised twice", decl.target.text()),
            )
            .with_primary(decl.span, "second initial value")
            .with_secondary(inits[i].span, "first initial value"),
        ),
    }
}

/// The variables an `init` may set on a storage port: the state of its law's
/// form, and for a linear element also the co-energy variable (q = C e, p = I f).
fn init_variables(element: &Element, law: &ElementLaw, port: usize) -> Vec<PortVariable> {
    use PortVariable::*;
    match law {
        ElementLaw::LinearC { .. } => vec![Displacement, Effort],
        ElementLaw::LinearI { .. } => vec![Momentum, Flow],
        ElementLaw::PortLaws(laws) => {
            let rate = laws.iter().find(|l| l.port == port).is_some_and(|l| l.rate);
            match (element.kind, rate) {
                (ast::ElementKind::C, false) => vec![Displacement],
                (ast::ElementKind::C, true) => vec![Effort],
                (_, false) => vec![Momentum],
                (_, true) => vec![Flow],
            }
        }
        _ => Vec::new(),
    }
}

pub(super) fn resolve_settings(resolver: &mut Resolver, sims: &[&ast::SimDecl]) -> Settings {
    let mut settings = Settings::default();
    let mut seen: HashMap<String, Span> = HashMap::new();
    for sim in sims {
        for setting in &sim.settings {
            let key = setting.key.text();
            if let Some(&first) = seen.get(&key) {
                resolver.sink.push(
                    Diagnostic::error(
                        codes::BAD_SETTING,
                        format!("the setting `{key}` is given twice"),
                    )
                    .with_primary(setting.key.span, "given again here")
                    .with_secondary(first, "first given here"),
                );
                continue;
            }
            seen.insert(key.clone(), setting.key.span);
            if key == "solver" {
                let name = match &setting.value.kind {
                    ast::ExprKind::Path(p) if p.segments.len() == 1 => {
                        Some(p.segments[0].name.clone())
                    }
                    _ => None,
                };
                match name.as_deref().and_then(Method::from_name) {
                    Some(choice) => settings.solver = Some((choice, setting.value.span)),
                    None => {
                        let names: Vec<&str> = Method::ALL.iter().map(|(_, n)| *n).collect();
                        resolver.sink.push(
                            Diagnostic::error(codes::BAD_SETTING, "unknown solver")
                                .with_primary(setting.value.span, "not a solver of bgc")
                                .with_help(format!("choose one of {}", names.join(", "))),
                        );
                    }
                }
                continue;
            }
            resolver.what = "a simulation setting";
            let value = resolver.resolve(&setting.value, Context::Constant);
            let slot = match key.as_str() {
                "t_start" => &mut settings.t_start,
                "t_end" => &mut settings.t_end,
                "dt" => &mut settings.dt,
                "rtol" => &mut settings.rtol,
                "atol" => &mut settings.atol,
                "max_step" => &mut settings.max_step,
                _ => {
                    resolver.sink.push(
                        Diagnostic::error(
                            codes::BAD_SETTING,
                            format!("unknown simulation setting `{key}`"),
                        )
                        .with_primary(setting.key.span, "not a setting")
                        .with_help(
                            "the settings are t_start, t_end, dt, rtol, atol, max_step and solver",
                        ),
                    );
                    continue;
                }
            };
            *slot = Some(value);
        }
    }
    settings
}
