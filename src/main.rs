//! The `bgc` command-line tool: parses arguments and hands over to `cli`.

fn main() -> std::process::ExitCode {
    bgc::cli::main()
}
