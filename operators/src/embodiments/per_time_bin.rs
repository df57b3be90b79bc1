//! [`PerTimeBin`]: an image operator applied to every time bin of an `(x, y, t)` cube.

use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// `A` applied independently to each of `nt` time bins: `(A x)[.., t] = A (x[.., t])`, i.e.
/// `A kron I_nt` with time innermost.
///
/// Domain `[..A.domain, nt]`, range `[..A.range, nt]` (row-major, so each pixel's time series is
/// contiguous, as an `(x, y, t)` cube). Forward `y[q, t] = sum_p A[q, p] x[p, t]`, adjoint
/// `x[p, t] = sum_q conj(A[q, p]) y[q, t]`. It calls [`LinearOperator::apply_batch`], so operators
/// with bin-independent weights (lenslets, shears, codes) run one vectorised pass over the cube and
/// the rest fall back to a parallel bin-by-bin loop. This is the streak-camera ToF-CLIP model when
/// `A` is a [`super::LensletArray`]: 7 lenslets x `n_det` pixels x `nt` bins.
#[derive(Debug, Clone)]
pub struct PerTimeBin<T: Scalar> {
    op: SharedOperator<T>,
    bins: usize,
    domain: Shape,
    range: Shape,
}

impl<T: Scalar> PerTimeBin<T> {
    /// `op` on each of `bins` time bins.
    pub fn new(op: SharedOperator<T>, bins: usize) -> Result<Self, OperatorError> {
        if bins == 0 {
            return Err(OperatorError::invalid(
                "time bins",
                0,
                "needs at least one bin",
            ));
        }
        let t = Shape::vector(bins);
        Ok(PerTimeBin {
            domain: op.domain().concat(&t),
            range: op.range().concat(&t),
            op,
            bins,
        })
    }

    /// The per-bin operator.
    pub fn inner(&self) -> &SharedOperator<T> {
        &self.op
    }

    /// Number of time bins.
    pub fn bins(&self) -> usize {
        self.bins
    }
}

impl<T: Scalar> LinearOperator<T> for PerTimeBin<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn scratch_len(&self) -> usize {
        self.op.batch_scratch_len(self.bins)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.op.apply_batch(out, x, self.bins, scratch);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.op.apply_adjoint_batch(out, y, self.bins, scratch);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.op.batch_scratch_len(self.bins * batch)
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.op.apply_batch(out, x, self.bins * batch, scratch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.op
            .apply_adjoint_batch(out, y, self.bins * batch, scratch);
    }
    fn name(&self) -> String {
        format!("PerTimeBin[{}]({})", self.bins, self.op.name())
    }
}
