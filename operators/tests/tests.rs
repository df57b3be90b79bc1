//! The operators crate's integration tests: one module per area.
//!
//! One test binary per crate: each file beside this one is a module of it, so a release
//! test build links one binary instead of one per file (see the README's build figures).

mod algebra;
mod catalogue;
mod composite_spread;
mod diffuser;
mod embodiment_properties;
mod lenslet;
mod lenslet_line_integrals;
mod no_alloc;
mod properties;
mod shear;
mod single_pixel;
mod thread_counts;
mod time_of_flight;
mod transforms;
