//! `bgc explain CODE`: prints the documentation page of a diagnostic code.

use crate::diagnostics::codes;

/// Arguments of `bgc explain`.
#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// A diagnostic code such as E0030 or W0001.
    pub code: String,
}

pub(crate) fn run(args: &ExplainArgs) -> u8 {
    match codes::lookup(&args.code) {
        Some(info) => {
            print!("{}", info.page);
            0
        }
        None => {
            eprintln!("error: `{}` is not a bgc diagnostic code", args.code);
            eprintln!("help: codes look like E0001 (errors) or W0001 (warnings); the list is in docs/errors/README.md");
            2
        }
    }
}
