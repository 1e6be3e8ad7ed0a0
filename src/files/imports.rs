//! The file system behind `import "file.bg"`: a file is found relative to
//! the directory of the file that imports it, and known by its canonical
//! path (so that one file imported along two roads is loaded once), read
//! like a model file ([`read_bounded`]).

use super::read::{read_bounded, reason};
use crate::elaborate::{LoadedFile, Loader, RootFile};
use std::path::{Path, PathBuf};

/// Reads imported files from the disk, and remembers which it read.
#[derive(Debug, Default)]
pub struct ImportFiles {
    read: Vec<PathBuf>,
}

impl ImportFiles {
    /// The root file of a model read from `path` (known by its canonical
    /// path, named as given), and the reader of its imports.
    pub fn root(path: &Path) -> (RootFile, ImportFiles) {
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        (
            RootFile {
                key: key.display().to_string(),
                name: path.display().to_string(),
            },
            ImportFiles::default(),
        )
    }

    /// The files read so far, by their canonical paths.
    pub fn files_read(&self) -> &[PathBuf] {
        &self.read
    }
}

impl Loader for ImportFiles {
    fn load(&mut self, from_key: &str, from_name: &str, path: &str) -> Result<LoadedFile, String> {
        let dir = Path::new(from_key).parent().unwrap_or(Path::new("."));
        let file = dir.join(path);
        let name_dir = Path::new(from_name).parent().unwrap_or(Path::new(""));
        let name = normalise(&name_dir.join(path));
        let key = std::fs::canonicalize(&file)
            .map_err(|e| format!("cannot read {}: {}", name.display(), reason(&e)))?;
        let text =
            read_bounded(&key).map_err(|why| format!("cannot read {}: {why}", name.display()))?;
        self.read.push(key.clone());
        Ok(LoadedFile {
            key: key.display().to_string(),
            name: name.display().to_string().replace('\\', "/"),
            text,
        })
    }
}

/// A path with `a/../` and `./` taken out, for display.
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir
                if out
                    .components()
                    .next_back()
                    .is_some_and(|c| matches!(c, std::path::Component::Normal(_))) =>
            {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}
