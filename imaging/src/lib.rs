//! # clip imaging
//!
//! The imaging layer of clip: data I/O ([`io`]: `.npy` and PNG, typed errors, atomic writes),
//! built-in [`scene`]s and their light fields, sensor [`noise`], quality [`metrics`],
//! regularised [`reconstruction`] by any solver and prior, refocus sweeps and layered
//! all-in-focus models ([`focal_stack`]) and speed-accuracy figures ([`plot`]); the ToF-CLIP,
//! flash LiDAR and NLOS pipelines come with their issues. It builds on [`operators`], [`priors`]
//! and [`solvers`], following the one-way dependency direction
//! `operators <- priors <- solvers <- imaging <- clip`.

#![warn(missing_docs)]

mod error;
pub mod focal_stack;
pub mod io;
pub mod metrics;
pub mod noise;
pub mod plot;
pub mod reconstruction;
pub mod scene;

pub use error::ImagingError;

pub use operators;
pub use priors;
pub use solvers;
