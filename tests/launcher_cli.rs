//! `clip` started as several copies by an MPI launcher (`mpirun -np N`): a command that does not
//! share its work over the copies is refused before it does any, with an error that says why;
//! one copy, or no launcher, runs as usual. The launcher is simulated by its environment
//! variables (Open MPI's and PMI's).

use std::path::PathBuf;
use std::process::Command;

/// The variables of both launchers, cleared before each run so that only the test's own count.
const LAUNCHER_VARS: [&str; 4] = [
    "OMPI_COMM_WORLD_SIZE",
    "OMPI_COMM_WORLD_RANK",
    "PMI_SIZE",
    "PMI_RANK",
];

/// Runs `clip args` with the launcher variables `vars`: (exit code, stdout and stderr).
fn clip(args: &[&str], vars: &[(&str, &str)]) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_clip"));
    for v in LAUNCHER_VARS {
        cmd.env_remove(v);
    }
    let out = cmd.args(args).envs(vars.iter().copied()).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code().unwrap_or(-1), text)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-launcher-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

#[test]
fn a_command_that_does_not_share_its_work_is_refused_under_several_copies() {
    let out = out_dir("demo");
    let o = out.to_str().unwrap();
    let (code, text) = clip(
        &["demo", "--out", o],
        &[("PMI_SIZE", "2"), ("PMI_RANK", "0")],
    );
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("one of 2 processes"), "{text}");
    assert!(text.contains("`clip demo`"), "{text}");
    assert!(!text.contains("panicked"), "{text}");
    assert!(!out.exists(), "the refused demo wrote {}", out.display());
    // The other ranks fail as well, and leave the explanation to rank 0.
    let (code, text) = clip(
        &["verify", "--small"],
        &[("OMPI_COMM_WORLD_SIZE", "3"), ("OMPI_COMM_WORLD_RANK", "2")],
    );
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("rank 0 says why"), "{text}");
    assert!(!text.contains("operators checked"), "{text}");
}

#[cfg(not(feature = "mpi"))]
#[test]
fn lift_without_the_feature_mpi_names_the_feature_under_several_copies() {
    let out = out_dir("lift");
    let o = out.to_str().unwrap();
    let (code, text) = clip(
        &["lift", "--input", "no-such-snapshot.mat", "--out", o],
        &[("OMPI_COMM_WORLD_SIZE", "2"), ("OMPI_COMM_WORLD_RANK", "0")],
    );
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("--features mpi"), "{text}");
    // Refused before the input is even looked at.
    assert!(!text.contains("no-such-snapshot"), "{text}");
    assert!(!out.exists());
}

#[test]
fn one_copy_or_no_launcher_runs_as_usual() {
    for vars in [
        &[][..],
        &[("OMPI_COMM_WORLD_SIZE", "1"), ("OMPI_COMM_WORLD_RANK", "0")][..],
    ] {
        let (code, text) = clip(&["verify", "--small"], vars);
        assert_eq!(code, 0, "{vars:?}: {text}");
        assert!(
            text.contains("operators checked, 0 failed"),
            "{vars:?}: {text}"
        );
    }
}
