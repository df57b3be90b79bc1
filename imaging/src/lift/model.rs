//! The LIFT measurement model in clip's operators, and its correspondence with LIFT's code.
//!
//! LIFT's `RF_CylArray.m` (CPU) and `RF_CylArray_CUDA.m` model one frame `X` (`n x n`, MATLAB
//! indices `(i, j)`, `i` first) as, for each lenslet `k`, `imrotate(X, phi_k, 'bilinear',
//! 'crop')` with `phi_k = 90 - Angle_k`, summed over `i`: an `n`-sample line indexed by `j`.
//! clip models the same frame as [`LensletArray`] with
//!
//! | | LIFT | clip |
//! |---|---|---|
//! | angle | rotation `phi_k = 90 - Angle_k` (counter-clockwise as displayed) | projection `theta_k = Angle_k - 90` ([`theta_from_lenslet_angle`]), `u = x cos(theta) + y sin(theta)`, `x` right, `y` up |
//! | image axes | `X(i, j)`, `i` the first MATLAB index | `x[i, j]` row-major, `i` the row (same `i`, same `j`) |
//! | rotation centre | CPU `imrotate`: `(n + 1)/2` (1-based) = `(n - 1)/2` (0-based); CUDA kernel: `n - floor(n/2)` (0-based), half a pixel off for even `n` | `(n - 1)/2` (0-based), both axes |
//! | detector | `n` samples, one per column `j` after the rotation | `n_det = n` bins, bin `u` centred at `(n - 1)/2` |
//! | discretisation | bilinear rotation, then a sum: each output pixel reads 4 inputs | each input pixel's footprint (its square projected along the lenslet) averaged over up to 3 bins ([`Projector::Footprint`]), or split linearly between its 2 nearest bins ([`Projector::Linear`]) |
//! | normalisation | none (sum of pixel values) | none (`sum_u y[k, u] = sum x` when every pixel's bins lie on the detector) |
//! | field of view | CPU path: pixels with `((i - n/2)/n)^2 + ((j - n/2)/n)^2 >= 1/4` (1-based, strict; centred half a pixel off) are zeroed; CUDA: no mask | [`FieldOfView::Full`]: every pixel |
//! | adjoint | rotation by `-phi` (approximately the transpose) | the exact transpose |
//!
//! The two agree to the interpolation difference, measured in the tests against fixtures made
//! with LIFT's own code under Octave: with the footprint 0.03 % on smooth frames and 1.2 % on a
//! random one; with the linear splat 1.7 % and 1.4 %.

use clip_operators::embodiments::{theta_from_lenslet_angle, FieldOfView, LensletArray, Projector};
use clip_operators::{OperatorError, RealScalar};

/// One frame of LIFT's model: the lenslets at `angles_deg` (`Calib_Res.Angle`) over an
/// `n x n` image onto `n` bins each, full field of view (LIFT's published GPU model has no mask),
/// discretised by `projector`.
/// Wrap it in [`PerTimeBin`](clip_operators::embodiments::PerTimeBin) for the cube.
///
/// # Errors
/// An empty image or a non-finite angle.
pub fn lift_frame_model<T: RealScalar>(
    angles_deg: &[f64],
    n: usize,
    projector: Projector,
) -> Result<LensletArray<T>, OperatorError> {
    let thetas: Vec<f64> = angles_deg
        .iter()
        .map(|&a| theta_from_lenslet_angle(a))
        .collect();
    LensletArray::with_projector([n, n], &thetas, n, FieldOfView::Full, projector)
}
