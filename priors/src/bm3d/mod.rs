//! [`Bm3d`]: block-matching and 3-D collaborative filtering (Dabov, Foi, Katkovnik and
//! Egiazarian 2007), with the default parameters of the `bm3d` package's 'np' profile
//! (Makinen, Azzari and Foi 2020) for white Gaussian noise.

mod block_matching;
mod block_transform;
mod collaborative_filter;

use clip_operators::{RealScalar, Shape};
use rayon::prelude::*;

use crate::error::{check_lengths, check_step};
use crate::{Denoiser, PriorError, PriorResult};
use block_matching::{SearchParams, SliceStack};
use block_transform::BlockTransform;
pub use block_transform::BlockTransformKind;
use collaborative_filter::{run_stage, Shrinkage, StageConfig};

/// The parameters of one BM3D stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Bm3dStageParams {
    /// Block side `N1` (8).
    pub block_size: usize,
    /// Step between reference blocks (3).
    pub step: usize,
    /// Side of the square search window, odd (39).
    pub search_window: usize,
    /// Largest group `N2`, a power of two (16 hard thresholding, 32 Wiener).
    pub max_group: usize,
    /// Matching threshold: the largest accepted mean squared difference between two blocks, on
    /// the 8-bit scale of an image whose range is [`Bm3dParams::data_range`]
    /// (3000 hard thresholding, 400 Wiener).
    pub tau_match: f64,
    /// Noise allowance of the matching, in units of the expected squared distance between two
    /// noisy copies of one block, `2 sigma^2` per sample: blocks are accepted when their mean
    /// squared difference is at most `tau_match (range/255)^2 + noise_allowance 2 sigma^2`.
    pub noise_allowance: f64,
    /// Strong-noise matching prefilter (Dabov et al. 2007): when the noise exceeds
    /// `prefilter_above` on the 8-bit scale, blocks are compared on their 2-D coefficients
    /// hard-thresholded at `prefilter_lambda` noise standard deviations. `None` (the default:
    /// against the `bm3d` package it measured 0.3 dB worse at sigma 50) never prefilters.
    pub prefilter: Option<MatchingPrefilter>,
    /// Kaiser-window parameter of the aggregation (2).
    pub beta: f64,
    /// The 2-D block transform (bior1.5 hard thresholding, DCT Wiener).
    pub transform: BlockTransformKind,
}

/// The strong-noise matching prefilter of a stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchingPrefilter {
    /// Noise level (8-bit scale of [`Bm3dParams::data_range`]) above which it is used (40).
    pub prefilter_above: f64,
    /// Threshold in noise standard deviations (2).
    pub prefilter_lambda: f64,
}

/// BM3D parameters; [`Default`] is the 'np' profile of the `bm3d` package.
#[derive(Debug, Clone, PartialEq)]
pub struct Bm3dParams {
    /// Stage 1 (collaborative hard thresholding).
    pub hard: Bm3dStageParams,
    /// Stage 2 (collaborative Wiener filtering guided by the stage-1 estimate).
    pub wiener: Bm3dStageParams,
    /// Hard threshold in noise standard deviations of each 3-D coefficient (3.0 in 'np' for white
    /// noise).
    pub lambda_3d: f64,
    /// Noise-variance factor of the Wiener weights (see [`Bm3d`]).
    pub wiener_mu2: f64,
    /// The data range the matching thresholds refer to: 1 for images in [0, 1], 255 for 8-bit
    /// values.
    pub data_range: f64,
    /// Cubes only: slices searched on each side of the reference slice (1).
    pub slice_radius: usize,
    /// Cubes only: side of the (odd) search window in the neighbouring slices (15).
    pub slice_search_window: usize,
}

impl Default for Bm3dParams {
    fn default() -> Self {
        Bm3dParams {
            hard: Bm3dStageParams {
                block_size: 8,
                step: 3,
                search_window: 39,
                max_group: 16,
                tau_match: 3000.0,
                noise_allowance: 1.0,
                prefilter: None,
                beta: 2.0,
                transform: BlockTransformKind::Bior15,
            },
            wiener: Bm3dStageParams {
                block_size: 8,
                step: 3,
                search_window: 39,
                max_group: 32,
                tau_match: 400.0,
                noise_allowance: 0.0,
                prefilter: None,
                beta: 2.0,
                transform: BlockTransformKind::Dct,
            },
            lambda_3d: 3.0,
            wiener_mu2: 0.4,
            data_range: 1.0,
            slice_radius: 1,
            slice_search_window: 15,
        }
    }
}

/// Which stages to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bm3dStages {
    /// Stage 1 only: the basic estimate.
    HardThreshold,
    /// Both stages (the default of [`Denoiser::denoise`]).
    All,
}

/// What a BM3D call did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bm3dInfo {
    /// Reference blocks per stage (stage 1, stage 2; 0 for a stage not run).
    pub reference_blocks: [usize; 2],
    /// Mean group size per stage, after truncation to a power of two.
    pub mean_group_size: [f64; 2],
}

/// BM3D denoising of a 2-D image or of a stack of slices.
///
/// For noisy data `z = y + sigma n` (`n` white, unit variance), every reference block `B_R` on
/// a grid of step `step` is grouped with the up to `N2` blocks `B` of its search window with
/// `||B_R - B||^2 / N1^2 <= tau (range / 255)^2` (nearest first, truncated to a power of two),
/// and the group `G` is filtered in the separable 3-D transform `T = T_2D (x) T_Haar`:
///
/// - stage 1 keeps the coefficients with `|T G| > lambda sigma s_c` (`s_c = ||t_i|| ||t_j||`,
///   the noise standard deviation of coefficient `c` under the non-orthonormal bior1.5) and
///   weights the group by `1 / (sigma^2 N_kept)`;
/// - stage 2 matches on the stage-1 estimate `y1` and shrinks `T G` by the empirical Wiener
///   weights `w = |T G1|^2 / (|T G1|^2 + mu2 sigma^2 s_c^2)` of the co-located estimate
///   blocks `G1`, weighting the group by `1 / (sigma^2 ||w||^2)`.
///
/// Each filtered block is added back with its group weight times a Kaiser window, and the
/// estimate is the weighted sum divided by the summed weights.
///
/// Shapes: `[rows, cols]` is an image; `[rows, cols, slices]` (slices innermost, like the
/// (x, y, t) cubes of the imaging layer) is a time or focal stack, where matching also searches
/// the `slice_radius` neighbouring slices (window `slice_search_window`). Every slice must be at
/// least one block in each direction.
///
/// The work is split into fixed bands of reference rows whose partial sums are merged in a fixed
/// order, so the result is bit-identical for any number of threads. Computation is in `f32`
/// on the data minus its mean, in units of `sigma`, so scale and offset do not matter.
#[derive(Debug, Clone)]
pub struct Bm3d {
    shape: Shape,
    params: Bm3dParams,
    /// The block transforms of stage 1 and stage 2, built once from the parameters.
    transforms: [BlockTransform; 2],
}

impl Bm3d {
    /// BM3D with the 'np' defaults for data of `shape` (`[rows, cols]` or `[rows, cols, slices]`).
    pub fn new(shape: impl Into<Shape>) -> Result<Self, PriorError> {
        Self::build(shape.into(), Bm3dParams::default())
    }

    /// The same denoiser with other parameters.
    pub fn with_params(self, params: Bm3dParams) -> Result<Self, PriorError> {
        Self::build(self.shape, params)
    }

    /// The parameters.
    pub fn params(&self) -> &Bm3dParams {
        &self.params
    }

    /// The data shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Validates `params` for `shape` and builds the block transforms.
    fn build(shape: Shape, params: Bm3dParams) -> Result<Self, PriorError> {
        let dims = shape.dims();
        if !(dims.len() == 2 || dims.len() == 3) {
            return Err(PriorError::invalid(
                "shape",
                &shape,
                "BM3D takes [rows, cols] or [rows, cols, slices]",
            ));
        }
        let p = &params;
        for (name, stage) in [("hard", &p.hard), ("wiener", &p.wiener)] {
            let err = |field: &str, value: String, why: &str| {
                PriorError::invalid("bm3d stage", format!("{name}.{field} = {value}"), why)
            };
            if stage.block_size == 0 || stage.block_size > 32 {
                return Err(err(
                    "block_size",
                    stage.block_size.to_string(),
                    "must be 1..=32",
                ));
            }
            if dims[0] < stage.block_size || dims[1] < stage.block_size {
                return Err(PriorError::invalid(
                    "shape",
                    &shape,
                    format!(
                        "each slice must be at least {0} x {0} (the block size)",
                        stage.block_size
                    ),
                ));
            }
            if stage.step == 0 {
                return Err(err("step", "0".into(), "must be positive"));
            }
            if stage.search_window % 2 == 0 {
                return Err(err(
                    "search_window",
                    stage.search_window.to_string(),
                    "must be odd",
                ));
            }
            if !stage.max_group.is_power_of_two() || stage.max_group > 256 {
                return Err(err(
                    "max_group",
                    stage.max_group.to_string(),
                    "must be a power of two up to 256",
                ));
            }
            if !(stage.tau_match.is_finite() && stage.tau_match >= 0.0) {
                return Err(err(
                    "tau_match",
                    stage.tau_match.to_string(),
                    "must be finite and >= 0",
                ));
            }
            if !(stage.noise_allowance.is_finite() && stage.noise_allowance >= 0.0) {
                return Err(err(
                    "noise_allowance",
                    stage.noise_allowance.to_string(),
                    "must be finite and >= 0",
                ));
            }
            if let Some(f) = stage.prefilter {
                if !(f.prefilter_above.is_finite()
                    && f.prefilter_lambda.is_finite()
                    && f.prefilter_lambda >= 0.0)
                {
                    return Err(err(
                        "prefilter",
                        format!("{f:?}"),
                        "must be finite, lambda >= 0",
                    ));
                }
            }
            if !(stage.beta.is_finite() && stage.beta >= 0.0) {
                return Err(err(
                    "beta",
                    stage.beta.to_string(),
                    "must be finite and >= 0",
                ));
            }
        }
        check_step("lambda_3d", p.lambda_3d)?;
        check_step("wiener_mu2", p.wiener_mu2)?;
        check_step("data_range", p.data_range)?;
        if p.slice_search_window.is_multiple_of(2) {
            return Err(PriorError::invalid(
                "slice_search_window",
                p.slice_search_window,
                "must be odd",
            ));
        }
        let transforms = [
            BlockTransform::new(p.hard.transform, p.hard.block_size)?,
            BlockTransform::new(p.wiener.transform, p.wiener.block_size)?,
        ];
        Ok(Bm3d {
            shape,
            params,
            transforms,
        })
    }

    /// Rows, columns and slices.
    fn extent(&self) -> (usize, usize, usize) {
        let d = self.shape.dims();
        (d[0], d[1], d.get(2).copied().unwrap_or(1))
    }

    /// Denoises `x` (noise standard deviation `sigma`, in the units of `x`) into `out`, running
    /// `stages`.
    ///
    /// # Errors
    /// `sigma` not positive and finite, mismatched lengths, or a non-finite sample (named by its
    /// index).
    pub fn denoise_stages<T: RealScalar>(
        &self,
        out: &mut [T],
        x: &[T],
        sigma: T,
        stages: Bm3dStages,
    ) -> Result<Bm3dInfo, PriorError> {
        let sigma = sigma.to_f64_lossy();
        check_step("sigma", sigma)?;
        check_lengths("Bm3d::denoise", out.len(), x.len(), Some(self.shape.len()))?;
        if let Some(i) = x.iter().position(|v| !v.to_f64_lossy().is_finite()) {
            return Err(PriorError::NonFinite {
                context: "Bm3d::denoise input",
                index: i,
            });
        }
        let (rows, cols, slices) = self.extent();
        let mean = x.iter().map(|v| v.to_f64_lossy()).sum::<f64>() / x.len() as f64;
        // Slice-major working copy in units of sigma: z[(s * rows + r) * cols + c].
        let mut z = vec![0.0f32; x.len()];
        z.par_chunks_mut(rows * cols)
            .enumerate()
            .for_each(|(s, slice)| {
                for (p, v) in slice.iter_mut().enumerate() {
                    *v = ((x[p * slices + s].to_f64_lossy() - mean) / sigma) as f32;
                }
            });
        let noisy = SliceStack {
            data: &z,
            slices,
            rows,
            cols,
        };
        let p = &self.params;
        let scale = p.data_range / (255.0 * sigma);
        let search = |stage: &Bm3dStageParams| SearchParams {
            block: stage.block_size,
            half_window: stage.search_window / 2,
            slice_radius: if slices > 1 { p.slice_radius } else { 0 },
            slice_half_window: p.slice_search_window / 2,
            threshold: ((stage.tau_match * scale * scale + 2.0 * stage.noise_allowance)
                * (stage.block_size * stage.block_size) as f64)
                .min(f32::MAX as f64) as f32,
            max_group: stage.max_group,
        };
        let sigma_8bit = 255.0 * sigma / p.data_range;
        let prefilter = |stage: &Bm3dStageParams| {
            stage
                .prefilter
                .filter(|f| sigma_8bit > f.prefilter_above)
                .map(|f| f.prefilter_lambda as f32)
        };
        let mut hard = StageConfig::new(
            p.hard.step,
            search(&p.hard),
            self.transforms[0].clone(),
            p.hard.beta,
            Shrinkage::HardThreshold {
                lambda: p.lambda_3d as f32,
            },
        );
        hard.matching_prefilter = prefilter(&p.hard);
        let (basic, stats1) = run_stage(&noisy, None, &hard);
        let mut info = Bm3dInfo {
            reference_blocks: [stats1.reference_blocks, 0],
            mean_group_size: [
                stats1.grouped_blocks as f64 / stats1.reference_blocks.max(1) as f64,
                0.0,
            ],
        };
        let estimate = match stages {
            Bm3dStages::HardThreshold => basic,
            Bm3dStages::All => {
                let mut wiener = StageConfig::new(
                    p.wiener.step,
                    search(&p.wiener),
                    self.transforms[1].clone(),
                    p.wiener.beta,
                    Shrinkage::Wiener {
                        mu2: p.wiener_mu2 as f32,
                    },
                );
                wiener.matching_prefilter = prefilter(&p.wiener);
                let pilot = SliceStack {
                    data: &basic,
                    ..noisy
                };
                let (final_estimate, stats2) = run_stage(&noisy, Some(&pilot), &wiener);
                info.reference_blocks[1] = stats2.reference_blocks;
                info.mean_group_size[1] =
                    stats2.grouped_blocks as f64 / stats2.reference_blocks.max(1) as f64;
                final_estimate
            }
        };
        out.par_chunks_mut(slices)
            .enumerate()
            .for_each(|(pixel, o)| {
                for (s, v) in o.iter_mut().enumerate() {
                    *v = T::from_f64_lossy(estimate[s * rows * cols + pixel] as f64 * sigma + mean);
                }
            });
        Ok(info)
    }
}

impl<T: RealScalar> Denoiser<T> for Bm3d {
    /// Both BM3D stages.
    fn denoise(&self, out: &mut [T], x: &[T], sigma: T) -> PriorResult {
        self.denoise_stages(out, x, sigma, Bm3dStages::All)
            .map(|_| ())
    }
}
