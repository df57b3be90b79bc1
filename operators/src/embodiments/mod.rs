//! The CLIP camera embodiments as matrix-free operators with exact adjoints, and the
//! time-of-flight operators on `(x, y, t)` cubes.
//!
//! Every CLIP camera measures `f = A' P` of a light field `P = [P_1; ..; P_l]` with
//! `A' = blockdiag(A_1, .., A_l)`, and with `P_k = B_k(d) h` (a shear of one reference image `h`)
//! `f = F(d) h`, `F(d) = A' [B_1(d); ..; B_l(d)]` ([`refocus_model`], [`light_field_model`]). The
//! per-view measurements `A_k` are:
//!
//! - [`LensletProjection`] / [`LensletArray`]: cylindrical lenslets, line integrals onto a 1-D sensor;
//! - [`SinglePixel`] (seeded random binary codes) and [`HadamardPatterns`] (fast Walsh-Hadamard);
//! - [`Diffuser`]: a wide depth-dependent PSF and a sensor crop ([`caustic_psf`] generates PSFs);
//! - [`CodedAperture`]: a binary mask casting its shadow on the sensor (the worked example of
//!   adding an embodiment, in the README);
//! - [`CameraArray`]: cameras recording a few coefficients of overlapping windows.
//!
//! The shears are [`BilinearShear`] and [`FourierShear`]; [`ViewGeometry`] turns depth into
//! disparity. Time of flight: [`PerTimeBin`] (any image operator on every time bin), [`TimeGain`],
//! [`TemporalResponse`] and [`TimeGate`].
//!
//! ```
//! use std::sync::Arc;
//! use clip_operators::embodiments::*;
//! use clip_operators::testing::check_operator;
//! use clip_operators::{LinearOperator, SharedOperator};
//!
//! // ToF-CLIP: the 7 measured lenslets over a 32 x 32 scene, every one of 50 time bins.
//! let camera = PerTimeBin::new(Arc::new(LensletArray::<f32>::measured(32)?), 50)?;
//! assert_eq!(camera.range().dims(), &[7, 32, 50]);
//! check_operator(&camera); // exact adjoint, batched path included
//!
//! // Refocused-image model F(d) of a 7-view single-pixel camera, refocused at 0.8 m.
//! let geometry = ViewGeometry::linear(7, 0.0025, 0.025, 1e-5, 1.0)?;
//! let views: Vec<SharedOperator<f64>> = SinglePixel::views([24, 24], 7, 7, CodeKind::ZeroOne, 1)?
//!     .into_iter()
//!     .map(|v| Arc::new(v) as SharedOperator<f64>)
//!     .collect();
//! let f_d = refocus_model(views, &geometry, [24, 24], 0.8, ShearKind::Bilinear)?;
//! assert_eq!(f_d.range().dims(), &[7, 7]); // 49 measurements of a 576-pixel image
//! check_operator(&f_d);
//! # Ok::<(), clip_operators::OperatorError>(())
//! ```

mod bilinear_shear;
mod camera_array;
mod caustic_psf;
mod clip_model;
mod coded_aperture;
mod diffuser;
mod fourier_shear;
mod hadamard;
mod lenslet;
mod per_time_bin;
mod simd_dispatch;
mod single_pixel;
mod splat_table;
mod temporal_response;
mod time_gain;
mod time_gate;
mod view_geometry;

pub use bilinear_shear::BilinearShear;
pub use camera_array::{ArrayCamera, CameraArray};
pub use caustic_psf::{caustic_psf, CausticParams};
pub use clip_model::{light_field_model, refocus_model, shear, shear_stack, ShearKind};
pub use coded_aperture::CodedAperture;
pub use diffuser::Diffuser;
pub use fourier_shear::FourierShear;
pub use hadamard::{fwht, HadamardPatterns};

pub use lenslet::{
    covering_detectors, measured_thetas_deg, theta_from_lenslet_angle, FieldOfView, LensletArray,
    LensletProjection, Projector, MEASURED_LENSLET_ANGLES_DEG,
};
pub use per_time_bin::PerTimeBin;
pub use single_pixel::{CodeKind, SinglePixel};
pub use temporal_response::TemporalResponse;
pub use time_gain::TimeGain;
pub use time_gate::TimeGate;
pub use view_geometry::ViewGeometry;
