//! [`FftPlanner`] and [`FftPlan`]: planned one-dimensional complex DFTs, for the pipelines whose
//! transforms are not an operator of whole arrays (the NLOS reconstructions' zero-padded and
//! pruned grids, the phasor field's time lines), so that every FFT of clip is planned here and
//! no other crate depends on the FFT library.

use std::sync::Arc;

use num_complex::Complex;

use crate::RealScalar;

/// Plans DFTs of any length, sharing twiddle tables between the plans it makes (plan once, reuse
/// the plans for every line).
pub struct FftPlanner<R: RealScalar> {
    planner: rustfft::FftPlanner<R>,
}

impl<R: RealScalar> FftPlanner<R> {
    /// An empty planner.
    pub fn new() -> Self {
        FftPlanner {
            planner: rustfft::FftPlanner::new(),
        }
    }

    /// The forward DFT of length `n`, `X_k = sum_j x_j exp(-2 pi i j k / n)` (unnormalised).
    pub fn forward(&mut self, n: usize) -> FftPlan<R> {
        FftPlan {
            fft: self.planner.plan_fft_forward(n),
        }
    }

    /// The inverse DFT of length `n`, `x_j = sum_k X_k exp(+2 pi i j k / n)` (unnormalised: the
    /// round trip multiplies by `n`).
    pub fn inverse(&mut self, n: usize) -> FftPlan<R> {
        FftPlan {
            fft: self.planner.plan_fft_inverse(n),
        }
    }
}

impl<R: RealScalar> Default for FftPlanner<R> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: RealScalar> std::fmt::Debug for FftPlanner<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FftPlanner")
    }
}

/// One planned DFT of one length and direction: cheap to clone and shared between threads.
#[derive(Clone)]
pub struct FftPlan<R: RealScalar> {
    fft: Arc<dyn rustfft::Fft<R>>,
}

impl<R: RealScalar> FftPlan<R> {
    /// The transform's length.
    pub fn len(&self) -> usize {
        self.fft.len()
    }

    /// Whether the length is zero.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Scratch values [`process_with_scratch`](Self::process_with_scratch) needs.
    pub fn scratch_len(&self) -> usize {
        self.fft.get_inplace_scratch_len()
    }

    /// Transforms, in place, every consecutive line of [`len`](Self::len) values of `lines`.
    ///
    /// # Panics
    /// When `lines.len()` is not a multiple of the length or `scratch` is shorter than
    /// [`scratch_len`](Self::scratch_len) (the callers size both from the plan).
    pub fn process_with_scratch(&self, lines: &mut [Complex<R>], scratch: &mut [Complex<R>]) {
        self.fft.process_with_scratch(lines, scratch);
    }
}

impl<R: RealScalar> std::fmt::Debug for FftPlan<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FftPlan({:?}, {})", self.fft.fft_direction(), self.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The forward plan is the DFT sum, and the inverse undoes it up to the factor `n`.
    #[test]
    fn plans_compute_the_dft_and_its_inverse() {
        let n = 12;
        let x: Vec<Complex<f64>> = (0..n)
            .map(|j| Complex::new((j as f64 * 0.7).sin(), (j as f64 * 0.3).cos()))
            .collect();
        let mut planner = FftPlanner::<f64>::new();
        let (fwd, inv) = (planner.forward(n), planner.inverse(n));
        let mut y = x.clone();
        let mut scratch = vec![Complex::new(0.0, 0.0); fwd.scratch_len().max(inv.scratch_len())];
        fwd.process_with_scratch(&mut y, &mut scratch);
        for (k, yk) in y.iter().enumerate() {
            let direct: Complex<f64> = x
                .iter()
                .enumerate()
                .map(|(j, &xj)| {
                    let phase = -2.0 * std::f64::consts::PI * (j * k) as f64 / n as f64;
                    xj * Complex::from_polar(1.0, phase)
                })
                .sum();
            assert!((yk - direct).norm() < 1e-12, "bin {k}");
        }
        inv.process_with_scratch(&mut y, &mut scratch);
        for (a, b) in y.iter().zip(&x) {
            assert!((a / n as f64 - b).norm() < 1e-13);
        }
    }
}
