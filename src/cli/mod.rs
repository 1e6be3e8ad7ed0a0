//! The command line, a module of the binary (`mod cli` in `src/main.rs`):
//! clap commands, one file each, and exit codes.
//!
//! Exit codes: 0 when the command succeeded (warnings allowed), 1 when the
//! model has errors or the simulation failed, 2 for usage and I/O errors
//! (also a failed write to standard output; a closed pipe is not one).
//! This is the only code that prints or writes files (the library reads
//! model files, `bgc::files`); every file it writes goes through `output`
//! (never onto an input, replaced atomically).

/// `println!` for a command's results: a closed stdout (`bgc check big.bg
/// | head`) is not an error (the reader has what it wanted), another write
/// error makes the command exit with 2 (`output::note_stdout`).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if $crate::cli::output::stdout_open() {
            $crate::cli::output::note_stdout(writeln!(std::io::stdout(), $($arg)*));
        }
    }};
}

/// `print!` for a command's results, like [`say!`].
macro_rules! say_part {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if $crate::cli::output::stdout_open() {
            $crate::cli::output::note_stdout(write!(std::io::stdout(), $($arg)*));
        }
    }};
}

/// `eprintln!` for messages to stderr, shadowing std's within the CLI: a
/// stderr that cannot be written (a closed pipe, `bgc sim m.bg 2>&1 | head`)
/// is ignored, as there is nowhere left to say anything, where std's macro
/// would panic. The exit code still tells the outcome.
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// `eprint!`, like [`eprintln!`].
macro_rules! eprint {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

mod check;
mod completions;
mod draw;
mod emit_rust;
mod equations;
mod explain;
mod output;
mod report;
mod sim;
mod sweep;

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

/// bgc, a bond-graph compiler: check, simulate and generate code from `.bg` models.
#[derive(Debug, Parser)]
#[command(name = "bgc", version, about, long_about = None, after_help = EXAMPLES)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// When to colour diagnostics.
    #[arg(
        long,
        value_enum,
        global = true,
        default_value_t = ColorChoice::Auto,
        help_heading = "Display"
    )]
    pub color: ColorChoice,
}

const EXAMPLES: &str = "\
Examples:
  bgc check models/rlc_series.bg
  bgc sim models/relief_valve.bg -o valve.csv --plot valve.svg
  bgc explain E0030
  bgc completions bash > ~/.local/share/bash-completion/completions/bgc";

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
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(completions::CompletionsArgs),
    /// Print the manual page of bgc, or of one of its commands, as roff.
    Man(completions::ManArgs),
}

/// The stack of the thread a command runs on. Recursion over expressions
/// grows its own stack ([`bgc::stack`]); this is defence in depth for
/// recursion that is not guarded (derived trait impls), at no cost but
/// address space: the pages are touched only when used.
const COMMAND_STACK: usize = 256 << 20;

/// Runs the tool with the process arguments, on a thread with a large stack.
pub fn main() -> ExitCode {
    match std::thread::Builder::new()
        .name("bgc".to_string())
        .stack_size(COMMAND_STACK)
        .spawn(run)
    {
        Ok(worker) => worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
        Err(_) => run(),
    }
}

fn run() -> ExitCode {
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
        Command::Completions(args) => completions::run_completions(args),
        Command::Man(args) => completions::run_man(args),
    };
    ExitCode::from(output::finish_stdout(code))
}

/// Reads a model file and checks it, its imports and tables read from the
/// file system; `Err(exit code)` when the file cannot be read, or when one
/// of the files read is an output `claims` holds (reported).
pub(crate) fn check_model(
    path: &std::path::Path,
    claims: &mut output::Claims,
) -> Result<bgc::Checked, u8> {
    claimed(
        bgc::files::check_path(path, &bgc::CheckOptions::default()),
        claims,
    )
}

/// [`check_model`] up to the state equations.
pub(crate) fn derive_model(
    path: &std::path::Path,
    claims: &mut output::Claims,
) -> Result<bgc::Derived, u8> {
    derive_model_with(path, &bgc::CheckOptions::default(), claims)
}

/// [`derive_model`] with options of the checking stages.
pub(crate) fn derive_model_with(
    path: &std::path::Path,
    options: &bgc::CheckOptions,
    claims: &mut output::Claims,
) -> Result<bgc::Derived, u8> {
    claimed(bgc::files::derive_path(path, options), claims)
}

/// A stage's output on a model file, once the files it read have joined
/// the inputs of `claims` (refused when one of them is a claimed output);
/// a file that cannot be read is reported (exit code 2).
fn claimed<T>(
    result: Result<bgc::files::FromFile<T>, bgc::files::ReadError>,
    claims: &mut output::Claims,
) -> Result<T, u8> {
    let from_file = result.map_err(|error| {
        eprintln!("error: {error}");
        2
    })?;
    claims.also_reading(from_file.read.iter().map(|p| p.as_path()))?;
    Ok(from_file.value)
}
