//! # clip imaging
//!
//! The imaging layer of clip: data I/O ([`io`]: `.npy`, PNG and MAT-files, typed errors, atomic
//! writes), real streak-camera data ([`lift`]: LIFT snapshots to wall cubes and light-in-flight
//! video, with [`polyphase_resample`]),
//! built-in [`scene`]s and their light fields, cameras ([`clip_camera`]: the built-in 7-lenslet
//! camera, its models, field of view and simulation; [`cameras`]: pinhole intrinsics, distortion,
//! poses, pixel rays and range images to [`point_cloud`]s; [`tof`]: transient cubes to range and
//! reflectance images), sensor [`noise`], quality [`metrics`],
//! regularised [`reconstruction`] by any solver and prior, refocus sweeps and layered
//! all-in-focus images ([`focal_stack`]) and figures ([`plot`], with `plotters`). It builds on [`operators`], [`priors`]
//! and [`solvers`], following the one-way dependency direction
//! `operators <- priors <- solvers <- imaging <- clip`.

#![warn(missing_docs)]

pub mod cameras;
pub mod clip_camera;
mod error;
pub mod focal_stack;
pub mod io;
pub mod lift;
pub mod metrics;
pub mod noise;
pub mod plot;
pub mod point_cloud;
pub mod polyphase_resample;
pub mod reconstruction;
pub mod scene;
pub mod tof;

pub use error::ImagingError;

pub use clip_operators;
pub use clip_priors;
pub use clip_solvers;
