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
//!
//! Its parts: this file the text renders (plain and in colour), what a
//! render shows and the closing summary; `excerpt.rs` the files as
//! codespan sees them, whole or as an excerpt of long lines; `json.rs` the
//! JSON of a diagnostic.

mod excerpt;
mod json;

pub use json::{line_column, to_json, to_json_map};

use excerpt::{lines_of, Excerpt, Shown, ShownFiles};

use super::SourceMap;
use super::{Diagnostic, Label, Severity};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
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

fn severity_word(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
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
