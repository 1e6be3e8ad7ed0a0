//! Byte spans into the source text.
//!
//! A span is a half-open byte range in the one offset space of a model's
//! files ([`SourceMap`](super::SourceMap)). Spans are plain data: they
//! never own or look at the text.

/// A half-open byte range `start..end` in the source.
///
/// The offsets are `u32` (a span is 8 bytes: the AST and the graph hold
/// several per statement and bond). An offset past `u32::MAX` is held as
/// `u32::MAX`: only a model whose files and instance expansions pass 4 GiB
/// has one, and its diagnostics may then point at the wrong place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    /// The offset of the first byte.
    pub start: u32,
    /// The offset just past the last byte.
    pub end: u32,
}

impl Span {
    /// The span `start..end` (each offset at most `u32::MAX`, see [`Span`]).
    pub fn new(start: usize, end: usize) -> Span {
        Span {
            start: offset(start),
            end: offset(end),
        }
    }

    /// The offset of the first byte.
    pub fn start(self) -> usize {
        self.start as usize
    }

    /// The offset just past the last byte.
    pub fn end(self) -> usize {
        self.end as usize
    }

    /// The span moved `delta` bytes later.
    pub fn shifted(self, delta: usize) -> Span {
        Span::new(self.start() + delta, self.end() + delta)
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// The range, for codespan.
    pub fn range(self) -> std::ops::Range<usize> {
        self.start()..self.end()
    }
}

/// An offset as a span holds it: `u32::MAX` for one past it.
fn offset(at: usize) -> u32 {
    u32::try_from(at).unwrap_or(u32::MAX)
}

impl From<pest::Span<'_>> for Span {
    fn from(span: pest::Span<'_>) -> Span {
        Span::new(span.start(), span.end())
    }
}
