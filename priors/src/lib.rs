//! # clip priors
//!
//! The functions that CLIP reconstructions minimise: regularisers as proximal operators ([`Prox`],
//! for FISTA, ADMM and PDHG) and as denoisers ([`Denoiser`], for RED and plug-and-play): the simple
//! priors with closed-form proxes, [`TotalVariation`], [`WaveletL1`] and [`WaveletShrinkage`],
//! [`Bm3d`] (a denoiser only); and the data terms: [`LeastSquares`] (a [`Smooth`] function, for
//! FISTA and RED), [`L2Data`] and [`L1Data`] (proxes, for splitting the data fit off the forward
//! model), with [`SeparableSum`] to stack functions over a stacked vector.
//! Every [`Prox`] gives `f(x)`, `prox_{tau f}` and `prox_{sigma f*}` (closed forms, tied by Moreau's identity
//! `x = prox_{tau f}(x) + tau prox_{f*/tau}(x / tau)`); a step `tau <= 0` is an error, never a NaN.
//!
//! ```
//! use clip_priors::{L1Norm, Prox};
//! let l1 = L1Norm::new(0.5).unwrap();
//! let mut out = [0.0f64; 3];
//! l1.prox(&mut out, &[2.0, -0.3, -1.0], 1.0).unwrap();
//! assert_eq!(out, [1.5, 0.0, -0.5]); // soft threshold at tau lambda = 0.5
//! assert!(l1.prox(&mut out, &[1.0, 2.0, 3.0], 0.0).is_err());
//! ```

#![warn(missing_docs)]

mod bm3d;
mod box_constraint;
pub mod catalogue;
mod denoiser;
mod error;
mod group_l21;
mod l1;
mod l1_data;
mod l2_ball;
mod l2_data;
mod least_squares;
mod non_negative_l1;
mod prox;
mod separable_sum;
mod smooth;
mod squared_l2;
#[cfg(feature = "testing")]
pub mod testing;
mod total_variation;
mod wavelet_denoise;
mod wavelet_l1;
mod wavelet_shrinkage;

pub use bm3d::{
    BlockTransformKind, Bm3d, Bm3dInfo, Bm3dParams, Bm3dStageParams, Bm3dStages, MatchingPrefilter,
};
pub use box_constraint::BoxConstraint;
pub use clip_operators;
pub use denoiser::{Denoiser, ProxDenoiser};
pub use error::{PriorError, PriorResult};
pub use group_l21::GroupL21;
pub use l1::{soft_threshold, L1Norm};
pub use l1_data::L1Data;
pub use l2_ball::L2Ball;
pub use l2_data::L2Data;
pub use least_squares::LeastSquares;
pub use non_negative_l1::NonNegativeL1;
pub use prox::Prox;
pub use separable_sum::SeparableSum;
pub use smooth::Smooth;
pub use squared_l2::SquaredL2;
pub use total_variation::{TotalVariation, TvInfo, TvNorm, TvParams, TvSolver};
pub use wavelet_denoise::{ThresholdMethod, WaveletBoundary, WaveletDenoise, WaveletDenoiseInfo};
pub use wavelet_l1::{ApproximationBand, ThresholdKind, WaveletL1};
pub use wavelet_shrinkage::WaveletShrinkage;
