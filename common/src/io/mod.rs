//! Data I/O: `.npy` arrays and grayscale PNG images (read and written), MATLAB MAT-files (read,
//! [`MatFile`]), JSON ([`write_json`], [`read_json`]), PLY point clouds ([`write_ply`], [`read_ply`]), read into and written from [`ArrayData`],
//! with typed errors (never a panic on a bad file) and atomic writes (a temporary file renamed
//! into place, so a failed write leaves no half-written output; [`OutputFolder`] does the same
//! for a folder of results; temporaries are removed on SIGINT/SIGTERM by the tool's handler and,
//! after a SIGKILL, by the next write into the folder).

mod array_data;
mod atomic_write;
mod error;
mod json_file;
mod mat_file;
mod npy;
mod output_folder;
mod ply;
mod png_image;
mod temporaries;

pub use array_data::{ArrayData, ElementType};
pub use atomic_write::{write_atomically, TEST_PAUSE_AFTER_WRITE_VAR};
pub use error::IoError;
pub use json_file::{read_json, write_json};
pub use mat_file::{MatArray, MatClass, MatFile, MatValue};
pub use npy::{read_npy, read_npy_bytes, write_npy};
pub use output_folder::OutputFolder;
pub use ply::{read_ply, read_ply_bytes, write_ply, write_ply_to, PlyFormat};
pub use png_image::{read_png, read_png_bytes, write_png};
pub use temporaries::{remove_pending_temporaries, remove_stale_temporaries};

use std::path::Path;

/// The file formats [`read_array`] and [`write_array`] know, chosen by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// NumPy `.npy`.
    Npy,
    /// PNG (grayscale 8- or 16-bit).
    Png,
}

impl FileFormat {
    /// The format of `path` from its extension (`.npy`, `.png`, case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self, IoError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("npy") => Ok(FileFormat::Npy),
            Some("png") => Ok(FileFormat::Png),
            _ => Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: "file extension (expected .npy or .png)".into(),
            }),
        }
    }
}

/// Reads `path` as `.npy` or PNG (by extension).
pub fn read_array(path: &Path) -> Result<ArrayData, IoError> {
    match FileFormat::from_path(path)? {
        FileFormat::Npy => read_npy(path),
        FileFormat::Png => read_png(path),
    }
}

/// Writes `array` to `path` as `.npy` (in its element type, floats only) or PNG (values in [0, 1]
/// mapped to 8 or 16 bits by its element type), atomically.
pub fn write_array(path: &Path, array: &ArrayData) -> Result<(), IoError> {
    match FileFormat::from_path(path)? {
        FileFormat::Npy => write_npy(path, array),
        FileFormat::Png => write_png(path, array),
    }
}
