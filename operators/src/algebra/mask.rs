use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Keeps the entries where a boolean mask is true and zeroes the rest, on one shape.
///
/// `(M x)_i = x_i` if `mask_i` else `0`. Self-adjoint and idempotent (an orthogonal projection).
/// Use [`Restriction`](super::Restriction) to drop the masked entries instead of zeroing them.
#[derive(Debug, Clone)]
pub struct Mask {
    mask: Vec<bool>,
    shape: Shape,
}

impl Mask {
    /// The mask operator on `shape` (lengths must agree).
    pub fn new(mask: Vec<bool>, shape: impl Into<Shape>) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if mask.len() != shape.len() {
            return Err(OperatorError::mismatch(
                "Mask: mask entries vs shape",
                &Shape::vector(mask.len()),
                &shape,
            ));
        }
        Ok(Mask { mask, shape })
    }
    /// The mask.
    pub fn mask(&self) -> &[bool] {
        &self.mask
    }
    fn project<T: Scalar>(&self, out: &mut [T], x: &[T]) {
        for ((o, &v), &m) in out.iter_mut().zip(x).zip(&self.mask) {
            *o = if m { v } else { T::zero() };
        }
    }
}

impl<T: Scalar> LinearOperator<T> for Mask {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        self.project(out, x);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        self.project(out, y);
    }
}
