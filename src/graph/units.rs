//! Units written in a model, read with [`crate::units`] and applied.
//!
//! A unit on a `param` or `let` whose value is made of numbers alone says
//! what the number is in: `param yo = 2.5 [mm]` is 0.0025 m in the graph,
//! the value wrapped in the conversion steps (`2.5/1000`), so that the
//! graph holds SI values only. On a value that uses other quantities the
//! unit is a claim about its dimension, checked by the `dimensions` pass,
//! and scales nothing. A unit that cannot be read is `E0080` or `E0081`.

use super::expr::{Expr, ExprKind};
use super::{BondUnits, WrittenUnit};
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::syntax::ast::{BinaryOp, UnitText};
use crate::syntax::Span;
use crate::units::{self, Step, UnitError, UnitErrorKind};

fn report(error: UnitError, start: usize, sink: &mut Sink) {
    let code = match error.kind {
        UnitErrorKind::Unknown => codes::UNKNOWN_UNIT,
        UnitErrorKind::Malformed => codes::MALFORMED_UNIT,
    };
    let span = Span::new(start + error.range.start, start + error.range.end);
    let mut d = Diagnostic::error(code, error.message).with_primary(span, error.label);
    if let Some(help) = error.help {
        d = d.with_help(help);
    }
    sink.push(d);
}

/// Reads a unit written on a definition; reports it when it cannot be read.
pub(super) fn read_unit(text: &UnitText, sink: &mut Sink) -> Option<WrittenUnit> {
    match units::parse(&text.text) {
        Ok(unit) => Some(WrittenUnit {
            unit,
            span: text.span,
        }),
        Err(e) => {
            report(e, text.span.start(), sink);
            None
        }
    }
}

/// Reads the `[effort, flow]` units of a bond.
pub(super) fn read_bond_units(text: &UnitText, sink: &mut Sink) -> Option<BondUnits> {
    let parts: Vec<&str> = text.text.split([',', ';']).collect();
    if parts.len() != 2 {
        sink.push(
            Diagnostic::error(
                codes::MALFORMED_UNIT,
                "a bond takes two units, its effort's and its flow's",
            )
            .with_primary(
                text.span,
                format!(
                    "{} unit{} here",
                    parts.len(),
                    if parts.len() == 1 { "" } else { "s" }
                ),
            )
            .with_help(
                "write the effort's unit, a comma and the flow's: `bond 1: pump -> P [Pa, m^3/s]`",
            ),
        );
        return None;
    }
    let mut offset = 0;
    let mut read = Vec::new();
    for part in parts {
        let start = text.span.start() + offset;
        offset += part.len() + 1;
        let lead = part.len() - part.trim_start().len();
        let span = Span::new(start + lead, start + lead + part.trim().len());
        read.push(read_unit(
            &UnitText {
                text: part.trim().to_string(),
                span,
            },
            sink,
        ));
    }
    let flow = read.pop()??;
    let effort = read.pop()??;
    Some(BondUnits { effort, flow })
}

/// Wraps `value` in the steps of `steps`, each node with `span`.
pub fn apply_steps(value: Expr, steps: &[Step], span: Span) -> Expr {
    steps.iter().fold(value, |v, step| {
        let (op, c) = match *step {
            Step::Add(c) => (BinaryOp::Add, c),
            Step::Sub(c) => (BinaryOp::Sub, c),
            Step::Mul(c) => (BinaryOp::Mul, c),
            Step::Div(c) => (BinaryOp::Div, c),
        };
        let constant = Expr {
            kind: ExprKind::Number(c),
            span,
        };
        Expr {
            kind: ExprKind::Binary(op, Box::new(v), Box::new(constant)),
            span,
        }
    })
}

/// The value of a definition in SI: a value of numbers alone is in its
/// unit and is converted; any other value is already SI.
pub(super) fn to_si(value: Expr, unit: Option<&WrittenUnit>) -> Expr {
    match unit {
        Some(w) if value.is_numbers_only() && !w.unit.is_coherent() => {
            let span = value.span;
            apply_steps(value, &w.unit.to_si_steps(), span)
        }
        _ => value,
    }
}
