//! Turning diagnostics into text: codespan-reporting for people, JSON for tools.
//!
//! This is the only place that knows about codespan-reporting. It writes to
//! the writer or string it is given and never decides exit codes. Spans are
//! offsets of a [`SourceMap`]: each label is shown in its own file, and a
//! diagnostic in an instance of a submodel is told which one (`annotate`).
//!
//! What a render echoes is bounded whatever the input: at most
//! [`MAX_SHOWN`] diagnostics (then a count of the rest), and a source line
//! longer than [`MAX_LINE`] characters is shown as a window around its
//! labels. Control characters and bidirectional controls, in the source
//! and in messages (which quote the source), are shown as `\u{..}` escapes,
//! never sent to the terminal raw.

use super::SourceMap;
use super::{Diagnostic, Label, Severity};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::{Files, SimpleFile};
use codespan_reporting::term;
use std::borrow::Cow;
use std::ops::Range;

/// The most diagnostics one render shows.
pub const MAX_SHOWN: usize = 100;

/// The longest source line a diagnostic echoes whole, in characters.
pub const MAX_LINE: usize = 120;

/// Characters of context kept before a label in a long line.
const CONTEXT: usize = 40;

/// The most lines one label spans in a windowed excerpt.
const MAX_LABEL_LINES: usize = 4;

/// Whether `c` is a bidirectional formatting character (it would reorder
/// the text a terminal shows around it).
pub fn is_bidi(c: char) -> bool {
    matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}' | '\u{061C}')
}

/// Whether a character must not reach a terminal raw.
fn unsafe_char(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t') || is_bidi(c)
}

/// `text` with every control character (but line feed and tab) and every
/// bidirectional control written as a `\u{..}` escape.
pub fn sanitize(text: &str) -> Cow<'_, str> {
    if !text.chars().any(unsafe_char) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if unsafe_char(c) {
            out.push_str(&escape(c));
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

fn escape(c: char) -> String {
    format!("\\u{{{:x}}}", c as u32)
}

/// The codespan diagnostic of `diagnostic`, whose labels are shown at
/// `places` (one per label: its file and range there, or `None` to leave
/// it out).
fn to_codespan(
    diagnostic: &Diagnostic,
    places: &[Option<(usize, Range<usize>)>],
) -> cs::Diagnostic<usize> {
    let base = match diagnostic.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    };
    let labels = diagnostic
        .labels
        .iter()
        .zip(places)
        .filter_map(|(label, place)| {
            let (file, range) = place.clone()?;
            let style = if label.primary {
                cs::LabelStyle::Primary
            } else {
                cs::LabelStyle::Secondary
            };
            Some(
                cs::Label::new(style, file, range)
                    .with_message(sanitize(&label.message).into_owned()),
            )
        })
        .collect();
    let mut notes: Vec<String> = diagnostic
        .notes
        .iter()
        .map(|note| format!("note: {}", sanitize(note)))
        .collect();
    notes.extend(
        diagnostic
            .help
            .iter()
            .map(|help| format!("help: {}", sanitize(help))),
    );
    base.with_code(diagnostic.code.as_str())
        .with_message(sanitize(&diagnostic.message).into_owned())
        .with_labels(labels)
        .with_notes(notes)
}

/// A diagnostic whose primary label lies in an instance of a submodel, with
/// the instance told: a note with its path and submodel, and a secondary
/// label at the statement that made the instance.
pub fn annotate(map: &SourceMap, diagnostic: &Diagnostic) -> Diagnostic {
    let mut annotated = diagnostic.clone();
    let Some(label) = diagnostic
        .labels
        .iter()
        .find(|l| l.primary)
        .or(diagnostic.labels.first())
    else {
        return annotated;
    };
    let chain = map.instances_of(label.span);
    let Some(innermost) = chain.first() else {
        return annotated;
    };
    let defined = map
        .position(innermost.target)
        .map(|(file, line, _)| format!(", defined at {}:{line}", map.file(file).name))
        .unwrap_or_default();
    annotated.notes.push(format!(
        "in {} of `{}`{defined}",
        instances(&innermost.instance, &diagnostic.also_in),
        innermost.submodel
    ));
    annotated.labels.push(Label {
        span: innermost.use_span,
        message: format!("in this instance (`{}`)", innermost.instance),
        primary: false,
    });
    annotated
}

/// "instance `a`", or "instances `a`, `b` and `c`" (at most
/// [`MAX_INSTANCES`] named, then how many more).
fn instances(first: &str, others: &[String]) -> String {
    if others.is_empty() {
        return format!("instance `{first}`");
    }
    let all: Vec<String> = std::iter::once(first)
        .chain(others.iter().map(String::as_str))
        .take(MAX_INSTANCES)
        .map(|p| format!("`{p}`"))
        .collect();
    let more = others.len() + 1 - all.len();
    let listed = if more > 0 {
        format!("{} and {more} more", all.join(", "))
    } else {
        let (last, rest) = all.split_last().expect("two or more");
        format!("{} and {last}", rest.join(", "))
    };
    format!("instances {listed}")
}

/// The most instances a note names.
const MAX_INSTANCES: usize = 5;

/// Renders one diagnostic with `emit`, each file it shows whole when every
/// line it shows there is short and printable, else as an [`Excerpt`].
fn render_one(
    map: &SourceMap,
    diagnostic: &Diagnostic,
    emit: &mut dyn FnMut(&ShownFiles, &cs::Diagnostic<usize>) -> bool,
) -> bool {
    let diagnostic = annotate(map, diagnostic);
    let located: Vec<Option<(usize, Range<usize>)>> = diagnostic
        .labels
        .iter()
        .map(|label| map.locate(label.span).map(|(file, range)| (file.0, range)))
        .collect();
    let names: Vec<Cow<str>> = map.files().iter().map(|f| sanitize(&f.name)).collect();
    let mut shown: Vec<Option<Shown>> = (0..names.len()).map(|_| None).collect();
    let mut places = located.clone();
    for (id, slot) in shown.iter_mut().enumerate() {
        let mine: Vec<usize> = (0..located.len())
            .filter(|&i| located[i].as_ref().is_some_and(|(f, _)| *f == id))
            .collect();
        if mine.is_empty() {
            continue;
        }
        let source = map.files()[id].text.as_str();
        // The labels of this file, at their ranges in it.
        let local = Diagnostic {
            labels: mine
                .iter()
                .map(|&i| {
                    let (_, range) = located[i].clone().expect("located");
                    Label {
                        span: super::Span::new(range.start, range.end),
                        ..diagnostic.labels[i].clone()
                    }
                })
                .collect(),
            ..diagnostic.clone()
        };
        let short = lines_of(source, &local).iter().all(|&(start, end)| {
            source[start..end].chars().count() <= MAX_LINE
                && !source[start..end].chars().any(unsafe_char)
        });
        if short {
            *slot = Some(Shown::Whole(SimpleFile::new(names[id].as_ref(), source)));
        } else {
            let (excerpt, mapped) = Excerpt::new(names[id].as_ref(), source, &local);
            for (k, &i) in mine.iter().enumerate() {
                let span = mapped.labels[k].span;
                places[i] = Some((id, span.range()));
            }
            *slot = Some(Shown::Excerpt(excerpt));
        }
    }
    emit(&ShownFiles(shown), &to_codespan(&diagnostic, &places))
}

/// The files a diagnostic shows, by their index in the source map.
struct ShownFiles<'a>(Vec<Option<Shown<'a>>>);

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
enum Shown<'a> {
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

/// The line after the shown diagnostics when some were left out.
fn more_line(total: usize) -> Option<String> {
    (total > MAX_SHOWN).then(|| {
        let rest = total - MAX_SHOWN;
        format!(
            "note: {rest} more diagnostic{} not shown\n\n",
            if rest == 1 { "" } else { "s" }
        )
    })
}

/// The diagnostics one render shows: all of them up to [`MAX_SHOWN`], in
/// order; past that the errors first, so that the one error among a
/// thousand warnings (derivative causality of every element on a junction)
/// is never among those not shown.
fn shown(diagnostics: &[Diagnostic]) -> Vec<&Diagnostic> {
    if diagnostics.len() <= MAX_SHOWN {
        return diagnostics.iter().collect();
    }
    let errors = diagnostics.iter().filter(|d| d.is_error());
    let others = diagnostics.iter().filter(|d| !d.is_error());
    errors.chain(others).take(MAX_SHOWN).collect()
}

/// Renders diagnostics as plain text, the way `bgc` prints them without colour
/// (a model of one file).
pub fn render_plain(file_name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    render_plain_map(&SourceMap::single(file_name, source), diagnostics)
}

/// Renders diagnostics whose spans lie in the files of `map` as plain text.
pub fn render_plain_map(map: &SourceMap, diagnostics: &[Diagnostic]) -> String {
    let config = term::Config::default();
    let mut out = String::new();
    for diagnostic in shown(diagnostics) {
        let ok = render_one(map, diagnostic, &mut |files, d| {
            term::emit_to_string(&mut out, &config, files, d).is_ok()
        });
        if !ok {
            out.push_str(&format!(
                "{}[{}]: {}\n",
                severity_word(diagnostic.severity),
                diagnostic.code,
                sanitize(&diagnostic.message)
            ));
        }
    }
    out.extend(more_line(diagnostics.len()));
    out
}

/// Renders diagnostics with colour to a terminal stream.
pub fn render_color(
    stream: &mut term::termcolor::StandardStream,
    map: &SourceMap,
    diagnostics: &[Diagnostic],
) {
    use std::io::Write;
    let config = term::Config::default();
    for diagnostic in shown(diagnostics) {
        // A failure to write to the terminal leaves nothing better to do.
        render_one(map, diagnostic, &mut |files, d| {
            term::emit_to_write_style(stream, &config, files, d).is_ok()
        });
    }
    if let Some(line) = more_line(diagnostics.len()) {
        let _ = stream.write_all(line.as_bytes());
    }
}

/// The lines (start, end without the newline) that a diagnostic's labels touch.
fn lines_of(source: &str, diagnostic: &Diagnostic) -> Vec<(usize, usize)> {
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
struct Excerpt<'a> {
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
    fn new(name: &'a str, source: &'a str, diagnostic: &Diagnostic) -> (Excerpt<'a>, Diagnostic) {
        let mut diagnostic = diagnostic.clone();
        // A label over many lines is shown on its first line only.
        for label in &mut diagnostic.labels {
            let (_, first_end) = line_bounds(source, label.span.start());
            if source[label.span.range()].matches('\n').count() >= MAX_LABEL_LINES {
                label.span = super::Span::new(label.span.start(), first_end);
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
            label.span = super::Span::new(start, end);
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

fn severity_word(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

/// The 1-based line and column of a byte offset.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..floor_char_boundary(source, offset)];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

fn floor_char_boundary(source: &str, mut offset: usize) -> usize {
    while offset > 0 && !source.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// One diagnostic as a JSON value for editors and scripts (a model of one file).
pub fn to_json(source: &str, diagnostic: &Diagnostic) -> serde_json::Value {
    to_json_map(&SourceMap::single("", source), diagnostic)
}

/// One diagnostic as a JSON value: each label with its file, its line and
/// column, and its byte offsets in that file.
pub fn to_json_map(map: &SourceMap, diagnostic: &Diagnostic) -> serde_json::Value {
    let diagnostic = annotate(map, diagnostic);
    let labels: Vec<serde_json::Value> = diagnostic
        .labels
        .iter()
        .filter_map(|label| {
            let (file, range) = map.locate(label.span)?;
            let (_, line, column) = map.position(label.span.start())?;
            Some(serde_json::json!({
                "file": map.file(file).name,
                "start": range.start,
                "end": range.end,
                "line": line,
                "column": column,
                "message": label.message,
                "primary": label.primary,
            }))
        })
        .collect();
    serde_json::json!({
        "code": diagnostic.code.as_str(),
        "severity": severity_word(diagnostic.severity),
        "message": diagnostic.message,
        "labels": labels,
        "notes": diagnostic.notes,
        "help": diagnostic.help,
    })
}

/// The closing line of diagnostics, like rustc's: `aborting: 2 errors, 1
/// warning` when there are errors, `1 warning emitted` when there are
/// only warnings, `None` for none.
pub fn summary_line(diagnostics: &[Diagnostic]) -> Option<String> {
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = diagnostics.len() - errors;
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    match (errors, warnings) {
        (0, 0) => None,
        (0, w) => Some(format!("{} emitted", plural(w, "warning"))),
        (e, 0) => Some(format!("aborting: {}", plural(e, "error"))),
        (e, w) => Some(format!(
            "aborting: {}, {}",
            plural(e, "error"),
            plural(w, "warning")
        )),
    }
}
