use crate::random::Xoshiro256PlusPlus;
use crate::{LinearOperator, RealScalar, Scalar, VectorSpace};

/// Settings of the power iteration in [`opnorm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpNormParams {
    /// Stop when the estimate changes by less than `tol` relative to itself.
    pub tol: f64,
    /// At most this many iterations (each one `A` and one `A^H`).
    pub max_iter: usize,
    /// Seed of the random start vector.
    pub seed: u64,
}

impl Default for OpNormParams {
    fn default() -> Self {
        OpNormParams {
            tol: 1e-6,
            max_iter: 200,
            seed: 0x5eed,
        }
    }
}

/// Result of [`opnorm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpNorm {
    /// Estimate of the largest singular value `||A||_2` (a lower bound that increases with the iterations).
    pub norm: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether the relative change fell below the tolerance within the cap.
    pub converged: bool,
}

/// The factor [`OpNorm::inflated`] multiplies a power-iteration estimate by before it sets step
/// sizes: the estimate approaches `||A||` from below (to a relative `tol`, 1e-6 by default, when it
/// converged), so 1 % above it is an upper bound in practice. The one inflation of the workspace:
/// FISTA's and RED's Lipschitz constants and PDHG's steps all go through it.
pub const NORM_ESTIMATE_INFLATION: f64 = 1.01;

impl OpNorm {
    /// The estimate times [`NORM_ESTIMATE_INFLATION`]: a norm to set step sizes with.
    pub fn inflated(&self) -> f64 {
        self.norm * NORM_ESTIMATE_INFLATION
    }
}

/// Largest singular value `||A||_2` by power iteration on `A^H A`.
///
/// From a random unit `x_0`, iterate `x_{k+1} = A^H A x_k / ||A^H A x_k||`; the estimate is
/// `s_k = ||A x_k||`, which increases to `sigma_max` at a rate set by `(sigma_2 / sigma_1)^2`.
/// Stops when `|s_k - s_{k-1}| <= tol s_k`. Returns 0 (converged) for the zero operator or an empty
/// domain. The iterations used are reported so a caller can tell a capped run from a converged one.
/// Norms are taken over the operator's [`domain_space`](LinearOperator::domain_space) and
/// [`range_space`](LinearOperator::range_space), so a distributed operator gets its whole norm
/// (every process starting from the same seeded vector on its part).
pub fn opnorm<T, L>(op: &L, params: &OpNormParams) -> OpNorm
where
    T: Scalar,
    L: LinearOperator<T> + ?Sized,
{
    let n = op.domain().len();
    if n == 0 || op.range().is_empty() {
        return OpNorm {
            norm: 0.0,
            iterations: 0,
            converged: true,
        };
    }
    let mut x: Vec<T> = Xoshiro256PlusPlus::seed_from_u64(params.seed).uniform_vector(n);
    let mut ax = vec![T::zero(); op.range().len()];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let mut prev = 0.0;
    let mut iterations = 0;
    let (domain, range) = (op.domain_space(), op.range_space());
    normalise(domain, &mut x);
    while iterations < params.max_iter.max(1) {
        iterations += 1;
        op.apply(&mut ax, &x, &mut scratch);
        let s = range.norm(&ax);
        if s == 0.0 || !s.is_finite() {
            return OpNorm {
                norm: s,
                iterations,
                converged: s == 0.0,
            };
        }
        op.apply_adjoint(&mut x, &ax, &mut scratch);
        if !normalise(domain, &mut x) {
            return OpNorm {
                norm: s,
                iterations,
                converged: true,
            };
        }
        if (s - prev).abs() <= params.tol * s {
            return OpNorm {
                norm: s,
                iterations,
                converged: true,
            };
        }
        prev = s;
    }
    OpNorm {
        norm: prev,
        iterations,
        converged: false,
    }
}

/// Scales `x` to unit norm; false when it is zero or not finite.
fn normalise<T: Scalar>(space: &dyn VectorSpace, x: &mut [T]) -> bool {
    let n = space.norm(x);
    if n == 0.0 || !n.is_finite() {
        return false;
    }
    let inv = T::Real::from_f64_lossy(1.0 / n);
    x.iter_mut().for_each(|v| *v = v.scale(inv));
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::Dense;
    use crate::analysis::to_dense;
    use crate::testing::{random_vector, seeded_rng};
    use faer::Mat;
    use num_complex::Complex;

    fn largest_singular_value_f64(m: &Mat<f64>) -> f64 {
        m.singular_values().unwrap().into_iter().fold(0.0, f64::max)
    }

    #[test]
    fn matches_faer_svd_on_random_dense_f64() {
        let mut rng = seeded_rng(1);
        for (r, c) in [(20, 30), (30, 20), (1, 7), (16, 16)] {
            let data: Vec<f64> = random_vector(r * c, &mut rng);
            let op = Dense::from_row_major(r, c, &data).unwrap();
            let est = opnorm(
                &op,
                &OpNormParams {
                    tol: 1e-12,
                    max_iter: 5000,
                    seed: 3,
                },
            );
            let exact = largest_singular_value_f64(&to_dense(&op));
            assert!(est.converged, "{est:?}");
            assert!(
                (est.norm - exact).abs() <= 1e-6 * exact,
                "{} vs {}",
                est.norm,
                exact
            );
        }
    }

    #[test]
    fn matches_faer_svd_on_complex_and_f32() {
        let mut rng = seeded_rng(2);
        let data: Vec<Complex<f64>> = random_vector(12 * 9, &mut rng);
        let op = Dense::from_row_major(12, 9, &data).unwrap();
        let exact = to_dense(&op)
            .singular_values()
            .unwrap()
            .into_iter()
            .fold(0.0, f64::max);
        let est = opnorm(
            &op,
            &OpNormParams {
                tol: 1e-12,
                max_iter: 5000,
                seed: 3,
            },
        );
        assert!(
            (est.norm - exact).abs() <= 1e-6 * exact,
            "{} vs {}",
            est.norm,
            exact
        );

        let d32: Vec<f32> = data.iter().map(|z| z.re as f32).collect();
        let op32 = Dense::from_row_major(12, 9, &d32).unwrap();
        let d64: Vec<f64> = d32.iter().map(|&v| v as f64).collect();
        let exact =
            largest_singular_value_f64(&to_dense(&Dense::from_row_major(12, 9, &d64).unwrap()));
        let est = opnorm(
            &op32,
            &OpNormParams {
                tol: 1e-6,
                max_iter: 5000,
                seed: 3,
            },
        );
        assert!(
            (est.norm - exact).abs() <= 1e-4 * exact,
            "{} vs {}",
            est.norm,
            exact
        );
    }

    #[test]
    fn reports_the_cap_when_not_converged() {
        let mut rng = seeded_rng(5);
        let data: Vec<f64> = random_vector(40 * 40, &mut rng);
        let op = Dense::from_row_major(40, 40, &data).unwrap();
        let est = opnorm(
            &op,
            &OpNormParams {
                tol: 0.0,
                max_iter: 3,
                seed: 1,
            },
        );
        assert_eq!(est.iterations, 3);
        assert!(!est.converged);
    }
}
