//! The files of tables, read from the disk: a `csv("xv.csv", ...)` path is
//! relative to the folder of the model file that names it, read like a
//! model file ([`super::read_bounded`]). For a model given as text whose
//! tables lie beside a file: `crate::check_with(&source, &mut
//! TableFolder::of(path))`.

use crate::graph::tables::DataFiles;
use std::path::{Path, PathBuf};

/// Reads table files beside a model file, and remembers which it read.
#[derive(Debug, Clone)]
pub struct TableFolder {
    dir: PathBuf,
    read: Vec<PathBuf>,
}

impl TableFolder {
    /// The folder of the model file `model`.
    pub fn of(model: &Path) -> TableFolder {
        let dir = model
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        TableFolder {
            dir: dir.to_path_buf(),
            read: Vec::new(),
        }
    }

    /// The files read so far (each once, in the order first read).
    pub fn files_read(&self) -> &[PathBuf] {
        &self.read
    }
}

impl DataFiles for TableFolder {
    fn read(&mut self, path: &str) -> Result<String, String> {
        let file = self.dir.join(path);
        let text = super::read::read_bounded(&file)?;
        if !self.read.contains(&file) {
            self.read.push(file);
        }
        Ok(text)
    }
}
