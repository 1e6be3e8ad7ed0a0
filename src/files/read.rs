//! What commands read: the model file, every file it imports and every
//! table's file go through one bounded reader, [`read_bounded`].
//!
//! A file is read only when it is a regular file (not a device such as
//! `/dev/zero`, a pipe or a folder; checked before it is opened, since
//! opening a FIFO waits for a writer) of at most [`MAX_INPUT_BYTES`], in
//! UTF-8. The read itself is bounded too, for a file that grows while it
//! is read. The paths read are recorded by the import reader and the table
//! folder, so that a caller can refuse to write onto one of them.

use std::io::Read;
use std::path::Path;

/// The largest file bgc reads as a model, an import or a table (64 MiB: a
/// generated model of a million bonds is about 60 MiB, a table of two
/// columns of a million rows about 30 MiB).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The text of the file `path` under the rules of the module, or why it
/// cannot be read, as a phrase that follows "cannot read FILE: " (`no such
/// file`, `it is a folder`, ...).
pub fn read_bounded(path: &Path) -> Result<String, String> {
    // Before opening: a FIFO would block the open itself.
    regular(std::fs::metadata(path).map_err(|e| reason(&e))?)?;
    let file = std::fs::File::open(path).map_err(|e| reason(&e))?;
    // After opening too: the path may have been replaced in between.
    let meta = file.metadata().map_err(|e| reason(&e))?;
    let len = meta.len();
    regular(meta)?;
    // Sized once for the file as it is now (at most `MAX_INPUT_BYTES`): a
    // vector grown by doubling may hold up to twice the text.
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| reason(&e))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    String::from_utf8(bytes).map_err(|error| {
        format!(
            "it is not UTF-8 text (invalid byte at offset {})",
            error.utf8_error().valid_up_to()
        )
    })
}

/// Whether `meta` is of a regular file bgc may read whole.
fn regular(meta: std::fs::Metadata) -> Result<(), String> {
    if meta.is_dir() {
        Err("it is a folder".to_string())
    } else if !meta.is_file() {
        Err("it is not a regular file (a device, a pipe or a socket)".to_string())
    } else if meta.len() > MAX_INPUT_BYTES {
        Err(too_large())
    } else {
        Ok(())
    }
}

fn too_large() -> String {
    format!(
        "it is larger than {} MiB, the most bgc reads",
        MAX_INPUT_BYTES >> 20
    )
}

/// An I/O error in words, without the OS error number.
pub(crate) fn reason(error: &std::io::Error) -> String {
    match error.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => {
            let text = error.to_string();
            match text.find(" (os error") {
                Some(i) => text[..i].to_string(),
                None => text,
            }
        }
    }
}
