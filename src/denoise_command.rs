//! `clip denoise`: one prior's denoiser applied to an `.npy` array or a grayscale PNG.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;

use crate::cli_values::{at_least_one, non_negative, positive, show, variant, wavelet};
use clip::imaging::io::{read_array, write_array, ArrayData, ElementType, FileFormat};
use clip::operators::transforms::Wavelet;
use clip::priors::{
    Bm3d, Bm3dParams, Bm3dStages, ThresholdKind, ThresholdMethod, TotalVariation, TvNorm, TvParams,
    TvSolver, WaveletBoundary, WaveletDenoise, WaveletShrinkage,
};

/// The prior whose denoiser runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DenoisePrior {
    /// Total variation (ROF), Chambolle's projection as scikit-image.
    Tv,
    /// Wavelet shrinkage as scikit-image's denoise_wavelet (BayesShrink, symmetric extension).
    Wavelet,
    /// BM3D, both stages, 'np' profile.
    Bm3d,
}

clip::operators::named_variants!(DenoisePrior, "prior", {
    Tv => "tv", "total variation (ROF), Chambolle's projection as scikit-image",
    Wavelet => "wavelet", "wavelet shrinkage as scikit-image's denoise_wavelet",
    Bm3d => "bm3d", "BM3D, both stages, 'np' profile",
});

/// The options of `clip denoise`.
#[derive(Debug, Clone, Args)]
pub(crate) struct DenoiseArgs {
    /// Which denoiser: tv, wavelet or bm3d.
    #[arg(long, value_parser = variant::<DenoisePrior>())]
    pub(crate) prior: DenoisePrior,
    /// Noise standard deviation in the units of the data (0.1 for an image in [0, 1]; PNG
    /// samples are read as v / 255 or v / 65535). Needed by tv and bm3d; wavelet estimates it
    /// from the finest diagonal band (median absolute value / 0.6745) when it is left out.
    #[arg(long, value_parser = positive)]
    pub(crate) sigma: Option<f64>,
    /// Input: `.npy` (float32/float64/integers, C or Fortran order) or grayscale 8/16-bit `.png`.
    #[arg(long)]
    pub(crate) input: PathBuf,
    /// The output file (the one file `clip denoise` writes; `--output` is the same flag):
    /// `.npy` (the input's float type, float64 otherwise) or `.png` (the input's bit depth,
    /// 8-bit otherwise; values clipped to [0, 1]). Written only on success.
    #[arg(long, alias = "output")]
    pub(crate) out: PathBuf,
    /// TV: the weight `lambda` of `min_u 1/2 ||u - f||^2 + lambda TV(u)` (default: sigma).
    #[arg(long, value_parser = non_negative)]
    pub(crate) weight: Option<f64>,
    /// TV: iteration cap (default 200).
    #[arg(long, value_parser = at_least_one)]
    pub(crate) iters: Option<usize>,
    /// TV: relative energy change that stops the iteration (default scikit-image's 2e-4; 0 runs
    /// every iteration).
    #[arg(long, value_parser = non_negative)]
    pub(crate) eps: Option<f64>,
    /// TV: anisotropic instead of isotropic.
    #[arg(long)]
    pub(crate) anisotropic: bool,
    /// Wavelet: haar, db2, db4 (default), db8 or sym4.
    #[arg(long, value_parser = wavelet)]
    pub(crate) wavelet: Option<Wavelet>,
    /// Wavelet: decomposition levels (default: scikit-image's, max(dwt_max_level - 3, 1); at
    /// most dwt_max_level of the shortest axis).
    #[arg(long, value_parser = at_least_one)]
    pub(crate) levels: Option<usize>,
    /// Wavelet: threshold rule, BayesShrink per band (default, scikit-image's) or VisuShrink.
    #[arg(long, value_parser = variant::<ThresholdMethod>())]
    pub(crate) method: Option<ThresholdMethod>,
    /// Wavelet: boundary extension, symmetric (default; any sizes; scikit-image's) or periodic
    /// (every axis divisible by 2^levels).
    #[arg(long, value_parser = variant::<WaveletBoundary>())]
    pub(crate) boundary: Option<WaveletBoundary>,
    /// Wavelet: hard instead of soft thresholding.
    #[arg(long)]
    pub(crate) hard: bool,
    /// Wavelet: cycle spins per axis (default 1 = none; at most 2^levels, the distinct shifts
    /// of the transform: more repeat them).
    #[arg(long, value_parser = at_least_one)]
    pub(crate) cycle_spins: Option<usize>,
    /// BM3D: run the hard-thresholding stage only.
    #[arg(long)]
    pub(crate) basic_only: bool,
    /// BM3D: the data range its matching thresholds refer to (default 1 for [0, 1]; 255 for
    /// 8-bit values).
    #[arg(long, value_parser = positive)]
    pub(crate) data_range: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

impl DenoiseArgs {
    /// The prior-specific flags that were given, each with the prior it belongs to.
    fn given_flags(&self) -> Vec<(&'static str, DenoisePrior)> {
        use DenoisePrior::{Bm3d, Tv, Wavelet};
        [
            ("--weight", Tv, self.weight.is_some()),
            ("--iters", Tv, self.iters.is_some()),
            ("--eps", Tv, self.eps.is_some()),
            ("--anisotropic", Tv, self.anisotropic),
            ("--wavelet", Wavelet, self.wavelet.is_some()),
            ("--levels", Wavelet, self.levels.is_some()),
            ("--method", Wavelet, self.method.is_some()),
            ("--boundary", Wavelet, self.boundary.is_some()),
            ("--hard", Wavelet, self.hard),
            ("--cycle-spins", Wavelet, self.cycle_spins.is_some()),
            ("--basic-only", Bm3d, self.basic_only),
            ("--data-range", Bm3d, self.data_range.is_some()),
        ]
        .into_iter()
        .filter(|&(_, _, given)| given)
        .map(|(flag, prior, _)| (flag, prior))
        .collect()
    }

    /// Why these flags do not go together, if they do not: a flag of another prior (which this
    /// one would ignore); TV and BM3D need `--sigma`, and so do wavelet cycle spins
    /// (VisuShrink's threshold).
    pub(crate) fn usage_error(&self) -> Option<String> {
        if let Some((flag, owner)) = self
            .given_flags()
            .into_iter()
            .find(|&(_, owner)| owner != self.prior)
        {
            return Some(format!(
                "{flag} is an option of --prior {}; --prior {} would ignore it",
                owner.name(),
                self.prior.name()
            ));
        }
        if self.sigma.is_some() {
            return None;
        }
        match self.prior {
            DenoisePrior::Tv => Some("--prior tv needs --sigma".into()),
            DenoisePrior::Bm3d => Some("--prior bm3d needs --sigma".into()),
            DenoisePrior::Wavelet if self.cycle_spins.unwrap_or(1) > 1 => {
                Some("--cycle-spins above 1 needs --sigma".into())
            }
            DenoisePrior::Wavelet => None,
        }
    }
}

/// Runs `clip denoise`; returns a one-line summary.
pub(crate) fn run_denoise(args: &DenoiseArgs) -> Result<String> {
    // Check the output's format before any work, so a typo costs nothing.
    let out_format = FileFormat::from_path(&args.out)?;
    let input = read_array(&args.input)?;
    if input.data.is_empty() {
        bail!("{}: the array is empty", args.input.display());
    }
    if input.shape.ndim() == 0 {
        bail!(
            "{}: a 0-d array (one number) has no neighbours to denoise against; give an array with at least one axis",
            args.input.display()
        );
    }
    if let Some(i) = input.first_non_finite() {
        bail!(
            "{}: non-finite value at flat index {i} (C order)",
            args.input.display()
        );
    }
    let shape = input.shape.clone();
    let mut out = vec![0.0; input.data.len()];
    let start = Instant::now();
    let spinner = crate::progress::spinner(
        args.quiet,
        format!("denoising {shape} with {}", args.prior.name()),
    );
    let detail = match args.prior {
        DenoisePrior::Tv => {
            let sigma = args
                .sigma
                .ok_or_else(|| anyhow::anyhow!("--prior tv needs --sigma"))?;
            let weight = args.weight.unwrap_or(sigma);
            let norm = if args.anisotropic {
                TvNorm::Anisotropic
            } else {
                TvNorm::Isotropic
            };
            let tv = TotalVariation::new(shape.clone(), weight, norm)?;
            let params = TvParams {
                solver: TvSolver::Chambolle {
                    eps: args.eps.unwrap_or(2e-4),
                },
                max_iter: args.iters.unwrap_or(200),
            };
            let info = tv.solve(&mut out, &input.data, weight, &params)?;
            format!(
                "weight {}, {} iterations, duality gap {:.3e}",
                show(weight),
                info.iterations,
                info.duality_gap
            )
        }
        DenoisePrior::Wavelet => {
            let wavelet = args.wavelet.unwrap_or(Wavelet::Db4);
            let boundary = args.boundary.unwrap_or(WaveletBoundary::Symmetric);
            let method = args.method.unwrap_or(ThresholdMethod::BayesShrink);
            let cycle_spins = args.cycle_spins.unwrap_or(1);
            let kind = if args.hard {
                ThresholdKind::Hard
            } else {
                ThresholdKind::Soft
            };
            if cycle_spins > 1 {
                // Cycle spinning: VisuShrink on the periodized transform, averaged over shifts.
                if boundary != WaveletBoundary::Periodization
                    || method != ThresholdMethod::VisuShrink
                {
                    bail!("--cycle-spins {cycle_spins} needs --boundary periodic --method visu");
                }
                let sigma = args
                    .sigma
                    .ok_or_else(|| anyhow::anyhow!("--cycle-spins needs --sigma"))?;
                let levels = args
                    .levels
                    .unwrap_or_else(|| WaveletDenoise::default_levels(&shape, wavelet));
                let shrink = WaveletShrinkage::new(shape.clone(), wavelet, levels, kind, 1.0)?
                    .with_cycle_spins(cycle_spins)?;
                let t = shrink.visushrink_threshold(sigma);
                shrink.shrink(&mut out, &input.data, t)?;
                format!("{wavelet} level {levels}, VisuShrink threshold {t:.4e}, {cycle_spins} cycle spins per axis")
            } else {
                let d = WaveletDenoise::new(
                    shape.clone(),
                    wavelet,
                    args.levels,
                    boundary,
                    method,
                    kind,
                )?;
                let info = d.denoise(&mut out, &input.data, args.sigma)?;
                format!(
                    "{wavelet} level {}, {}, {} boundary, sigma {}{}",
                    info.levels,
                    method.name(),
                    boundary.name(),
                    show(info.sigma),
                    if info.sigma_estimated {
                        " (estimated from the finest diagonal band)"
                    } else {
                        ""
                    }
                )
            }
        }
        DenoisePrior::Bm3d => {
            let params = Bm3dParams {
                data_range: args.data_range.unwrap_or(1.0),
                ..Bm3dParams::default()
            };
            let bm3d = Bm3d::new(shape.clone())?.with_params(params)?;
            let stages = if args.basic_only {
                Bm3dStages::HardThreshold
            } else {
                Bm3dStages::All
            };
            let sigma = args
                .sigma
                .ok_or_else(|| anyhow::anyhow!("--prior bm3d needs --sigma"))?;
            let info = bm3d.denoise_stages(&mut out, &input.data, sigma, stages)?;
            format!(
                "{} + {} reference blocks, mean group sizes {:.1} / {:.1}",
                info.reference_blocks[0],
                info.reference_blocks[1],
                info.mean_group_size[0],
                info.mean_group_size[1]
            )
        }
    };
    spinner.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        bail!("internal error: the denoised array has a non-finite value at {i}; nothing written");
    }
    let element = match (out_format, input.element) {
        (FileFormat::Npy, ElementType::F32) => ElementType::F32,
        (FileFormat::Npy, _) => ElementType::F64,
        (FileFormat::Png, ElementType::U16) => ElementType::U16,
        (FileFormat::Png, _) => ElementType::U8,
    };
    let result = ArrayData::new(shape.clone(), out, element)
        .context("output length does not match the shape")?;
    write_array(&args.out, &result)?;
    Ok(format!(
        "{} denoised {} ({shape}) in {seconds:.3} s: {detail}; wrote {}",
        args.prior.name(),
        args.input.display(),
        args.out.display()
    ))
}
