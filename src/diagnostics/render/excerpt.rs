//! The files a rendered diagnostic shows, as codespan reads them: each
//! whole when every line it shows there is short and printable, else as an
//! [`Excerpt`], its lines cut to a window around the labels and sanitised,
//! with the map back to the file's lines and columns.

use super::{escape, unsafe_char, CONTEXT, MAX_LABEL_LINES, MAX_LINE};
use crate::diagnostics::{Diagnostic, Span};
use codespan_reporting::files::{Files, SimpleFile};
use std::ops::Range;

/// The files a diagnostic shows, by their index in the source map.
pub(super) struct ShownFiles<'a>(pub(super) Vec<Option<Shown<'a>>>);

impl ShownFiles<'_> {
    fn file(&self, id: usize) -> FilesResult<&Shown<'_>> {
        self.0
            .get(id)
            .and_then(Option::as_ref)
            .ok_or(codespan_reporting::files::Error::FileMissing)
    }
}

impl<'a> Files<'a> for ShownFiles<'_> {
    type FileId = usize;
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, id: usize) -> FilesResult<&'a str> {
        self.file(id)?.name(())
    }

    fn source(&'a self, id: usize) -> FilesResult<&'a str> {
        self.file(id)?.source(())
    }

    fn line_index(&'a self, id: usize, byte_index: usize) -> FilesResult<usize> {
        self.file(id)?.line_index((), byte_index)
    }

    fn column_number(
        &'a self,
        id: usize,
        line_index: usize,
        byte_index: usize,
    ) -> FilesResult<usize> {
        self.file(id)?.column_number((), line_index, byte_index)
    }

    fn line_range(&'a self, id: usize, line_index: usize) -> FilesResult<Range<usize>> {
        self.file(id)?.line_range((), line_index)
    }
}

/// What a diagnostic renders against: the whole file, or an excerpt.
pub(super) enum Shown<'a> {
    Whole(SimpleFile<&'a str, &'a str>),
    Excerpt(Excerpt<'a>),
}

type FilesResult<T> = Result<T, codespan_reporting::files::Error>;

impl<'a> Files<'a> for Shown<'_> {
    type FileId = ();
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, (): ()) -> FilesResult<&'a str> {
        match self {
            Shown::Whole(file) => Ok(file.name()),
            Shown::Excerpt(excerpt) => Ok(excerpt.name),
        }
    }

    fn source(&'a self, (): ()) -> FilesResult<&'a str> {
        match self {
            Shown::Whole(file) => Ok(file.source()),
            Shown::Excerpt(excerpt) => Ok(&excerpt.text),
        }
    }

    fn line_index(&'a self, (): (), byte_index: usize) -> FilesResult<usize> {
        match self {
            Shown::Whole(file) => file.line_index((), byte_index),
            Shown::Excerpt(excerpt) => Ok(excerpt.line_index(byte_index)),
        }
    }

    fn column_number(&'a self, (): (), line_index: usize, byte_index: usize) -> FilesResult<usize> {
        match self {
            Shown::Whole(file) => file.column_number((), line_index, byte_index),
            Shown::Excerpt(excerpt) => Ok(excerpt.column_number(line_index, byte_index)),
        }
    }

    fn line_range(&'a self, (): (), line_index: usize) -> FilesResult<Range<usize>> {
        match self {
            Shown::Whole(file) => file.line_range((), line_index),
            Shown::Excerpt(excerpt) => Ok(excerpt.line_range(line_index)),
        }
    }
}

/// The lines (start, end without the newline) that a diagnostic's labels touch.
pub(super) fn lines_of(source: &str, diagnostic: &Diagnostic) -> Vec<(usize, usize)> {
    let mut lines = Vec::new();
    for label in &diagnostic.labels {
        for at in [label.span.start(), label.span.end()] {
            lines.push(line_bounds(source, at));
        }
    }
    lines.sort_unstable();
    lines.dedup();
    lines
}

/// The line holding byte `at`: its start and its end before the newline.
fn line_bounds(source: &str, at: usize) -> (usize, usize) {
    let start = source[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = source[at..].find('\n').map_or(source.len(), |i| at + i);
    (start, end)
}

/// The lines a diagnostic shows, each cut to a window around its labels
/// and sanitised, with the map back to the file's lines and columns.
pub(super) struct Excerpt<'a> {
    name: &'a str,
    source: &'a str,
    text: String,
    lines: Vec<ExcerptLine>,
}

/// One line of an excerpt.
struct ExcerptLine {
    /// The line's index in the file.
    index: usize,
    /// The line's start in the file.
    file_start: usize,
    /// Its text in the excerpt, with the newline.
    range: Range<usize>,
    /// Pieces `(file offset, excerpt offset, file length, excerpt length)`.
    pieces: Vec<(usize, usize, usize, usize)>,
}

impl<'a> Excerpt<'a> {
    pub(super) fn new(
        name: &'a str,
        source: &'a str,
        diagnostic: &Diagnostic,
    ) -> (Excerpt<'a>, Diagnostic) {
        let mut diagnostic = diagnostic.clone();
        // A label over many lines is shown on its first line only.
        for label in &mut diagnostic.labels {
            let (_, first_end) = line_bounds(source, label.span.start());
            if source[label.span.range()].matches('\n').count() >= MAX_LABEL_LINES {
                label.span = Span::new(label.span.start(), first_end);
            }
        }
        let mut excerpt = Excerpt {
            name,
            source,
            text: String::new(),
            lines: Vec::new(),
        };
        let mut wanted: Vec<(usize, usize)> = lines_of(source, &diagnostic);
        // codespan shows a single line between two shown lines.
        let mut gaps = Vec::new();
        for pair in wanted.windows(2) {
            let (_, end) = pair[0];
            if end < source.len() {
                let next = line_bounds(source, end + 1);
                if next.0 < pair[1].0 && next.1 + 1 >= pair[1].0 {
                    gaps.push(next);
                }
            }
        }
        wanted.extend(gaps);
        wanted.sort_unstable();
        wanted.dedup();
        for (start, end) in wanted {
            let points: Vec<usize> = diagnostic
                .labels
                .iter()
                .flat_map(|l| [l.span.start(), l.span.end()])
                .filter(|&p| (start..=end).contains(&p))
                .collect();
            excerpt.push_line(start, end, points.iter().copied().min().unwrap_or(start));
        }
        for label in &mut diagnostic.labels {
            let start = excerpt.map(label.span.start());
            let end = excerpt.map(label.span.end()).max(start);
            label.span = Span::new(start, end);
        }
        (excerpt, diagnostic)
    }

    /// Adds the file's line `start..end`, windowed around byte `focus`.
    fn push_line(&mut self, start: usize, end: usize, focus: usize) {
        let line = &self.source[start..end];
        let chars = line.chars().count();
        let (from, to) = if chars <= MAX_LINE {
            (start, end)
        } else {
            let before = self.source[start..focus].chars().count();
            let skip = before.saturating_sub(CONTEXT).min(chars - MAX_LINE);
            let from = start + line.char_indices().nth(skip).map_or(0, |(i, _)| i);
            let to = from
                + self.source[from..end]
                    .char_indices()
                    .nth(MAX_LINE)
                    .map_or(end - from, |(i, _)| i);
            (from, to)
        };
        let text_start = self.text.len();
        let mut pieces = Vec::new();
        if from > start {
            pieces.push((from, self.text.len(), 0, "…".len()));
            self.text.push('…');
        }
        for (i, c) in self.source[from..to].char_indices() {
            let at = from + i;
            let written = self.text.len();
            if unsafe_char(c) {
                self.text.push_str(&escape(c));
            } else {
                self.text.push(c);
            }
            pieces.push((at, written, c.len_utf8(), self.text.len() - written));
        }
        if to < end {
            pieces.push((to, self.text.len(), 0, "…".len()));
            self.text.push('…');
        }
        self.text.push('\n');
        self.lines.push(ExcerptLine {
            index: self.source[..start].matches('\n').count(),
            file_start: start,
            range: text_start..self.text.len(),
            pieces,
        });
    }

    /// The excerpt offset of file offset `at`.
    fn map(&self, at: usize) -> usize {
        let Some(line) = self.lines.iter().rev().find(|l| l.file_start <= at) else {
            return 0;
        };
        let content_end = line.range.end - 1;
        let mut last = line.range.start;
        for &(file, excerpt, file_len, excerpt_len) in &line.pieces {
            if file_len > 0 && at < file {
                return last;
            }
            if file_len > 0 && at < file + file_len {
                return excerpt;
            }
            last = excerpt + excerpt_len;
        }
        last.min(content_end)
    }

    /// The file offset of excerpt offset `at`.
    fn unmap(&self, line: &ExcerptLine, at: usize) -> usize {
        let mut file_at = line.file_start;
        for &(file, excerpt, file_len, _) in &line.pieces {
            if excerpt > at {
                break;
            }
            file_at = file + if excerpt == at { 0 } else { file_len };
        }
        file_at
    }

    fn line_at(&self, index: usize) -> Option<&ExcerptLine> {
        self.lines.iter().find(|l| l.index == index)
    }
}

impl Excerpt<'_> {
    fn line_index(&self, byte_index: usize) -> usize {
        self.lines
            .iter()
            .find(|l| byte_index < l.range.end)
            .or(self.lines.last())
            .map_or(0, |l| l.index)
    }

    /// The column in the file, not in the excerpt.
    fn column_number(&self, line_index: usize, byte_index: usize) -> usize {
        let Some(line) = self.line_at(line_index) else {
            return 1;
        };
        let file_at = self.unmap(line, byte_index);
        self.source[line.file_start..file_at].chars().count() + 1
    }

    fn line_range(&self, line_index: usize) -> Range<usize> {
        match self.line_at(line_index) {
            Some(line) => line.range.clone(),
            None => {
                // A line that is not shown: empty, where the next shown one starts.
                let next = self.lines.iter().find(|l| l.index > line_index);
                let at = next.map_or(self.text.len(), |l| l.range.start);
                at..at
            }
        }
    }
}
