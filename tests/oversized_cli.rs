//! Sizes a flag can set that no machine holds are refused before anything is allocated, with
//! the memory they imply: never an abort ("memory allocation failed", exit 134) or a run
//! without end (issue 33). The sizes are far beyond any machine, so the refusal does not
//! depend on the memory of the one running the test.

use crate::common::run_clip;

fn assert_refused(args: &[&str], needle: &str) {
    let out = std::env::temp_dir().join(format!("clip-oversized-cli-{}", std::process::id()));
    let out = out.to_string_lossy().into_owned();
    let mut full: Vec<&str> = args.to_vec();
    full.extend(["--out", &out]);
    let (code, text) = run_clip(&full);
    assert!(
        code == 1 || code == 2,
        "{args:?}: exit {code} (an abort is 134, a signal -1):\n{text}"
    );
    assert!(text.contains(needle), "{args:?}:\n{text}");
    assert!(!text.contains("panicked"), "{args:?}:\n{text}");
    assert!(
        !std::path::Path::new(&out).exists(),
        "{args:?} left {out} behind"
    );
}

#[test]
fn oversized_simulations_are_refused_with_the_memory_they_need() {
    // 7 views of 1e9 x 1e9 pixels: refused by the camera's own size check.
    assert_refused(&["tof", "simulate", "--n", "1000000000"], "camera size");
    // 7 views x 125 pixels x 1e12 bins of f64: 6.2 PiB.
    assert_refused(
        &["tof", "simulate", "--bins", "1000000000000"],
        "of memory, and",
    );
    assert_refused(
        &["tof", "simulate", "--supersample", "100000"],
        "at most 64",
    );
    // 1e5 views: a 6e5 x 6e5 normal matrix, four times over (10.5 TiB).
    assert_refused(&["calibrate", "--views", "100000"], "the refinement needs");
    // 1e7 x 1e7 wall points x 512 bins.
    assert_refused(
        &["nlos", "simulate", "--wall-points", "10000000"],
        "of memory, and",
    );
}
