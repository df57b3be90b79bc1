//! [`VectorSpace`]: how the elements of a vector are spread over processes, the one seam through
//! which the solvers' reductions (inner products, norms, objective values) reach a distributed
//! vector.
//!
//! A solver holds only this process's part of each vector (a slice) and computes every sum over
//! it locally, in f64, as [`norm_sq_f64`] and [`real_inner_f64`] do. The space then completes the
//! partial sums into the sums over the whole vector:
//!
//! ```text
//! <u, v> = sum_p <u_p, v_p>        (scattered: process p holds the part u_p)
//! <u, v> = <u_p, v_p>              (one process, or every process holding all of u)
//! ```
//!
//! [`LocalSpace`], the default of every operator, is the second case and does nothing, so the
//! single-process path pays one virtual call per reduction. A distributed space (the
//! `clip-distributed` crate, on MPI) is the first, and must return the same bits on every process,
//! because the solvers' stopping decisions are taken from these sums on every process alike.

use std::fmt::Debug;

use crate::{distance_f64, norm_sq_f64, real_inner_f64, Scalar};

/// How the vectors of an operator's domain or range are spread over processes: completes sums
/// computed on this process's elements into sums over the whole vector.
///
/// Operators report theirs through [`LinearOperator::domain_space`](crate::LinearOperator::domain_space)
/// and [`range_space`](crate::LinearOperator::range_space); the solvers take every inner product,
/// norm and objective value through it (the methods on `dyn VectorSpace` below).
///
/// # Contract
/// [`sum_partials`](Self::sum_partials) is collective: every process holding a part of the vector
/// calls it with the same number of partial sums, in the same order, and gets back the same bits.
pub trait VectorSpace: Send + Sync + Debug {
    /// Replaces each partial sum (over this process's elements) by the sum over all processes,
    /// in place, identically on every process.
    fn sum_partials(&self, partials: &mut [f64]);

    /// Whether the vectors are spread over more than one process (false for [`LocalSpace`]).
    fn is_distributed(&self) -> bool {
        false
    }
}

/// The space of vectors held whole by this process: sums are already complete. The default
/// space of every operator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LocalSpace;

impl VectorSpace for LocalSpace {
    #[inline]
    fn sum_partials(&self, _partials: &mut [f64]) {}
}

impl dyn VectorSpace + '_ {
    /// The sum over all processes of a value computed on this process's part (an objective
    /// value of a separable function, a count).
    pub fn sum(&self, partial: f64) -> f64 {
        let mut s = [partial];
        self.sum_partials(&mut s);
        s[0]
    }

    /// The sums over all processes of two partial values, in one collective call.
    pub fn sum2(&self, a: f64, b: f64) -> (f64, f64) {
        let mut s = [a, b];
        self.sum_partials(&mut s);
        (s[0], s[1])
    }

    /// `||u||^2` over the whole vector, accumulated in f64.
    pub fn norm_sq<T: Scalar>(&self, u: &[T]) -> f64 {
        self.sum(norm_sq_f64(u))
    }

    /// `||u||_2` over the whole vector, accumulated in f64.
    pub fn norm<T: Scalar>(&self, u: &[T]) -> f64 {
        self.norm_sq(u).sqrt()
    }

    /// `Re <u, v>` over the whole vector, accumulated in f64.
    pub fn real_inner<T: Scalar>(&self, u: &[T], v: &[T]) -> f64 {
        self.sum(real_inner_f64(u, v))
    }

    /// `||u - v||_2` over the whole vector, accumulated in f64.
    pub fn distance<T: Scalar>(&self, u: &[T], v: &[T]) -> f64 {
        if self.is_distributed() {
            let d = distance_f64(u, v);
            self.sum(d * d).sqrt()
        } else {
            distance_f64(u, v)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::norm_f64;

    /// A space of two processes holding equal parts, both simulated here: the partial sums are
    /// doubled, as if the other process held a copy of this one's part.
    #[derive(Debug)]
    struct TwoCopies;
    impl VectorSpace for TwoCopies {
        fn sum_partials(&self, partials: &mut [f64]) {
            for p in partials {
                *p *= 2.0;
            }
        }
        fn is_distributed(&self) -> bool {
            true
        }
    }

    #[test]
    fn the_local_space_gives_the_bits_of_the_plain_reductions() {
        let u = [3.0f64, -4.0, 0.5];
        let v = [1.0f64, 2.0, -7.0];
        let local: &dyn VectorSpace = &LocalSpace;
        assert_eq!(local.norm(&u).to_bits(), norm_f64(&u).to_bits());
        assert_eq!(local.norm_sq(&u).to_bits(), norm_sq_f64(&u).to_bits());
        assert_eq!(
            local.real_inner(&u, &v).to_bits(),
            real_inner_f64(&u, &v).to_bits()
        );
        assert_eq!(
            local.distance(&u, &v).to_bits(),
            distance_f64(&u, &v).to_bits()
        );
        assert!(!local.is_distributed());
    }

    #[test]
    fn a_distributed_space_completes_every_reduction() {
        // Two equal parts: the whole vector is [u, u], so every square sum doubles.
        let u = [3.0f64, -4.0];
        let v = [1.0f64, 2.0];
        let two: &dyn VectorSpace = &TwoCopies;
        assert_eq!(two.norm_sq(&u), 50.0);
        assert!((two.norm(&u) - 50f64.sqrt()).abs() < 1e-15);
        assert_eq!(two.real_inner(&u, &v), -10.0);
        assert!((two.distance(&u, &v) - (2.0f64 * (4.0 + 36.0)).sqrt()).abs() < 1e-14);
        assert_eq!(two.sum2(1.5, -2.0), (3.0, -4.0));
    }
}
