//! The CLIP forward models assembled from the algebra: the 4-D light-field model
//! `A' = blockdiag(A_k)` and the refocused-image model `F(d) = A' [B_1(d); ..; B_l(d)]`.

use std::sync::Arc;

use super::{BilinearShear, FourierShear, ViewGeometry};
use crate::algebra::{Compose, Stack};
use crate::{OperatorError, Scalar, Shape, SharedOperator};

/// How the per-view shears `B_k(d)` interpolate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShearKind {
    /// [`BilinearShear`]: local, zero outside the image (content leaves the field of view).
    Bilinear,
    /// [`FourierShear`]: band-limited, circular.
    Fourier,
}

/// The shear operator of one view by `shift = [dy, dx]` pixels.
pub fn shear<T: Scalar>(
    image: [usize; 2],
    shift: [f64; 2],
    kind: ShearKind,
) -> Result<SharedOperator<T>, OperatorError> {
    Ok(match kind {
        ShearKind::Bilinear => Arc::new(BilinearShear::new(image, shift)?),
        ShearKind::Fourier => Arc::new(FourierShear::new(image, shift)?),
    })
}

/// `[B_1(d); ..; B_l(d)]`: the light field `P = [P_1; ..; P_l]` (range `[l, ny, nx]`) of a reference
/// image `h` at depth `d` metres, `P_k = B_k(d) h` with the shears of `geometry`.
pub fn shear_stack<T: Scalar>(
    image: [usize; 2],
    geometry: &ViewGeometry,
    depth: f64,
    kind: ShearKind,
) -> Result<Stack<T>, OperatorError> {
    let parts = (0..geometry.views())
        .map(|k| shear(image, geometry.shear(k, depth)?, kind))
        .collect::<Result<Vec<_>, _>>()?;
    Stack::vertical(parts)
}

/// The 4-D light-field model `f = A' P`, `A' = blockdiag(A_1, .., A_l)`: view `k`'s measurement
/// operator acts on its own sub-aperture image `P_k`.
pub fn light_field_model<T: Scalar>(
    views: Vec<SharedOperator<T>>,
) -> Result<Stack<T>, OperatorError> {
    Stack::block_diagonal(views)
}

/// The refocused-image model `f = F(d) h`, `F(d) = blockdiag(A_k) . [B_1(d); ..; B_l(d)]`, built as a
/// lazy [`Compose`] of [`light_field_model`] and [`shear_stack`] (nothing is fused, so any
/// embodiment's `A_k` works and the adjoint is exact by construction).
///
/// # Errors
/// When the number of views differs from the geometry's, when a view's domain is not the image,
/// or when a shear parameter is invalid.
pub fn refocus_model<T: Scalar>(
    views: Vec<SharedOperator<T>>,
    geometry: &ViewGeometry,
    image: [usize; 2],
    depth: f64,
    kind: ShearKind,
) -> Result<Compose<T>, OperatorError> {
    if views.len() != geometry.views() {
        return Err(OperatorError::mismatch(
            "refocus_model: measurement views vs geometry views",
            &Shape::vector(views.len()),
            &Shape::vector(geometry.views()),
        ));
    }
    let img = Shape::new(image);
    if let Some(v) = views.iter().find(|v| *v.domain() != img) {
        return Err(OperatorError::mismatch(
            "refocus_model: a view's domain vs the reference image",
            v.domain(),
            &img,
        ));
    }
    let stack = shear_stack(image, geometry, depth, kind)?;
    Compose::new(Arc::new(light_field_model(views)?), Arc::new(stack))
}
