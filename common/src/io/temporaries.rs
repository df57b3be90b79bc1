//! Temporary files and folders of the atomic writes: one name pattern, a registry of those in
//! use, removal of those in use (for a signal handler) and of those a killed run left behind.
//!
//! A temporary beside `DIR/NAME` is `DIR/.NAME.clip-tmp-PID`, `PID` the writing process. While
//! a write is in progress its temporary is registered here, so that a handler of SIGINT/SIGTERM
//! can remove it ([`remove_pending_temporaries`]) before the process exits. A process killed by
//! SIGKILL cannot clean up; the next write into the same folder removes every temporary whose
//! process is no longer running ([`remove_stale_temporaries`]).

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The marker between the target's name and the process id.
const MARKER: &str = ".clip-tmp-";

/// The temporaries this process is writing now.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The temporary beside `path` for this process: `.NAME.clip-tmp-PID` in the same folder;
/// `None` when `path` has no file name.
pub(super) fn temporary_beside(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?;
    let mut tmp = OsString::from(".");
    tmp.push(name);
    tmp.push(format!("{MARKER}{}", std::process::id()));
    Some(path.with_file_name(tmp))
}

/// The folder that holds `path` (`.` for a bare file name).
pub(super) fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Registers `tmp` as in use until [`release`] (so a signal handler can remove it).
pub(super) fn register(tmp: &Path) {
    if let Ok(mut p) = PENDING.lock() {
        p.push(tmp.to_path_buf());
    }
}

/// Unregisters `tmp` (renamed into place or removed).
pub(super) fn release(tmp: &Path) {
    if let Ok(mut p) = PENDING.lock() {
        p.retain(|q| q != tmp);
    }
}

fn remove_path(path: &Path) {
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

/// Removes every temporary file and folder that a write in progress in this process holds. For
/// a handler of SIGINT/SIGTERM (the `clip` tool installs one) to call before the process exits;
/// the writes themselves then fail, and nothing of theirs remains.
pub fn remove_pending_temporaries() {
    // A handler may run while a writer holds the lock only between two pushes; a poisoned lock
    // still holds the list.
    let pending = match PENDING.lock() {
        Ok(p) => p.clone(),
        Err(poisoned) => poisoned.into_inner().clone(),
    };
    for path in pending.iter().rev() {
        remove_path(path);
    }
}

/// Whether process `pid` is running. Where the system cannot say (no `/proc`), every process
/// counts as running, so nothing is removed that might still be written.
fn process_is_running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return true;
    }
    proc.join(pid.to_string()).exists()
}

/// The process id of a temporary's name `.NAME.clip-tmp-PID`, if it is one.
fn temporary_owner(name: &str) -> Option<u32> {
    if !name.starts_with('.') {
        return None;
    }
    let (_, pid) = name.rsplit_once(MARKER)?;
    pid.parse().ok()
}

/// Removes, from `dir`, the temporaries (`.NAME.clip-tmp-PID`) of processes that no longer run:
/// what a run killed by SIGKILL left. Errors are ignored (this is housekeeping); the temporaries
/// of running processes, this one included, are kept.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temporary_owner) else {
            continue;
        };
        if pid != me && !process_is_running(pid) {
            remove_path(&entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_owner_is_read_from_the_name() {
        assert_eq!(temporary_owner(".out.npy.clip-tmp-1234"), Some(1234));
        assert_eq!(temporary_owner("out.npy.clip-tmp-1234"), None);
        assert_eq!(temporary_owner(".out.npy.tmp-1234"), None);
        assert_eq!(temporary_owner(".out.npy.clip-tmp-12x"), None);
        let t = temporary_beside(Path::new("/a/b/out.npy")).unwrap();
        assert_eq!(
            temporary_owner(t.file_name().unwrap().to_str().unwrap()),
            Some(std::process::id())
        );
        assert_eq!(t.parent(), Some(Path::new("/a/b")));
    }
}
