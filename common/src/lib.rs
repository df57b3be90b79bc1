//! # clip common
//!
//! What clip's imaging modalities share, and nothing that belongs to one of them: data I/O
//! ([`io`]: `.npy`, PNG, MAT-files, PLY point clouds and JSON reports, typed errors, atomic
//! writes into checked output folders), figures ([`plot`] with `plotters`; [`map_figure`] for
//! range, depth and intensity maps with a colour bar), quality [`metrics`], sensor [`noise`],
//! [`polyphase_resample`] (rational-rate resampling), [`point_cloud`]s, the one [`time_axis`] of
//! every transient, the pipelines' shared
//! [`progress`] stages and [`run_header`], memory accounting ([`memory_budget`],
//! [`peak_memory`]), where tests find the [`measured_data`], and the pipelines' one error type,
//! [`ImagingError`].
//!
//! It builds on [`clip_operators`], [`clip_priors`] and [`clip_solvers`] (for their error types
//! and scalars) and is what `clip-imaging`'s modalities (the light-field camera, LIFT, NLOS,
//! ToF and ToF-CLIP, calibration) stand on: `operators <- priors <- solvers <- common <-
//! imaging <- clip`. The distributed layer needs none of it.

#![warn(missing_docs)]

mod error;
pub mod io;
pub mod map_figure;
pub mod measured_data;
pub mod memory_budget;
pub mod metrics;
pub mod noise;
pub mod peak_memory;
pub mod plot;
pub mod point_cloud;
pub mod polyphase_resample;
pub mod progress;
pub mod run_header;
pub mod time_axis;

pub use error::ImagingError;
