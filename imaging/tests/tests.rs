//! The imaging crate's integration tests: one module per area.
//!
//! One test binary per crate: each file beside this one is a module of it, so a release
//! test build links one binary instead of one per file (see the README's build figures).

mod authors_reference;
mod calibration;
mod calibration_opencv;
mod demo;
mod lift_data;
mod nlos;
mod nlos_lct_data;
mod nlos_lift_data;
mod nlos_renderer;
mod pipeline;
mod tof_clip;
mod tof_range;

/// The progress a one-read, one-solve pipeline reports (calibration, ToF reconstruction): each
/// stage begun at 0 and ended at its one unit.
const READ_THEN_SOLVE: [(clip_imaging::progress::Stage, usize, usize); 4] = {
    use clip_imaging::progress::Stage;
    [
        (Stage::Read, 0, 1),
        (Stage::Read, 1, 1),
        (Stage::Solve, 0, 1),
        (Stage::Solve, 1, 1),
    ]
};
