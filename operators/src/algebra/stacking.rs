//! Shared plumbing of the stacked composites (BlockDiag, VStack, HStack, Sum).

use crate::{LinearOperator, Scalar, Shape, SharedOperator};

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
) {
    if let [op] = ops {
        let x = if split_input {
            &input[..in_len(op, adjoint)]
        } else {
            input
        };
        let s = &mut scratch[..op.scratch_len()];
        if adjoint {
            op.apply_adjoint(out, x, s)
        } else {
            op.apply(out, x, s)
        }
        return;
    }
    if ops.is_empty() {
        return;
    }
    let (left, right) = ops.split_at(ops.len() / 2);
    let o = left.iter().map(|op| out_len(op, adjoint)).sum();
    let s = left.iter().map(|op| op.scratch_len()).sum();
    let (o1, o2) = out.split_at_mut(o);
    let (s1, s2) = scratch.split_at_mut(s);
    let (x1, x2) = if split_input {
        input.split_at(left.iter().map(|op| in_len(op, adjoint)).sum())
    } else {
        (input, input)
    };
    rayon::join(
        || apply_parts_in_parallel(left, o1, x1, split_input, s1, adjoint),
        || apply_parts_in_parallel(right, o2, x2, split_input, s2, adjoint),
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
) {
    let (partial, rest) = scratch.split_at_mut(out.len());
    let mut offset = 0;
    for (k, op) in ops.iter().enumerate() {
        let n = in_len(op, adjoint);
        let x = if split_input {
            &input[offset..offset + n]
        } else {
            input
        };
        offset += n;
        let target: &mut [T] = if k == 0 { out } else { partial };
        let s = &mut rest[..op.scratch_len()];
        if adjoint {
            op.apply_adjoint(target, x, s)
        } else {
            op.apply(target, x, s)
        }
        if k > 0 {
            for (o, &p) in out.iter_mut().zip(partial.iter()) {
                *o += p;
            }
        }
    }
}

/// Scratch needed by [`accumulate_parts`]: one output-sized buffer plus the largest part's scratch.
pub(crate) fn accumulate_scratch<T: Scalar>(ops: &[SharedOperator<T>], out_len: usize) -> usize {
    let extra = if ops.len() > 1 { out_len } else { 0 };
    extra + ops.iter().map(|op| op.scratch_len()).max().unwrap_or(0)
}
