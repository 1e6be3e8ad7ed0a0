//! Printing diagnostics to stderr, with or without colour.

use super::ColorChoice;
pub(crate) use bgc::diagnostics::render::summary_line;
use bgc::diagnostics::{render, Diagnostic};
use bgc::syntax::SourceMap;
use codespan_reporting::term::termcolor::{ColorChoice as TermColor, StandardStream};
use std::io::IsTerminal;

/// Prints diagnostics, whose spans lie in the files of `sources`, to stderr.
pub(crate) fn print_diagnostics(
    color: ColorChoice,
    sources: &SourceMap,
    diagnostics: &[Diagnostic],
) {
    let colored = match color {
        ColorChoice::Always => true,
        ColorChoice::Never => false,
        ColorChoice::Auto => {
            std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
        }
    };
    if colored {
        let mut stream = StandardStream::stderr(TermColor::Always);
        render::render_color(&mut stream, sources, diagnostics);
    } else {
        eprint!("{}", render::render_plain_map(sources, diagnostics));
    }
}
