//! # clip imaging
//!
//! The imaging layer of clip: data I/O ([`io`]: `.npy`, PNG and MAT-files, typed errors, atomic
//! writes), real streak-camera data ([`lift`]: LIFT snapshots to wall cubes and light-in-flight
//! video, with [`polyphase_resample`]),
//! built-in [`scene`]s and their light fields, cameras ([`clip_camera`]: the built-in 7-lenslet
//! camera, its models, field of view and simulation; [`cameras`]: pinhole intrinsics, distortion,
//! poses, pixel rays and range images to [`point_cloud`]s; [`calibration`]: Zhang's method from
//! checkerboard corners; [`tof`]: transient cubes to range and
//! reflectance images; [`tof_clip`]: the time-of-flight CLIP camera, its simulated snapshots and
//! their 3-D reconstruction), sensor [`noise`], quality [`metrics`],
//! regularised [`reconstruction`] by any solver and prior, refocus sweeps and layered
//! all-in-focus images ([`focal_stack`]) and figures ([`plot`], with `plotters`; [`map_figure`]
//! for range, depth and intensity maps with a colour bar). It builds on [`clip_operators`], [`clip_priors`]
//! and [`clip_solvers`], following the one-way dependency direction
//! `operators <- priors <- solvers <- imaging <- clip`.

#![warn(missing_docs)]

pub mod calibration;
pub mod cameras;
pub mod clip_camera;
pub mod clip_tradeoff;
pub mod demo;
mod error;
pub mod focal_stack;
pub mod io;
pub mod lift;
pub mod map_figure;
pub mod measured_data;
pub mod memory_budget;
pub mod metrics;
pub mod nlos;
pub mod noise;
pub mod peak_memory;
pub mod plot;
pub mod point_cloud;
pub mod polyphase_resample;
pub mod progress;
pub mod reconstruction;
pub mod run_header;
pub mod scene;
pub mod tof;
pub mod tof_clip;

pub use error::ImagingError;

pub use clip_operators;
pub use clip_priors;
pub use clip_solvers;
/// The geometry crate of the camera and point-cloud types (points, vectors, rotations).
pub use nalgebra;
