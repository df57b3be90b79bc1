//! # clip
//!
//! A toolkit for compact light-field photography (CLIP) and matrix-free inverse problems in
//! computational imaging. This facade re-exports the member crates, in their dependency order:
//!
//! - [`operators`]: the `LinearOperator` trait, lazy algebra, transforms, the CLIP embodiments,
//!   operator analysis, the catalogue of built-in operators and (feature `testing`, on here) the
//!   verification kit;
//! - [`priors`]: regularisers and data terms, as proximal operators, smooth functions and
//!   denoisers;
//! - [`solvers`]: CG, CGLS, FISTA, PDHG, ADMM, RED and plug-and-play on one driver;
//! - [`common`]: what the modalities share: file formats and output folders, figures, metrics,
//!   noise, resampling, point clouds, the time axis, progress stages and run headers;
//! - [`imaging`]: the modalities: the light-field camera and its demo, LIFT, NLOS, ToF and
//!   ToF-CLIP, cameras and calibration.
//!
//! The `clip` command-line tool (`src/main.rs`) parses flags, calls these libraries and prints.
//!
//! ```
//! use clip::operators::{testing::check_operator, transforms::{Wavelet, WaveletTransform}};
//! let w = WaveletTransform::<f64>::new([32, 32], Wavelet::Db4, 2).unwrap();
//! let report = check_operator(&w);
//! assert!(report.dot_error < 1e-12);
//! ```

pub use clip_common as common;
#[cfg(feature = "mpi")]
pub use clip_distributed as distributed;
pub use clip_imaging as imaging;
pub use clip_operators as operators;
pub use clip_priors as priors;
pub use clip_solvers as solvers;
