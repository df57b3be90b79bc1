//! [`TemporalResponse`]: the instrument response of a time-resolved sensor, a 1-D convolution
//! along the time axis of every pixel.

use crate::batch::run_tasks;
use crate::transforms::{ConvMode, Convolution};
use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Kernels up to this many taps run as direct sums (one contiguous axpy per tap), longer ones by
/// FFT per pixel.
const DIRECT_TAPS: usize = 48;

/// Parallel tasks of the FFT path (each with its own scratch).
const TASKS: usize = 8;

/// Convolution of each pixel's time series with the instrument response `k` (zero before and
/// after the record, centre `c`), on cubes `[.., nt]`:
///
/// ```text
/// forward  y[p, t] = sum_j k[j] x[p, t + c - j]
/// adjoint  x[p, s] = sum_j conj(k[j]) y[p, s - c + j]
/// ```
///
/// (terms outside `0..nt` are zero). Short kernels (up to 48 taps) are direct sums vectorised along
/// time, longer ones use a 1-D FFT convolution per pixel; both are exact transposes.
#[derive(Debug, Clone)]
pub struct TemporalResponse<T: Scalar> {
    shape: Shape,
    kernel: Vec<T>,
    centre: usize,
    fft: Option<std::sync::Arc<Convolution<T>>>,
}

impl<T: Scalar> TemporalResponse<T> {
    /// The response `kernel` (finite, at least one tap) with its peak/time zero at `centre`, on cubes
    /// of `shape` (time last).
    pub fn new(
        shape: impl Into<Shape>,
        kernel: &[T],
        centre: usize,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        let nt = shape.dims().last().copied().unwrap_or(0);
        if nt == 0 {
            return Err(OperatorError::invalid("shape", &shape, "has no time bins"));
        }
        if kernel.is_empty() || centre >= kernel.len() {
            return Err(OperatorError::invalid(
                "kernel centre",
                centre,
                format!("must index the {} taps", kernel.len()),
            ));
        }
        if let Some(v) = kernel.iter().find(|v| !v.is_finite_value()) {
            return Err(OperatorError::invalid("kernel", v, "must be finite"));
        }
        let fft = if kernel.len() > DIRECT_TAPS {
            Some(std::sync::Arc::new(Convolution::with_centre(
                [nt],
                kernel,
                [kernel.len()],
                vec![centre],
                ConvMode::Same,
            )?))
        } else {
            None
        };
        Ok(TemporalResponse {
            shape,
            kernel: kernel.to_vec(),
            centre,
            fft,
        })
    }

    /// A Gaussian response of standard deviation `sigma` bins, truncated at 4 sigma, unit sum.
    pub fn gaussian(shape: impl Into<Shape>, sigma: f64) -> Result<Self, OperatorError> {
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(OperatorError::invalid(
                "sigma",
                sigma,
                "must be positive and finite",
            ));
        }
        let half = (4.0 * sigma).ceil().min(1e6) as usize;
        let w: Vec<f64> = (0..=2 * half)
            .map(|j| (-((j as f64 - half as f64).powi(2)) / (2.0 * sigma * sigma)).exp())
            .collect();
        let s: f64 = w.iter().sum();
        let k: Vec<T> = w
            .iter()
            .map(|v| T::from_real(<T::Real as crate::RealScalar>::from_f64_lossy(v / s)))
            .collect();
        TemporalResponse::new(shape, &k, half)
    }

    fn nt(&self) -> usize {
        self.shape.dims()[self.shape.ndim() - 1]
    }

    /// Direct sums on every row: `out[t] += w in[t + off]` per tap.
    fn direct(&self, out: &mut [T], input: &[T], adjoint: bool) {
        use rayon::prelude::*;
        let nt = self.nt() as i64;
        let c = self.centre as i64;
        out.par_chunks_mut(nt as usize)
            .zip(input.par_chunks(nt as usize))
            .with_min_len((1 << 14) / nt as usize + 1)
            .for_each(|(o, x)| {
                o.fill(T::zero());
                for (j, &k) in self.kernel.iter().enumerate() {
                    let (off, w) = if adjoint {
                        (j as i64 - c, k.conj())
                    } else {
                        (c - j as i64, k)
                    };
                    // t ranges over 0 <= t < nt with 0 <= t + off < nt.
                    let lo = (-off).max(0);
                    let hi = (nt - off).min(nt);
                    if lo >= hi {
                        continue;
                    }
                    let (lo, hi) = (lo as usize, hi as usize);
                    let src = &x[(lo as i64 + off) as usize..(hi as i64 + off) as usize];
                    for (o, &v) in o[lo..hi].iter_mut().zip(src) {
                        *o += w * v;
                    }
                }
            });
    }

    fn run(&self, out: &mut [T], input: &[T], scratch: &mut [T], adjoint: bool) {
        match &self.fft {
            None => self.direct(out, input, adjoint),
            Some(conv) => {
                let nt = self.nt();
                let s_len = conv.scratch_len();
                let one = |o: &mut [T], x: &[T], s: &mut [T]| {
                    if adjoint {
                        conv.apply_adjoint(o, x, s)
                    } else {
                        conv.apply(o, x, s)
                    }
                };
                let rows = out.len() / nt;
                let tasks = TASKS.min(rows.max(1));
                run_tasks(
                    &one,
                    out,
                    input,
                    &mut scratch[..tasks * s_len],
                    tasks,
                    nt,
                    nt,
                    s_len,
                );
            }
        }
    }
}

impl<T: Scalar> LinearOperator<T> for TemporalResponse<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn scratch_len(&self) -> usize {
        self.fft.as_ref().map_or(0, |c| TASKS * c.scratch_len())
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.run(out, x, scratch, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.run(out, y, scratch, true);
    }
    fn name(&self) -> String {
        format!("TemporalResponse[{} taps]", self.kernel.len())
    }
}
