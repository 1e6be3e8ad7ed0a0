//! A [`Derivation`] as plain text or as LaTeX (`align*` environments and
//! `bmatrix` matrices, for a document that loads `amsmath`).

use super::derivation::{Block, Derivation, Relation};
use super::linear::StateSpace;
use super::names::latex_escape;
use super::term::{format_rounded, latex_number, rounded, Term};
use std::fmt::Write;

/// Significant digits of the numeric matrices.
const DIGITS: usize = 6;

fn relation_text(r: &Relation) -> String {
    r.sides
        .iter()
        .map(Term::text)
        .collect::<Vec<_>>()
        .join(" = ")
}

/// Writes relations with their notes aligned in a column.
fn write_relations(out: &mut String, indent: &str, relations: &[Relation]) {
    let texts: Vec<String> = relations.iter().map(relation_text).collect();
    let width = texts
        .iter()
        .zip(relations)
        .filter(|(_, r)| r.note.is_some())
        .map(|(t, _)| t.chars().count())
        .filter(|&w| w <= 48)
        .max()
        .unwrap_or(0);
    for (text, r) in texts.iter().zip(relations) {
        match &r.note {
            Some(note) => {
                let pad = width.saturating_sub(text.chars().count());
                let _ = writeln!(out, "{indent}{text}{}   ({note})", " ".repeat(pad));
            }
            None => {
                let _ = writeln!(out, "{indent}{text}");
            }
        }
    }
}

fn write_blocks(out: &mut String, blocks: &[Block]) {
    for block in blocks {
        let _ = writeln!(out, "  {}", block.title);
        write_relations(out, "    ", &block.relations);
    }
}

/// Lines of a matrix, columns right-aligned: `[ -1  -1 ]`.
fn matrix_lines(cells: &[Vec<String>]) -> Vec<String> {
    let cols = cells.first().map_or(0, Vec::len);
    let widths: Vec<usize> = (0..cols)
        .map(|j| {
            cells
                .iter()
                .map(|r| r[j].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    cells
        .iter()
        .map(|row| {
            let cells: Vec<String> = row
                .iter()
                .zip(&widths)
                .map(|(c, &w)| format!("{}{c}", " ".repeat(w - c.chars().count())))
                .collect();
            format!("[ {} ]", cells.join("  "))
        })
        .collect()
}

fn numbers(m: &[Vec<f64>]) -> Vec<Vec<String>> {
    m.iter()
        .map(|r| r.iter().map(|&v| format_rounded(v, DIGITS)).collect())
        .collect()
}

fn write_matrix(
    out: &mut String,
    name: &str,
    symbolic: Option<&Vec<Vec<Term>>>,
    numeric: &[Vec<f64>],
    empty: &str,
) {
    if numeric.is_empty() || numeric[0].is_empty() {
        let _ = writeln!(out, "  {name} = []   ({empty})");
        return;
    }
    let num = matrix_lines(&numbers(numeric));
    let sym = symbolic.map(|s| {
        matrix_lines(
            &s.iter()
                .map(|r| r.iter().map(Term::text).collect())
                .collect::<Vec<_>>(),
        )
    });
    let same = sym.as_ref().is_some_and(|s| *s == num);
    for (i, line) in num.iter().enumerate() {
        let head = if i == 0 {
            format!("{name} = ")
        } else {
            " ".repeat(name.len() + 3)
        };
        match &sym {
            Some(sym) if !same => {
                let join = if i == 0 { " = " } else { "   " };
                let _ = writeln!(out, "  {head}{}{join}{line}", sym[i]);
            }
            _ => {
                let _ = writeln!(out, "  {head}{line}");
            }
        }
    }
}

fn vector_text(items: &[String]) -> String {
    format!("({})", items.join(", "))
}

fn write_state_space(out: &mut String, ss: &StateSpace) {
    let _ = writeln!(
        out,
        "(d) Linear state-space form: dx/dt = A x + B u, y = C x + D u"
    );
    let states: Vec<String> = ss.states.iter().map(|s| s.text.clone()).collect();
    let _ = writeln!(out, "  x = {}", vector_text(&states));
    if ss.inputs.is_empty() {
        let _ = writeln!(out, "  u = ()   (no sources)");
    } else {
        let inputs: Vec<String> = ss.inputs.iter().map(|i| i.symbol.text.clone()).collect();
        let _ = writeln!(out, "  u = {}", vector_text(&inputs));
        for i in &ss.inputs {
            let _ = writeln!(
                out,
                "    {} = {} = {}   (the value of {})",
                i.symbol.text,
                i.variable.text,
                i.value.text(),
                i.source
            );
        }
    }
    let outputs: Vec<String> = ss.outputs.iter().map(|s| s.text.clone()).collect();
    let _ = writeln!(out, "  y = {}", vector_text(&outputs));
    if !ss.left_out.is_empty() {
        let _ = writeln!(
            out,
            "    (left out of y, not linear: {})",
            ss.left_out.join(", ")
        );
    }
    let sym = ss.symbolic.as_ref();
    let d_empty = if ss.outputs.is_empty() {
        "no outputs"
    } else {
        "no inputs"
    };
    write_matrix(out, "A", sym.map(|s| &s.a), &ss.a, "no states");
    write_matrix(out, "B", sym.map(|s| &s.b), &ss.b, "no inputs");
    write_matrix(out, "C", sym.map(|s| &s.c), &ss.c, "no outputs");
    write_matrix(out, "D", sym.map(|s| &s.d), &ss.d, d_empty);
    if ss.symbolic.is_none() {
        let _ = writeln!(
            out,
            "  (numbers only: a loop of several unknowns would have to be solved by hand to write the entries symbolically)"
        );
    }
    if let Some(p) = super::poles::poles(&ss.a) {
        let _ = writeln!(out, "  poles (the eigenvalues of A):");
        out.push_str(&super::poles::text(&p));
    }
}

/// The derivation as plain text.
pub fn text(d: &Derivation) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "State equations of {}, derived by hand", d.model);
    let _ = writeln!(out);
    let _ = writeln!(out, "(a) Junction equations");
    if d.junctions.is_empty() {
        let _ = writeln!(out, "  (no junctions)");
    }
    write_blocks(&mut out, &d.junctions);
    let _ = writeln!(out);
    let _ = writeln!(out, "(b) Constitutive laws, in causal form");
    write_blocks(&mut out, &d.laws);
    if !d.signals.is_empty() {
        let _ = writeln!(out, "  signals");
        write_relations(&mut out, "    ", &d.signals);
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "(c) State equations (the laws substituted into the junction equations)"
    );
    if d.states.is_empty() {
        let _ = writeln!(out, "  (no states)");
    }
    write_relations(&mut out, "  ", &d.states);
    for block in &d.loops {
        let _ = writeln!(out, "  where, {}:", block.title);
        write_relations(&mut out, "    ", &block.relations);
    }
    if !d.outputs.is_empty() {
        let _ = writeln!(out, "  outputs");
        write_relations(&mut out, "    ", &d.outputs);
    }
    if d.cut {
        let _ = writeln!(
            out,
            "  (`...` stands for a subexpression too long to write out)"
        );
    }
    let _ = writeln!(out);
    match &d.linear {
        Ok(ss) => write_state_space(&mut out, ss),
        Err(why) => {
            let _ = writeln!(out, "(d) No state-space matrices: {why}");
        }
    }
    out
}

fn relation_latex(r: &Relation) -> String {
    let mut sides = r.sides.iter().map(Term::latex);
    let first = sides.next().unwrap_or_default();
    let rest: Vec<String> = sides.collect();
    let mut line = format!("{first} &= {}", rest.join(" = "));
    if let Some(note) = &r.note {
        let _ = write!(line, " && \\text{{{}}}", latex_escape(note));
    }
    line
}

fn write_align(out: &mut String, relations: &[Relation]) {
    if relations.is_empty() {
        return;
    }
    let _ = writeln!(out, "\\begin{{align*}}");
    let lines: Vec<String> = relations.iter().map(relation_latex).collect();
    let _ = writeln!(out, "  {}", lines.join(" \\\\\n  "));
    let _ = writeln!(out, "\\end{{align*}}");
}

fn write_latex_blocks(out: &mut String, blocks: &[Block]) {
    for block in blocks {
        let _ = writeln!(out, "{}", latex_escape(&block.title));
        write_align(out, &block.relations);
    }
}

fn bmatrix(cells: Vec<Vec<String>>) -> String {
    let rows: Vec<String> = cells.into_iter().map(|r| r.join(" & ")).collect();
    format!(
        "\\begin{{bmatrix}} {} \\end{{bmatrix}}",
        rows.join(" \\\\ ")
    )
}

fn latex_state_space(out: &mut String, ss: &StateSpace) {
    let _ = writeln!(out, "\\paragraph{{Linear state-space form}}");
    let _ = writeln!(out, "$\\dot{{x}} = A x + B u$, $y = C x + D u$, with");
    let column = |items: Vec<String>| {
        if items.is_empty() {
            "\\emptyset".to_string()
        } else {
            bmatrix(items.into_iter().map(|i| vec![i]).collect())
        }
    };
    let mut rows = vec![
        format!(
            "x &= {}",
            column(ss.states.iter().map(|s| s.latex()).collect())
        ),
        format!(
            "u &= {}",
            column(ss.inputs.iter().map(|i| i.symbol.latex()).collect())
        ),
    ];
    for i in &ss.inputs {
        rows.push(format!(
            "{} &= {} = {} && \\text{{the value of {}}}",
            i.symbol.latex(),
            i.variable.latex(),
            i.value.latex(),
            latex_escape(&i.source)
        ));
    }
    rows.push(format!(
        "y &= {}",
        column(ss.outputs.iter().map(|s| s.latex()).collect())
    ));
    let sym = ss.symbolic.as_ref();
    let named = [
        ("A", sym.map(|s| &s.a), &ss.a),
        ("B", sym.map(|s| &s.b), &ss.b),
        ("C", sym.map(|s| &s.c), &ss.c),
        ("D", sym.map(|s| &s.d), &ss.d),
    ];
    for (name, symbolic, numeric) in named {
        if numeric.is_empty() || numeric[0].is_empty() {
            continue;
        }
        let num = bmatrix(
            numeric
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|&v| latex_number(rounded(v, DIGITS)))
                        .collect()
                })
                .collect(),
        );
        let line = match symbolic {
            Some(s) => {
                let sym = bmatrix(
                    s.iter()
                        .map(|r| r.iter().map(Term::latex).collect())
                        .collect(),
                );
                if sym == num {
                    format!("{name} &= {num}")
                } else {
                    format!("{name} &= {sym} = {num}")
                }
            }
            None => format!("{name} &= {num}"),
        };
        rows.push(line);
    }
    let _ = writeln!(out, "\\begin{{align*}}");
    let _ = writeln!(out, "  {}", rows.join(" \\\\\n  "));
    let _ = writeln!(out, "\\end{{align*}}");
    if !ss.left_out.is_empty() {
        let _ = writeln!(
            out,
            "Left out of $y$ (not linear): {}.",
            latex_escape(&ss.left_out.join(", "))
        );
    }
    if let Some(p) = super::poles::poles(&ss.a) {
        let _ = writeln!(out, "Poles (the eigenvalues of $A$):");
        let _ = writeln!(out, "\\begin{{align*}}");
        let _ = writeln!(out, "  {}", super::poles::latex(&p).join(" \\\\\n  "));
        let _ = writeln!(out, "\\end{{align*}}");
    }
}

/// The derivation as LaTeX: a fragment for a document with `amsmath`.
pub fn latex(d: &Derivation) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "% State equations of {}, derived by bgc; needs \\usepackage{{amsmath}}",
        d.model
    );
    let _ = writeln!(out, "\\paragraph{{Junction equations}}");
    write_latex_blocks(&mut out, &d.junctions);
    let _ = writeln!(out, "\\paragraph{{Constitutive laws in causal form}}");
    write_latex_blocks(&mut out, &d.laws);
    if !d.signals.is_empty() {
        let _ = writeln!(out, "Signals");
        write_align(&mut out, &d.signals);
    }
    let _ = writeln!(out, "\\paragraph{{State equations}}");
    write_align(&mut out, &d.states);
    for block in &d.loops {
        let _ = writeln!(out, "where, {}:", latex_escape(&block.title));
        write_align(&mut out, &block.relations);
    }
    if !d.outputs.is_empty() {
        let _ = writeln!(out, "Outputs");
        write_align(&mut out, &d.outputs);
    }
    match &d.linear {
        Ok(ss) => latex_state_space(&mut out, ss),
        Err(why) => {
            let _ = writeln!(
                out,
                "No state-space matrices: {}.",
                latex_escape(&why.replace('`', ""))
            );
        }
    }
    out
}
