//! Batched application (batch axis innermost): the bin-by-bin fallback of
//! [`LinearOperator::apply_batch`].

use crate::layout::transpose_blocks;
use crate::{LinearOperator, Scalar, Shape};

/// Most parallel tasks the bin-by-bin fallback splits a batch into (each gets its own operator
/// scratch, so the scratch length does not depend on the thread pool).
pub(crate) const FALLBACK_TASKS: usize = 8;

/// Scratch of the bin-by-bin fallback: bin-major copies of input and output plus one operator
/// scratch per task.
pub(crate) fn fallback_scratch_len(
    domain: &Shape,
    range: &Shape,
    scratch_len: usize,
    batch: usize,
) -> usize {
    if batch <= 1 {
        return scratch_len;
    }
    batch * (domain.len() + range.len()) + FALLBACK_TASKS.min(batch) * scratch_len
}

/// The default batched application: transpose to bin-major, apply bin by bin in up to
/// [`FALLBACK_TASKS`] parallel tasks, transpose back.
pub(crate) fn apply_bin_by_bin<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    out: &mut [T],
    input: &[T],
    batch: usize,
    scratch: &mut [T],
    adjoint: bool,
) {
    let (n_in, n_out) = if adjoint {
        (op.range().len(), op.domain().len())
    } else {
        (op.domain().len(), op.range().len())
    };
    let one = |o: &mut [T], x: &[T], s: &mut [T]| {
        if adjoint {
            op.apply_adjoint_unchecked(o, x, s)
        } else {
            op.apply_unchecked(o, x, s)
        }
    };
    if batch == 0 {
        return;
    }
    if batch == 1 {
        one(out, input, scratch);
        return;
    }
    if n_out == 0 {
        return;
    }
    if n_in == 0 {
        out.fill(T::zero());
        return;
    }
    let (bin_in, rest) = scratch.split_at_mut(batch * n_in);
    let (bin_out, op_scratch) = rest.split_at_mut(batch * n_out);
    // [n_in, batch] -> [batch, n_in]
    transpose_blocks(bin_in, input, 1, n_in, batch);
    let tasks = FALLBACK_TASKS.min(batch);
    let s_len = op.scratch_len();
    run_tasks(
        &one,
        bin_out,
        bin_in,
        &mut op_scratch[..tasks * s_len],
        tasks,
        n_in,
        n_out,
        s_len,
    );
    transpose_blocks(out, bin_out, 1, batch, n_out);
}

/// Splits `bins` (bin-major, `n_in`/`n_out` per bin) into `tasks` parallel groups by recursive
/// `rayon::join`, each with its own `s_len` of scratch.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_tasks<T: Scalar, F: Fn(&mut [T], &[T], &mut [T]) + Sync>(
    one: &F,
    out: &mut [T],
    input: &[T],
    scratch: &mut [T],
    tasks: usize,
    n_in: usize,
    n_out: usize,
    s_len: usize,
) {
    let bins = out.len() / n_out;
    if tasks <= 1 || bins <= 1 {
        for (o, x) in out.chunks_mut(n_out).zip(input.chunks(n_in)) {
            one(o, x, &mut scratch[..s_len]);
        }
        return;
    }
    let left_tasks = tasks / 2;
    let left_bins = bins * left_tasks / tasks;
    let (o1, o2) = out.split_at_mut(left_bins * n_out);
    let (x1, x2) = input.split_at(left_bins * n_in);
    let (s1, s2) = scratch.split_at_mut(left_tasks * s_len);
    rayon::join(
        || run_tasks(one, o1, x1, s1, left_tasks, n_in, n_out, s_len),
        || run_tasks(one, o2, x2, s2, tasks - left_tasks, n_in, n_out, s_len),
    );
}
