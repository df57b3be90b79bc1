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
