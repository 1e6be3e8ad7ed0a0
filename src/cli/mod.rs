//! The command line: clap commands, one file each, and exit codes.
//!
//! Exit codes: 0 when the command succeeded (warnings allowed), 1 when the
//! model has errors or the simulation failed, 2 for usage and I/O errors.
//! This is the only module that prints or touches files.

/// `println!` that ignores a closed stdout (`bgc check big.bg | head`):
/// the reader has what it wanted, which is not an error of bgc.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `print!` that ignores a closed stdout.
macro_rules! say_part {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

mod check;
mod draw;
mod emit_rust;
mod equations;
mod explain;
mod loader;
mod report;
mod sim;
mod sweep;

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

/// bgc, a bond-graph compiler: check, simulate and generate code from `.bg` models.
#[derive(Debug, Parser)]
#[command(name = "bgc", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// When to colour diagnostics.
    #[arg(long, value_enum, global = true, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
}

/// Colour of diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse a model, build its bond graph, assign causality and report problems.
    Check(check::CheckArgs),
    /// Explain an error code (`bgc explain E0030`), or a model's causality step by step.
    Explain(explain::ExplainArgs),
    /// Simulate a model: CSV of its outputs on stdout (or -o), optionally a plot.
    Sim(sim::SimArgs),
    /// Run a model for every value of swept parameters, in parallel: one CSV, one plot.
    Sweep(sweep::SweepArgs),
    /// Derive a model's state equations by hand: junction equations, laws, A B C D.
    Equations(equations::EquationsArgs),
    /// Draw the bond graph: SVG (laid out by bgc) or DOT (for Graphviz).
    Draw(draw::DrawArgs),
    /// Write the model as one std-only Rust file (with bgc's solver; `--main` for a program).
    EmitRust(emit_rust::EmitRustArgs),
}

/// Runs the tool with the process arguments.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            let code = if error.use_stderr() { 2 } else { 0 };
            let _ = error.print();
            return ExitCode::from(code);
        }
    };
    let code = match &cli.command {
        Command::Check(args) => check::run(args, cli.color),
        Command::Explain(args) => explain::run(args, cli.color),
        Command::Sim(args) => sim::run(args, cli.color),
        Command::Sweep(args) => sweep::run(args, cli.color),
        Command::Equations(args) => equations::run(args, cli.color),
        Command::Draw(args) => draw::run(args, cli.color),
        Command::EmitRust(args) => emit_rust::run(args, cli.color),
    };
    ExitCode::from(code)
}

/// Writes text to stdout; a closed pipe (`bgc equations big.bg | head`) is not an error.
pub(crate) fn print_stdout(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// Reads a model file and checks it, its imports read from the file system;
/// `Err(exit code)` when the file cannot be read (reported).
pub(crate) fn check_model(path: &std::path::Path) -> Result<crate::Checked, u8> {
    let source = read_model(path)?;
    let (root, mut loader) = loader::root(path);
    Ok(crate::check_file(&root, &source, &mut loader))
}

/// [`check_model`] up to the state equations.
pub(crate) fn derive_model(path: &std::path::Path) -> Result<crate::Derived, u8> {
    let source = read_model(path)?;
    let (root, mut loader) = loader::root(path);
    Ok(crate::derive_file(&root, &source, &mut loader))
}

/// Reads a model file, or reports why it cannot (exit code 2).
pub(crate) fn read_model(path: &std::path::Path) -> Result<String, u8> {
    match std::fs::read(path) {
        Ok(bytes) => match String::from_utf8(bytes) {
            Ok(text) => Ok(text),
            Err(error) => {
                eprintln!(
                    "error: {} is not UTF-8 text (invalid byte at offset {})",
                    path.display(),
                    error.utf8_error().valid_up_to()
                );
                Err(2)
            }
        },
        Err(error) => {
            eprintln!("error: cannot read {}: {}", path.display(), error);
            Err(2)
        }
    }
}
