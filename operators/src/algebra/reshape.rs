use crate::operator::check_lengths;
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
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        check_lengths(self, out, x, scratch, false);
        out.copy_from_slice(x);
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        check_lengths(self, out, y, scratch, true);
        out.copy_from_slice(y);
    }
}
