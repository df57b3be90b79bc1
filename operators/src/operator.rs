//! The [`LinearOperator`] trait: a matrix-free linear map with an exact adjoint.
//!
//! The public methods ([`apply`](LinearOperator::apply), [`apply_adjoint`](LinearOperator::apply_adjoint),
//! their batched forms and the allocating wrappers) are provided by the trait and check every
//! slice length before they run; an implementor writes only the kernels
//! ([`apply_unchecked`](LinearOperator::apply_unchecked) and
//! [`apply_adjoint_unchecked`](LinearOperator::apply_adjoint_unchecked), optionally the batched
//! ones), which may assume the lengths. The check is written once, here, as RustFFT's
//! `process_with_scratch` checks once over the `perform_fft_*` kernels and PyLops' `matvec` over
//! `_matvec`, so an operator cannot forget it.

use std::fmt::Debug;
use std::sync::Arc;

use crate::{LocalSpace, Scalar, Shape, VectorSpace};

/// A linear map `A : K^domain -> K^range` given by its action and the action of its adjoint `A^H`.
///
/// Vectors are flat slices laid out row-major in the [`Shape`]s returned by [`domain`](Self::domain)
/// and [`range`](Self::range). `apply` computes `out = A x` and `apply_adjoint` computes
/// `out = A^H y`, where the adjoint is exact for the discretisation:
/// `<A x, y> = <x, A^H y>` with `<u, v> = sum_i conj(u_i) v_i` up to rounding
/// (check it with `clip_operators::testing::check_operator`, feature `testing`).
///
/// Both write every element of `out` (it may hold garbage on entry) and may use `scratch`, a caller
/// buffer of at least [`scratch_len`](Self::scratch_len) elements whose contents on entry are
/// arbitrary. Nothing is allocated on this path, so a solver sizes its buffers once.
///
/// # Implementing an operator
/// Write `domain`, `range`, the two kernels `apply_unchecked` and `apply_adjoint_unchecked` (and
/// `scratch_len` when they need scratch). The kernels are called only through the checked public
/// methods, so they may assume `x.len() == domain().len()`, `out.len() == range().len()` (swapped
/// for the adjoint) and `scratch.len() >= scratch_len()`. The provided methods are not meant to be
/// overridden; `check_operator` verifies that `apply` refuses a wrong length. Operators whose
/// weights do not depend on the batch index may also override the batched kernels.
///
/// The trait is object-safe: operators compose as `Arc<dyn LinearOperator<T>>` (see
/// [`SharedOperator`]) and are `Send + Sync`, so kernels may run in parallel inside (rayon).
pub trait LinearOperator<T: Scalar>: Send + Sync + Debug {
    /// Shape of the model (input of `apply`).
    fn domain(&self) -> &Shape;
    /// Shape of the data (output of `apply`).
    fn range(&self) -> &Shape;
    /// Number of scratch elements `apply` and `apply_adjoint` need (0 by default).
    fn scratch_len(&self) -> usize {
        0
    }
    /// A short human-readable name (type name without module path by default).
    fn name(&self) -> String {
        short_type_name(std::any::type_name::<Self>())
    }
    /// How the domain vectors spread over processes ([`LocalSpace`], one process, by default):
    /// the solvers take their inner products and norms over `x` through it. Only operators
    /// whose vectors span processes (the `clip-distributed` crate) and composites that pass
    /// their factors' spaces on override it.
    fn domain_space(&self) -> &dyn VectorSpace {
        &LocalSpace
    }
    /// How the range vectors spread over processes ([`LocalSpace`] by default); see
    /// [`domain_space`](Self::domain_space).
    fn range_space(&self) -> &dyn VectorSpace {
        &LocalSpace
    }
    /// An upper bound on `||A||_2` that holds by construction, when the operator knows one
    /// (`None`, the default, when it does not). The 2-D forward-difference
    /// [`Gradient`](crate::transforms::Gradient) has `||D||^2 <= 8` (each axis's difference has
    /// norm at most 2), the identity 1, and the composites combine their parts' bounds: `|c| B`
    /// for `c A`, `B_1 B_2` for `A_1 A_2`, `sqrt(sum_i B_i^2)` for a vertical or horizontal stack,
    /// `max_i B_i` for a block diagonal, `sum_i B_i` for a sum (each `None` when a part's is).
    /// [`crate::analysis::step_norm`] uses it in place of a power-iteration estimate.
    fn norm_bound(&self) -> Option<f64> {
        None
    }

    /// The kernel of [`apply`](Self::apply): `out = A x`, lengths already checked.
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]);
    /// The kernel of [`apply_adjoint`](Self::apply_adjoint): `out = A^H y`, lengths already
    /// checked.
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]);

    /// Scratch (in `T` units) that [`apply_batch`](Self::apply_batch) and
    /// [`apply_adjoint_batch`](Self::apply_adjoint_batch) need for `batch` interleaved inputs.
    ///
    /// The default covers the bin-by-bin fallback: both transposed copies plus one operator scratch
    /// per parallel task.
    fn batch_scratch_len(&self, batch: usize) -> usize {
        crate::batch::fallback_scratch_len(self.domain(), self.range(), self.scratch_len(), batch)
    }
    /// The kernel of [`apply_batch`](Self::apply_batch), lengths already checked. The default
    /// transposes into bin-major scratch, applies the operator bin by bin (in parallel) and
    /// transposes back.
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        crate::batch::apply_bin_by_bin(self, out, x, batch, scratch, false)
    }
    /// The kernel of [`apply_adjoint_batch`](Self::apply_adjoint_batch), lengths already checked.
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        crate::batch::apply_bin_by_bin(self, out, y, batch, scratch, true)
    }

    /// `out = A x`.
    ///
    /// # Panics
    /// When `x` or `out` does not have the length of the domain or range, or `scratch` is shorter
    /// than [`scratch_len`](Self::scratch_len); the message names the operator and both shapes.
    /// That is a programming error on the hot path, not bad user data.
    #[track_caller]
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        check_lengths(self, out, x, scratch, false);
        self.apply_unchecked(out, x, scratch)
    }
    /// `out = A^H y`.
    ///
    /// # Panics
    /// As [`apply`](Self::apply), with domain and range swapped.
    #[track_caller]
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        check_lengths(self, out, y, scratch, true);
        self.apply_adjoint_unchecked(out, y, scratch)
    }
    /// `out = A x` for `batch` inputs at once, stored interleaved with the batch axis innermost:
    /// element `p` of input `b` is `x[p * batch + b]` and element `q` of result `b` is
    /// `out[q * batch + b]` (row-major `[..domain, batch]` in, `[..range, batch]` out).
    ///
    /// This is how an operator on images acts on every time bin of an `(x, y, t)` cube (see
    /// [`crate::embodiments::PerTimeBin`]).
    ///
    /// # Panics
    /// When the slice lengths are not `batch` times the shapes, or the scratch is shorter than
    /// [`batch_scratch_len`](Self::batch_scratch_len).
    #[track_caller]
    fn apply_batch(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        check_batch_lengths(self, out, x, batch, scratch, false);
        self.apply_batch_unchecked(out, x, batch, scratch)
    }
    /// `out = A^H y` for `batch` interleaved inputs (layout of [`apply_batch`](Self::apply_batch)).
    ///
    /// # Panics
    /// As [`apply_batch`](Self::apply_batch), with domain and range swapped.
    #[track_caller]
    fn apply_adjoint_batch(&self, out: &mut [T], y: &[T], batch: usize, scratch: &mut [T]) {
        check_batch_lengths(self, out, y, batch, scratch, true);
        self.apply_adjoint_batch_unchecked(out, y, batch, scratch)
    }
    /// `A x` into a new vector (allocates the output and the scratch).
    ///
    /// # Panics
    /// When `x` does not have the length of the domain.
    #[track_caller]
    fn apply_alloc(&self, x: &[T]) -> Vec<T> {
        let mut out = vec![T::zero(); self.range().len()];
        let mut scratch = vec![T::zero(); self.scratch_len()];
        self.apply(&mut out, x, &mut scratch);
        out
    }
    /// `A^H y` into a new vector (allocates the output and the scratch).
    ///
    /// # Panics
    /// When `y` does not have the length of the range.
    #[track_caller]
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

/// Inside an `impl LinearOperator<T>`, forwards the scratch sizes and the kernels (`apply` and
/// `apply_adjoint` and their batched forms) to an inner operator, written as `s => inner` with `s`
/// standing for `self` (`s => **s` for the smart pointers below, `s => s.op` for the operators
/// that are a named composite of the algebra, a diffuser or a camera array, which then only write
/// their name: `shapes s => s.op` forwards the domain and range too): the one forwarding
/// mechanism. The provided checked methods of the outer operator check once, then the inner
/// kernels run.
macro_rules! forward_kernels {
    (shapes $s:ident => $inner:expr) => {
        fn domain(&self) -> &$crate::Shape {
            let $s = self;
            ($inner).domain()
        }
        fn range(&self) -> &$crate::Shape {
            let $s = self;
            ($inner).range()
        }
        forward_kernels!($s => $inner);
    };
    ($s:ident => $inner:expr) => {
        fn domain_space(&self) -> &dyn $crate::VectorSpace {
            let $s = self;
            ($inner).domain_space()
        }
        fn range_space(&self) -> &dyn $crate::VectorSpace {
            let $s = self;
            ($inner).range_space()
        }
        fn scratch_len(&self) -> usize {
            let $s = self;
            ($inner).scratch_len()
        }
        fn norm_bound(&self) -> Option<f64> {
            let $s = self;
            ($inner).norm_bound()
        }
        fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
            let $s = self;
            ($inner).apply_unchecked(out, x, scratch)
        }
        fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
            let $s = self;
            ($inner).apply_adjoint_unchecked(out, y, scratch)
        }
        fn batch_scratch_len(&self, batch: usize) -> usize {
            let $s = self;
            ($inner).batch_scratch_len(batch)
        }
        fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
            let $s = self;
            ($inner).apply_batch_unchecked(out, x, batch, scratch)
        }
        fn apply_adjoint_batch_unchecked(
            &self,
            out: &mut [T],
            y: &[T],
            batch: usize,
            scratch: &mut [T],
        ) {
            let $s = self;
            ($inner).apply_adjoint_batch_unchecked(out, y, batch, scratch)
        }
    };
}
pub(crate) use forward_kernels;

/// `&L`, `Arc<L>` and `Box<L>` are operators wherever `L` is (`L` may be `dyn LinearOperator<T>`).
macro_rules! forward_pointer {
    ($($ptr:ty),*) => {$(
        impl<T: Scalar, L: LinearOperator<T> + ?Sized> LinearOperator<T> for $ptr {
            fn domain(&self) -> &Shape {
                (**self).domain()
            }
            fn range(&self) -> &Shape {
                (**self).range()
            }
            fn name(&self) -> String {
                (**self).name()
            }
            forward_kernels!(s => **s);
        }
    )*};
}

forward_pointer!(&L, Arc<L>, Box<L>);

/// Strips module paths from a type name: `a::b::Foo<c::Bar>` becomes `Foo<Bar>` (the default
/// [`LinearOperator::name`], and the priors' `Prox::name`).
pub fn short_type_name(full: &str) -> String {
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

/// `(input, output)` shapes of `op` in the given direction.
fn directed<T: Scalar, L: LinearOperator<T> + ?Sized>(op: &L, adjoint: bool) -> (&Shape, &Shape) {
    if adjoint {
        (op.range(), op.domain())
    } else {
        (op.domain(), op.range())
    }
}

/// Panics with both lengths when `out`, `input` or `scratch` do not fit `op`'s shapes
/// (`adjoint = true` swaps domain and range). The one length check of the provided methods.
#[inline]
#[track_caller]
pub(crate) fn check_lengths<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    out: &[T],
    input: &[T],
    scratch: &[T],
    adjoint: bool,
) {
    let (ins, outs) = directed(op, adjoint);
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

/// The batched form of [`check_lengths`]: `batch` times the shapes, and the batch scratch.
#[inline]
#[track_caller]
pub(crate) fn check_batch_lengths<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    out: &[T],
    input: &[T],
    batch: usize,
    scratch: &[T],
    adjoint: bool,
) {
    let (ins, outs) = directed(op, adjoint);
    assert!(
        input.len() == ins.len() * batch && out.len() == outs.len() * batch,
        "{}{} batch of {batch}: input length {} (expected {} for [{}, {batch}]), output length {} \
         (expected {} for [{}, {batch}])",
        op.name(),
        if adjoint { " adjoint" } else { "" },
        input.len(),
        ins.len() * batch,
        ins,
        out.len(),
        outs.len() * batch,
        outs
    );
    assert!(
        scratch.len() >= op.batch_scratch_len(batch),
        "{}: batch scratch length {} is below the {} required",
        op.name(),
        scratch.len(),
        op.batch_scratch_len(batch)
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
