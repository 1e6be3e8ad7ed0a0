//! Models read from the disk: the model file, the files it imports
//! (relative to the file that imports them) and its tables' files
//! (relative to the file that declares the table), each through one
//! bounded reader ([`read_bounded`]). This is the only module of the
//! library that touches the file system, and it only reads; writing
//! (outputs, atomically replaced) is the command line's.
//!
//! [`check_path`] and [`derive_path`] run the checking stages on a model
//! file and also return the files read, so that a caller can refuse to
//! write an output onto one of them (the command line does).

mod imports;
mod read;
mod tables;

pub use imports::ImportFiles;
pub use read::{read_bounded, MAX_INPUT_BYTES};
pub use tables::TableFolder;

use crate::elaborate::RootFile;
use crate::{CheckOptions, Checked, Derived};
use std::fmt;
use std::path::{Path, PathBuf};

/// What a stage made of a model file, and the other files it read.
#[derive(Debug)]
pub struct FromFile<T> {
    /// The stage's output.
    pub value: T,
    /// The files imported (by their canonical paths) and the tables' files
    /// read, each once; the model file itself is not among them.
    pub read: Vec<PathBuf>,
}

/// A model file that cannot be read: it is missing, not a regular file,
/// too large or not UTF-8.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadError {
    /// The path as given.
    pub path: PathBuf,
    /// Why, as a phrase that follows "cannot read FILE: " (`no such file`).
    pub why: String,
}

impl fmt::Display for ReadError {
    /// `cannot read FILE: WHY`, the path with its control characters shown
    /// escaped (`diagnostics::render::sanitize`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let shown = self.path.display().to_string();
        let shown = crate::diagnostics::render::sanitize(&shown);
        write!(f, "cannot read {shown}: {}", self.why)
    }
}

impl std::error::Error for ReadError {}

/// Checks the model in the file `path` ([`crate::check_file`]), its
/// imports and tables read from the disk.
pub fn check_path(path: &Path, options: &CheckOptions) -> Result<FromFile<Checked>, ReadError> {
    with_files(path, |root, source, imports, tables| {
        crate::check_file(root, source, imports, tables, options)
    })
}

/// [`check_path`] up to the state equations ([`crate::derive_file`]).
pub fn derive_path(path: &Path, options: &CheckOptions) -> Result<FromFile<Derived>, ReadError> {
    with_files(path, |root, source, imports, tables| {
        crate::derive_file(root, source, imports, tables, options)
    })
}

/// Runs `stage` on the model file `path` with the file system behind its
/// imports and tables; the file's text is given to it (the source map
/// keeps it, once).
fn with_files<T>(
    path: &Path,
    stage: impl FnOnce(&RootFile, String, &mut ImportFiles, &mut TableFolder) -> T,
) -> Result<FromFile<T>, ReadError> {
    let source = read_bounded(path).map_err(|why| ReadError {
        path: path.to_path_buf(),
        why,
    })?;
    let (root, mut imports) = ImportFiles::root(path);
    let mut tables = TableFolder::of(path);
    let value = stage(&root, source, &mut imports, &mut tables);
    let read = imports.files_read().iter().chain(tables.files_read());
    Ok(FromFile {
        value,
        read: read.cloned().collect(),
    })
}
