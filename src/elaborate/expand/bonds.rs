//! Bonds of a body: each end resolved to a node of the flat model or to a
//! port point (an instance's port, or the body's own), and recorded for
//! `ports` to join where bonds of different bodies meet.

use super::{Expander, Frame};
use crate::diagnostics::Diagnostic;
use crate::elaborate::index::{self, indexed, Bindings};
use crate::elaborate::ports::{BondRecord, End, PortPoint, Side};
use crate::elaborate::{codes, suggest_name};
use crate::syntax::ast;
use crate::syntax::Span;

impl<'a> Expander<'a> {
    /// The port point of an instance's port, made when first named.
    pub(in crate::elaborate) fn point(&mut self, instance: &str, port: &str) -> usize {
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

    pub(super) fn bond(&mut self, frame: &Frame<'a>, decl: ast::BondDecl, loops: &Bindings) {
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
                .with_primary(endpoint.span(), "a port of the submodel itself")
                .with_help(format!("name it alone: `{name}`")),
            );
            return End::Bad;
        }
        let point = self.point(&frame.path, name);
        self.out.points[point]
            .inner
            .push((record, side, endpoint.span()));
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
                .with_primary(endpoint.span(), "which port?")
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
            .push((record, side, endpoint.span()));
        End::Port(point)
    }
}
