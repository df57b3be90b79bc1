use std::fmt;
use std::sync::Arc;

use num_complex::Complex;
use rustfft::FftPlanner;

use super::fft_lines::{
    tile_len, transform_axis, transform_slabs, AxisLines, PassIo, SlabAxis, SLAB_BYTES,
};
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// Scaling convention of [`Fft`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FftNorm {
    /// `1/sqrt(N)` on both directions: the transform is unitary and its adjoint is its inverse.
    Unitary,
    /// No scaling (numpy's default forward transform); the adjoint is the unscaled inverse
    /// transform, so `F^H F = N I`.
    Unnormalised,
}

/// Discrete Fourier transform along chosen axes of a complex row-major array.
///
/// `(F x)[k] = s sum_n x[n] exp(-2 pi i sum_a k_a n_a / N_a)` over the transformed axes `a`, with
/// `s = 1/sqrt(prod N_a)` ([`FftNorm::Unitary`]) or `s = 1` ([`FftNorm::Unnormalised`]); the adjoint
/// is the same sum with `exp(+2 pi i ..)`. Lines along the last axis are transformed in place;
/// strided lines are gathered a tile of neighbouring columns at a time into a cache-sized buffer,
/// transformed there and scattered back, so every axis costs one read and one write of the array.
/// The operator's copy `out <- x` is fused into the first axis's pass and the unitary scale into
/// the last's. Work runs in parallel (rayon) above 2^15 values with per-task scratch sized at
/// construction (independent of the array's size), so `apply` never allocates.
pub struct Fft<R: RealScalar> {
    shape: Shape,
    axes: Vec<usize>,
    norm: FftNorm,
    plans: Vec<AxisPlan<R>>,
    /// Runs of work with their own scratch (four per thread of the pool at construction).
    slots: usize,
    /// Scratch per slot: the largest FFT scratch plus the largest column tile.
    slot_len: usize,
    /// The first of the trailing axes transformed slab by slab, if any ([`slab_start`]).
    slab_from: Option<usize>,
    /// The slab group's axes, forward and inverse, built once so that `apply` does not allocate.
    slab_forward: Vec<SlabAxis<R>>,
    slab_inverse: Vec<SlabAxis<R>>,
    /// The plans of the axes outside the slab group, in order.
    whole: Vec<usize>,
}

struct AxisPlan<R: RealScalar> {
    axis: usize,
    forward: Arc<dyn rustfft::Fft<R>>,
    inverse: Arc<dyn rustfft::Fft<R>>,
}

impl<R: RealScalar> fmt::Debug for Fft<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fft")
            .field("shape", &self.shape)
            .field("axes", &self.axes)
            .field("norm", &self.norm)
            .finish()
    }
}

impl<R: RealScalar> Fft<R> {
    /// The DFT of `shape` along `axes` (each at most once, in any order).
    pub fn new(
        shape: impl Into<Shape>,
        axes: &[usize],
        norm: FftNorm,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if shape.is_empty() {
            // Found by tests/transform_sizes.rs: an empty shape built, then divided by zero in apply.
            return Err(OperatorError::invalid(
                "shape",
                &shape,
                "an FFT needs at least one sample along every axis",
            ));
        }
        let mut seen = vec![false; shape.ndim()];
        for &a in axes {
            if a >= shape.ndim() || seen[a] {
                return Err(OperatorError::invalid(
                    "axis",
                    a,
                    format!("must be distinct axes of {shape}"),
                ));
            }
            seen[a] = true;
        }
        let mut planner = FftPlanner::<R>::new();
        let plans: Vec<AxisPlan<R>> = axes
            .iter()
            .map(|&axis| {
                let n = shape.dims()[axis];
                AxisPlan {
                    axis,
                    forward: planner.plan_fft_forward(n),
                    inverse: planner.plan_fft_inverse(n),
                }
            })
            .collect();
        let fft_scratch = plans
            .iter()
            .map(|p| {
                p.forward
                    .get_inplace_scratch_len()
                    .max(p.inverse.get_inplace_scratch_len())
            })
            .max()
            .unwrap_or(0);
        let tile = plans
            .iter()
            .map(|p| tile_len::<R>(lines_of(&shape, p.axis)))
            .max()
            .unwrap_or(0);
        let slab_from = slab_start::<R>(&shape, axes);
        let in_slab = |p: &AxisPlan<R>| slab_from.is_some_and(|a| p.axis >= a);
        let slab_axes = |inverse: bool| -> Vec<SlabAxis<R>> {
            plans
                .iter()
                .filter(|p| in_slab(p))
                .map(|p| SlabAxis {
                    lines: slab_lines(&shape, slab_from.unwrap_or(0), p.axis),
                    fft: Arc::clone(if inverse { &p.inverse } else { &p.forward }),
                })
                .collect()
        };
        let (slab_forward, slab_inverse) = (slab_axes(false), slab_axes(true));
        let whole = (0..plans.len()).filter(|&k| !in_slab(&plans[k])).collect();
        Ok(Fft {
            slab_from,
            slab_forward,
            slab_inverse,
            whole,
            slots: 4 * rayon::current_num_threads().max(1),
            shape,
            axes: axes.to_vec(),
            norm,
            plans,
            // At least one value: `in_runs` splits the scratch in runs of `slot_len`, and plans
            // that need none (small butterflies over contiguous lines) would split it in runs of
            // zero, which rayon refuses (`clip verify` panicked there at 2 threads).
            slot_len: (fft_scratch + tile).max(1),
        })
    }
    /// As [`new`](Self::new), run on the calling thread only: one slot of scratch, for callers
    /// that transform many small arrays in parallel themselves.
    pub(crate) fn serial(
        shape: impl Into<Shape>,
        axes: &[usize],
        norm: FftNorm,
    ) -> Result<Self, OperatorError> {
        let mut fft = Fft::new(shape, axes, norm)?;
        fft.slots = 1;
        Ok(fft)
    }

    /// The DFT over every axis of `shape`.
    pub fn all_axes(shape: impl Into<Shape>, norm: FftNorm) -> Result<Self, OperatorError> {
        let shape = shape.into();
        let axes: Vec<usize> = (0..shape.ndim()).collect();
        Fft::new(shape, &axes, norm)
    }
    /// The transformed axes.
    pub fn axes(&self) -> &[usize] {
        &self.axes
    }
    /// The scaling convention.
    pub fn norm(&self) -> FftNorm {
        self.norm
    }
    /// Scratch needed by [`transform_in_place`](Self::transform_in_place), in complex values:
    /// one tile and one FFT scratch per task, independent of the array's size.
    pub fn complex_scratch_len(&self) -> usize {
        self.slots * self.slot_len
    }

    /// Transforms `data` in place without any normalisation: `inverse = false` applies the
    /// `exp(-2 pi i ..)` sum, `inverse = true` the `exp(+2 pi i ..)` sum.
    pub fn transform_in_place(
        &self,
        data: &mut [Complex<R>],
        scratch: &mut [Complex<R>],
        inverse: bool,
    ) {
        self.check(data.len(), scratch.len());
        self.passes(data, None, None, scratch, inverse);
    }

    fn check(&self, data: usize, scratch: usize) {
        assert_eq!(
            data,
            self.shape.len(),
            "Fft: data length vs shape {}",
            self.shape
        );
        assert!(
            scratch >= self.complex_scratch_len(),
            "Fft: scratch too short"
        );
    }

    /// Every axis's pass over `data`: first the slab group (the trailing axes, slab by slab),
    /// then the other axes one pass each. `src` (the input, when it is not already in `data`) is
    /// read by the first pass, and `scale` applied by the last.
    fn passes(
        &self,
        data: &mut [Complex<R>],
        src: Option<&[Complex<R>]>,
        scale: Option<R>,
        scratch: &mut [Complex<R>],
        inverse: bool,
    ) {
        let mut src = src;
        let whole = &self.whole;
        if let Some(a) = self.slab_from {
            let axes = if inverse {
                &self.slab_inverse
            } else {
                &self.slab_forward
            };
            let io = PassIo {
                src: src.take(),
                scale: scale.filter(|_| whole.is_empty()),
            };
            let slab_len = self.shape.dims()[a..].iter().product();
            transform_slabs(data, io, slab_len, axes, scratch, self.slots, self.slot_len);
        }
        let last = whole.len().saturating_sub(1);
        for (k, &p) in whole.iter().enumerate() {
            let plan = &self.plans[p];
            let io = PassIo {
                src: src.take(),
                scale: scale.filter(|_| k == last),
            };
            let lines = lines_of(&self.shape, plan.axis);
            let f = if inverse {
                &*plan.inverse
            } else {
                &*plan.forward
            };
            transform_axis(data, io, lines, f, scratch, self.slots, self.slot_len);
        }
    }

    /// `out = s F x` (or its adjoint): the copy fused into the first pass, the scale into the
    /// last.
    fn run(
        &self,
        out: &mut [Complex<R>],
        x: &[Complex<R>],
        scratch: &mut [Complex<R>],
        inverse: bool,
    ) {
        let scale = match self.norm {
            FftNorm::Unitary => {
                let total: usize = self.axes.iter().map(|&a| self.shape.dims()[a]).product();
                Some(R::from_f64_lossy(1.0 / (total as f64).sqrt()))
            }
            FftNorm::Unnormalised => None,
        };
        if self.plans.is_empty() {
            out.copy_from_slice(x);
            return;
        }
        self.passes(out, Some(x), scale, scratch, inverse);
    }
}

/// The first axis of the slab group of `shape` transformed along `axes`: the smallest `a >= 1`
/// whose trailing block `dims[a..]` fits [`SLAB_BYTES`], if at least two transformed axes lie in
/// it (one axis alone gains nothing from the grouping).
fn slab_start<R: RealScalar>(shape: &Shape, axes: &[usize]) -> Option<usize> {
    let dims = shape.dims();
    let a = (1..dims.len()).find(|&a| {
        dims[a..].iter().product::<usize>() * std::mem::size_of::<Complex<R>>() <= SLAB_BYTES
    })?;
    (axes.iter().filter(|&&x| x >= a).count() >= 2).then_some(a)
}

/// The lines of `axis` inside one slab `dims[from..]` of `shape`.
fn slab_lines(shape: &Shape, from: usize, axis: usize) -> AxisLines {
    let dims = shape.dims();
    AxisLines {
        outer: dims[from..axis].iter().product(),
        len: dims[axis],
        inner: dims[axis + 1..].iter().product(),
    }
}

/// The `[outer, len, inner]` split of `shape` at `axis`.
fn lines_of(shape: &Shape, axis: usize) -> AxisLines {
    let (outer, len, inner) = shape.split_at_axis(axis);
    AxisLines { outer, len, inner }
}

impl<R: RealScalar> LinearOperator<Complex<R>> for Fft<R>
where
    Complex<R>: Scalar<Real = R>,
{
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn scratch_len(&self) -> usize {
        self.complex_scratch_len()
    }
    fn apply_unchecked(
        &self,
        out: &mut [Complex<R>],
        x: &[Complex<R>],
        scratch: &mut [Complex<R>],
    ) {
        self.run(out, x, scratch, false);
    }
    fn apply_adjoint_unchecked(
        &self,
        out: &mut [Complex<R>],
        y: &[Complex<R>],
        scratch: &mut [Complex<R>],
    ) {
        self.run(out, y, scratch, true);
    }
    fn name(&self) -> String {
        format!("Fft{:?}", self.axes)
    }
}

/// The smallest `m >= n` whose prime factors are all 2, 3, 5 or 7 (fast FFT lengths).
pub fn fast_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5, 7] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}
