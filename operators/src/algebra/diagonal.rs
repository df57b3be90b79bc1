use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Pointwise multiplication `(D x)_i = d_i x_i`; adjoint `(D^H y)_i = conj(d_i) y_i`.
///
/// Time-gain compensation, pixel weights and masks with soft edges are diagonal operators.
#[derive(Debug, Clone)]
pub struct Diagonal<T: Scalar> {
    diag: Vec<T>,
    shape: Shape,
}

impl<T: Scalar> Diagonal<T> {
    /// The diagonal operator with entries `diag` on `shape` (lengths must agree).
    pub fn new(diag: Vec<T>, shape: impl Into<Shape>) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if diag.len() != shape.len() {
            return Err(OperatorError::mismatch(
                "Diagonal: diagonal entries vs shape",
                &Shape::vector(diag.len()),
                &shape,
            ));
        }
        Ok(Diagonal { diag, shape })
    }
    /// The diagonal entries.
    pub fn diagonal(&self) -> &[T] {
        &self.diag
    }
}

impl<T: Scalar> LinearOperator<T> for Diagonal<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        for ((o, &v), &d) in out.iter_mut().zip(x).zip(&self.diag) {
            *o = d * v;
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        for ((o, &v), &d) in out.iter_mut().zip(y).zip(&self.diag) {
            *o = d.conj() * v;
        }
    }
}
