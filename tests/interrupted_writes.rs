//! Interrupts while a folder of results is being written: `clip lift`, `clip nlos` and `clip
//! tof reconstruct` pause after each file (the test-only `CLIP_TEST_PAUSE_AFTER_WRITE_MS`), get
//! SIGINT or SIGKILL once the first file is in their staging folder, and must leave the target
//! absent (never a half set of files); SIGINT also leaves no temporary, and after SIGKILL the
//! next run removes the dead run's staging folder and writes the whole folder.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use clip::imaging::io::TEST_PAUSE_AFTER_WRITE_VAR;
use common::run_clip;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-interrupt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The entries of `dir` that are clip temporaries (`.NAME.clip-tmp-PID`).
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with('.') && n.contains(".clip-tmp-"))
        })
        .collect()
}

/// Runs `clip args` (whose output folder is `out`), pausing after each file, and sends `signal`
/// once its staging folder holds a file; returns the exit status's code (`None`: killed) and
/// what it printed on stderr.
fn interrupt_while_writing(args: &[&str], out: &Path, signal: &str) -> (Option<i32>, String) {
    let parent = out.parent().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_clip"))
        .args(args)
        .env(TEST_PAUSE_AFTER_WRITE_VAR, "400")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let staged = temporaries(parent)
            .iter()
            .any(|t| t.is_dir() && std::fs::read_dir(t).is_ok_and(|mut e| e.next().is_some()));
        if staged {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{args:?} ended ({status}) before a file was staged");
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "{args:?}: nothing staged"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        !out.exists(),
        "{args:?}: the target appeared before the last file"
    );
    let sent = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut text = String::new();
            if let Some(mut stderr) = child.stderr.take() {
                std::io::Read::read_to_string(&mut stderr, &mut text).unwrap();
            }
            return (status.code(), text);
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "SIG{signal} ignored"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// SIGINT, then SIGKILL and a clean rerun, for one command writing `files` into `out`.
fn check_command(args: &[&str], out: &Path, files: &[&str]) {
    let parent = out.parent().unwrap();
    let (code, text) = interrupt_while_writing(args, out, "INT");
    assert_eq!(code, Some(130), "{args:?}: {text}");
    // One line says what happened.
    assert_eq!(text.lines().count(), 1, "{args:?}: {text:?}");
    assert!(text.starts_with("interrupted: "), "{args:?}: {text:?}");
    assert!(!out.exists(), "{args:?}: SIGINT left {}", out.display());
    assert!(
        temporaries(parent).is_empty(),
        "{args:?}: SIGINT left {:?}",
        temporaries(parent)
    );
    assert_eq!(
        interrupt_while_writing(args, out, "KILL").0,
        None,
        "{args:?}"
    );
    assert!(!out.exists(), "{args:?}: SIGKILL left {}", out.display());
    assert!(!temporaries(parent).is_empty(), "SIGKILL cannot clean up");
    let (code, text) = run_clip(args);
    assert_eq!(code, 0, "{args:?}: {text}");
    for f in files {
        assert!(
            out.join(f).is_file(),
            "{args:?}: {f} missing after the rerun"
        );
    }
    assert!(
        temporaries(parent).is_empty(),
        "{args:?}: the killed run's staging folder is still there: {:?}",
        temporaries(parent)
    );
}

#[test]
fn nlos_and_tof_folders_are_whole_or_absent_after_an_interrupt() {
    let d = scratch("nlos-tof");
    let out = d.join("nlos");
    check_command(
        &[
            "nlos",
            "simulate",
            "--scene",
            "points",
            "--wall-points",
            "8",
            "--photons",
            "0",
            "--method",
            "bp",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
        &clip::imaging::nlos::NLOS_OUTPUT_FILES,
    );
    let snapshot = d.join("snapshot");
    let (code, text) = run_clip(&[
        "tof",
        "simulate",
        "--n",
        "32",
        "--bins",
        "512",
        "--quiet",
        "--out",
        snapshot.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    let out = d.join("tof");
    check_command(
        &[
            "tof",
            "reconstruct",
            "--input",
            snapshot.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
        &clip::imaging::tof_clip::RECONSTRUCTION_FILES,
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// `clip lift` on LetterN: a 63 MB wall cube among its files.
#[test]
fn lift_folder_is_whole_or_absent_after_an_interrupt() {
    let Some(input) = clip::imaging::measured_data::measured_data("lift/nlos/raw_data_LetterN.mat")
    else {
        return;
    };
    let d = scratch("lift");
    let out = d.join("lift");
    check_command(
        &[
            "lift",
            "--input",
            input.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
        &clip::imaging::lift::SnapshotKind::Nlos.output_files(),
    );
    std::fs::remove_dir_all(&d).unwrap();
}
