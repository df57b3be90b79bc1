use num_complex::Complex;
use num_traits::{One, Zero};
use rayon::prelude::*;

use super::fft::{fast_len, Fft, FftNorm};
use super::real_fft::RealFft;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// Boundary handling of [`Convolution`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ConvMode {
    /// Periodic: `(h * x)[i] = sum_j h[j] x[(i + c - j) mod n]` on each axis.
    Circular,
    /// Zero boundary, output the size of the input (scipy/PyLops `'same'`):
    /// `(h * x)[i] = sum_j h[j] x[i + c - j]` with `x` zero outside the array. Computed on a zero-padded
    /// grid of fast FFT lengths `>= n + k - 1`, so there is no wrap-around.
    Same,
}

/// N-d convolution with a fixed kernel by FFT, with exact adjoint (correlation).
///
/// Forward `y[i] = sum_j h[j] x[i + c - j]` (per axis, `c` the kernel centre, `k/2` by default, PyLops'
/// `offset`); adjoint `x[j] = sum_i conj(h[i + c - j]) y[i]`, i.e. correlation with `conj(h)`, computed
/// as `F^-1(conj(H) F y)` on the same grid. Works for 1-D, 2-D and 3-D (any rank).
///
/// Real `T` (with a real kernel) go through the real-input [`RealFft`]: the spectra of real arrays
/// are Hermitian, so only the half spectrum `k_last = 0 ..= n/2` of the grid is transformed,
/// multiplied and inverted (`y = C2R(H . R2C(x)) / N`), half the work and memory of a complex
/// transform; complex `T` use the complex [`Fft`]. Scratch is counted in `T` units.
pub struct Convolution<T: Scalar> {
    shape: Shape,
    kernel_shape: Shape,
    centre: Vec<usize>,
    mode: ConvMode,
    grid: Shape,
    grid_strides: Vec<usize>,
    window_offset: Vec<usize>,
    origin: Vec<usize>,
    engine: Engine<T::Real>,
}

/// The transform behind a [`Convolution`] and the kernel's spectrum on its grid, scaled by `1/N`
/// (`N` the grid's size) so that the inverse transforms need no scaling.
enum Engine<R: RealScalar> {
    /// Complex data: the full spectrum.
    Complex {
        fft: Fft<R>,
        spectrum: Vec<Complex<R>>,
    },
    /// Real data: the half spectrum along the last axis.
    Real {
        fft: Box<RealFft<R>>,
        spectrum: Vec<Complex<R>>,
    },
}

impl<T: Scalar> std::fmt::Debug for Convolution<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Convolution")
            .field("shape", &self.shape)
            .field("kernel_shape", &self.kernel_shape)
            .field("centre", &self.centre)
            .field("mode", &self.mode)
            .field("grid", &self.grid)
            .finish()
    }
}

/// Calls `f(flat_index, multi_index)` for every element of `dims` in row-major order.
fn for_each_index(dims: &[usize], mut f: impl FnMut(usize, &[usize])) {
    let n: usize = dims.iter().product();
    let mut idx = vec![0; dims.len()];
    for flat in 0..n {
        f(flat, &idx);
        for a in (0..dims.len()).rev() {
            idx[a] += 1;
            if idx[a] < dims[a] {
                break;
            }
            idx[a] = 0;
        }
    }
}

impl<T: Scalar> Convolution<T> {
    /// Convolution of arrays of `shape` with `kernel` (row-major, `kernel_shape`, same rank), centred
    /// at `k/2` on each axis.
    pub fn new(
        shape: impl Into<Shape>,
        kernel: &[T],
        kernel_shape: impl Into<Shape>,
        mode: ConvMode,
    ) -> Result<Self, OperatorError> {
        let kernel_shape = kernel_shape.into();
        let centre = kernel_shape.dims().iter().map(|&k| k / 2).collect();
        Convolution::with_centre(shape, kernel, kernel_shape, centre, mode)
    }

    /// As [`new`](Self::new) with an explicit kernel centre (PyLops' `offset`), `centre[a] < k[a]`.
    pub fn with_centre(
        shape: impl Into<Shape>,
        kernel: &[T],
        kernel_shape: impl Into<Shape>,
        centre: Vec<usize>,
        mode: ConvMode,
    ) -> Result<Self, OperatorError> {
        let (shape, kernel_shape) = (shape.into(), kernel_shape.into());
        if kernel_shape.ndim() != shape.ndim() || centre.len() != shape.ndim() {
            return Err(OperatorError::mismatch(
                "Convolution: kernel rank vs array rank",
                &kernel_shape,
                &shape,
            ));
        }
        if kernel.len() != kernel_shape.len() || kernel.is_empty() || shape.is_empty() {
            return Err(OperatorError::mismatch(
                "Convolution: kernel entries vs kernel shape (both non-empty)",
                &Shape::vector(kernel.len()),
                &kernel_shape,
            ));
        }
        if let Some(a) = (0..centre.len()).find(|&a| centre[a] >= kernel_shape.dims()[a]) {
            return Err(OperatorError::invalid(
                "centre",
                centre[a],
                format!("outside kernel axis {a} of {kernel_shape}"),
            ));
        }
        if let Some(v) = kernel.iter().find(|v| !v.is_finite_value()) {
            return Err(OperatorError::invalid(
                "kernel",
                v,
                "kernel entries must be finite",
            ));
        }
        let grid = match mode {
            ConvMode::Circular => shape.clone(),
            ConvMode::Same => Shape::new(
                shape
                    .dims()
                    .iter()
                    .zip(kernel_shape.dims())
                    .map(|(&n, &k)| fast_len(n + k - 1))
                    .collect::<Vec<_>>(),
            ),
        };
        // The kernel on the grid, rolled (circular) or placed at the origin (same).
        let mut placed = vec![Complex::new(T::Real::zero(), T::Real::zero()); grid.len()];
        let gstrides = grid.strides();
        let gd = grid.dims().to_vec();
        for_each_index(kernel_shape.dims(), |flat, idx| {
            let pos: usize = (0..idx.len())
                .map(|a| {
                    let p = match mode {
                        // roll so that the centre sits at the origin
                        ConvMode::Circular => {
                            (idx[a] + gd[a] * (centre[a] / gd[a] + 1) - centre[a]) % gd[a]
                        }
                        ConvMode::Same => idx[a],
                    };
                    p * gstrides[a]
                })
                .sum();
            placed[pos] = placed[pos] + kernel[flat].to_complex();
        });
        let inv = T::Real::from_f64_lossy(1.0 / grid.len() as f64);
        let engine = if T::IS_COMPLEX {
            let fft = Fft::<T::Real>::all_axes(grid.clone(), FftNorm::Unnormalised)?;
            let mut scratch =
                vec![Complex::new(T::Real::zero(), T::Real::zero()); fft.complex_scratch_len()];
            fft.transform_in_place(&mut placed, &mut scratch, false);
            placed.iter_mut().for_each(|v| *v = *v * inv);
            Engine::Complex {
                fft,
                spectrum: placed,
            }
        } else {
            let fft = RealFft::<T::Real>::new(grid.clone(), FftNorm::Unnormalised)?;
            let real: Vec<T::Real> = placed.iter().map(|v| v.re).collect();
            let mut half = vec![T::Real::zero(); fft.range().len()];
            let mut work = vec![T::Real::zero(); fft.work_len()];
            fft.forward_into(&mut half, &real, &mut work);
            let spectrum = half
                .chunks_exact(2)
                .map(|p| Complex::new(p[0] * inv, p[1] * inv))
                .collect();
            Engine::Real {
                fft: Box::new(fft),
                spectrum,
            }
        };
        let window_offset = match mode {
            ConvMode::Circular => vec![0; shape.ndim()],
            ConvMode::Same => centre.clone(),
        };
        Ok(Convolution {
            origin: vec![0; shape.ndim()],
            grid_strides: grid.strides(),
            window_offset,
            shape,
            kernel_shape,
            centre,
            mode,
            grid,
            engine,
        })
    }

    /// The padded FFT grid.
    pub fn grid(&self) -> &Shape {
        &self.grid
    }

    /// Calls `f(array_start, grid_start, row_len)` for every row (along the last axis) of the
    /// array placed in the grid at `offset`.
    fn for_each_row(&self, offset: &[usize], mut f: impl FnMut(usize, usize, usize)) {
        let dims = self.shape.dims();
        let nd = dims.len();
        let row = dims[nd - 1];
        let gstr = &self.grid_strides;
        let rows = self.shape.len() / row;
        let outer_dims = &dims[..nd - 1];
        for r in 0..rows {
            let mut rem = r;
            let mut g = offset[nd - 1];
            for a in (0..nd - 1).rev() {
                let i = rem % outer_dims[a];
                rem /= outer_dims[a];
                g += (i + offset[a]) * gstr[a];
            }
            f(r * row, g, row);
        }
    }

    /// The input and output windows of the grid: `(in, out)` offsets.
    fn offsets(&self, adjoint: bool) -> (&[usize], &[usize]) {
        let (offset, origin) = (&self.window_offset[..], &self.origin[..]);
        if adjoint {
            (offset, origin)
        } else {
            (origin, offset)
        }
    }

    fn run_complex(
        &self,
        out: &mut [T],
        input: &[T],
        scratch: &mut [T],
        adjoint: bool,
        fft: &Fft<T::Real>,
        spectrum: &[Complex<T::Real>],
    ) {
        let cs = T::as_complex_mut(scratch);
        let (grid, fft_scratch) = cs.split_at_mut(self.grid.len());
        let (in_off, out_off) = self.offsets(adjoint);
        zero(grid);
        self.for_each_row(in_off, |a, g, n| {
            for (d, &v) in grid[g..g + n].iter_mut().zip(&input[a..a + n]) {
                *d = v.to_complex();
            }
        });
        fft.transform_in_place(grid, fft_scratch, false);
        multiply(grid, spectrum, adjoint);
        fft.transform_in_place(grid, fft_scratch, true);
        self.for_each_row(out_off, |a, g, n| {
            for (d, &v) in out[a..a + n].iter_mut().zip(&grid[g..g + n]) {
                *d = T::from_complex(v);
            }
        });
    }

    fn run_real(
        &self,
        out: &mut [T],
        input: &[T],
        scratch: &mut [T],
        adjoint: bool,
        fft: &RealFft<T::Real>,
        spectrum: &[Complex<T::Real>],
    ) {
        // Only built for real `T`, whose `Real` is `T` itself: the casts are between one type
        // and itself (same size and alignment), so `bytemuck` cannot refuse them.
        let out: &mut [T::Real] = bytemuck::cast_slice_mut(out);
        let input: &[T::Real] = bytemuck::cast_slice(input);
        let scratch: &mut [T::Real] = bytemuck::cast_slice_mut(scratch);
        let (grid, rest) = scratch.split_at_mut(self.grid.len());
        let (half, work) = rest.split_at_mut(fft.range().len());
        let (in_off, out_off) = self.offsets(adjoint);
        zero(grid);
        self.for_each_row(in_off, |a, g, n| {
            grid[g..g + n].copy_from_slice(&input[a..a + n]);
        });
        fft.forward_into(half, grid, work);
        let half = <T::Real as Scalar>::as_complex_mut(half);
        multiply(half, spectrum, adjoint);
        fft.backward_in_place(grid, half, work, false, T::Real::one());
        self.for_each_row(out_off, |a, g, n| {
            out[a..a + n].copy_from_slice(&grid[g..g + n]);
        });
    }

    fn run(&self, out: &mut [T], input: &[T], scratch: &mut [T], adjoint: bool) {
        match &self.engine {
            Engine::Complex { fft, spectrum } => {
                self.run_complex(out, input, scratch, adjoint, fft, spectrum)
            }
            Engine::Real { fft, spectrum } => {
                self.run_real(out, input, scratch, adjoint, fft, spectrum)
            }
        }
    }
}

/// `v = 0` for every value, in parallel on large arrays.
fn zero<V: Zero + Send>(values: &mut [V]) {
    values
        .par_iter_mut()
        .with_min_len(1 << 15)
        .for_each(|v| *v = V::zero());
}

/// `g = g h` (or `g conj(h)` for the adjoint), value by value.
fn multiply<R: RealScalar>(g: &mut [Complex<R>], h: &[Complex<R>], adjoint: bool) {
    g.par_iter_mut()
        .zip(h.par_iter())
        .with_min_len(1 << 14)
        .for_each(|(g, &h)| *g = if adjoint { *g * h.conj() } else { *g * h });
}

impl<T: Scalar> LinearOperator<T> for Convolution<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn scratch_len(&self) -> usize {
        match &self.engine {
            Engine::Complex { fft, .. } => {
                T::PER_COMPLEX * (self.grid.len() + fft.complex_scratch_len())
            }
            Engine::Real { fft, .. } => self.grid.len() + fft.range().len() + fft.work_len(),
        }
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.run(out, x, scratch, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.run(out, y, scratch, true);
    }
    fn name(&self) -> String {
        format!("Convolution{:?}{}", self.mode, self.kernel_shape)
    }
}
