//! Shared plumbing of the stacked composites (BlockDiag, VStack, HStack, Sum).

use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// `Err` when a part's domain or range is spread over processes differently from the first
/// part's (one distributed, the other held whole): the composite reports the first part's
/// spaces, so its sums would be wrong for the others.
pub fn check_same_spread<T: Scalar>(
    composite: &'static str,
    parts: &[SharedOperator<T>],
) -> Result<(), OperatorError> {
    let spread = |p: &SharedOperator<T>| {
        (
            p.domain_space().is_distributed(),
            p.range_space().is_distributed(),
        )
    };
    let Some(first) = parts.first().map(spread) else {
        return Ok(());
    };
    match parts.iter().position(|p| spread(p) != first) {
        Some(i) => Err(OperatorError::invalid(
            composite,
            format!("part {i} ({})", parts[i].name()),
            "is spread over processes differently from the first part: stack distributed \
             operators only with operators spread the same way",
        )),
        None => Ok(()),
    }
}

/// The shape of several shapes stacked along a new leading axis: `[k, ..s]` when all `k` shapes equal
/// `s`, otherwise the flat `[sum of lengths]`.
pub fn stacked_shape<'a>(shapes: impl IntoIterator<Item = &'a Shape>) -> Shape {
    let shapes: Vec<&Shape> = shapes.into_iter().collect();
    match shapes.first() {
        Some(first) if shapes.iter().all(|s| s == first) => first.stacked(shapes.len()),
        _ => Shape::vector(shapes.iter().map(|s| s.len()).sum()),
    }
}

fn in_len<T: Scalar>(op: &SharedOperator<T>, adjoint: bool) -> usize {
    if adjoint {
        op.range().len()
    } else {
        op.domain().len()
    }
}

fn out_len<T: Scalar>(op: &SharedOperator<T>, adjoint: bool) -> usize {
    in_len(op, !adjoint)
}

/// Scratch of one part for a batch of `batch` (plain `scratch_len` when `batch == 1`).
/// `sqrt(sum_i B_i^2)` over the parts' norm bounds (`None` when a part has none): a bound on the
/// norm of their vertical or horizontal stack.
pub(crate) fn root_sum_square_bound<T: Scalar>(parts: &[SharedOperator<T>]) -> Option<f64> {
    let sum_sq: Option<f64> = parts.iter().map(|p| p.norm_bound().map(|b| b * b)).sum();
    sum_sq.map(f64::sqrt)
}

pub(crate) fn part_scratch<T: Scalar>(op: &SharedOperator<T>, batch: usize) -> usize {
    if batch == 1 {
        op.scratch_len()
    } else {
        op.batch_scratch_len(batch)
    }
}

/// Runs one part (or its adjoint) on `batch` interleaved inputs (a plain call when `batch == 1`).
pub(crate) fn run_part<T: Scalar>(
    op: &SharedOperator<T>,
    out: &mut [T],
    x: &[T],
    batch: usize,
    scratch: &mut [T],
    adjoint: bool,
) {
    match (batch == 1, adjoint) {
        (true, false) => op.apply(out, x, scratch),
        (true, true) => op.apply_adjoint(out, x, scratch),
        (false, false) => op.apply_batch(out, x, batch, scratch),
        (false, true) => op.apply_adjoint_batch(out, x, batch, scratch),
    }
}

/// A stack of one part: the part on its input (its own slice with `split_input`).
fn run_single<T: Scalar>(
    op: &SharedOperator<T>,
    out: &mut [T],
    input: &[T],
    split_input: bool,
    scratch: &mut [T],
    adjoint: bool,
    batch: usize,
) {
    let x = if split_input {
        &input[..in_len(op, adjoint) * batch]
    } else {
        input
    };
    run_part(
        op,
        out,
        x,
        batch,
        &mut scratch[..part_scratch(op, batch)],
        adjoint,
    );
}

/// Applies each part (or its adjoint) to its own slice of the output, in parallel.
///
/// `out` is split into consecutive pieces of the parts' output lengths, `scratch` into pieces of their
/// scratch lengths. With `split_input` the input is split the same way (block-diagonal), otherwise
/// every part reads the whole input (the forward of a vertical stack). Recursion by halves through
/// `rayon::join`: no allocation.
pub(crate) fn apply_parts_in_parallel<T: Scalar>(
    ops: &[SharedOperator<T>],
    out: &mut [T],
    input: &[T],
    split_input: bool,
    scratch: &mut [T],
    adjoint: bool,
    batch: usize,
) {
    if let [op] = ops {
        return run_single(op, out, input, split_input, scratch, adjoint, batch);
    }
    if ops.is_empty() {
        return;
    }
    let (left, right) = ops.split_at(ops.len() / 2);
    let o = left.iter().map(|op| out_len(op, adjoint) * batch).sum();
    let s = left.iter().map(|op| part_scratch(op, batch)).sum();
    let (o1, o2) = out.split_at_mut(o);
    let (s1, s2) = scratch.split_at_mut(s);
    let (x1, x2) = if split_input {
        input.split_at(left.iter().map(|op| in_len(op, adjoint) * batch).sum())
    } else {
        (input, input)
    };
    rayon::join(
        || apply_parts_in_parallel(left, o1, x1, split_input, s1, adjoint, batch),
        || apply_parts_in_parallel(right, o2, x2, split_input, s2, adjoint, batch),
    );
}

/// `out = sum_k P_k(x_k)` where `P_k` is part `k` or its adjoint and `x_k` is part `k`'s slice of the
/// input (`split_input`) or the whole input. Uses `scratch[..out.len()]` for the partial results and
/// the rest for the parts' own scratch.
pub(crate) fn accumulate_parts<T: Scalar>(
    ops: &[SharedOperator<T>],
    out: &mut [T],
    input: &[T],
    split_input: bool,
    scratch: &mut [T],
    adjoint: bool,
    batch: usize,
) {
    if let [op] = ops {
        // One part: no partial sums, so no output-sized scratch (see `accumulate_scratch`).
        return run_single(op, out, input, split_input, scratch, adjoint, batch);
    }
    let (partial, rest) = scratch.split_at_mut(out.len());
    let mut offset = 0;
    for (k, op) in ops.iter().enumerate() {
        let n = in_len(op, adjoint) * batch;
        let x = if split_input {
            &input[offset..offset + n]
        } else {
            input
        };
        offset += n;
        let target: &mut [T] = if k == 0 { out } else { partial };
        let s = &mut rest[..part_scratch(op, batch)];
        run_part(op, target, x, batch, s, adjoint);
        if k > 0 {
            for (o, &p) in out.iter_mut().zip(partial.iter()) {
                *o += p;
            }
        }
    }
}

/// Scratch needed by [`accumulate_parts`] for a batch of `batch`: one output-sized buffer plus the
/// largest part's scratch.
pub(crate) fn accumulate_scratch<T: Scalar>(
    ops: &[SharedOperator<T>],
    out_len: usize,
    batch: usize,
) -> usize {
    let extra = if ops.len() > 1 { out_len * batch } else { 0 };
    extra
        + ops
            .iter()
            .map(|op| part_scratch(op, batch))
            .max()
            .unwrap_or(0)
}

/// Scratch needed by [`apply_parts_in_parallel`] for a batch of `batch`: every part's own scratch.
pub(crate) fn parallel_scratch<T: Scalar>(ops: &[SharedOperator<T>], batch: usize) -> usize {
    ops.iter().map(|op| part_scratch(op, batch)).sum()
}
