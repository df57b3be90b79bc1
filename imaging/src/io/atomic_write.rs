//! Atomic file writes: write beside the target, then rename.

use std::io::Write;
use std::path::Path;

use super::IoError;

/// Writes the bytes produced by `fill` to `path` atomically: into a temporary file in the same
/// folder, flushed and synced, then renamed over `path`. On any error the temporary file is
/// removed and `path` is untouched.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let os = |cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    };
    let name = path.file_name().ok_or_else(|| IoError::InvalidData {
        path: path.to_path_buf(),
        reason: "no file name".into(),
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut writer = std::io::BufWriter::new(file);
        fill(&mut writer)?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(os)
}
