//! Physical constants, in one place: every crate of the workspace converts time to path length
//! through these two, and nowhere else.
//!
//! The time-of-flight models (ToF-CLIP, flash LiDAR, time-gain compensation) use the exact value.
//! The NLOS and LIFT pipelines use the authors' rounded one, so that their bins, shifts and depth
//! axes are the ones the published codes compute from the same files.

/// The speed of light in vacuum, m/s: exact, by the SI definition of the metre.
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// `3e8` m/s, the speed of light the published NLOS codes use: the LCT and f-k releases (O'Toole
/// et al. 2018, Lindell et al. 2019) and LIFT's MATLAB code (its `nlos_unwarp` and `DeltaT`).
///
/// clip's NLOS reconstructions (`c dt` per bin of a confocal scan, the depth axes of LCT and
/// f-k, the phasor field's path lengths) and LIFT's wall cube (the unwarp's per-pixel shift
/// `round(d / (c dt))`, the wall cube's `c dt`) use it, so that they agree with those codes bin
/// for bin. It is 0.069 % above [`SPEED_OF_LIGHT`]: every path length converted from time comes
/// out 0.069 % longer (0.69 mm per metre). Measured on the data beside the project: on LIFT's
/// LetterN (bins of 4.6 ps, shifts up to 460 bins) the unwarp moves 1753 of the 15 625 wall
/// pixels by one bin and none by more (`imaging/tests/lift_data.rs`); the LCT `s_u` scan (2048
/// bins of 4 ps, 1.2 mm of path each) gets a 1.7 mm (1.42 bins) longer time window, so its depth
/// axis is labelled up to 0.85 mm deeper at the far end (`imaging/tests/nlos_lct_data.rs`).
pub const ROUNDED_SPEED_OF_LIGHT: f64 = 3e8;
