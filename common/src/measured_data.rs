//! Where the tests and benchmarks find the measured datasets beside the project
//! (`../shared/data`, or the folder `CLIP_DATA_DIR` names), and what they do without them.
//!
//! Elsewhere a real-data test may skip, printing why; in CI, which sets `CLIP_REQUIRE_DATA=1`,
//! a missing dataset must fail the test instead of letting it pass.

use std::path::PathBuf;

/// The measured-data folder: `CLIP_DATA_DIR`, else `../shared/data` beside the workspace.
pub fn measured_data_dir() -> PathBuf {
    std::env::var_os("CLIP_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

/// `relative` (a file or folder) inside [`measured_data_dir`] when it exists. When it does not,
/// `None` after printing that the caller is skipped, or, with `CLIP_REQUIRE_DATA=1`, a panic
/// that names the missing path: for tests and benchmarks, which must not pass on absent data in
/// CI.
///
/// # Panics
/// When the path is missing and `CLIP_REQUIRE_DATA` is `1`.
pub fn measured_data(relative: &str) -> Option<PathBuf> {
    let path = measured_data_dir().join(relative);
    if path.exists() {
        return Some(path);
    }
    let required = std::env::var_os("CLIP_REQUIRE_DATA").is_some_and(|v| v == "1");
    assert!(
        !required,
        "CLIP_REQUIRE_DATA=1 but the measured data {} is missing (set CLIP_DATA_DIR)",
        path.display()
    );
    eprintln!(
        "skipped: no measured data at {} (set CLIP_DATA_DIR)",
        path.display()
    );
    None
}
