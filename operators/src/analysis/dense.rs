use faer::traits::ComplexField;
use faer::Mat;

use crate::{LinearOperator, Scalar};

/// The matrix of a (small) operator as a faer [`Mat`] of `|range| x |domain|`: column `j` is `A e_j`.
///
/// Costs one `apply` per domain element; meant for verification and conditioning studies.
pub fn to_dense<T, L>(op: &L) -> Mat<T>
where
    T: Scalar + ComplexField,
    L: LinearOperator<T> + ?Sized,
{
    let (rows, cols) = (op.range().len(), op.domain().len());
    let data = to_dense_row_major(op, false);
    Mat::from_fn(rows, cols, |i, j| data[i * cols + j])
}

/// The matrix of `op` (or of its adjoint when `adjoint`) as row-major entries.
///
/// For `adjoint = false` the result is `|range| x |domain|` with column `j` equal to `A e_j`;
/// for `adjoint = true` it is `|domain| x |range|` with column `i` equal to `A^H e_i`.
pub fn to_dense_row_major<T, L>(op: &L, adjoint: bool) -> Vec<T>
where
    T: Scalar,
    L: LinearOperator<T> + ?Sized,
{
    let (rows, cols) = if adjoint {
        (op.domain().len(), op.range().len())
    } else {
        (op.range().len(), op.domain().len())
    };
    let mut out = vec![T::zero(); rows * cols];
    let mut e = vec![T::zero(); cols];
    let mut col = vec![T::zero(); rows];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    for j in 0..cols {
        e[j] = T::one();
        if adjoint {
            op.apply_adjoint(&mut col, &e, &mut scratch);
        } else {
            op.apply(&mut col, &e, &mut scratch);
        }
        e[j] = T::zero();
        for i in 0..rows {
            out[i * cols + j] = col[i];
        }
    }
    out
}
