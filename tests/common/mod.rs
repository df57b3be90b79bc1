//! What the command-line tests share: running the built `clip` binary.

use std::process::Command;

/// Runs `clip args..` to completion: its exit status (-1 when killed by a signal) and its stderr
/// followed by its stdout.
pub fn run_clip(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clip"))
        .args(args)
        .output()
        .expect("run the clip binary");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout),
    )
}

/// Runs `clip args..` to completion in the working directory `dir` (relative paths in `args`
/// are `dir`'s): its exit status (-1 when killed by a signal) and its stderr followed by its
/// stdout.
pub fn run_clip_in(dir: &std::path::Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clip"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run the clip binary");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout),
    )
}
