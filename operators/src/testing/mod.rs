//! Verification kit for operators (feature `testing`): dot tests, full operator checks, random
//! vectors and the verification table of the whole catalogue; with the feature `proptest`, also proptest strategies for random shapes and
//! random composition trees.
//!
//! Every built-in operator is checked with these tools, and so can any user's new embodiment:
//!
//! ```
//! use clip_operators::{testing::check_operator, transforms::FiniteDifference, transforms::Boundary};
//! let d = FiniteDifference::new([16, 12], 1, Boundary::Neumann).unwrap();
//! let report = check_operator::<f64, _>(&d);
//! assert!(report.dot_error < 1e-12);
//! ```

mod check;
mod counting_allocator;
mod cpu_paths;
mod dot;
mod random;
mod source_scan;
#[cfg(feature = "proptest")]
pub mod strategies;
mod verification;

pub use check::{
    check_operator, try_check_operator, CheckFailure, CheckOptions, CheckReport, BATCH_CHECK_SIZE,
};
pub use counting_allocator::CountingAllocator;
pub use cpu_paths::skip_without_instructions;
pub use dot::{dot_test, dot_test_tolerance, dot_test_with_norm};
pub use random::{random_scalar, random_vector, seeded_rng, TestRng};
pub use source_scan::{check_catalogue_coverage, implementors_in_sources};
pub use verification::{format_table, verify_all, verify_builtin, VerifyRow};
