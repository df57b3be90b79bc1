use std::fmt;
use std::sync::Arc;

use num_complex::Complex;
use rayon::prelude::*;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use super::fft::{Fft, FftNorm};
use super::fft_lines::serial;
use crate::{LinearOperator, OperatorError, RealScalar, Shape};

/// The DFT of a real array over all its axes, kept on its half spectrum: real input, half the
/// work and memory of the complex [`Fft`].
///
/// For a real `x` of shape `[d_0, .., d_{m-1}, n]` the spectrum is Hermitian,
/// `X[-k] = conj(X[k])`, so only the bins `k_last = 0 ..= n/2` are kept:
///
/// ```text
/// (A x)[k_0, .., k_{m-1}, j] = s sum_p x[p] exp(-2 pi i (sum_a k_a p_a / d_a + j p_last / n)),
///     j = 0 ..= n/2 (h = n/2 + 1 bins),
/// ```
///
/// with `s = 1/sqrt(n prod d_a)` ([`FftNorm::Unitary`]) or `s = 1` ([`FftNorm::Unnormalised`]).
/// The range is stored as real pairs, shape `[d_0, .., d_{m-1}, h, 2]` (`(re, im)` of each bin), so
/// the operator is a real linear map `R^N -> R^{2 N h / n}` and its inner product on the range is
/// `Re <y, y'>`: exactly the one solvers and the dot tests use.
///
/// **The adjoint.** Under that inner product,
/// `A^T y = s Re( sum_k y[k] exp(+2 pi i k . p / N) )` over the kept bins only. A complex-to-real
/// inverse transform sums the full Hermitian spectrum, where every bin with `0 < j < n/2` appears
/// twice (as itself and as its conjugate mirror) and the self-conjugate bins `j = 0` and
/// `j = n/2` (`n` even) once. So the adjoint halves the doubled bins, drops the imaginary parts
/// the mirror sum cannot see at `j = 0, n/2` (along the last axis only those bins are real-
/// valued in a Hermitian spectrum), and runs the inverse transform:
///
/// ```text
/// A^T y = s C2R(w . y),  w_j = 1 for j = 0 and j = n/2 (n even), 1/2 otherwise.
/// ```
///
/// The half spectrum is therefore not an isometry even when unitary: `A^T A != I`. Parseval holds
/// with the weights `2 w`: `sum_k 2 w_j |(A x)_k|^2 = ||x||^2` (unitary). [`invert`](Self::invert)
/// is the inverse transform, `A^{-1} y = C2R(y) / (s N)`.
///
/// Lines along the last axis go through `realfft` (the rustfft companion); the other axes are
/// complex [`Fft`]s of the `[d_0, .., d_{m-1}, h]` half spectrum: axes `1 ..= m-1` slab by slab
/// (`dims[1..]`, together with the slab's real lines, while it is in cache), then axis 0 over the
/// whole array, so the array is read and written twice whatever its rank. `apply` never
/// allocates.
pub struct RealFft<R: RealScalar> {
    shape: Shape,
    range: Shape,
    norm: FftNorm,
    forward: Arc<dyn RealToComplex<R>>,
    inverse: Arc<dyn ComplexToReal<R>>,
    /// Axis 0 of the half spectrum (arrays of two axes or more).
    leading: Option<Fft<R>>,
    /// Axes `1 ..= m-1` of one slab `[d_1, .., d_{m-1}, h]` of the half spectrum (three axes or
    /// more), run serially inside each slab's task while the slab is in cache.
    inner: Option<Fft<R>>,
    slots: usize,
    /// Complex scratch of the line transforms (the larger of the two).
    line_scratch: usize,
    /// Real values of scratch per slot: a copy of one line, the line transforms' scratch and the
    /// inner transform's (complex, so twice that many reals).
    slot_len: usize,
}

impl<R: RealScalar> fmt::Debug for RealFft<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RealFft")
            .field("shape", &self.shape)
            .field("norm", &self.norm)
            .finish()
    }
}

impl<R: RealScalar> RealFft<R> {
    /// The real DFT over every axis of `shape`, halved along the last axis.
    pub fn new(shape: impl Into<Shape>, norm: FftNorm) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if shape.is_empty() || shape.ndim() == 0 {
            return Err(OperatorError::invalid(
                "shape",
                &shape,
                "a real FFT needs at least one axis and one sample along every axis",
            ));
        }
        let dims = shape.dims();
        let n = dims[dims.len() - 1];
        let h = n / 2 + 1;
        let mut half = dims[..dims.len() - 1].to_vec();
        half.push(h);
        let leading = if dims.len() > 1 {
            Some(Fft::new(half.clone(), &[0], FftNorm::Unnormalised)?)
        } else {
            None
        };
        let inner = if dims.len() > 2 {
            let axes: Vec<usize> = (0..dims.len() - 2).collect();
            Some(Fft::serial(
                half[1..].to_vec(),
                &axes,
                FftNorm::Unnormalised,
            )?)
        } else {
            None
        };
        let mut range = half;
        range.push(2);
        let mut planner = RealFftPlanner::<R>::new();
        let forward = planner.plan_fft_forward(n);
        let inverse = planner.plan_fft_inverse(n);
        let complex_scratch = forward
            .get_scratch_len()
            .max(inverse.get_scratch_len())
            .max(1);
        Ok(RealFft {
            range: Shape::new(range),
            slots: 4 * rayon::current_num_threads().max(1),
            line_scratch: complex_scratch,
            slot_len: n
                + 2 * complex_scratch
                + inner.as_ref().map_or(0, |f| 2 * f.complex_scratch_len()),
            inner,
            shape,
            norm,
            forward,
            inverse,
            leading,
        })
    }

    /// The scaling convention.
    pub fn norm(&self) -> FftNorm {
        self.norm
    }

    /// Bins kept along the last axis, `n/2 + 1`.
    pub fn half_len(&self) -> usize {
        self.range.dims()[self.range.ndim() - 2]
    }

    /// `s` of the definition.
    fn scale(&self) -> R {
        match self.norm {
            FftNorm::Unitary => R::from_f64_lossy(1.0 / (self.shape.len() as f64).sqrt()),
            FftNorm::Unnormalised => R::one(),
        }
    }

    /// The inverse transform, `x = A^{-1} y`, for a `y` in the operator's range (the half spectrum
    /// of a real array; imaginary parts that no real array has, at the self-conjugate bins, are
    /// ignored). `scratch` as for `apply_adjoint`.
    pub fn invert(&self, out: &mut [R], y: &[R], scratch: &mut [R]) -> Result<(), OperatorError> {
        if out.len() != self.shape.len() || y.len() != self.range.len() {
            return Err(OperatorError::invalid(
                "lengths",
                format!("out {}, y {}", out.len(), y.len()),
                format!(
                    "must be {} and {} (domain {}, range {})",
                    self.shape.len(),
                    self.range.len(),
                    self.shape,
                    self.range
                ),
            ));
        }
        if scratch.len() < self.scratch_len() {
            return Err(OperatorError::invalid(
                "scratch",
                scratch.len(),
                format!("must hold at least {}", self.scratch_len()),
            ));
        }
        let s = self.scale();
        let unscale = R::one() / (s * R::from_f64_lossy(self.shape.len() as f64));
        self.backward(out, y, scratch, false, unscale);
        Ok(())
    }

    /// `out = scale C2R(w y)` after the leading axes' inverse transforms; `w` halves the doubled
    /// bins when `halve`. `y` is copied into `scratch` first.
    fn backward(&self, out: &mut [R], y: &[R], scratch: &mut [R], halve: bool, scale: R) {
        let (spectrum, work) = scratch.split_at_mut(self.range.len());
        spectrum.copy_from_slice(y);
        self.backward_in_place(out, R::as_complex_mut(spectrum), work, halve, scale);
    }

    /// Scratch of [`forward_into`](Self::forward_into) and
    /// [`backward_in_place`](Self::backward_in_place), in real values.
    pub(crate) fn work_len(&self) -> usize {
        self.leading_scratch_len() + self.slots * self.slot_len
    }

    /// [`backward`](Self::backward) on a half spectrum the caller lets it overwrite.
    pub(crate) fn backward_in_place(
        &self,
        out: &mut [R],
        spectrum: &mut [Complex<R>],
        work: &mut [R],
        halve: bool,
        scale: R,
    ) {
        let n = self.shape.dims()[self.shape.ndim() - 1];
        let h = self.half_len();
        let (fft_scratch, slots) = work.split_at_mut(self.leading_scratch_len());
        if let Some(f) = &self.leading {
            f.transform_in_place(spectrum, R::as_complex_mut(fft_scratch), true);
        }
        let c2r = &self.inverse;
        let run = |outs: &mut [R], bins: &mut [Complex<R>], slot: &mut [R]| {
            let (line_sc, inner_sc) = self.split_slot(slot);
            for (slab_out, slab) in outs
                .chunks_mut(self.slab_len())
                .zip(bins.chunks_mut(self.slab_half_len()))
            {
                if let Some(f) = &self.inner {
                    f.transform_in_place(slab, inner_sc, true);
                }
                for (line, z) in slab_out.chunks_mut(n).zip(slab.chunks_mut(h)) {
                    let zero = R::zero();
                    z[0].im = zero;
                    if n.is_multiple_of(2) {
                        z[h - 1].im = zero;
                    }
                    if halve {
                        let half = R::from_f64_lossy(0.5);
                        let upper = if n.is_multiple_of(2) { h - 1 } else { h };
                        z[1..upper].iter_mut().for_each(|v| *v = *v * half);
                    }
                    // The input was just made Hermitian-consistent (real first and Nyquist
                    // bins), the only condition under which realfft reports an error; the
                    // lengths are the plan's.
                    let done = c2r.process_with_scratch(z, line, line_sc);
                    debug_assert!(done.is_ok());
                    line.iter_mut().for_each(|v| *v *= scale);
                }
            }
        };
        self.over_slabs(out, spectrum, slots, run);
    }

    /// `out = A x` (the half spectrum as real pairs) with `work` of [`work_len`](Self::work_len):
    /// slab by slab (`dims[1..]`), the real lines and then the inner axes while the slab is in
    /// cache; then axis 0 over the whole half spectrum.
    pub(crate) fn forward_into(&self, out: &mut [R], x: &[R], work: &mut [R]) {
        let n = self.shape.dims()[self.shape.ndim() - 1];
        let h = self.half_len();
        let s = self.scale();
        let (fft_scratch, slots) = work.split_at_mut(self.leading_scratch_len());
        let r2c = &self.forward;
        let unitary = self.norm == FftNorm::Unitary && self.leading.is_none();
        let bins = R::as_complex_mut(out);
        // Reads `x` through the closure's own copy of each line (realfft overwrites its input).
        let run = |xs: &[R], bins: &mut [Complex<R>], slot: &mut [R]| {
            let (line, rest) = slot.split_at_mut(n);
            let (line_sc, inner_sc) = self.split_slot(rest);
            for (slab_x, slab) in xs
                .chunks(self.slab_len())
                .zip(bins.chunks_mut(self.slab_half_len()))
            {
                for (z, x) in slab.chunks_mut(h).zip(slab_x.chunks(n)) {
                    line.copy_from_slice(x);
                    // Lengths are the plan's (`n` in, `n/2 + 1` out): realfft cannot fail here.
                    let done = r2c.process_with_scratch(line, z, line_sc);
                    debug_assert!(done.is_ok());
                    if unitary {
                        z.iter_mut().for_each(|v| *v = *v * s);
                    }
                }
                if let Some(f) = &self.inner {
                    f.transform_in_place(slab, inner_sc, false);
                }
            }
        };
        self.over_slabs_from(x, bins, slots, run);
        if let Some(f) = &self.leading {
            f.transform_in_place(bins, R::as_complex_mut(fft_scratch), false);
            if self.norm == FftNorm::Unitary {
                bins.par_iter_mut()
                    .with_min_len(1 << 14)
                    .for_each(|v| *v = *v * s);
            }
        }
    }

    /// Real values of one slab `dims[1..]` (the whole array in 1-D).
    fn slab_len(&self) -> usize {
        let d = self.shape.dims();
        if d.len() == 1 {
            d[0]
        } else {
            d[1..].iter().product()
        }
    }

    /// Complex values of one slab of the half spectrum.
    fn slab_half_len(&self) -> usize {
        let n = self.shape.dims()[self.shape.ndim() - 1];
        self.slab_len() / n * self.half_len()
    }

    /// A slot's scratch past its line copy: the line transforms' and the inner transform's.
    fn split_slot<'s>(&self, rest: &'s mut [R]) -> (&'s mut [Complex<R>], &'s mut [Complex<R>]) {
        let (line_sc, inner_sc) = rest.split_at_mut(2 * self.line_scratch);
        (R::as_complex_mut(line_sc), R::as_complex_mut(inner_sc))
    }

    /// Runs `run(out_slabs, spectrum_slabs, slot)` over runs of whole slabs, in parallel above
    /// the threshold (the backward direction: the spectrum is read and overwritten).
    fn over_slabs(
        &self,
        out: &mut [R],
        spectrum: &mut [Complex<R>],
        slots: &mut [R],
        run: impl Fn(&mut [R], &mut [Complex<R>], &mut [R]) + Sync,
    ) {
        let n = self.shape.dims()[self.shape.ndim() - 1];
        if serial(out.len(), self.slots) {
            // the slot's line copy is not used backwards
            run(out, spectrum, &mut slots[n..self.slot_len]);
            return;
        }
        let per = (out.len() / self.slab_len()).div_ceil(self.slots).max(1);
        out.par_chunks_mut(per * self.slab_len())
            .zip(spectrum.par_chunks_mut(per * self.slab_half_len()))
            .zip(slots[..self.slots * self.slot_len].par_chunks_mut(self.slot_len))
            .for_each(|((o, z), slot)| run(o, z, &mut slot[n..]));
    }

    /// As [`over_slabs`](Self::over_slabs) in the forward direction: `x` read, the spectrum
    /// written; `run` gets whole slots (it needs the line copy).
    fn over_slabs_from(
        &self,
        x: &[R],
        spectrum: &mut [Complex<R>],
        slots: &mut [R],
        run: impl Fn(&[R], &mut [Complex<R>], &mut [R]) + Sync,
    ) {
        if serial(x.len(), self.slots) {
            run(x, spectrum, &mut slots[..self.slot_len]);
            return;
        }
        let per = (x.len() / self.slab_len()).div_ceil(self.slots).max(1);
        x.par_chunks(per * self.slab_len())
            .zip(spectrum.par_chunks_mut(per * self.slab_half_len()))
            .zip(slots[..self.slots * self.slot_len].par_chunks_mut(self.slot_len))
            .for_each(|((xs, z), slot)| run(xs, z, slot));
    }

    fn leading_scratch_len(&self) -> usize {
        self.leading
            .as_ref()
            .map_or(0, |f| 2 * f.complex_scratch_len())
    }
}

impl<R: RealScalar> LinearOperator<R> for RealFft<R> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn scratch_len(&self) -> usize {
        self.range.len() + self.work_len()
    }
    fn apply_unchecked(&self, out: &mut [R], x: &[R], scratch: &mut [R]) {
        self.forward_into(out, x, &mut scratch[self.range.len()..]);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [R], y: &[R], scratch: &mut [R]) {
        self.backward(out, y, scratch, true, self.scale());
    }
    fn name(&self) -> String {
        format!("RealFft{}", self.shape)
    }
}
