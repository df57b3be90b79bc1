//! # clip imaging
//!
//! The imaging layer of clip: data I/O ([`io`]: `.npy` and PNG, typed errors, atomic writes),
//! built-in [`scene`]s and their light fields, cameras ([`clip_camera`]: the built-in 7-lenslet
//! camera, its models, field of view and simulation), sensor [`noise`], quality [`metrics`],
//! regularised [`reconstruction`] by any solver and prior, refocus sweeps and layered
//! all-in-focus images ([`focal_stack`]) and figures ([`plot`], with `plotters`). It builds on [`operators`], [`priors`]
//! and [`solvers`], following the one-way dependency direction
//! `operators <- priors <- solvers <- imaging <- clip`.

#![warn(missing_docs)]

pub mod clip_camera;
mod error;
pub mod focal_stack;
pub mod io;
pub mod metrics;
pub mod noise;
pub mod plot;
pub mod reconstruction;
pub mod scene;

pub use error::ImagingError;

pub use clip_operators;
pub use clip_priors;
pub use clip_solvers;
