use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Sampling `(R x)_j = x_{idx_j}` of chosen entries (time gating, sub-sampled pixels).
///
/// The adjoint scatters back, `R^H y = sum_j y_j e_{idx_j}` (zero elsewhere; repeated indices add).
#[derive(Debug, Clone)]
pub struct Restriction {
    indices: Vec<usize>,
    domain: Shape,
    range: Shape,
}

impl Restriction {
    /// Samples the flat `indices` of `domain`; the range is `[indices.len()]`.
    pub fn new(domain: impl Into<Shape>, indices: Vec<usize>) -> Result<Self, OperatorError> {
        let domain = domain.into();
        if let Some(&bad) = indices.iter().find(|&&i| i >= domain.len()) {
            return Err(OperatorError::invalid(
                "index",
                bad,
                format!("outside the domain {domain} of {} elements", domain.len()),
            ));
        }
        let range = Shape::vector(indices.len());
        Ok(Restriction {
            indices,
            domain,
            range,
        })
    }
    /// Keeps the entries where `mask` is true, in order.
    pub fn from_mask(domain: impl Into<Shape>, mask: &[bool]) -> Result<Self, OperatorError> {
        let domain = domain.into();
        if mask.len() != domain.len() {
            return Err(OperatorError::mismatch(
                "Restriction: mask entries vs shape",
                &Shape::vector(mask.len()),
                &domain,
            ));
        }
        let idx = mask
            .iter()
            .enumerate()
            .filter_map(|(i, &m)| m.then_some(i))
            .collect();
        Restriction::new(domain, idx)
    }
    /// The sampled flat indices.
    pub fn indices(&self) -> &[usize] {
        &self.indices
    }
}

impl<T: Scalar> LinearOperator<T> for Restriction {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        for (o, &i) in out.iter_mut().zip(&self.indices) {
            *o = x[i];
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        out.fill(T::zero());
        for (&v, &i) in y.iter().zip(&self.indices) {
            out[i] += v;
        }
    }
}
