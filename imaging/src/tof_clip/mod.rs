//! ToF-CLIP: the compact light-field camera with a streak camera behind its lenslets, imaging in
//! 3-D from one snapshot (Feng and Gao, "Compact light field photography towards versatile
//! three-dimensional vision", Nat. Commun. 2022).
//!
//! The camera ([`TofClipCamera`]): `l` views in a row, each an `n x n` pinhole image that a
//! cylindrical lenslet at angle `theta_k` integrates onto `n` slit pixels, swept in time by a
//! streak camera after a flash laser pulse. Its snapshot `y[k, u, t]` holds, for each time bin,
//! one Radon projection per view:
//!
//! ```text
//! y[k, ., t] = A_k P_k(t),     P_k(t) = B_k(d) h(t)  for the light that left depth d
//! ```
//!
//! with `A_k` the lenslet's line integrals ([`LensletProjection`]) and `B_k(d)` the shear that
//! relates view `k` to the reference image `h` at depth `d`. A co-located flash makes the time
//! of flight fix the depth of each bin, `d_t = c t / 2`, so the snapshot is a stack of
//! refocus problems, one per bin, each at its own depth ([`reconstruct_tof`]).
//!
//! Simulation ([`simulate_snapshot`]) is independent of those operators: rays per view through
//! the scene's patches ([`crate::tof::FlashScene`]), pulses at each path's time, the continuous
//! line integral onto the slit. The built-in scenes are [`TofScene`]s.
//!
//! [`LensletProjection`]: clip_operators::embodiments::LensletProjection

mod camera;
mod files;
mod gating;
mod hidden_returns;
mod light_field;
mod light_field_study;
mod pipeline;
mod reconstruct;
mod scenes;
mod simulate;

pub use camera::{
    TofClipCamera, PROTOTYPE_BASELINE_M, PROTOTYPE_BINS, PROTOTYPE_FOCAL_LENGTH_M,
    PROTOTYPE_IMAGE_SIDE,
};
/// The streak camera's time axis: the one [`TimeAxis`] of
/// every transient.
pub use clip_common::time_axis::TimeAxis;
pub use files::{
    read_snapshot, write_reconstruction, write_snapshot, SnapshotSidecar, HIDDEN_RETURN_FILES,
    RECONSTRUCTION_FILES, SNAPSHOT_SCHEMA,
};
pub use gating::{gate_bins, Gate, GateParams};
pub use hidden_returns::{hidden_returns, HiddenReturns};
pub use light_field::{
    light_field_relative_error, reconstruct_light_field, refocused_light_field, LightFieldModel,
    LightFieldParams, LightFieldReconstruction,
};
pub use light_field_study::{
    run_light_field_study, write_light_field_study, LightFieldRow, LightFieldStudy,
    LightFieldStudyReport,
};
pub use pipeline::{
    run_tof_reconstruct, run_tof_simulate, write_tof_reconstruct, write_tof_simulate, TofCube,
    TofReconstructJob, TofReconstructRun, TofReport, TofSimulateJob, TofSimulateRun,
};
pub use reconstruct::{
    expand_to_window, reconstruct_tof, time_integrated, DepthSweep, TofMethod, TofReconstruction,
    TofReconstructionParams, TofRedParams, TofTimings,
};
pub use scenes::{SceneSetup, TofScene};
pub use simulate::{
    simulate_reference_transient, simulate_snapshot, simulate_view_transients, Rendering,
};
