//! # clip imaging
//!
//! The imaging modalities of clip, each a top-level module that uses the others only through
//! their public items: the light-field camera ([`clip_camera`]: the built-in 7-lenslet camera,
//! its models, field of view and simulation; built-in [`scene`]s; regularised
//! [`reconstruction`] by any solver and prior; refocus sweeps and layered all-in-focus images,
//! [`focal_stack`]; the [`demo`] and the [`clip_tradeoff`]), real streak-camera data ([`lift`]:
//! LIFT snapshots to wall cubes and light-in-flight video), non-line-of-sight imaging
//! ([`nlos`]), time of flight ([`tof`]: transient cubes to range and reflectance images;
//! [`tof_clip`]: the time-of-flight CLIP camera, its simulated snapshots and their 3-D
//! reconstruction), and cameras ([`cameras`]: pinhole intrinsics, distortion, poses, pixel rays
//! and range images to point clouds; [`calibration`]: Zhang's method from checkerboard corners).
//!
//! What they share and none owns (file I/O, figures, metrics, noise, resampling, point clouds,
//! the time axis, progress, run headers, [`ImagingError`]) is the [`clip_common`] crate,
//! re-exported here under its old paths ([`io`], [`plot`], [`metrics`], ...). The chain is
//! `operators <- priors <- solvers <- common <- imaging <- clip`.

#![warn(missing_docs)]

pub mod calibration;
pub mod cameras;
pub mod clip_camera;
pub mod clip_tradeoff;
pub mod demo;
pub mod focal_stack;
pub mod lift;
pub mod nlos;
pub mod reconstruction;
pub mod scene;
pub mod tof;
pub mod tof_clip;

/// The generic infrastructure every modality shares, from [`clip_common`] (re-exported under
/// its old paths, `clip_imaging::io` and so on).
pub use clip_common::{
    io, map_figure, measured_data, memory_budget, metrics, noise, peak_memory, plot, point_cloud,
    polyphase_resample, progress, run_header, time_axis, ImagingError,
};

pub use clip_common;
pub use clip_operators;
pub use clip_priors;
pub use clip_solvers;
/// The geometry crate of the camera and point-cloud types (points, vectors, rotations).
pub use nalgebra;
