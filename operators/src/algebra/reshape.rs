use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Reinterprets a row-major array under another shape with the same number of elements.
///
/// The data are copied unchanged; the adjoint is the reshape back.
#[derive(Debug, Clone)]
pub struct Reshape {
    from: Shape,
    to: Shape,
}

impl Reshape {
    /// Reshape from `from` to `to` (equal lengths).
    pub fn new(from: impl Into<Shape>, to: impl Into<Shape>) -> Result<Self, OperatorError> {
        let (from, to) = (from.into(), to.into());
        if from.len() != to.len() {
            return Err(OperatorError::mismatch(
                "Reshape: element counts",
                &from,
                &to,
            ));
        }
        Ok(Reshape { from, to })
    }
}

impl<T: Scalar> LinearOperator<T> for Reshape {
    fn domain(&self) -> &Shape {
        &self.from
    }
    fn range(&self) -> &Shape {
        &self.to
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        out.copy_from_slice(x);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        out.copy_from_slice(y);
    }
}
