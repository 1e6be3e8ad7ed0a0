//! Syntax: `.bg` text to [`ast::Model`].
//!
//! The parser (pest, `grammar/bg.pest`) is the only code that sees pest
//! pairs. It recovers at statement boundaries so that one run reports every
//! syntax error, not only the first.

pub mod ast;
mod builtin;
pub mod dump;
mod expected;
mod hints;
mod lexical;
mod parser;

/// The positions the parser gives every node: the diagnostics' spans and map.
pub use crate::diagnostics::{FileId, SourceMap, Span};
pub use builtin::Builtin;
pub use lexical::{capitalised, MAX_NESTING};
pub use parser::parse;
