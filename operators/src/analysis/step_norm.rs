//! [`step_norm`]: the operator norm a solver sets its steps with.

use super::{opnorm, OpNormParams};
use crate::{LinearOperator, Scalar};

/// An upper bound on `||A||_2` for step sizes: the operator's own
/// [`norm_bound`](LinearOperator::norm_bound) when it knows one (no application of `A` at all),
/// otherwise the power-iteration estimate [`opnorm`] with `params`,
/// [inflated](super::OpNorm::inflated) by [`NORM_ESTIMATE_INFLATION`](super::NORM_ESTIMATE_INFLATION).
///
/// FISTA's `1 / L` with `L = ||A||^2`, PDHG's `tau sigma ||K||^2 < 1` and RED's steepest-descent
/// step all need an upper bound: a lower one makes the iteration diverge.
pub fn step_norm<T, L>(op: &L, params: &OpNormParams) -> f64
where
    T: Scalar,
    L: LinearOperator<T> + ?Sized,
{
    op.norm_bound()
        .unwrap_or_else(|| opnorm(op, params).inflated())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::{Dense, Scaled, Stack};
    use crate::analysis::{singular_values, OpNorm, NORM_ESTIMATE_INFLATION};
    use crate::transforms::{Boundary, Gradient};
    use crate::SharedOperator;
    use std::sync::Arc;

    #[test]
    fn a_known_bound_is_used_and_holds_against_the_singular_values() {
        // The 2-D gradient's sqrt 8 is its bound; its largest singular value (dense SVD) lies below.
        let g = Gradient::new([6, 5], Boundary::Neumann).unwrap();
        let bound = step_norm::<f64, _>(&g, &OpNormParams::default());
        assert_eq!(bound, 8f64.sqrt());
        let s_max = singular_values::<f64, _>(&g).unwrap()[0];
        assert!(s_max <= bound && s_max > 0.9 * bound, "{s_max} vs {bound}");
        // A stack [A; 3 D] of a dense A without a bound falls back to the inflated estimate.
        let a = Dense::from_row_major(
            30,
            30,
            &(0..900)
                .map(|i| ((i * 7) % 11) as f64 - 5.0)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let a: SharedOperator<f64> = Arc::new(a);
        // The stacked parts share the flat domain of A: a 1-D gradient, bound 2 sqrt 1.
        let g1 = Gradient::new([30], Boundary::Neumann).unwrap();
        let d: SharedOperator<f64> = Arc::new(Scaled::new(3.0, Arc::new(g1)));
        let k = Stack::vertical(vec![a.clone(), d.clone()]).unwrap();
        assert_eq!(LinearOperator::<f64>::norm_bound(&k), None);
        let est = step_norm::<f64, _>(&k, &OpNormParams::default());
        let exact = singular_values::<f64, _>(&k).unwrap()[0];
        assert!(
            est >= exact && est <= exact * NORM_ESTIMATE_INFLATION * (1.0 + 1e-5),
            "{est} vs {exact}"
        );
        // With both bounds known the stack's is sqrt(2^2 + (3 * 2)^2), above its true norm.
        let k2 = Stack::vertical(vec![
            Arc::new(Scaled::new(
                2.0,
                Arc::new(crate::algebra::Identity::new([30])),
            )) as SharedOperator<f64>,
            d,
        ])
        .unwrap();
        let b2 = LinearOperator::<f64>::norm_bound(&k2).unwrap();
        assert!((b2 - (4.0f64 + 36.0).sqrt()).abs() < 1e-12);
        assert!(singular_values::<f64, _>(&k2).unwrap()[0] <= b2);
    }

    #[test]
    fn the_inflation_is_one_percent_of_the_estimate() {
        let est = OpNorm {
            norm: 2.0,
            iterations: 1,
            converged: true,
        };
        assert_eq!(est.inflated(), 2.0 * 1.01);
    }
}
