use num_complex::Complex;
use num_traits::Zero;
use rayon::prelude::*;

use super::fft::{fast_len, Fft, FftNorm};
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
/// as `F^-1(conj(H) F y)` on the same grid. Works for 1-D, 2-D and 3-D (any rank); real `T` use a
/// complex FFT internally (scratch counted in `T` units).
pub struct Convolution<T: Scalar> {
    shape: Shape,
    kernel_shape: Shape,
    centre: Vec<usize>,
    mode: ConvMode,
    grid: Shape,
    grid_strides: Vec<usize>,
    window_offset: Vec<usize>,
    origin: Vec<usize>,
    spectrum: Vec<Complex<T::Real>>,
    fft: Fft<T::Real>,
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
        let fft = Fft::<T::Real>::all_axes(grid.clone(), FftNorm::Unnormalised)?;
        let mut spectrum = vec![Complex::new(T::Real::zero(), T::Real::zero()); grid.len()];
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
            spectrum[pos] = spectrum[pos] + kernel[flat].to_complex();
        });
        let mut scratch =
            vec![Complex::new(T::Real::zero(), T::Real::zero()); fft.complex_scratch_len()];
        fft.transform_in_place(&mut spectrum, &mut scratch, false);
        let inv = T::Real::from_f64_lossy(1.0 / grid.len() as f64);
        spectrum.iter_mut().for_each(|v| *v = *v * inv);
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
            spectrum,
            fft,
        })
    }

    /// The padded FFT grid.
    pub fn grid(&self) -> &Shape {
        &self.grid
    }

    /// Copies `src` (of `self.shape`) into the zeroed grid at `offset`, or the window back out.
    fn window(
        &self,
        grid: &mut [Complex<T::Real>],
        arr_in: Option<&[T]>,
        arr_out: Option<&mut [T]>,
        offset: &[usize],
    ) {
        let dims = self.shape.dims();
        let nd = dims.len();
        let row = dims[nd - 1];
        let gstr = &self.grid_strides;
        let rows = self.shape.len() / row;
        let outer_dims = &dims[..nd - 1];
        let start_of = |r: usize| -> usize {
            let mut rem = r;
            let mut pos = offset[nd - 1];
            for a in (0..nd - 1).rev() {
                let i = rem % outer_dims[a];
                rem /= outer_dims[a];
                pos += (i + offset[a]) * gstr[a];
            }
            pos
        };
        match (arr_in, arr_out) {
            (Some(src), None) => {
                for r in 0..rows {
                    let g = start_of(r);
                    for (d, &s) in grid[g..g + row]
                        .iter_mut()
                        .zip(&src[r * row..(r + 1) * row])
                    {
                        *d = s.to_complex();
                    }
                }
            }
            (None, Some(dst)) => {
                for r in 0..rows {
                    let g = start_of(r);
                    for (d, &s) in dst[r * row..(r + 1) * row]
                        .iter_mut()
                        .zip(&grid[g..g + row])
                    {
                        *d = T::from_complex(s);
                    }
                }
            }
            _ => unreachable!("window copies one way"),
        }
    }

    fn run(&self, out: &mut [T], input: &[T], scratch: &mut [T], adjoint: bool) {
        let cs = T::as_complex_mut(scratch);
        let (grid, fft_scratch) = cs.split_at_mut(self.grid.len());
        let (offset, origin) = (&self.window_offset, &self.origin);
        let (in_off, out_off) = if adjoint {
            (offset, origin)
        } else {
            (origin, offset)
        };
        grid.par_iter_mut()
            .with_min_len(1 << 15)
            .for_each(|v| *v = Complex::new(T::Real::zero(), T::Real::zero()));
        self.window(grid, Some(input), None, in_off);
        self.fft.transform_in_place(grid, fft_scratch, false);
        grid.par_iter_mut()
            .zip(self.spectrum.par_iter())
            .with_min_len(1 << 14)
            .for_each(|(g, &h)| *g = if adjoint { *g * h.conj() } else { *g * h });
        self.fft.transform_in_place(grid, fft_scratch, true);
        self.window(grid, None, Some(out), out_off);
    }
}

impl<T: Scalar> LinearOperator<T> for Convolution<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn scratch_len(&self) -> usize {
        T::PER_COMPLEX * (self.grid.len() + self.fft.complex_scratch_len())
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
