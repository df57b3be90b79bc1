//! The solvers crate's integration tests: one module per area.
//!
//! One test binary per crate: each file beside this one is a module of it, so a release
//! test build links one binary instead of one per file (see the README's build figures).

mod admm;
mod agreement;
mod cg;
mod cgls;
mod common;
mod fista;
mod no_alloc;
mod pdhg;
mod plug_and_play;
mod red;
mod vector_space_seam;
