//! JSON files: [`write_json`] (pretty-printed, atomic) and [`read_json`] (typed, with the file
//! named in every error).

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::{write_atomically, IoError};

/// Writes `value` as pretty-printed JSON to `path`, atomically.
///
/// # Errors
/// A value serde cannot write as JSON (a map with non-string keys), or a file that cannot be
/// written.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), IoError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| IoError::InvalidData {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    write_atomically(path, |o| o.write_all(text.as_bytes()))
}

/// Reads `path` as JSON of type `T`; `format` names the kind of file in errors.
///
/// # Errors
/// A file that cannot be read, or whose text is not JSON of `T` (the message gives serde's line
/// and column).
pub fn read_json<T: DeserializeOwned>(path: &Path, format: &'static str) -> Result<T, IoError> {
    let text = std::fs::read_to_string(path).map_err(|cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    })?;
    serde_json::from_str(&text).map_err(|e| IoError::Corrupt {
        path: path.to_path_buf(),
        format,
        reason: e.to_string(),
    })
}
