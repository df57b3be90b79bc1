//! [`SplitTerms`]: a sum `sum_i g_i(K_i x)` of functions of linear maps, the one way to give
//! several terms to [`pdhg`](crate::pdhg) and [`admm`](crate::admm).

use clip_operators::algebra::Stack;
use clip_operators::{LinearOperator, Scalar, SharedOperator};
use clip_priors::{Prox, SeparableSum};

use crate::SolverError;

/// `G(x) = sum_i g_i(K_i x)`: as one function of one operator, `g(K x)` with the stacked
/// `K = [K_1; ..; K_n]` (a vertical [`Stack`]: the parts run in parallel) and the separable
/// `g(z_1, .., z_n) = sum_i g_i(z_i)` (a [`SeparableSum`]). PDHG uses the stack as it is; ADMM
/// splits `z_i = K_i x` term by term. A term can be a prior on an analysis operator
/// (TV: `GroupL21` on a `Gradient`), a constraint on the identity, or a data fit on the forward
/// model ([`L2Data`](clip_priors::L2Data), [`L1Data`](clip_priors::L1Data) on `F`).
#[derive(Debug)]
pub struct SplitTerms<'a, T: Scalar> {
    stack: Stack<T>,
    function: SeparableSum<'a, T>,
}

impl<'a, T: Scalar> SplitTerms<'a, T> {
    /// The terms `(g_i, K_i)`; every `K_i` acts on the same domain.
    ///
    /// # Errors
    /// No terms, or operators over different domains.
    pub fn new(terms: Vec<(&'a dyn Prox<T>, SharedOperator<T>)>) -> Result<Self, SolverError> {
        if terms.is_empty() {
            return Err(SolverError::invalid(
                "terms",
                0,
                "needs at least one term g(K x)",
            ));
        }
        let function =
            SeparableSum::new(terms.iter().map(|(g, k)| (k.range().len(), *g)).collect())?;
        let stack = Stack::vertical(terms.into_iter().map(|(_, k)| k).collect())?;
        Ok(SplitTerms { stack, function })
    }

    /// One term `g(K x)`.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn single(g: &'a dyn Prox<T>, k: SharedOperator<T>) -> Result<Self, SolverError> {
        Self::new(vec![(g, k)])
    }

    /// The stacked operator `K = [K_1; ..; K_n]`.
    pub fn operator(&self) -> &Stack<T> {
        &self.stack
    }

    /// The separable function `g = sum_i g_i` over the stacked range.
    pub fn function(&self) -> &SeparableSum<'a, T> {
        &self.function
    }

    /// The operators `K_i`, in order.
    pub fn parts(&self) -> &[SharedOperator<T>] {
        self.stack.parts()
    }

    /// Length of the unknown `x`.
    pub fn domain_len(&self) -> usize {
        self.stack.domain().len()
    }

    /// Length of the stacked `K x`.
    pub fn range_len(&self) -> usize {
        self.stack.range().len()
    }
}
