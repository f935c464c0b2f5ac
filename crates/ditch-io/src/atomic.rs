//! Write-then-rename, so that a crash never leaves a half-written file.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, io};

/// The temporary sibling of `path`: same folder (so the rename stays on one
/// file system), name `.{file name}.tmp` (hidden, and not matched by ParaView's
/// `*.vtu` patterns).
pub(crate) fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Write a file through `body`, into a temporary sibling first, then rename it
/// onto `path`. On any error the temporary file is removed and `path` is left
/// as it was (absent, or the previous complete version).
///
/// The data is not `fsync`ed: this guards against a crash of the program, not
/// against a power cut.
pub(crate) fn write_atomically(path: &Path, body: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let file = File::create(&tmp).map_err(io(&tmp))?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        body(&mut w)?;
        w.flush().map_err(io(&tmp))?;
        drop(w);
        fs::rename(&tmp, path).map_err(io(path))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Refuse `value` if it is not finite, naming the array and index.
pub(crate) fn check_finite(path: &Path, array: &str, index: usize, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite { path: path.to_path_buf(), array: array.to_string(), index, value })
    }
}
