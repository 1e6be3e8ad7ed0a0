//! The command line: clap commands, one file each, and exit codes.
//!
//! Exit codes: 0 when the command succeeded (warnings allowed), 1 when the
//! model has errors or the simulation failed, 2 for usage and I/O errors
//! (also a failed write to standard output; a closed pipe is not one).
//! This is the only module that prints or touches files; every file it
//! writes goes through `output` (never onto an input, replaced atomically).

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
mod data;
pub use data::ModelFolder;
mod draw;
mod emit_rust;
mod equations;
mod explain;
mod input;
mod loader;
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
/// grows its own stack ([`crate::stack`]); this is defence in depth for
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
) -> Result<crate::Checked, u8> {
    with_files(path, claims, |root, source, loader, files| {
        crate::check_file(root, source, loader, files, &crate::CheckOptions::default())
    })
}

/// [`check_model`] up to the state equations.
pub(crate) fn derive_model(
    path: &std::path::Path,
    claims: &mut output::Claims,
) -> Result<crate::Derived, u8> {
    derive_model_with(path, &crate::CheckOptions::default(), claims)
}

/// [`derive_model`] with options of the checking stages.
pub(crate) fn derive_model_with(
    path: &std::path::Path,
    options: &crate::CheckOptions,
    claims: &mut output::Claims,
) -> Result<crate::Derived, u8> {
    with_files(path, claims, |root, source, loader, files| {
        crate::derive_file(root, source, loader, files, options)
    })
}

/// Runs `stage` on the model file `path` with the file system behind its
/// imports and tables, then adds the files it read to the inputs of
/// `claims` (refused when one of them is a claimed output).
fn with_files<T>(
    path: &std::path::Path,
    claims: &mut output::Claims,
    stage: impl FnOnce(
        &crate::elaborate::RootFile,
        &str,
        &mut loader::FsLoader,
        &mut data::ModelFolder,
    ) -> T,
) -> Result<T, u8> {
    let source = read_model(path)?;
    let (root, mut loader) = loader::root(path);
    let mut files = data::ModelFolder::of(path);
    let result = stage(&root, &source, &mut loader, &mut files);
    let read = loader.files_read().iter().chain(files.files_read());
    claims.also_reading(read.map(|p| p.as_path()))?;
    Ok(result)
}

/// Reads a model file (`input::read_bounded`), or reports why it cannot
/// (exit code 2).
pub(crate) fn read_model(path: &std::path::Path) -> Result<String, u8> {
    input::read_bounded(path).map_err(|why| {
        let shown = crate::diagnostics::render::sanitize(&path.display().to_string()).into_owned();
        eprintln!("error: cannot read {shown}: {why}");
        2
    })
}
