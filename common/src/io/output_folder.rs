//! [`OutputFolder`]: a folder of results that appears whole or not at all.

use std::path::{Path, PathBuf};

use super::temporaries::{
    folder_of, register, release, remove_stale_temporaries, temporary_beside,
};
use super::IoError;

/// A folder of results written as one unit. Files go into a hidden staging folder beside the
/// target (`.NAME.clip-tmp-PID`); [`commit`](Self::commit) renames it to the target (or, when the
/// target exists, moves each file into it, replacing files of the same name). Dropped without a
/// commit (an error on the way, a full disk), the staging folder and any parent folders it had to
/// create are removed, so a failed run leaves the target as it was: no half set of files, no
/// empty folder. The staging folder is registered like the temporaries of
/// [`write_atomically`](super::write_atomically), so a SIGINT/SIGTERM handler removes it too.
#[derive(Debug)]
pub struct OutputFolder {
    target: PathBuf,
    staging: PathBuf,
    created_parents: Vec<PathBuf>,
    committed: bool,
}

fn os(path: &Path) -> impl FnOnce(std::io::Error) -> IoError + '_ {
    move |cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    }
}

impl OutputFolder {
    /// Starts a folder of results that [`commit`](Self::commit) will place at `target`.
    ///
    /// # Errors
    /// `target` has no final name, exists and is not a folder, or the staging folder cannot be
    /// created (permissions, a full disk).
    pub fn new(target: &Path) -> Result<Self, IoError> {
        let staging = temporary_beside(target).ok_or_else(|| IoError::InvalidData {
            path: target.to_path_buf(),
            reason: "an output folder needs a name".into(),
        })?;
        if target.exists() && !target.is_dir() {
            return Err(IoError::InvalidData {
                path: target.to_path_buf(),
                reason: "exists and is a file, not a folder".into(),
            });
        }
        let parent = folder_of(target);
        let mut created_parents = Vec::new();
        let mut missing = parent.as_path();
        while !missing.exists() {
            created_parents.push(missing.to_path_buf());
            match missing.parent() {
                Some(p) if !p.as_os_str().is_empty() => missing = p,
                _ => break,
            }
        }
        created_parents.reverse();
        let folder = OutputFolder {
            target: target.to_path_buf(),
            staging,
            created_parents,
            committed: false,
        };
        // Errors name the folder the user gave, never the hidden staging folder.
        std::fs::create_dir_all(&parent).map_err(|cause| Self::cannot_create(target, cause))?;
        remove_stale_temporaries(&parent);
        register(&folder.staging);
        // On an error `folder` drops: what this call created is removed.
        std::fs::create_dir(&folder.staging).map_err(|cause| Self::cannot_create(target, cause))?;
        Ok(folder)
    }

    /// Checks, before any work, that [`new`](Self::new) can start `target`: starts it and drops
    /// it, which removes what it created, so an unwritable or impossible output folder is
    /// reported before the computing starts instead of after it.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn check(target: &Path) -> Result<(), IoError> {
        Self::new(target).map(drop)
    }

    /// Why `target` cannot be made: a file where a folder on its path must be, or what the
    /// system said.
    fn cannot_create(target: &Path, cause: std::io::Error) -> IoError {
        let blocked = target
            .ancestors()
            .skip(1)
            .find(|a| !a.as_os_str().is_empty() && a.exists() && !a.is_dir());
        let reason = match blocked {
            Some(file) => format!(
                "{} is a file, where this output folder needs a folder",
                file.display()
            ),
            None => format!("the output folder cannot be created ({cause})"),
        };
        IoError::InvalidData {
            path: target.to_path_buf(),
            reason,
        }
    }

    /// Where to write the files now (the staging folder).
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Places the files at the target and returns its path.
    ///
    /// # Errors
    /// A rename the file system refuses; the staging folder is then removed.
    pub fn commit(mut self) -> Result<PathBuf, IoError> {
        if !self.target.exists() {
            std::fs::rename(&self.staging, &self.target).map_err(os(&self.target))?;
        } else {
            let entries = std::fs::read_dir(&self.staging).map_err(os(&self.staging))?;
            for entry in entries {
                let entry = entry.map_err(os(&self.staging))?;
                let to = self.target.join(entry.file_name());
                std::fs::rename(entry.path(), &to).map_err(os(&to))?;
            }
            std::fs::remove_dir(&self.staging).map_err(os(&self.staging))?;
        }
        self.committed = true;
        release(&self.staging);
        Ok(self.target.clone())
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        let _ = std::fs::remove_dir_all(&self.staging);
        release(&self.staging);
        for dir in self.created_parents.iter().rev() {
            // Only folders this run created, and only while empty.
            let _ = std::fs::remove_dir(dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("clip-outfolder-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_dropped_folder_leaves_nothing_and_a_committed_one_appears_whole() {
        let root = scratch("drop");
        let target = root.join("a").join("b").join("out");
        {
            let f = OutputFolder::new(&target).unwrap();
            std::fs::write(f.path().join("x.txt"), b"x").unwrap();
            assert!(!target.exists());
        }
        assert!(!root.exists(), "the parents this run created are removed");
        let f = OutputFolder::new(&target).unwrap();
        std::fs::write(f.path().join("x.txt"), b"1").unwrap();
        assert_eq!(f.commit().unwrap(), target);
        assert_eq!(std::fs::read(target.join("x.txt")).unwrap(), b"1");
        // Into an existing folder: files replaced, others kept, no staging folder left.
        std::fs::write(target.join("keep.txt"), b"k").unwrap();
        let f = OutputFolder::new(&target).unwrap();
        std::fs::write(f.path().join("x.txt"), b"2").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read(target.join("x.txt")).unwrap(), b"2");
        assert_eq!(std::fs::read(target.join("keep.txt")).unwrap(), b"k");
        let names: Vec<String> = std::fs::read_dir(target.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["out".to_string()]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let root = scratch("stale");
        std::fs::create_dir_all(&root).unwrap();
        // A process that has exited: its pid is free (and, on Linux, not reused at once).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let stale = root.join(format!(".out.npy.clip-tmp-{dead}"));
        std::fs::write(&stale, b"left by a killed run").unwrap();
        let mine = temporary_beside(&root.join("other.npy")).unwrap();
        std::fs::write(&mine, b"mine").unwrap();
        super::super::write_atomically(&root.join("out.npy"), |w| w.write_all(b"new")).unwrap();
        assert!(!stale.exists(), "the dead process's temporary is removed");
        assert!(mine.exists(), "a running process's temporary is kept");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
