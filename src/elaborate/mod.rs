//! Elaboration: a model with imports, submodels and instances made flat.
//!
//! ```text
//! ast::Model + Loader --elaborate--> FlatModel --graph::build--> BondGraph
//! ```
//!
//! [`elaborate`] loads every import (files through the caller's [`Loader`],
//! `std.*` modules from the binary), copies each instance's submodel body
//! into the model with every name made a full path, and joins the bonds
//! that meet at ports (`ports.rs` says how). Later stages see a flat model
//! and need no knowledge of submodels but the names.
//!
//! Invariants of a [`FlatModel`]: no submodel, instance, `for`, `import`,
//! `use` or `input` is left; every name is a full path (`pilot.poppet.C35`,
//! a dotted name in one identifier); every bond joins two nodes, none a
//! port; a model without submodels and imports is its own flat model,
//! statement for statement. The span of a statement of an instance lies in
//! the instance's expansion in the [`SourceMap`], which tells the
//! definition's text and the instance's path.

mod expand;
mod index;
pub mod library;
mod load;
mod plan;
mod ports;
mod rename;
mod shift;
mod unused;

use crate::diagnostics::{codes, Sink};
use crate::syntax::ast::{self, ExprKind, Item};
use crate::syntax::{SourceMap, Span};
use foldhash::{HashMap, HashSet};

/// How deep instances may nest.
pub const MAX_DEPTH: usize = 64;
/// How many instances a model may have once expanded.
pub const MAX_INSTANCES: usize = 500_000;

/// Reads the files a model imports. The library never touches the file
/// system: the command line supplies a loader that does.
pub trait Loader {
    /// The file that an `import "path"` in the file `from_key` (named
    /// `from_name` in diagnostics) asks for, or why it cannot be read.
    fn load(&mut self, from_key: &str, from_name: &str, path: &str) -> Result<LoadedFile, String>;
}

/// A file a [`Loader`] read.
#[derive(Debug, Clone)]
pub struct LoadedFile {
    /// What identifies the file (a canonical path): a file is loaded once,
    /// and an import cycle is found by its key.
    pub key: String,
    /// Its name in diagnostics (the path as the user would write it).
    pub name: String,
    /// The file's contents.
    pub text: String,
}

/// A loader for models that come without a file system: every file import
/// fails (the `std.*` modules still work).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoFiles;

impl Loader for NoFiles {
    fn load(&mut self, _: &str, _: &str, _: &str) -> Result<LoadedFile, String> {
        Err("this model was given as text: no file can be imported".to_string())
    }
}

/// The model's own file: its key for the loader and its name.
#[derive(Debug, Clone)]
pub struct RootFile {
    /// As [`LoadedFile::key`]: imports relative to it are asked of the
    /// loader with it, and an import of it is a cycle.
    pub key: String,
    /// As [`LoadedFile::name`].
    pub name: String,
}

/// A model with its instances expanded; see the module's invariants.
///
/// Once the graph is built from it, its statements are dropped
/// ([`FlatModel::drop_items`]): the graph holds what later stages read, and
/// the instances and top-level bonds (the word bond graph) stay.
#[derive(Debug, Clone, Default)]
pub struct FlatModel {
    /// The statements of the model and of its instances' bodies, with
    /// full-path names (empty once [`FlatModel::drop_items`] has run).
    pub items: Vec<Item>,
    /// Every instance, in the order expanded (a parent before its children).
    pub instances: Vec<Instance>,
    /// The bonds written in the model's own body, as written: the word bond
    /// graph of the top level.
    pub top_bonds: Vec<TopBond>,
    /// Values of instances: what a submodel does not use is warned about
    /// at its definition, so the graph builder does not warn again.
    pub quiet_values: HashSet<String>,
    /// Nodes at the ends of bonds left out for errors already reported:
    /// their bond counts would only repeat them.
    pub incomplete_nodes: HashSet<String>,
    /// The spans of the `init` statements of instances: defaults, which
    /// apply when the element has a state (`graph::Init::default`).
    pub default_inits: HashSet<Span>,
    /// The flat bonds made of bonds written in several bodies, by name.
    pub bond_parts: HashMap<String, BondParts>,
}

impl FlatModel {
    /// Drops the statements, which `graph::build` has read: what is left
    /// is the outline of the instances (`draw::word` reads it).
    pub fn drop_items(&mut self) {
        self.items = Vec::new();
    }
}

/// A flat bond made of bonds written in several bodies and joined at
/// ports: its parts, from its tail to its head.
#[derive(Debug, Clone, PartialEq)]
pub struct BondParts {
    /// The ports crossed, from the tail: part `i` of the bond lies before
    /// `crossings[i]` and part `i + 1` after it.
    pub crossings: Vec<Crossing>,
    /// The units written on each part's statement, from the tail.
    pub units: Vec<Option<ast::UnitText>>,
    /// The part whose statement names the flat bond (the outermost).
    pub named: usize,
}

/// A port a flat bond crosses.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// The instance's path and the port's name: `t.p`.
    pub port: String,
    /// The name of the instance's submodel.
    pub submodel: String,
    /// The port in the submodel's list of ports.
    pub definition: Span,
    /// Where the bond outside names the port (`t.p`).
    pub outer: Span,
    /// Where the bond inside names it (`p`).
    pub inner: Span,
    /// Whether the bond outside is the part toward the tail.
    pub outer_first: bool,
    /// How deep the instance is (1 for an instance of the model's body).
    pub depth: usize,
}

/// One instance of a submodel.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The full path: `pilot.poppet`, `cell[3]`.
    pub path: String,
    /// The name of the submodel it instantiates.
    pub submodel: String,
    /// The submodel's ports, in their declared order.
    pub ports: Vec<String>,
    /// The enclosing instance, if any (an index into `instances`).
    pub parent: Option<usize>,
    /// 1 for an instance of the model's own body.
    pub depth: usize,
    /// The instance statement.
    pub span: Span,
    /// The instance's name in that statement.
    pub name_span: Span,
}

/// A bond of the model's own body, as written.
#[derive(Debug, Clone)]
pub struct TopBond {
    /// The bond's number or name, as written.
    pub name: String,
    /// Where the power comes from.
    pub tail: TopEnd,
    /// Where the power goes.
    pub head: TopEnd,
    /// The flat bond it is part of.
    pub flat: String,
}

/// An end of a [`TopBond`].
#[derive(Debug, Clone, PartialEq)]
pub enum TopEnd {
    /// A junction or element of the model's own body.
    Node(String),
    /// A port of an instance.
    Port {
        /// The instance, an index into [`FlatModel::instances`].
        instance: usize,
        /// The port's name in the instance's submodel.
        port: String,
    },
}

/// Whether a model needs expanding: it imports, defines or uses submodels.
fn needs_elaboration(model: &ast::Model) -> bool {
    model.items.iter().any(|item| match item {
        Item::Submodel(_)
        | Item::Use(_)
        | Item::Import(_)
        | Item::Input(_)
        | Item::Instance(_)
        | Item::For(_) => true,
        Item::Param(d) => d.value.is_none(),
        _ => false,
    })
}

/// Elaborates a parsed model (the file `root`, already in `sources`),
/// loading its imports with `loader`; reports into `sink`. The model is
/// taken, not copied: a model that needs no elaboration is its own flat
/// model, and the AST of one that does is dropped once it is expanded.
pub fn elaborate(
    model: ast::Model,
    root: &RootFile,
    sources: &mut SourceMap,
    loader: &mut dyn Loader,
    sink: &mut Sink,
) -> FlatModel {
    if !needs_elaboration(&model) {
        return FlatModel {
            items: model.items,
            ..FlatModel::default()
        };
    }
    let library = load::load(root, &model.items, loader, sources, sink);
    let mut expander = expand::Expander::new(&library, sources, sink);
    expander.root(&model.items);
    let expanded = std::mem::take(&mut expander.out);
    let joined = ports::join(
        &expanded.bonds,
        &expanded.points,
        &expanded.instances,
        &expanded.tried,
        sink,
    );
    let mut items = expanded.items;
    items.extend(joined.bonds);
    if !joined.aliases.is_empty() {
        for item in &mut items {
            alias_bonds(item, &joined.aliases);
        }
    }
    FlatModel {
        items,
        instances: expanded.instances,
        top_bonds: joined.top,
        quiet_values: expanded.quiet,
        incomplete_nodes: joined.incomplete,
        default_inits: expanded.default_inits,
        bond_parts: joined.parts,
    }
}

/// Renames the bond variables of a statement to the flat bonds.
fn alias_bonds(item: &mut Item, aliases: &HashMap<String, String>) {
    let mut visit = |e: &mut ast::Expr| {
        walk_mut(e, &mut |e| {
            if let ExprKind::BondVar { bond, .. } = &mut e.kind {
                if let Some(name) = aliases.get(&bond.text()) {
                    bond.segments[0].name = name.clone();
                    bond.segments.truncate(1);
                }
            }
        })
    };
    match item {
        Item::Param(d) => d.value.iter_mut().for_each(&mut visit),
        Item::Function(d) => visit(&mut d.body),
        Item::Let(d) => visit(&mut d.value),
        Item::Element(d) => match &mut d.body {
            ast::ElementBody::Value(e) => visit(e),
            ast::ElementBody::Laws(laws) => laws.iter_mut().for_each(|l| visit(&mut l.value)),
        },
        Item::Init(d) => {
            visit(&mut d.value);
            if let Some(sc) = &mut d.scale {
                visit(&mut sc.value);
            }
        }
        Item::Output(d) => visit(&mut d.value),
        Item::Stop(d) => visit(&mut d.condition),
        _ => {}
    }
}

fn walk_mut(e: &mut ast::Expr, f: &mut dyn FnMut(&mut ast::Expr)) {
    crate::stack::guard(|| walk_here(e, f));
}

fn walk_here(e: &mut ast::Expr, f: &mut dyn FnMut(&mut ast::Expr)) {
    f(e);
    match &mut e.kind {
        ExprKind::Unary(_, a) => walk_mut(a, f),
        ExprKind::Binary(_, a, b) => {
            walk_mut(a, f);
            walk_mut(b, f);
        }
        ExprKind::Call { args, .. } => args.iter_mut().for_each(|a| walk_mut(a, f)),
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            walk_mut(cond, f);
            walk_mut(then, f);
            walk_mut(otherwise, f);
        }
        _ => {}
    }
}

/// The closest name by edit distance (the graph builder's rule).
pub(super) fn suggest_name<'n>(
    name: &str,
    candidates: impl Iterator<Item = &'n String>,
) -> Option<String> {
    crate::diagnostics::suggest(name, candidates)
}
