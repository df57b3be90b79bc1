//! # clip
//!
//! A toolkit for compact light-field photography (CLIP) and matrix-free inverse problems in
//! computational imaging. This facade re-exports the member crates:
//!
//! - [`operators`]: the `LinearOperator` trait, lazy algebra, transforms and adjoint verification;
//! - [`priors`], [`solvers`], [`imaging`]: regularisers, reconstruction algorithms and pipelines;
//! - [`verify`]: the operator verification table behind `clip verify`;
//! - [`demo_command`]: `clip demo`, the end-to-end CLIP job on the built-in two-depth scene;
//! - [`tradeoff_command`]: `clip bench tradeoff`, time against quality of solver x prior x
//!   iterations x precision;
//! - [`denoise_command`]: `clip denoise` on `.npy` and PNG files.
//!
//! ```
//! use clip::operators::{testing::check_operator, transforms::{Wavelet, WaveletTransform}};
//! let w = WaveletTransform::<f64>::new([32, 32], Wavelet::Db4, 2).unwrap();
//! let report = check_operator(&w);
//! assert!(report.dot_error < 1e-12);
//! ```

pub use imaging;
pub use operators;
pub use priors;
pub use solvers;

pub mod demo_command;
pub mod denoise_command;
pub mod tradeoff_command;
pub mod verify;
