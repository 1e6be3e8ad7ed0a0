//! The `bgc` command-line tool: parses arguments and hands over to `cli`.
//! The command line is this binary's alone; the library (`bgc`) does no
//! printing and knows no exit codes.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
