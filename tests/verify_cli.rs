//! `clip verify`: every built-in operator passes, and the command line reports it.

use std::process::Command;

#[test]
fn every_builtin_operator_passes_verification() {
    let sizes = clip::operators::catalogue::CatalogueSizes::small();
    let rows = clip::operators::testing::verify_builtin(&sizes).expect("catalogue builds");
    assert!(
        rows.len() >= 100,
        "expected the full catalogue in five precisions, got {}",
        rows.len()
    );
    for r in &rows {
        assert!(
            r.passed(),
            "{} ({}) failed: {:?}",
            r.name,
            r.precision,
            r.failures
        );
        assert!(r.dot_error <= r.rtol);
    }
    for p in ["f32", "f64", "c32", "c64"] {
        assert!(rows.iter().any(|r| r.precision == p), "no {p} rows");
    }
}

#[test]
fn clip_verify_prints_the_table_and_exits_zero() {
    let out = Command::new(env!("CARGO_BIN_EXE_clip"))
        .args(["verify", "--small"])
        .output()
        .expect("run clip");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "clip verify failed:\n{text}");
    assert!(
        text.contains("dot err")
            && text.contains("Wavelet(db4, 3 levels)")
            && text.contains("Fft[0, 1]")
    );
    assert!(text.contains(" 0 failed"), "{text}");
}

/// The README's command as written: the representative sizes (128 x 128 images, 64 bins) lie
/// above the transforms' parallel thresholds, where `clip verify` once panicked.
#[test]
fn clip_verify_at_its_default_sizes_checks_every_operator_and_exits_zero() {
    let out = Command::new(env!("CARGO_BIN_EXE_clip"))
        .arg("verify")
        .output()
        .expect("run clip");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "clip verify failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("[128, 128, 64]"), "{text}");
    let summary = text
        .lines()
        .find(|l| l.contains("operators checked"))
        .expect("a summary line");
    assert!(summary.ends_with(" 0 failed"), "{summary}");
    let checked: usize = summary
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .expect("a count");
    assert!(checked >= 100, "{summary}");
}

#[test]
fn clip_rejects_unknown_commands() {
    let out = Command::new(env!("CARGO_BIN_EXE_clip"))
        .arg("no-such-command")
        .output()
        .expect("run clip");
    assert!(!out.status.success());
}
