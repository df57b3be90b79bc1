//! Back-projection and filtered back-projection: the adjoint of the [`TransientModel`] applied to
//! the measured transient (Velten et al., "Recovering three-dimensional shape around a corner
//! using ultrafast time-of-flight imaging", Nat. Commun. 3 (2012)), and its sharpened form.
//!
//! ```text
//! BP(v)  = sum_p sum_t y[p, t] w(p, v) K(t - path(p, v) / bin)     = (A^T y)(v)
//! FBP(v) = max(0, -d^2/dz^2 BP(v))                                  (discrete, along depth)
//! ```
//!
//! With the falloff off (`w = 1`) this is the classic ellipsoidal back-projection; with it on, it
//! is the exact adjoint the iterative solvers use. The Laplacian along depth removes the
//! low-frequency haze every ellipsoid leaves (the filter of Velten et al. and Arellano et al.,
//! here only along `z`, across the shells).

use clip_operators::LinearOperator;

use super::{NlosError, NlosVolume, TransientModel};

/// `A^T y`: the back-projection of `data` (`[wall points, bins]`) through `model`.
///
/// # Errors
/// Data of the wrong length (naming both) or with a non-finite value.
pub fn back_project(model: &TransientModel, data: &[f64]) -> Result<NlosVolume, NlosError> {
    let want = model.wall().len() * model.time().bins;
    if data.len() != want {
        return Err(NlosError::invalid(
            "transient",
            data.len(),
            format!(
                "must hold wall points x bins = {} x {} values",
                model.wall().len(),
                model.time().bins
            ),
        ));
    }
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(NlosError::invalid(
            "transient",
            format!("index {i}: {}", data[i]),
            "must be finite",
        ));
    }
    let values = LinearOperator::<f64>::apply_adjoint_alloc(model, data);
    Ok(NlosVolume::new(*model.grid(), values))
}

/// The filtered back-projection: [`back_project`], then `max(0, -(v[z-1] - 2 v[z] + v[z+1]))`
/// along depth (zero beyond the ends).
///
/// # Errors
/// As [`back_project`].
pub fn filtered_back_project(
    model: &TransientModel,
    data: &[f64],
) -> Result<NlosVolume, NlosError> {
    Ok(depth_laplacian(&back_project(model, data)?))
}

/// `max(0, -d^2/dz^2 v)` of a volume, the second difference along depth with zeros beyond the
/// first and last slices.
pub fn depth_laplacian(volume: &NlosVolume) -> NlosVolume {
    let [nz, ny, nx] = volume.grid.dims;
    let s = ny * nx;
    let v = &volume.values;
    let mut out = vec![0.0; v.len()];
    for iz in 0..nz {
        for i in 0..s {
            let c = v[iz * s + i];
            let lo = if iz > 0 { v[(iz - 1) * s + i] } else { 0.0 };
            let hi = if iz + 1 < nz {
                v[(iz + 1) * s + i]
            } else {
                0.0
            };
            out[iz * s + i] = (2.0 * c - lo - hi).max(0.0);
        }
    }
    NlosVolume::new(volume.grid, out)
}
