//! One diagnostic per problem in a submodel, not one per instance.
//!
//! The stages after elaboration see the flat model, where every instance
//! has its own copy of its submodel's statements and names (`first.Rl`,
//! `second.Rl`): a mistake in a submodel's text is found once per instance.
//! [`fold`] writes each such diagnostic in the submodel's own names (`Rl`,
//! as the text at its primary label says) and keeps one of those that then
//! say the same thing at the same place, the others' instances listed in
//! [`Diagnostic::also_in`].

use super::Diagnostic;
use super::SourceMap;
use std::collections::hash_map::{Entry, HashMap};
use std::fmt::Write;

/// The diagnostics with those of several instances folded into one (the
/// first, in order), names inside an instance without its path.
pub fn fold(map: &SourceMap, diagnostics: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let mut kept: Vec<Diagnostic> = Vec::with_capacity(diagnostics.len());
    let mut seen: HashMap<String, usize> = HashMap::new();
    for mut d in diagnostics {
        let Some((instance, submodel)) = primary_instance(map, &d) else {
            kept.push(d);
            continue;
        };
        strip(&mut d, &format!("`{instance}."));
        // A name looked for in an instance was looked for in its submodel.
        if let Some(rest) = d.message.strip_suffix(" in this model") {
            d.message = format!("{rest} in the submodel `{submodel}`");
        }
        match seen.entry(key(map, &d)) {
            Entry::Occupied(first) => kept[*first.get()].also_in.push(instance),
            Entry::Vacant(slot) => {
                slot.insert(kept.len());
                kept.push(d);
            }
        }
    }
    kept
}

/// The path and the submodel of the innermost instance that holds a
/// diagnostic's primary label.
fn primary_instance(map: &SourceMap, d: &Diagnostic) -> Option<(String, String)> {
    let label = d.labels.iter().find(|l| l.primary).or(d.labels.first())?;
    map.expansion_at(label.span.start())
        .map(|e| (e.instance.clone(), e.submodel.clone()))
}

/// Removes an instance's path from the names the texts quote: `` `first.Rl` ``
/// becomes `` `Rl` ``.
fn strip(d: &mut Diagnostic, quoted_prefix: &str) {
    let texts = std::iter::once(&mut d.message)
        .chain(d.labels.iter_mut().map(|l| &mut l.message))
        .chain(d.notes.iter_mut())
        .chain(d.help.iter_mut());
    for text in texts {
        if text.contains(quoted_prefix) {
            *text = text.replace(quoted_prefix, "`");
        }
    }
}

/// What makes two diagnostics the same: everything they say, and where
/// their labels are in the files.
fn key(map: &SourceMap, d: &Diagnostic) -> String {
    let mut key = format!("{}|{:?}|{}", d.code, d.severity, d.message);
    for label in &d.labels {
        let at = map.original(label.span);
        let _ = write!(
            key,
            "|{}:{}:{}:{}",
            at.start, at.end, label.primary, label.message
        );
    }
    for text in d.notes.iter().chain(&d.help) {
        let _ = write!(key, "|{text}");
    }
    key
}
