//! Atomic file writes: write beside the target, then rename.

use std::io::Write;
use std::path::Path;

use super::temporaries::{
    folder_of, register, release, remove_stale_temporaries, temporary_beside,
};
use super::IoError;

/// Writes the bytes produced by `fill` to `path` atomically: into a temporary file in the same
/// folder (`.NAME.clip-tmp-PID`), flushed and synced, then renamed over `path`. On any error the
/// temporary file is removed and `path` is untouched. The temporary is registered while it exists,
/// so [`remove_pending_temporaries`](super::remove_pending_temporaries) (the `clip` tool's
/// SIGINT/SIGTERM handler) removes it; temporaries of processes that no longer run (killed by
/// SIGKILL) are removed from the folder first.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let os = |cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    };
    let tmp = temporary_beside(path).ok_or_else(|| IoError::InvalidData {
        path: path.to_path_buf(),
        reason: "no file name".into(),
    })?;
    remove_stale_temporaries(&folder_of(path));
    register(&tmp);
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
    release(&tmp);
    if result.is_ok() {
        pause_for_tests();
    }
    result.map_err(os)
}

/// The environment variable that makes every atomic write pause afterwards, milliseconds: for
/// tests only, so that an interrupt can be sent while a folder of results is half written.
pub const TEST_PAUSE_AFTER_WRITE_VAR: &str = "CLIP_TEST_PAUSE_AFTER_WRITE_MS";

/// Sleeps for [`TEST_PAUSE_AFTER_WRITE_VAR`] milliseconds when it is set (read once).
fn pause_for_tests() {
    static PAUSE: std::sync::OnceLock<Option<std::time::Duration>> = std::sync::OnceLock::new();
    let pause = PAUSE.get_or_init(|| {
        std::env::var(TEST_PAUSE_AFTER_WRITE_VAR)
            .ok()
            .and_then(|v| v.parse::<u64>().ok())
            .map(|ms| std::time::Duration::from_millis(ms.min(60_000)))
    });
    if let Some(d) = pause {
        std::thread::sleep(*d);
    }
}
