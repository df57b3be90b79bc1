//! Singular values and the 2-norm condition number of a (small) operator, from its dense matrix.

use faer::traits::ComplexField;

use crate::analysis::to_dense;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar};

/// The singular values of `op`'s matrix, largest first (faer's SVD of [`to_dense`]; costs one
/// `apply` per domain element and `O(m n min(m, n))` flops: for verification and conditioning
/// studies of small operators).
///
/// # Errors
/// When the SVD does not converge (non-finite entries).
pub fn singular_values<T, L>(op: &L) -> Result<Vec<f64>, OperatorError>
where
    T: Scalar + ComplexField<Real = <T as Scalar>::Real>,
    L: LinearOperator<T> + ?Sized,
{
    let m = to_dense(op);
    let mut s: Vec<f64> = m
        .singular_values()
        .map_err(|e| OperatorError::invalid("matrix", op.name(), format!("SVD failed: {e:?}")))?
        .into_iter()
        .map(RealScalar::to_f64_lossy)
        .collect();
    s.sort_by(|a, b| b.total_cmp(a));
    Ok(s)
}

/// `kappa_2(A) = sigma_max / sigma_min` over the `min(m, n)` singular values (infinite for a
/// rank-deficient operator, 1 for an empty one).
///
/// ```
/// use clip_operators::algebra::Diagonal;
/// use clip_operators::analysis::condition_number;
/// let d = Diagonal::new(vec![1.0f64, 10.0, 1e6], [3]).unwrap();
/// assert!((condition_number(&d).unwrap() - 1e6).abs() < 1e-3);
/// ```
///
/// # Errors
/// As [`singular_values`].
pub fn condition_number<T, L>(op: &L) -> Result<f64, OperatorError>
where
    T: Scalar + ComplexField<Real = <T as Scalar>::Real>,
    L: LinearOperator<T> + ?Sized,
{
    let s = singular_values(op)?;
    Ok(match (s.first(), s.last()) {
        (Some(&max), Some(&min)) if min > 0.0 => max / min,
        (Some(_), Some(_)) => f64::INFINITY,
        _ => 1.0,
    })
}
