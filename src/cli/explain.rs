//! `bgc explain CODE` prints the documentation page of a diagnostic code;
//! `bgc explain model.bg` tells the causality assignment of a model step by step.

use super::output::Claims;
use super::report::{print_diagnostics, summary_line};
use super::{check_model, ColorChoice};
use bgc::diagnostics::codes;
use std::path::Path;

/// Arguments of `bgc explain`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc explain E0030                   # what a diagnostic code means
  bgc explain models/dc_motor.bg      # the causality, step by step")]
pub struct ExplainArgs {
    /// A diagnostic code such as E0030 or W0001, or a model file.
    #[arg(value_name = "CODE|MODEL")]
    pub what: String,
}

/// Whether an argument has the shape of a diagnostic code: `E0030`, `W0001`.
fn looks_like_code(text: &str) -> bool {
    let mut chars = text.chars();
    matches!(chars.next(), Some('E' | 'W' | 'e' | 'w'))
        && text.len() == 5
        && chars.all(|c| c.is_ascii_digit())
}

pub(crate) fn run(args: &ExplainArgs, color: ColorChoice) -> u8 {
    if looks_like_code(&args.what) {
        return match codes::lookup(&args.what) {
            Some(info) => {
                say_part!("{}", info.page);
                0
            }
            None => {
                eprintln!("error: `{}` is not a bgc diagnostic code", args.what);
                eprintln!("help: codes look like E0001 (errors) or W0001 (warnings); the list is in docs/errors/README.md");
                2
            }
        };
    }
    let path = Path::new(&args.what);
    let checked = match check_model(path, &mut Claims::default()) {
        Ok(checked) => checked,
        Err(code) => {
            eprintln!("help: `bgc explain` takes a diagnostic code (E0030) or a model file");
            return code;
        }
    };
    if let (Some(graph), Some(causality)) = (&checked.graph, &checked.causality) {
        say_part!("{}", bgc::teach::explain::explain(graph, causality).text());
    }
    print_diagnostics(color, &checked.sources, &checked.diagnostics);
    if let Some(line) = summary_line(&checked.diagnostics) {
        if checked.has_errors() {
            eprintln!("error: {line}");
            return 1;
        }
        eprintln!("warning: {line}");
    }
    0
}
