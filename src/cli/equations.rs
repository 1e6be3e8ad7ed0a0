//! `bgc equations model.bg`: the derivation of the state equations as a
//! student writes it by hand, as text or (`--latex`) LaTeX.

use super::output::Claims;
use super::report::{print_diagnostics, summary_line};
use super::{derive_model, ColorChoice};
use bgc::teach::{derivation, render, units};
use std::path::PathBuf;

/// Arguments of `bgc equations`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc equations models/rlc_series.bg
  bgc equations models/dc_motor.bg --latex > dc_motor.tex
  bgc equations models/orifice_tank.bg --units")]
pub struct EquationsArgs {
    /// The model file.
    pub file: PathBuf,
    /// Print LaTeX (`align*` environments, for a document with amsmath).
    #[arg(long)]
    pub latex: bool,
    /// Also print the unit of every state, bond variable and parameter.
    #[arg(long)]
    pub units: bool,
}

pub(crate) fn run(args: &EquationsArgs, color: ColorChoice) -> u8 {
    let derived = match derive_model(&args.file, &mut Claims::default()) {
        Ok(derived) => derived,
        Err(code) => return code,
    };
    let checked = &derived.checked;
    let diagnostics = &checked.diagnostics;
    let failed = checked.has_errors();
    if let (Some(graph), Some(causality), Some(dimensions), Some(equations)) = (
        &checked.graph,
        &checked.causality,
        &checked.dimensions,
        &derived.equations,
    ) {
        let d = derivation::derivation(graph, causality, equations);
        let mut out = if args.latex {
            render::latex(&d)
        } else {
            render::text(&d)
        };
        if args.units {
            let table = units::text(&units::units(graph, dimensions, equations));
            if args.latex {
                out.push_str(&format!("\\begin{{verbatim}}{table}\\end{{verbatim}}\n"));
            } else {
                out.push_str(&table);
            }
        }
        super::output::print_stdout(&out);
    }
    print_diagnostics(color, &checked.sources, diagnostics);
    if let Some(line) = summary_line(diagnostics) {
        if failed {
            eprintln!("error: {line}");
            return 1;
        }
        eprintln!("warning: {line}");
    }
    0
}
