//! # clip imaging
//!
//! Placeholder crate of the clip workspace (see the workspace README): the imaging layer builds on
//! [`operators`] and is filled in by its own issue. It re-exports the operator core so that the
//! dependency direction `operators <- priors <- solvers <- imaging <- clip` is already wired.

pub use operators;
