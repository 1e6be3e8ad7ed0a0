//! Imports: every file a model imports, loaded once, parsed into the
//! [`SourceMap`], and the submodels each file can see.
//!
//! A file sees the submodels it defines and those defined by the files it
//! imports directly (not what those import in turn). Files come from the
//! [`Loader`] the caller supplies, built-in modules (`std.hydraulics`) from
//! the binary itself: nothing here touches the file system.

use super::library;
use super::{codes, Loader, RootFile};
use crate::diagnostics::{Diagnostic, Sink};
use crate::syntax::ast::{self, ImportTarget, Item};
use crate::syntax::{SourceMap, Span};
use foldhash::{HashMap, HashMapExt};

/// How deep imports may nest (a chain of files, each importing the next).
const MAX_IMPORT_DEPTH: usize = 64;

/// A submodel definition, with the file it was written in.
#[derive(Debug)]
pub(super) struct Definition {
    pub decl: ast::SubmodelDecl,
    /// The scope (file) whose names its body sees.
    pub scope: usize,
}

/// The submodel names one file sees.
#[derive(Debug, Default)]
pub(super) struct Scope {
    /// Defined here and imported, name -> definition.
    pub visible: HashMap<String, usize>,
    /// The definitions written in this file, in order.
    pub local: Vec<usize>,
    /// The file's folder relative to the model's (`parts/`, empty for the
    /// model's own and the built-in modules): a table's `csv("...")` in a
    /// submodel is relative to the file that declares it.
    pub dir: String,
}

/// Every definition of every file loaded, and the scope of each file.
/// Scope 0 is the model's own file.
#[derive(Debug, Default)]
pub(super) struct Library {
    pub definitions: Vec<Definition>,
    pub scopes: Vec<Scope>,
}

struct Loading<'a> {
    loader: &'a mut dyn Loader,
    sources: &'a mut SourceMap,
    sink: &'a mut Sink,
    library: Library,
    /// Files loaded so far: key -> scope.
    loaded: HashMap<String, usize>,
    /// The files being loaded, outermost first: (key, name).
    stack: Vec<(String, String)>,
}

/// Loads every import of the model (whose statements are `items`) and
/// collects the submodels.
pub(super) fn load(
    root: &RootFile,
    items: &[Item],
    loader: &mut dyn Loader,
    sources: &mut SourceMap,
    sink: &mut Sink,
) -> Library {
    let mut loading = Loading {
        loader,
        sources,
        sink,
        library: Library::default(),
        loaded: HashMap::new(),
        stack: Vec::new(),
    };
    loading.file(&root.key, &root.name, String::new(), items, true);
    loading.library
}

impl Loading<'_> {
    /// Loads one file whose statements are parsed; returns its scope.
    fn file(&mut self, key: &str, name: &str, dir: String, items: &[Item], root: bool) -> usize {
        let scope = self.library.scopes.len();
        self.library.scopes.push(Scope {
            dir,
            ..Scope::default()
        });
        self.loaded.insert(key.to_string(), scope);
        self.stack.push((key.to_string(), name.to_string()));
        // Definitions first, so that a clash with an import names both.
        for item in items {
            if let Item::Submodel(decl) = item {
                self.define(scope, decl);
            }
        }
        let mut ignored = false;
        for item in items {
            match item {
                Item::Import(decl) => {
                    let dir = self.library.scopes[scope].dir.clone();
                    if let Some(imported) = self.import(key, name, &dir, decl) {
                        self.bring_in(scope, imported, decl.span);
                    }
                }
                Item::Submodel(_) => {}
                // A file's own model is not imported with its submodels.
                other if !root && !ignored => {
                    ignored = true;
                    self.sink.push(
                        Diagnostic::warning(
                            codes::IGNORED_TOP_LEVEL,
                            format!("the top-level statements of `{name}` are not imported"),
                        )
                        .with_primary(item_span(other), "not part of the importing model")
                        .with_note("an import brings in the file's submodels only")
                        .with_help("move what the parts share into the submodels, or into the model that imports them"),
                    );
                }
                _ => {}
            }
        }
        self.stack.pop();
        scope
    }

    fn define(&mut self, scope: usize, decl: &ast::SubmodelDecl) {
        let name = &decl.name.name;
        if let Some(&first) = self.library.scopes[scope].visible.get(name) {
            let first = &self.library.definitions[first].decl;
            self.sink.push(
                Diagnostic::error(
                    codes::DUPLICATE_NAME,
                    format!("the submodel `{name}` is defined twice"),
                )
                .with_primary(decl.name.span, "defined again here")
                .with_secondary(first.name.span, "first defined here")
                .with_help("rename one of them"),
            );
            return;
        }
        if !name.starts_with(|c: char| c.is_ascii_uppercase()) {
            let capital = crate::syntax::capitalised(name);
            let help = if capital == *name {
                "start it with a capital letter".to_string()
            } else {
                format!("call it `{capital}`")
            };
            self.sink.push(
                Diagnostic::error(
                    codes::SUBMODEL_NAME,
                    format!("the submodel `{name}` does not start with a capital letter"),
                )
                .with_primary(decl.name.span, "starts in lower case")
                .with_note("an instance is told from other statements by its submodel's capital: `Pipe p1(...)`")
                .with_help(help),
            );
            return;
        }
        if crate::syntax::ast::ElementKind::from_keyword(name).is_some() {
            self.sink.push(
                Diagnostic::error(
                    codes::DUPLICATE_NAME,
                    format!("a submodel cannot be named `{name}`, like an element kind"),
                )
                .with_primary(decl.name.span, "the name of an element kind")
                .with_help("choose another name"),
            );
            return;
        }
        let index = self.library.definitions.len();
        self.library.definitions.push(Definition {
            decl: decl.clone(),
            scope,
        });
        let scope = &mut self.library.scopes[scope];
        scope.visible.insert(name.clone(), index);
        scope.local.push(index);
    }

    /// Makes the submodels defined in `imported` visible in `scope`.
    fn bring_in(&mut self, scope: usize, imported: usize, at: Span) {
        if imported == scope {
            return;
        }
        let local = self.library.scopes[imported].local.clone();
        for def in local {
            let name = self.library.definitions[def].decl.name.name.clone();
            match self.library.scopes[scope].visible.get(&name) {
                Some(&existing) if existing == def => {}
                Some(&existing) => {
                    let first = self.library.definitions[existing].decl.name.span;
                    let second = self.library.definitions[def].decl.name.span;
                    self.sink.push(
                        Diagnostic::error(
                            codes::SUBMODEL_CLASH,
                            format!("two submodels named `{name}` are visible here"),
                        )
                        .with_primary(at, format!("brings in another `{name}`"))
                        .with_secondary(first, "one is defined here")
                        .with_secondary(second, "the other here")
                        .with_help("rename one of them, or import only one of the files"),
                    );
                }
                None => {
                    self.library.scopes[scope].visible.insert(name, def);
                }
            }
        }
    }

    /// Loads the file an import names (once); its scope.
    fn import(
        &mut self,
        from_key: &str,
        from_name: &str,
        from_dir: &str,
        decl: &ast::ImportDecl,
    ) -> Option<usize> {
        let (key, name, text, at, dir) = match &decl.target {
            ImportTarget::Module(path) => {
                let module = path.text();
                let Some(text) = library::module(&module) else {
                    let names: Vec<String> = library::MODULES
                        .iter()
                        .map(|(n, _)| format!("`std.{n}`"))
                        .collect();
                    let help = if module.starts_with("std.") {
                        format!("the built-in modules are {}", names.join(", "))
                    } else {
                        format!("import a file with a string, `import \"{}.bg\"`, or a built-in module: {}", module.replace('.', "/"), names.join(", "))
                    };
                    self.sink.push(
                        Diagnostic::error(
                            codes::IMPORT_FAILED,
                            format!("there is no module `{module}`"),
                        )
                        .with_primary(path.span, "not a module of bgc")
                        .with_help(help),
                    );
                    return None;
                };
                let file = format!("std/{}.bg", &module["std.".len()..]);
                (
                    format!("<{module}>"),
                    file,
                    text.to_string(),
                    path.span,
                    String::new(),
                )
            }
            ImportTarget::File(path, span) => match self.loader.load(from_key, from_name, path) {
                Ok(file) => {
                    let dir = match path.rfind('/') {
                        Some(slash) => beside(from_dir, &path[..=slash]),
                        None => from_dir.to_string(),
                    };
                    (file.key, file.name, file.text, *span, dir)
                }
                Err(reason) => {
                    self.sink.push(
                        Diagnostic::error(codes::IMPORT_FAILED, format!("cannot import `{path}`"))
                            .with_primary(*span, reason)
                            .with_note("a file is imported relative to the directory of the file that imports it"),
                    );
                    return None;
                }
            },
        };
        if let Some(start) = self.stack.iter().position(|(k, _)| *k == key) {
            let chain: Vec<String> = self.stack[start..]
                .iter()
                .map(|(_, n)| format!("`{n}`"))
                .chain(std::iter::once(format!("`{name}`")))
                .collect();
            self.sink.push(
                Diagnostic::error(
                    codes::IMPORT_CYCLE,
                    format!("`{name}` imports itself, through a cycle of imports"),
                )
                .with_primary(at, "this import closes the cycle")
                .with_note(format!("the cycle: {}", chain.join(" imports ")))
                .with_help("move the submodels both files need into a third file that both import"),
            );
            return None;
        }
        if let Some(&scope) = self.loaded.get(&key) {
            return Some(scope);
        }
        if self.stack.len() >= MAX_IMPORT_DEPTH {
            self.sink.push(
                Diagnostic::error(
                    codes::IMPORT_FAILED,
                    format!("cannot import `{name}`: imports are nested too deeply"),
                )
                .with_primary(
                    at,
                    format!("the {}th file in a chain of imports", self.stack.len() + 1),
                )
                .with_note(format!(
                    "imports nest at most {MAX_IMPORT_DEPTH} files deep"
                )),
            );
            return None;
        }
        let (_, base) = self.sources.add_file(&name, &text);
        let items = parse_at(&text, base, self.sink);
        Some(self.file(&key, &name, dir, &items, false))
    }
}

/// The path `path`, written in a file of the folder `dir` (relative to the
/// model's, ending in `/` or empty), made relative to the model's folder.
/// An absolute path stays as it is.
pub(super) fn beside(dir: &str, path: &str) -> String {
    if dir.is_empty() || std::path::Path::new(path).is_absolute() {
        return path.to_string();
    }
    let path = path.strip_prefix("./").unwrap_or(path);
    format!("{dir}{path}")
}

/// Parses a file placed at `base` in the source map: its statements and
/// diagnostics with spans in the global offset space.
pub(super) fn parse_at(text: &str, base: usize, sink: &mut Sink) -> Vec<Item> {
    let mut local = Sink::new();
    let model = crate::syntax::parse(text, &mut local);
    for mut diagnostic in local.into_sorted() {
        for label in &mut diagnostic.labels {
            label.span = label.span.shifted(base);
        }
        sink.push(diagnostic);
    }
    let mut items = model.items;
    for item in &mut items {
        super::shift::item(item, base);
    }
    items
}

/// The span of a whole statement.
pub(super) fn item_span(item: &Item) -> Span {
    match item {
        Item::Model(d) => d.span,
        Item::Param(d) => d.span,
        Item::Function(d) => d.span,
        Item::Let(d) => d.span,
        Item::Junction(d) => d.span,
        Item::Element(d) => d.span,
        Item::Bond(d) => d.span,
        Item::Init(d) => d.span,
        Item::Output(d) => d.span,
        Item::Sim(d) => d.span,
        Item::Table(d) => d.span,
        Item::Stop(d) => d.span,
        Item::Submodel(d) => d.span,
        Item::Use(d) => d.span,
        Item::Import(d) => d.span,
        Item::Input(d) => d.span,
        Item::Instance(d) => d.span,
        Item::For(d) => d.span,
    }
}
