//! Transforms as operators: FFTs (complex, and real-input on the half spectrum), FFT
//! convolution, finite differences, orthogonal (periodized) wavelets and symmetric-extension
//! wavelet frames.

mod convolution;
mod fft;
mod fft_lines;
mod fft_plan;
mod finite_difference;
mod gradient;
mod real_fft;
mod symmetric_wavelet;
mod wavelet;
mod wavelet_filters;

pub use convolution::{ConvMode, Convolution};
pub use fft::{fast_len, Fft, FftNorm};
pub use fft_plan::{FftPlan, FftPlanner};
pub use finite_difference::{Boundary, FiniteDifference};
pub use gradient::{Divergence, Gradient};
pub use real_fft::RealFft;
pub use symmetric_wavelet::{dwt_max_level, SymmetricWaveletTransform, WaveletBand};
pub use wavelet::WaveletTransform;
pub use wavelet_filters::Wavelet;
