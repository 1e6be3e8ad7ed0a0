//! `bgc emit-rust model.bg`: write the model as one std-only Rust file.

use super::output::{Claims, Destination};
use super::sim::{fail, load};
use super::ColorChoice;
use bgc::codegen::Options;
use bgc::sim::run::Overrides;
use std::path::PathBuf;

/// Arguments of `bgc emit-rust`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  bgc emit-rust models/rlc_series.bg -o rlc.rs
  bgc emit-rust models/rlc_series.bg --main -o rlc_main.rs && rustc -O rlc_main.rs")]
pub struct EmitRustArgs {
    /// The model file.
    pub file: PathBuf,
    /// Write the Rust source here instead of to stdout.
    #[arg(short, long, value_name = "FILE.rs")]
    pub output: Option<PathBuf>,
    /// Add a `main` that prints the CSV of `bgc sim model.bg`.
    #[arg(long)]
    pub main: bool,
    /// Leave bgc's solvers out (only the model's equations).
    #[arg(long, conflicts_with = "main")]
    pub no_solver: bool,
}

pub(crate) fn run(args: &EmitRustArgs, color: ColorChoice) -> u8 {
    // The model must be one `bgc sim` can run with its defaults: the same
    // checks, diagnostics and exit codes.
    let mut claims = Claims::reading(&[&args.file]);
    let out = match Destination::open(&mut claims, args.output.as_deref()) {
        Ok(out) => out,
        Err(code) => return code,
    };
    let loaded = match load(&args.file, &Overrides::default(), color, &mut claims) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let options = Options {
        solver: !args.no_solver,
        main: args.main,
    };
    let rust = match loaded.model.emit_rust(&loaded.plan, &options) {
        Ok(rust) => rust,
        Err(e) => {
            fail(color, loaded.model.sources(), &e);
            return 1;
        }
    };
    match out.write_all_and_finish(rust.as_bytes(), "the Rust source") {
        Ok(()) => 0,
        Err(code) => code,
    }
}
