//! The common crate's integration tests: one module per area, one test binary.

mod io;
