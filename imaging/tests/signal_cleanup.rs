//! The SIGINT/SIGTERM clean-up path of the atomic writes, alone in its own test binary
//! (`remove_pending_temporaries` removes every temporary of the process, so no other test may
//! write at the same time).

use std::path::PathBuf;

use clip_imaging::io::OutputFolder;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-signal-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn pending_staging_folders_and_files_are_removed_for_a_signal_handler() {
    let root = scratch("pending");
    let f = OutputFolder::new(&root.join("out")).unwrap();
    std::fs::write(f.path().join("x.txt"), b"x").unwrap();
    let (started, wait) = (std::sync::Barrier::new(2), std::sync::Barrier::new(2));
    let file = root.join("big.npy");
    std::thread::scope(|s| {
        let writer = s.spawn(|| {
            clip_imaging::io::write_atomically(&file, |w| {
                w.write_all(b"partial")?;
                w.flush()?;
                started.wait();
                wait.wait();
                Ok(())
            })
        });
        started.wait();
        assert!(f.path().exists());
        clip_imaging::io::remove_pending_temporaries();
        assert!(!f.path().exists(), "the staging folder is removed");
        wait.wait();
        // The write in progress loses its temporary and fails; nothing is left.
        assert!(writer.join().unwrap().is_err());
    });
    let left: Vec<_> = std::fs::read_dir(&root).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    drop(f);
    assert!(
        !root.exists(),
        "the folder the output folder created is removed with it"
    );
}
