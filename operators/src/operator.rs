//! The [`LinearOperator`] trait: a matrix-free linear map with an exact adjoint.

use std::fmt::Debug;
use std::sync::Arc;

use crate::{Scalar, Shape};

/// A linear map `A : K^domain -> K^range` given by its action and the action of its adjoint `A^H`.
///
/// Vectors are flat slices laid out row-major in the [`Shape`]s returned by [`domain`](Self::domain)
/// and [`range`](Self::range). `apply` computes `out = A x` and `apply_adjoint` computes
/// `out = A^H y`, where the adjoint is exact for the discretisation:
/// `<A x, y> = <x, A^H y>` with `<u, v> = sum_i conj(u_i) v_i` up to rounding
/// (check it with [`crate::testing::check_operator`]).
///
/// Both write every element of `out` (it may hold garbage on entry) and may use `scratch`, a caller
/// buffer of at least [`scratch_len`](Self::scratch_len) elements whose contents on entry are
/// arbitrary. Nothing is allocated on this path, so a solver sizes its buffers once.
///
/// The trait is object-safe: operators compose as `Arc<dyn LinearOperator<T>>` (see
/// [`SharedOperator`]) and are `Send + Sync`, so `apply` may run in parallel inside (rayon).
///
/// # Panics
/// Implementations panic, naming both lengths, when a slice length does not match the shapes: that
/// is a programming error on the hot path, not bad user data.
pub trait LinearOperator<T: Scalar>: Send + Sync + Debug {
    /// Shape of the model (input of `apply`).
    fn domain(&self) -> &Shape;
    /// Shape of the data (output of `apply`).
    fn range(&self) -> &Shape;
    /// Number of scratch elements `apply` and `apply_adjoint` need (0 by default).
    fn scratch_len(&self) -> usize {
        0
    }
    /// `out = A x`.
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]);
    /// `out = A^H y`.
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]);

    /// A short human-readable name (type name without module path by default).
    fn name(&self) -> String {
        short_type_name(std::any::type_name::<Self>())
    }

    /// Scratch (in `T` units) that [`apply_batch`](Self::apply_batch) and
    /// [`apply_adjoint_batch`](Self::apply_adjoint_batch) need for `batch` interleaved inputs.
    ///
    /// The default covers the bin-by-bin fallback: both transposed copies plus one operator scratch
    /// per parallel task.
    fn batch_scratch_len(&self, batch: usize) -> usize {
        crate::batch::fallback_scratch_len(self.domain(), self.range(), self.scratch_len(), batch)
    }
    /// `out = A x` for `batch` inputs at once, stored interleaved with the batch axis innermost:
    /// element `p` of input `b` is `x[p * batch + b]` and element `q` of result `b` is
    /// `out[q * batch + b]` (row-major `[..domain, batch]` in, `[..range, batch]` out).
    ///
    /// This is how an operator on images acts on every time bin of an `(x, y, t)` cube (see
    /// [`crate::embodiments::PerTimeBin`]). The default transposes into bin-major scratch, applies the
    /// operator bin by bin (in parallel) and transposes back. Operators whose weights do not depend
    /// on the bin may override it with one pass of contiguous loops along the batch axis (the
    /// lenslet projections and the bilinear shear do; the composites forward it to their parts).
    ///
    /// # Panics
    /// When the slice lengths are not `batch` times the shapes, or the scratch is shorter than
    /// [`batch_scratch_len`](Self::batch_scratch_len) (see [`crate::check_batch_lengths`]).
    fn apply_batch(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        crate::batch::apply_bin_by_bin(self, out, x, batch, scratch, false)
    }
    /// `out = A^H y` for `batch` interleaved inputs (layout of [`apply_batch`](Self::apply_batch)).
    fn apply_adjoint_batch(&self, out: &mut [T], y: &[T], batch: usize, scratch: &mut [T]) {
        crate::batch::apply_bin_by_bin(self, out, y, batch, scratch, true)
    }
    /// `A x` into a new vector (allocates the output and the scratch).
    fn apply_alloc(&self, x: &[T]) -> Vec<T> {
        let mut out = vec![T::zero(); self.range().len()];
        let mut scratch = vec![T::zero(); self.scratch_len()];
        self.apply(&mut out, x, &mut scratch);
        out
    }
    /// `A^H y` into a new vector (allocates the output and the scratch).
    fn apply_adjoint_alloc(&self, y: &[T]) -> Vec<T> {
        let mut out = vec![T::zero(); self.domain().len()];
        let mut scratch = vec![T::zero(); self.scratch_len()];
        self.apply_adjoint(&mut out, y, &mut scratch);
        out
    }
    /// Moves the operator behind an `Arc<dyn LinearOperator<T>>` for use in the lazy algebra.
    fn into_shared(self) -> SharedOperator<T>
    where
        Self: Sized + 'static,
    {
        Arc::new(self)
    }
}

/// A shared, type-erased operator: the building block of the lazy algebra.
pub type SharedOperator<T> = Arc<dyn LinearOperator<T>>;

impl<T: Scalar, L: LinearOperator<T> + ?Sized> LinearOperator<T> for Arc<L> {
    fn domain(&self) -> &Shape {
        (**self).domain()
    }
    fn range(&self) -> &Shape {
        (**self).range()
    }
    fn scratch_len(&self) -> usize {
        (**self).scratch_len()
    }
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        (**self).apply(out, x, scratch)
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        (**self).apply_adjoint(out, y, scratch)
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        (**self).batch_scratch_len(batch)
    }
    fn apply_batch(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        (**self).apply_batch(out, x, batch, scratch)
    }
    fn apply_adjoint_batch(&self, out: &mut [T], y: &[T], batch: usize, scratch: &mut [T]) {
        (**self).apply_adjoint_batch(out, y, batch, scratch)
    }
    fn name(&self) -> String {
        (**self).name()
    }
}

impl<T: Scalar, L: LinearOperator<T> + ?Sized> LinearOperator<T> for &L {
    fn domain(&self) -> &Shape {
        (**self).domain()
    }
    fn range(&self) -> &Shape {
        (**self).range()
    }
    fn scratch_len(&self) -> usize {
        (**self).scratch_len()
    }
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        (**self).apply(out, x, scratch)
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        (**self).apply_adjoint(out, y, scratch)
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        (**self).batch_scratch_len(batch)
    }
    fn apply_batch(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        (**self).apply_batch(out, x, batch, scratch)
    }
    fn apply_adjoint_batch(&self, out: &mut [T], y: &[T], batch: usize, scratch: &mut [T]) {
        (**self).apply_adjoint_batch(out, y, batch, scratch)
    }
    fn name(&self) -> String {
        (**self).name()
    }
}

/// Strips module paths from a type name: `a::b::Foo<c::Bar>` becomes `Foo<Bar>`.
/// Inside an `impl LinearOperator<T>`, forwards the application methods (scratch sizes, `apply`,
/// `apply_adjoint` and their batched forms) to the operator in field `$inner`. Operators that are
/// a named composite of the algebra (a diffuser, a camera array) then only write their shapes and
/// name.
macro_rules! forward_application {
    ($inner:ident) => {
        fn scratch_len(&self) -> usize {
            self.$inner.scratch_len()
        }
        fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
            self.$inner.apply(out, x, scratch)
        }
        fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
            self.$inner.apply_adjoint(out, y, scratch)
        }
        fn batch_scratch_len(&self, batch: usize) -> usize {
            self.$inner.batch_scratch_len(batch)
        }
        fn apply_batch(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
            self.$inner.apply_batch(out, x, batch, scratch)
        }
        fn apply_adjoint_batch(&self, out: &mut [T], y: &[T], batch: usize, scratch: &mut [T]) {
            self.$inner.apply_adjoint_batch(out, y, batch, scratch)
        }
    };
}
pub(crate) use forward_application;

pub(crate) fn short_type_name(full: &str) -> String {
    let mut out = String::with_capacity(full.len());
    let mut token = String::new();
    for ch in full.chars() {
        if ch.is_alphanumeric() || ch == '_' || ch == ':' {
            token.push(ch);
        } else {
            out.push_str(token.rsplit("::").next().unwrap_or(""));
            token.clear();
            out.push(ch);
        }
    }
    out.push_str(token.rsplit("::").next().unwrap_or(""));
    out
}

/// Panics with both lengths when `out`, `input` or `scratch` do not fit `op`'s shapes.
///
/// Called at the top of every `apply`/`apply_adjoint` (`adjoint = true` swaps domain and range).
#[inline]
#[track_caller]
pub fn check_lengths<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    out: &[T],
    input: &[T],
    scratch: &[T],
    adjoint: bool,
) {
    let (ins, outs) = if adjoint {
        (op.range(), op.domain())
    } else {
        (op.domain(), op.range())
    };
    assert!(
        input.len() == ins.len() && out.len() == outs.len(),
        "{}{}: input length {} (expected {} for shape {}), output length {} (expected {} for shape {})",
        op.name(),
        if adjoint { " adjoint" } else { "" },
        input.len(),
        ins.len(),
        ins,
        out.len(),
        outs.len(),
        outs
    );
    assert!(
        scratch.len() >= op.scratch_len(),
        "{}: scratch length {} is below the {} required",
        op.name(),
        scratch.len(),
        op.scratch_len()
    );
}

#[cfg(test)]
mod tests {
    use super::short_type_name;

    #[test]
    fn type_names_lose_their_paths() {
        assert_eq!(short_type_name("a::b::Foo<c::Bar, f64>"), "Foo<Bar, f64>");
        assert_eq!(short_type_name("Foo"), "Foo");
    }
}
