use faer::linalg::matmul::matmul;
use faer::traits::ComplexField;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// An explicit matrix `A` (a faer [`Mat`]): forward `A x`, adjoint `A^H y` (conjugate transpose).
///
/// Domain `[ncols]`, range `[nrows]`. Products run through faer's matrix multiply (rayon-parallel
/// above 2^16 entries).
#[derive(Debug, Clone)]
pub struct Dense<T: Scalar + ComplexField> {
    matrix: Mat<T>,
    domain: Shape,
    range: Shape,
}

impl<T: Scalar + ComplexField> Dense<T> {
    /// Wraps a faer matrix.
    pub fn new(matrix: Mat<T>) -> Self {
        let domain = Shape::vector(matrix.ncols());
        let range = Shape::vector(matrix.nrows());
        Dense {
            matrix,
            domain,
            range,
        }
    }
    /// A `rows x cols` matrix from row-major entries.
    pub fn from_row_major(rows: usize, cols: usize, data: &[T]) -> Result<Self, OperatorError> {
        if data.len() != rows * cols {
            return Err(OperatorError::mismatch(
                "Dense: entries vs rows x cols",
                &Shape::vector(data.len()),
                &Shape::new([rows, cols]),
            ));
        }
        Ok(Dense::new(Mat::from_fn(rows, cols, |i, j| {
            data[i * cols + j]
        })))
    }
    /// The matrix.
    pub fn matrix(&self) -> &Mat<T> {
        &self.matrix
    }
    fn par(&self) -> Par {
        if self.matrix.nrows() * self.matrix.ncols() >= 1 << 16 {
            Par::rayon(0)
        } else {
            Par::Seq
        }
    }
}

impl<T: Scalar + ComplexField> LinearOperator<T> for Dense<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        let n = out.len();
        let dst = MatMut::from_column_major_slice_mut(out, n, 1);
        let rhs = MatRef::from_column_major_slice(x, x.len(), 1);
        matmul(
            dst,
            Accum::Replace,
            self.matrix.as_ref(),
            rhs,
            T::one(),
            self.par(),
        );
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        let n = out.len();
        let dst = MatMut::from_column_major_slice_mut(out, n, 1);
        let rhs = MatRef::from_column_major_slice(y, y.len(), 1);
        matmul(
            dst,
            Accum::Replace,
            self.matrix.adjoint(),
            rhs,
            T::one(),
            self.par(),
        );
    }
}
