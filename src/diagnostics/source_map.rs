//! Where every span comes from: the files of a model and the instances of
//! its submodels, in one offset space.
//!
//! A [`Span`] is a byte range in one global offset space, as in rustc: every
//! file loaded (the model, each imported file, each built-in library file)
//! gets a base offset, and a span inside it is its local range shifted by
//! that base. The model's own file starts at 0, so a model without imports
//! has exactly the spans it always had. Each instance of a submodel gets an
//! [`Expansion`]: a fresh copy of the offsets of the submodel's definition,
//! so that a span in an instantiated body tells both where the text is (the
//! definition) and which instance it belongs to (`pilot.poppet`).
//!
//! The map is plain data: it neither reads files nor renders; the renderer
//! (`diagnostics::render`) maps spans back through it.

use super::Span;

/// The index of a file in a [`SourceMap`], in the order the files were added.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(pub usize);

/// One loaded file.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// The name diagnostics show: a path as the user would write it, or
    /// `std/hydraulics.bg` for a built-in library file.
    pub name: String,
    /// The file's whole text.
    pub text: String,
    /// The global offset of the file's first byte.
    pub base: usize,
}

/// The offsets of one instance's copy of a submodel definition: a span in
/// `start..start + len` stands for the same span shifted to `target`.
#[derive(Debug, Clone)]
pub struct Expansion {
    /// The global offset where the copy starts.
    pub start: usize,
    /// The copy's length in bytes (the definition's).
    pub len: usize,
    /// The global offset of the definition's text (always in a file, never
    /// in another expansion).
    pub target: usize,
    /// The instance's full path, `pilot.poppet`.
    pub instance: String,
    /// The submodel's name, `Poppet`.
    pub submodel: String,
    /// The instance statement that made this copy (it may itself lie in an
    /// expansion: the body of the parent instance).
    pub use_span: Span,
}

/// Every file and every expansion of a model. Invariant: files and
/// expansions occupy disjoint ranges, in increasing order of `base` and
/// `start`, with a gap of one offset after each (so an empty span at the
/// end of one is not the start of the next).
#[derive(Debug, Clone, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
    expansions: Vec<Expansion>,
    next: usize,
}

impl SourceMap {
    /// An empty map.
    pub fn new() -> SourceMap {
        SourceMap::default()
    }

    /// A map of one file, at offset 0. An owned text is kept, not copied
    /// (a model's text is then held once, here).
    pub fn single(name: &str, text: impl Into<String>) -> SourceMap {
        let mut map = SourceMap::new();
        map.add_file(name, text);
        map
    }

    /// Adds a file (an owned text is kept, not copied); its spans start at
    /// the returned base offset.
    pub fn add_file(&mut self, name: &str, text: impl Into<String>) -> (FileId, usize) {
        let text = text.into();
        let base = self.next;
        self.next = base + text.len() + 1;
        self.files.push(SourceFile {
            name: name.to_string(),
            text,
            base,
        });
        (FileId(self.files.len() - 1), base)
    }

    /// Adds a copy of the definition at `target` (a span in a file) for one
    /// instance; returns the offset to add to a span of the definition to
    /// get the instance's span.
    pub fn add_expansion(
        &mut self,
        target: Span,
        instance: String,
        submodel: String,
        use_span: Span,
    ) -> usize {
        let len = target.end().saturating_sub(target.start());
        let start = self.next;
        self.next = start + len + 1;
        self.expansions.push(Expansion {
            start,
            len,
            target: target.start(),
            instance,
            submodel,
            use_span,
        });
        start - target.start()
    }

    /// The files, in the order added.
    pub fn files(&self) -> &[SourceFile] {
        &self.files
    }

    /// One file.
    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id.0]
    }

    /// The expansion that holds an offset, if any.
    pub fn expansion_at(&self, offset: usize) -> Option<&Expansion> {
        let i = self.expansions.partition_point(|e| e.start <= offset);
        let e = self.expansions.get(i.checked_sub(1)?)?;
        (offset <= e.start + e.len).then_some(e)
    }

    /// A span with every expansion undone: where its text is.
    pub fn original(&self, span: Span) -> Span {
        match self.expansion_at(span.start()) {
            Some(e) => {
                let len = span.end().saturating_sub(span.start());
                let start = span.start() - e.start + e.target;
                Span::new(start, start + len)
            }
            None => span,
        }
    }

    /// The file of a span and its range in that file's text (clamped to the
    /// text and to char boundaries), or `None` for an offset outside every file.
    pub fn locate(&self, span: Span) -> Option<(FileId, std::ops::Range<usize>)> {
        let span = self.original(span);
        let i = self.files.partition_point(|f| f.base <= span.start());
        let id = i.checked_sub(1)?;
        let file = &self.files[id];
        if span.start() > file.base + file.text.len() {
            return None;
        }
        let clamp = |offset: usize| {
            let mut o = offset.saturating_sub(file.base).min(file.text.len());
            while o > 0 && !file.text.is_char_boundary(o) {
                o -= 1;
            }
            o
        };
        let start = clamp(span.start());
        let end = clamp(span.end().max(span.start())).max(start);
        Some((FileId(id), start..end))
    }

    /// The instances a span lies in, innermost first.
    pub fn instances_of(&self, span: Span) -> Vec<&Expansion> {
        let mut chain = Vec::new();
        let mut at = span.start();
        // Each step moves to a use site, which lies before its expansion:
        // the walk ends.
        while let Some(e) = self.expansion_at(at) {
            chain.push(e);
            at = e.use_span.start();
        }
        chain
    }

    /// `file:line:column` of an offset, 1-based, as diagnostics print it.
    pub fn position(&self, offset: usize) -> Option<(FileId, usize, usize)> {
        let (id, range) = self.locate(Span::new(offset, offset))?;
        let text = &self.files[id.0].text[..range.start];
        let line = text.matches('\n').count() + 1;
        let column = text.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
        Some((id, line, column))
    }

    /// The text of a span (empty when it is not in a file).
    pub fn text(&self, span: Span) -> &str {
        match self.locate(span) {
            Some((id, range)) => &self.files[id.0].text[range],
            None => "",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_and_expansions_map_back() {
        let mut map = SourceMap::single("a.bg", "model a\nS s()\n");
        let (b, base) = map.add_file("b.bg", "submodel S() {\n  0 j\n}\n");
        assert_eq!(base, 15);
        let def = Span::new(base, base + 20);
        let delta = map.add_expansion(def, "s".into(), "S".into(), Span::new(8, 13));
        let j = Span::new(base + 19 + delta, base + 20 + delta);
        assert_eq!(map.locate(j), Some((b, 19..20)));
        assert_eq!(map.text(j), "j");
        assert_eq!(map.position(j.start()), Some((b, 2, 5)));
        let chain = map.instances_of(j);
        assert_eq!(chain.len(), 1);
        assert_eq!(chain[0].instance, "s");
        assert_eq!(map.text(chain[0].use_span), "S s()");
        assert_eq!(map.locate(Span::new(3, 5)), Some((FileId(0), 3..5)));
    }
}
