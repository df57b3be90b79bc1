//! The priors crate's integration tests: one module per area.
//!
//! One test binary per crate: each file beside this one is a module of it, so a release
//! test build links one binary instead of one per file (see the README's build figures).

mod bm3d;
mod catalogue;
mod prox_properties;
mod skimage_wavelet;
mod total_variation;
mod wavelet_shrinkage;
