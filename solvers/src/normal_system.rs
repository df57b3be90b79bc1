//! [`NormalSystem`]: the Hermitian positive-(semi)definite operator of ADMM's x-update,
//! `M = w A^H A + rho sum_i K_i^H K_i`, applied lazily.

use clip_operators::{LinearOperator, LocalSpace, RealScalar, Scalar, Shape, VectorSpace};

use crate::SolverError;

/// `M v = w A^H (A v) + rho sum_i K_i^H (K_i v)`: the normal operator of
/// `min_x w/2 ||A x - y||^2 + rho/2 sum_i ||K_i x - c_i||^2`. Matrix-free; it is what the
/// [`XUpdate`](crate::XUpdate) strategies solve with.
#[derive(Debug)]
pub struct NormalSystem<'a, T: Scalar> {
    data: Option<(&'a dyn LinearOperator<T>, f64)>,
    terms: Vec<&'a dyn LinearOperator<T>>,
    rho: f64,
    shape: Shape,
    range_len: usize,
    op_scratch: usize,
}

impl<'a, T: Scalar> NormalSystem<'a, T> {
    /// `w A^H A + rho sum K_i^H K_i`; `data` is `(A, w)` or `None` (no least-squares term).
    ///
    /// # Errors
    /// No operator at all, operators over different domains, or a non-positive `rho` or `w`.
    pub fn new(
        data: Option<(&'a dyn LinearOperator<T>, f64)>,
        terms: Vec<&'a dyn LinearOperator<T>>,
        rho: f64,
    ) -> Result<Self, SolverError> {
        crate::error::check_positive("rho", rho)?;
        if let Some((_, w)) = data {
            crate::error::check_positive("data weight", w)?;
        }
        let all: Vec<&dyn LinearOperator<T>> = data
            .iter()
            .map(|d| d.0)
            .chain(terms.iter().copied())
            .collect();
        let first = all.first().ok_or_else(|| {
            SolverError::invalid(
                "operators",
                0,
                "the normal system needs at least one operator",
            )
        })?;
        let shape = first.domain().clone();
        for op in &all {
            crate::error::check_len(
                "normal system: operator domains",
                op.domain().len(),
                shape.len(),
            )?;
        }
        let range_len = all.iter().map(|o| o.range().len()).max().unwrap_or(0);
        let op_scratch = all.iter().map(|o| o.scratch_len()).max().unwrap_or(0);
        Ok(NormalSystem {
            data,
            terms,
            rho,
            shape,
            range_len,
            op_scratch,
        })
    }

    /// The penalty `rho`.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The data operator and its weight.
    pub fn data(&self) -> Option<(&'a dyn LinearOperator<T>, f64)> {
        self.data
    }

    /// The splitting operators `K_i`.
    pub fn terms(&self) -> &[&'a dyn LinearOperator<T>] {
        &self.terms
    }

    fn accumulate(
        &self,
        out: &mut [T],
        v: &[T],
        op: &dyn LinearOperator<T>,
        weight: f64,
        scratch: &mut [T],
    ) {
        let (t, rest) = scratch.split_at_mut(self.range_len);
        let (tmp, rest) = rest.split_at_mut(self.shape.len());
        let t = &mut t[..op.range().len()];
        op.apply(t, v, &mut rest[..op.scratch_len()]);
        op.apply_adjoint(tmp, t, &mut rest[..op.scratch_len()]);
        let w = T::Real::from_f64_lossy(weight);
        for (o, &u) in out.iter_mut().zip(tmp.iter()) {
            *o = u.scale_add(w, *o);
        }
    }
}

impl<T: Scalar> LinearOperator<T> for NormalSystem<'_, T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    /// The data operator's domain space (the first term's without one).
    fn domain_space(&self) -> &dyn VectorSpace {
        match (self.data, self.terms.first()) {
            (Some((a, _)), _) => a.domain_space(),
            (None, Some(k)) => k.domain_space(),
            (None, None) => &LocalSpace,
        }
    }
    fn range_space(&self) -> &dyn VectorSpace {
        self.domain_space()
    }
    fn scratch_len(&self) -> usize {
        self.range_len + self.shape.len() + self.op_scratch
    }
    fn apply_unchecked(&self, out: &mut [T], v: &[T], scratch: &mut [T]) {
        out.iter_mut().for_each(|o| *o = T::zero());
        if let Some((a, w)) = self.data {
            self.accumulate(out, v, a, w, scratch);
        }
        for k in &self.terms {
            self.accumulate(out, v, *k, self.rho, scratch);
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.apply(out, y, scratch);
    }
}
