//! [`check_distributed`]: the verification kit across ranks.

use clip_operators::testing::{try_check_operator, CheckFailure, CheckOptions, CheckReport};
use clip_operators::{LinearOperator, Scalar};

/// [`try_check_operator`] on a distributed operator, called by every rank with the same
/// `options`: the dot test `|<A x, y> - <x, A^H y>| <= rtol ||A|| ||x|| ||y||`, linearity, dirty
/// scratch, finite outputs, batches and length checks, each sum over the whole vectors (the
/// operator's spaces complete them across ranks). The dense comparison is skipped
/// (`dense_limit = 0`): materialising an operator column by column would make the ranks call
/// the operator different numbers of times. Every rank gets the same report.
///
/// # Errors
/// The report and the failed criteria, on every rank.
#[allow(clippy::result_large_err)]
pub fn check_distributed<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    options: &CheckOptions,
) -> Result<CheckReport, CheckFailure> {
    try_check_operator(
        op,
        &CheckOptions {
            dense_limit: 0,
            ..options.clone()
        },
    )
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use clip_operators::algebra::Dense;
    use clip_operators::testing::{random_vector, seeded_rng, CheckOptions};
    use clip_operators::{Complex, SharedOperator};

    use super::check_distributed;
    use crate::{
        distributed_per_time_bin, DistributedHStack, DistributedVStack, MpiSession, RankBlockDiag,
    };

    fn dense<T: clip_operators::Scalar + faer::traits::ComplexField>(
        rows: usize,
        cols: usize,
        seed: u64,
    ) -> SharedOperator<T> {
        let data: Vec<T> = random_vector(rows * cols, &mut seeded_rng(seed));
        Arc::new(Dense::from_row_major(rows, cols, &data).unwrap())
    }

    /// The adjoint checks of every distributed operator in this process's world (one rank under
    /// `cargo test`; `examples/mpi_suite.rs` runs them on 2 and 3 ranks, and compares them with the
    /// single-process operators). MPI is initialised once per process, so one test runs them all.
    #[test]
    fn every_distributed_operator_passes_the_checks() {
        let mpi = MpiSession::init().unwrap();
        let world = mpi.world();
        let opts = CheckOptions::default();
        let lenslets: SharedOperator<f64> =
            Arc::new(clip_operators::embodiments::LensletArray::measured(12).unwrap());
        let reports = [
            check_distributed(
                &RankBlockDiag::new(dense::<f64>(5, 7, 1), &world).unwrap(),
                &opts,
            ),
            check_distributed(
                &distributed_per_time_bin(lenslets, 4, &world).unwrap(),
                &opts,
            ),
            check_distributed(
                &DistributedVStack::new(dense::<f64>(6, 4, 2), &world).unwrap(),
                &opts,
            ),
            check_distributed(
                &DistributedVStack::new(dense::<Complex<f64>>(3, 5, 3), &world).unwrap(),
                &opts,
            ),
            check_distributed(
                &DistributedHStack::new(dense::<f64>(4, 6, 4), &world).unwrap(),
                &opts,
            ),
            check_distributed(
                &DistributedHStack::new(dense::<Complex<f32>>(5, 3, 5), &world).unwrap(),
                &opts,
            ),
        ];
        for r in reports {
            let r = r.unwrap_or_else(|f| panic!("{f}"));
            assert!(
                r.dot_error <= r.rtol,
                "{}: dot error {:e}",
                r.name,
                r.dot_error
            );
        }
    }
}
