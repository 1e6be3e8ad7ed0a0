//! The symbols of the derivation: bond variables `e3`, `f3`, states `q_C3`,
//! parameters and signals by name, inputs `u1`, with their LaTeX spellings
//! (`e_{3}`, `q_{C3}`, `\rho`, `\mathit{Cd}_{1}`).

use super::term::Symbol;
use crate::graph::{BondGraph, ParamId};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::PortVariable;

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Upsilon", "Phi", "Psi",
    "Omega",
];

/// Escapes the characters LaTeX treats specially in text and `\mathrm`.
pub fn latex_escape(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        match c {
            '_' | '&' | '%' | '$' | '#' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '\\' => out.push_str("\\textbackslash{}"),
            '^' => out.push_str("\\^{}"),
            '~' => out.push_str("\\~{}"),
            c => out.push(c),
        }
    }
    out
}

/// One word as a LaTeX atom: a Greek letter, a single letter, or `\mathit{word}`.
fn latex_word(word: &str) -> String {
    if GREEK.contains(&word) {
        format!("\\{word}")
    } else if word.chars().count() == 1 {
        word.to_string()
    } else {
        format!("\\mathit{{{}}}", latex_escape(word))
    }
}

/// A subscript: upright when it holds two letters or more.
fn latex_subscript(sub: &str) -> String {
    let letters = sub.chars().filter(|c| c.is_ascii_alphabetic()).count();
    if GREEK.contains(&sub) {
        format!("\\{sub}")
    } else if letters >= 2 || !sub.chars().all(|c| c.is_ascii_alphanumeric()) {
        format!("\\mathrm{{{}}}", latex_escape(sub))
    } else {
        sub.to_string()
    }
}

/// A model name as a symbol: `rho` is `\rho`, `Cd1` is `\mathit{Cd}_{1}`,
/// `v_eps` is `v_{\mathrm{eps}}`.
pub fn named(name: &str) -> Symbol {
    let (base, sub) = match name.split_once('_') {
        Some((base, sub)) if !base.is_empty() && !sub.is_empty() => (base, Some(sub)),
        _ => {
            let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
            if digits > 0 && digits < name.len() {
                let (base, sub) = name.split_at(name.len() - digits);
                (base, Some(sub))
            } else {
                (name, None)
            }
        }
    };
    Symbol {
        text: name.to_string(),
        latex_base: latex_word(base),
        latex_sub: sub.map(latex_subscript),
    }
}

/// A parameter.
pub fn param(graph: &BondGraph, id: ParamId) -> Symbol {
    named(&graph.params[id.0].name)
}

/// The time `t`.
pub fn time() -> Symbol {
    Symbol {
        text: "t".to_string(),
        latex_base: "t".to_string(),
        latex_sub: None,
    }
}

/// A bond's name as it appears in a variable: `3` as is, other names in brackets.
fn bond_suffix(name: &str) -> (String, String) {
    if name.chars().all(|c| c.is_ascii_digit()) {
        (name.to_string(), name.to_string())
    } else {
        (format!("[{name}]"), latex_subscript(name))
    }
}

/// The effort `e3` or flow `f3` of a bond, by its name.
pub fn bond_var(name: &str, effort: bool) -> Symbol {
    let letter = if effort { "e" } else { "f" };
    let (text, sub) = bond_suffix(name);
    Symbol {
        text: format!("{letter}{text}"),
        latex_base: letter.to_string(),
        latex_sub: Some(sub),
    }
}

/// The effort or flow of a bond of the graph.
pub fn bond(graph: &BondGraph, bond: EdgeIndex, effort: bool) -> Symbol {
    bond_var(&graph[bond].name, effort)
}

/// The energy (or rate-form) variable of a storage port: `q_C3`, `p_mass`, `e_C3`.
pub fn state(graph: &BondGraph, node: NodeIndex, port: usize, var: PortVariable) -> Symbol {
    let label = graph.port_label(node, port);
    Symbol {
        text: format!("{}_{}", var.letter(), label),
        latex_base: var.letter().to_string(),
        latex_sub: Some(latex_subscript(&label)),
    }
}

/// The `k`-th input `u1` (1-based in the text).
pub fn input(k: usize) -> Symbol {
    Symbol {
        text: format!("u{}", k + 1),
        latex_base: "u".to_string(),
        latex_sub: Some((k + 1).to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_in_latex() {
        assert_eq!(named("rho").latex(), "\\rho");
        assert_eq!(named("Cd1").latex(), "\\mathit{Cd}_{1}");
        assert_eq!(named("v_eps").latex(), "v_{\\mathrm{eps}}");
        assert_eq!(named("V1").latex(), "V_{1}");
        assert_eq!(named("t_on").latex(), "t_{\\mathrm{on}}");
        assert_eq!(named("phi_deg").latex(), "\\phi_{\\mathrm{deg}}");
        assert_eq!(named("x").latex(), "x");
        assert_eq!(bond_var("3", true).latex(), "e_{3}");
        assert_eq!(bond_var("seat_y", false).text, "f[seat_y]");
        assert_eq!(bond_var("seat_y", false).latex(), "f_{\\mathrm{seat\\_y}}");
    }
}
