use std::fmt;
use std::sync::Arc;

use num_complex::Complex;
use rayon::prelude::*;
use rustfft::FftPlanner;

use crate::layout::transpose_blocks;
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
/// is the same sum with `exp(+2 pi i ..)`. Lines along the last axis are transformed in place,
/// other axes through a blocked transpose into scratch; lines run in parallel (rayon) with
/// per-task scratch sized at construction, so `apply` never allocates.
pub struct Fft<R: RealScalar> {
    shape: Shape,
    axes: Vec<usize>,
    norm: FftNorm,
    plans: Vec<AxisPlan<R>>,
    tasks: usize,
    task_scratch: usize,
    needs_transpose: bool,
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
        let task_scratch = plans
            .iter()
            .map(|p| {
                p.forward
                    .get_inplace_scratch_len()
                    .max(p.inverse.get_inplace_scratch_len())
            })
            .max()
            .unwrap_or(0);
        let needs_transpose = axes
            .iter()
            .any(|&a| a + 1 < shape.ndim() && shape.split_at_axis(a).2 > 1);
        Ok(Fft {
            tasks: 4 * rayon::current_num_threads().max(1),
            shape,
            axes: axes.to_vec(),
            norm,
            plans,
            task_scratch,
            needs_transpose,
        })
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
    /// Scratch needed by [`transform_in_place`](Self::transform_in_place), in complex values.
    pub fn complex_scratch_len(&self) -> usize {
        let t = if self.needs_transpose {
            self.shape.len()
        } else {
            0
        };
        t + self.tasks * self.task_scratch
    }

    /// Transforms `data` in place without any normalisation: `inverse = false` applies the
    /// `exp(-2 pi i ..)` sum, `inverse = true` the `exp(+2 pi i ..)` sum.
    pub fn transform_in_place(
        &self,
        data: &mut [Complex<R>],
        scratch: &mut [Complex<R>],
        inverse: bool,
    ) {
        assert_eq!(
            data.len(),
            self.shape.len(),
            "Fft: data length vs shape {}",
            self.shape
        );
        assert!(
            scratch.len() >= self.complex_scratch_len(),
            "Fft: scratch too short"
        );
        let n = self.shape.len();
        for plan in &self.plans {
            let fft = if inverse {
                &plan.inverse
            } else {
                &plan.forward
            };
            let (_, len, inner) = self.shape.split_at_axis(plan.axis);
            if inner == 1 {
                self.lines(data, len, fft, scratch);
            } else {
                let (tbuf, rest) = scratch.split_at_mut(n);
                let blocks = n / (len * inner);
                transpose_blocks(tbuf, data, blocks, len, inner);
                self.lines(tbuf, len, fft, rest);
                transpose_blocks(data, tbuf, blocks, inner, len);
            }
        }
    }

    fn lines(
        &self,
        buf: &mut [Complex<R>],
        len: usize,
        fft: &Arc<dyn rustfft::Fft<R>>,
        scratch: &mut [Complex<R>],
    ) {
        if len <= 1 || buf.is_empty() {
            return;
        }
        let count = buf.len() / len;
        let per_task = count.div_ceil(self.tasks).max(1);
        let s = self.task_scratch;
        if s == 0 {
            buf.par_chunks_mut(per_task * len)
                .for_each(|chunk| fft.process_with_scratch(chunk, &mut []));
            return;
        }
        buf.par_chunks_mut(per_task * len)
            .zip(scratch[..self.tasks * s].par_chunks_mut(s))
            .for_each(|(chunk, sc)| fft.process_with_scratch(chunk, sc));
    }

    fn run(
        &self,
        out: &mut [Complex<R>],
        x: &[Complex<R>],
        scratch: &mut [Complex<R>],
        inverse: bool,
    ) {
        out.copy_from_slice(x);
        self.transform_in_place(out, scratch, inverse);
        if self.norm == FftNorm::Unitary {
            let total: usize = self.axes.iter().map(|&a| self.shape.dims()[a]).product();
            let s = R::from_f64_lossy(1.0 / (total as f64).sqrt());
            out.par_iter_mut()
                .with_min_len(1 << 14)
                .for_each(|v| *v = *v * s);
        }
    }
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
