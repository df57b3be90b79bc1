//! [`SeparableSum`]: `g(z_1, .., z_n) = sum_i g_i(z_i)` over a stacked vector, the function that
//! meets a vertical [`Stack`](clip_operators::algebra::Stack) of operators.

use clip_operators::Scalar;

use crate::{PriorError, PriorResult, Prox};

/// `g(z) = sum_i g_i(z_i)` where `z = [z_1; ..; z_n]` is cut into consecutive blocks of the given
/// lengths. Separable, so `prox_{tau g}` and `prox_{sigma g*}` act block by block.
#[derive(Debug)]
pub struct SeparableSum<'a, T: Scalar> {
    blocks: Vec<(usize, &'a dyn Prox<T>)>,
    len: usize,
}

impl<'a, T: Scalar> SeparableSum<'a, T> {
    /// The blocks `(length, g_i)` in stacking order.
    ///
    /// # Errors
    /// No blocks.
    pub fn new(blocks: Vec<(usize, &'a dyn Prox<T>)>) -> Result<Self, PriorError> {
        if blocks.is_empty() {
            return Err(PriorError::invalid("blocks", 0, "needs at least one block"));
        }
        let len = blocks.iter().map(|b| b.0).sum();
        Ok(SeparableSum { blocks, len })
    }

    /// Total length of the stacked vector.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the stacked vector is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl<T: Scalar> Prox<T> for SeparableSum<'_, T> {
    /// The total length of the stacked vector.
    fn input_len(&self) -> Option<usize> {
        Some(self.len)
    }

    /// Each block through its own checked method, which refuses a block of the wrong length.
    fn value_unchecked(&self, z: &[T]) -> PriorResult<f64> {
        let mut at = 0;
        let mut s = 0.0;
        for &(n, g) in &self.blocks {
            s += g.value(&z[at..at + n])?;
            at += n;
        }
        Ok(s)
    }

    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let mut at = 0;
        for &(n, g) in &self.blocks {
            g.prox(&mut out[at..at + n], &x[at..at + n], tau)?;
            at += n;
        }
        Ok(())
    }

    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let mut at = 0;
        for &(n, g) in &self.blocks {
            g.prox_conjugate(&mut out[at..at + n], &v[at..at + n], sigma)?;
            at += n;
        }
        Ok(())
    }
}
