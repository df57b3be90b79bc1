//! Transforms as operators: FFTs, FFT convolution, finite differences and orthogonal wavelets.

mod convolution;
mod fft;
mod finite_difference;
mod gradient;
mod wavelet;
mod wavelet_filters;

pub use convolution::{ConvMode, Convolution};
pub use fft::{fast_len, Fft, FftNorm};
pub use finite_difference::{Boundary, FiniteDifference};
pub use gradient::{Divergence, Gradient};
pub use wavelet::WaveletTransform;
pub use wavelet_filters::Wavelet;
