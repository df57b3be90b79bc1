//! [`reconstruct_tof`]: a ToF-CLIP snapshot to a transient cube of the reference view, refocused
//! bin by bin at the depth its time of flight gives, then to range, all-in-focus and point cloud.

use std::ops::Range;
use std::sync::Arc;
use std::time::Instant;

use clip_operators::analysis::{opnorm, OpNormParams};
use clip_operators::embodiments::PerTimeBin;
use clip_operators::{LinearOperator, RealScalar, SharedOperator};
use clip_solvers::Monitor;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{gate_bins, Gate, GateParams, TofClipCamera};
use crate::cameras::range_image_to_points;
use crate::point_cloud::PointCloud;
use crate::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use crate::tof::{range_image_of_bins, PeakInterpolation, RangeImage, RangeImageParams};
use crate::ImagingError;

/// How each time bin's image is recovered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TofMethod {
    /// `c F(d_t)^T y_t`, one scale `c` fitted over all bins: the fast path.
    Adjoint,
    /// The regularised solve of [`Reconstructor`] over each group of bins.
    Iterative,
    /// Regularisation by denoising with BM3D on each group's `[n, n, m]` cube (the paper's
    /// reconstruction), warm-started from the scaled adjoint.
    Red,
}

clip_operators::named_variants!(TofMethod, "ToF method", {
    Iterative => "iterative", "the regularised solve of every group of bins",
    Adjoint => "adjoint", "the scaled adjoint (the fast path)",
    Red => "red", "regularisation by denoising with BM3D (the paper's method)",
});

/// Settings of the [`TofMethod::Red`] solve of each group:
/// `(F^T F + lambda I) h_{k+1} = F^T y + lambda D_sigma(h_k)` with `D_sigma` BM3D on the group's
/// `[n, n, m]` cube, each fixed-point step by warm-started CG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TofRedParams {
    /// `lambda`, relative to `||F||^2` (so that it does not depend on the model's scale).
    pub lambda: f64,
    /// The denoiser's `sigma`, relative to the brightest pixel of the adjoint estimate.
    pub sigma: f64,
    /// Fixed-point iterations (one BM3D call each).
    pub max_iter: usize,
    /// CG steps per fixed-point iteration.
    pub inner_iter: usize,
}

impl Default for TofRedParams {
    /// `lambda = 0.1 ||F||^2`, `sigma = 0.05` of the peak, 10 iterations of 10 CG steps.
    fn default() -> Self {
        TofRedParams {
            lambda: 0.1,
            sigma: 0.05,
            max_iter: 10,
            inner_iter: 10,
        }
    }
}

/// Settings of [`reconstruct_tof`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TofReconstructionParams {
    /// Adjoint or iterative.
    pub method: TofMethod,
    /// The per-bin solve; its `weight` is relative to the brightest pixel of the adjoint
    /// estimate (so that it does not depend on the photon count).
    pub solve: ReconstructionParams,
    /// The RED solve of [`TofMethod::Red`].
    pub red: TofRedParams,
    /// Which bins are solved.
    pub gate: GateParams,
    /// Bins share a refocus depth while the outermost view's shear differs by at most this many
    /// pixels from the depth of their own range.
    pub max_shear_step_px: f64,
    /// Multiply bin `t` by `(r_t / reference_range_m)^2` before solving (time-gain compensation
    /// of the `1/r^2` fall-off, so that one weight suits near and far bins).
    pub time_gain: bool,
    /// The range at which the gain is 1, metres.
    pub reference_range_m: f64,
    /// How the range is placed between bins.
    pub peak: PeakInterpolation,
    /// Pixels whose transient peaks below this fraction of the brightest pixel's peak have no
    /// return.
    pub min_peak_fraction: f64,
}

impl Default for TofReconstructionParams {
    /// Iterative PDHG with non-negative TV (weight 0.3 of the adjoint's peak, 40 iterations,
    /// tolerance 1e-3), gated bins, 0.1-pixel depth steps, time-gain compensation to 1 m,
    /// centroid peaks over 3 bins each side, returns above 5 % of the brightest.
    fn default() -> Self {
        TofReconstructionParams {
            method: TofMethod::Iterative,
            solve: ReconstructionParams {
                solver: SolverKind::Pdhg,
                prior: PriorKind::TvNonNegative,
                weight: 0.3,
                max_iter: 40,
                tol: 1e-3,
            },
            red: TofRedParams::default(),
            gate: GateParams::default(),
            max_shear_step_px: 0.1,
            time_gain: true,
            reference_range_m: 1.0,
            peak: PeakInterpolation::Centroid { half_width: 3 },
            min_peak_fraction: 0.05,
        }
    }
}

impl TofReconstructionParams {
    /// The gain bin `t` of `camera`'s time axis is multiplied by: `(r_t / reference_range_m)^2`
    /// with time-gain compensation, 1 without.
    pub fn bin_gain(&self, camera: &TofClipCamera, t: usize) -> f64 {
        if self.time_gain {
            (camera.time.range_of_bin(t) / self.reference_range_m).powi(2)
        } else {
            1.0
        }
    }
}

/// The refocus depths a reconstruction uses: bin `bins[i]` is refocused at `depths[index[i]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthSweep {
    /// Distinct depths, metres, far to near (ascending dioptres).
    pub depths: Vec<f64>,
    /// For each gated bin, its depth's index.
    pub index: Vec<usize>,
    /// The dioptre step between sweep depths (`max_shear_step_px / (fx max |b_k|)`).
    pub dioptre_step: f64,
}

/// Where the time went, seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TofTimings {
    /// Gating.
    pub gate: f64,
    /// The adjoint estimate.
    pub adjoint: f64,
    /// The operator norm and the iterative solves (0 on the adjoint path).
    pub solve: f64,
    /// Range image and point cloud.
    pub range: f64,
}

/// A reconstructed snapshot.
#[derive(Debug, Clone)]
pub struct TofReconstruction<T> {
    /// The solved bins.
    pub gate: Gate,
    /// The span of the gated bins, `first..end`.
    pub window: Range<usize>,
    /// The reference view's transient cube over the gated bins only, `[n, n, gate.bins.len()]`
    /// (time innermost; slice `j` is bin `gate.bins[j]`), time-gain compensated when asked
    /// (units of photons at the reference range). The bins the gate dropped are zero and not
    /// held ([`expand_to_window`] fills them in).
    pub cube: Vec<T>,
    /// The gain each gated bin was multiplied by (1 without compensation).
    pub gains: Vec<f64>,
    /// The refocus depths.
    pub sweep: DepthSweep,
    /// Range, energy and reflectance of every pixel (from the cube with the gain undone).
    pub range: RangeImage,
    /// The all-in-focus image: each pixel's return energy with the `1/r^2` fall-off compensated
    /// to the reference range, `energy (r / r_ref)^2`, every bin refocused at its own depth.
    pub all_in_focus: Vec<f64>,
    /// The returns as points in the reference camera's frame, with reflectance.
    pub points: PointCloud,
    /// Solver iterations over all bins (0 on the adjoint path).
    pub iterations: usize,
    /// Where the time went.
    pub timings: TofTimings,
}

/// The sweep for the ranges of `bins`: dioptres quantised to `dq = step / (fx max |b_k|)`.
fn depth_sweep(
    camera: &TofClipCamera,
    bins: &[usize],
    step_px: f64,
) -> Result<DepthSweep, ImagingError> {
    if !(step_px.is_finite() && step_px > 0.0) {
        return Err(ImagingError::invalid(
            "max_shear_step_px",
            step_px,
            "must be positive and finite",
        ));
    }
    let reach = camera
        .view_offsets()
        .iter()
        .fold(0.0f64, |m, b| m.max(b.abs()));
    let slope = camera.focal_px() * reach;
    if slope == 0.0 {
        // No parallax: one depth serves every bin.
        return Ok(DepthSweep {
            depths: vec![camera.focus_m],
            index: vec![0; bins.len()],
            dioptre_step: f64::INFINITY,
        });
    }
    let dq = step_px / slope;
    let steps: Vec<i64> = bins
        .iter()
        .map(|&b| (1.0 / camera.time.range_of_bin(b).max(f64::MIN_POSITIVE) / dq).round() as i64)
        .collect();
    let mut distinct = steps.clone();
    distinct.sort_unstable();
    distinct.dedup();
    Ok(DepthSweep {
        depths: distinct.iter().map(|&s| 1.0 / (s as f64 * dq)).collect(),
        index: steps
            .iter()
            .map(|s| distinct.binary_search(s).unwrap_or(0))
            .collect(),
        dioptre_step: dq,
    })
}

/// A run of consecutive gated bins that share a refocus depth: solved together as one cube.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct BinGroup {
    /// Index into the sweep's depths.
    pub(super) depth: usize,
    /// The bins, consecutive and ascending.
    pub(super) bins: Vec<usize>,
}

/// The gated `bins` (ascending) cut into runs of consecutive bins of one depth index.
pub(super) fn bin_groups(bins: &[usize], index: &[usize]) -> Vec<BinGroup> {
    let mut groups: Vec<BinGroup> = Vec::new();
    for (&t, &d) in bins.iter().zip(index) {
        match groups.last_mut() {
            Some(g) if g.depth == d && g.bins.last().map(|l| l + 1) == Some(t) => g.bins.push(t),
            _ => groups.push(BinGroup {
                depth: d,
                bins: vec![t],
            }),
        }
    }
    groups
}

/// `PerTimeBin(F(d), bins)`: a group's model over its depth's `F(d)`
/// ([`TofClipCamera::refocus_model`]), which runs the lenslet kernels along the contiguous time
/// axis.
fn group_operator<T: RealScalar>(
    model: &SharedOperator<T>,
    bins: usize,
) -> Result<SharedOperator<T>, ImagingError> {
    Ok(Arc::new(PerTimeBin::new(model.clone(), bins)?))
}

/// A group's measurements `[lines, m]` (time innermost), each bin times its gain, in `T`.
pub(super) fn group_measurements<T: RealScalar>(
    snapshot: &[f64],
    bins: usize,
    group: &[usize],
    gain_of: &impl Fn(usize) -> f64,
) -> Vec<T> {
    let gains: Vec<f64> = group.iter().map(|&t| gain_of(t)).collect();
    snapshot
        .chunks_exact(bins)
        .flat_map(|line| {
            group
                .iter()
                .zip(&gains)
                .map(move |(&t, g)| T::from_f64_lossy(line[t] * g))
        })
        .collect()
}

/// The margin over one depth's power-iteration estimate that makes it a bound for every depth
/// of the sweep: 1.05. It covers the estimate being a lower bound (in place of the one-depth
/// [`NORM_ESTIMATE_INFLATION`](clip_operators::analysis::NORM_ESTIMATE_INFLATION) of 1.01 that
/// [`step_norm`](clip_operators::analysis::step_norm) applies) and the other depths, whose
/// shifts change the norm by their sub-pixel phase only (the tests check the margin over a range
/// of depths). The models are composites without a known bound, so `step_norm` would estimate.
const DEPTH_SWEEP_NORM_MARGIN: f64 = 1.05;

/// `||F(d)||` of one depth's model as a bound for every depth: its estimate times
/// [`DEPTH_SWEEP_NORM_MARGIN`].
fn norm_estimate<T: RealScalar>(model: &dyn LinearOperator<T>) -> f64 {
    let params = OpNormParams {
        tol: 1e-4,
        ..Default::default()
    };
    opnorm(model, &params).norm * DEPTH_SWEEP_NORM_MARGIN
}

/// Reconstructs a ToF-CLIP snapshot `[views, n, bins]` (time innermost) of `camera`.
///
/// The model of bin `t`: the light arriving at `t_t = t0 + t dt` left surfaces at range
/// `r_t = c t_t / 2` (a co-located flash), which for the prototype's 5.7-degree field lie within
/// 0.13 % of depth `r_t`; so bin `t` is one refocused image at depth `d_t = r_t`, and its
/// measurements are
///
/// ```text
/// y[., t] = F(d_t) h_t,     F(d) = blockdiag(A_k) [B_1(d); ..; B_l(d)]
/// ```
///
/// Each decision below models only what the data need; [`TofReconstruction`] reports its saving:
///
/// 1. **Gating** ([`gate_bins`]): only bins holding signal are solved.
/// 2. **One refocused image per bin, not a light field**: `n^2` unknowns per bin instead of
///    `l n^2`, because the time of flight fixes the depth.
/// 3. **A depth sweep of only the depths the bins need**: ranges are quantised in dioptres so
///    that the outermost view's shear moves by at most `max_shear_step_px` ([`DepthSweep`]).
/// 4. **Time-gain compensation**: bin `t` is multiplied by `(r_t / r_ref)^2` so one prior weight
///    suits every range; the range image undoes it.
/// 5. **Batches**: the bins of a group (consecutive, one depth) are solved together as one
///    `[n, n, m]` cube through `PerTimeBin(F(d))`, whose lenslet kernels run along the
///    contiguous time axis. Each group starts cold: a bin's surfaces move across the image from
///    one bin to the next, so the previous group's image is a poor start (a warm start, tried,
///    was less accurate at the same iterations and was removed).
///
/// Then the range of each pixel is the sub-bin peak of its transient ([`range_image_of_bins`]), the
/// all-in-focus image its energy times `(r / r_ref)^2` (each bin was refocused at its own depth),
/// and the returns go through the reference camera to a point cloud.
///
/// # Errors
/// An invalid camera, a snapshot of another length or holding a value that is not finite, bad
/// parameters, no bin with signal, or a solver failure.
pub fn reconstruct_tof<T: RealScalar>(
    snapshot: &[f64],
    camera: &TofClipCamera,
    params: &TofReconstructionParams,
) -> Result<TofReconstruction<T>, ImagingError> {
    camera.validate()?;
    if snapshot.len() != camera.snapshot_len() {
        return Err(ImagingError::invalid(
            "snapshot",
            snapshot.len(),
            format!(
                "the camera records views x n x bins = {} x {} x {}",
                camera.views(),
                camera.n,
                camera.time.bins
            ),
        ));
    }
    if let Some(i) = snapshot.iter().position(|v| !v.is_finite()) {
        return Err(ImagingError::invalid(
            "snapshot",
            format!("value {} at index {i}", snapshot[i]),
            "must be finite",
        ));
    }
    if !(params.reference_range_m.is_finite() && params.reference_range_m > 0.0) {
        return Err(ImagingError::invalid(
            "reference_range_m",
            params.reference_range_m,
            "must be positive and finite",
        ));
    }
    if !(0.0..1.0).contains(&params.min_peak_fraction) {
        return Err(ImagingError::invalid(
            "min_peak_fraction",
            params.min_peak_fraction,
            "must be in [0, 1)",
        ));
    }
    let (n, bins) = (camera.n, camera.time.bins);
    let mut timings = TofTimings::default();

    let clock = Instant::now();
    let gate = gate_bins(snapshot, bins, &params.gate)?;
    if gate.bins.is_empty() {
        return Err(ImagingError::invalid(
            "snapshot",
            "no bin above the gate",
            "holds no signal to reconstruct",
        ));
    }
    let window = gate.window();
    let sweep = depth_sweep(camera, &gate.bins, params.max_shear_step_px)?;
    let gain_of = |t: usize| params.bin_gain(camera, t);
    timings.gate = clock.elapsed().as_secs_f64();

    let clock = Instant::now();
    let groups = bin_groups(&gate.bins, &sweep.index);
    // One lenslet table per depth (its build costs about as much as 20 applications), built in
    // parallel and shared by both stages.
    let models = sweep
        .depths
        .par_iter()
        .map(|&d| -> Result<SharedOperator<T>, ImagingError> {
            Ok(Arc::new(camera.refocus_model::<T>(d)?))
        })
        .collect::<Result<Vec<_>, _>>()?;
    // The adjoint of every group, and one least-squares scale over them all.
    let mut cubes = Vec::with_capacity(groups.len());
    let mut measurements = Vec::with_capacity(groups.len());
    let (mut num, mut den) = (0.0, 0.0);
    for g in &groups {
        let op = group_operator(&models[g.depth], g.bins.len())?;
        let y = group_measurements::<T>(snapshot, bins, &g.bins, &gain_of);
        let back = op.apply_adjoint_alloc(&y);
        let fwd = op.apply_alloc(&back);
        num += fwd
            .iter()
            .zip(&y)
            .map(|(a, b)| a.to_f64_lossy() * b.to_f64_lossy())
            .sum::<f64>();
        den += fwd.iter().map(|a| a.to_f64_lossy().powi(2)).sum::<f64>();
        cubes.push(back);
        measurements.push(y);
    }
    let scale = if den > 0.0 { num / den } else { 0.0 };
    for cube in &mut cubes {
        for v in cube.iter_mut() {
            *v = T::from_f64_lossy(v.to_f64_lossy() * scale);
        }
    }
    timings.adjoint = clock.elapsed().as_secs_f64();

    let mut iterations = 0;
    // What both regularised paths scale by: the adjoint's brightest voxel and one model's norm.
    let solved = (params.method != TofMethod::Adjoint).then(|| {
        let peak = cubes
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.to_f64_lossy()));
        (peak, norm_estimate(models[models.len() / 2].as_ref()))
    });
    if let (TofMethod::Iterative, Some((peak, norm))) = (params.method, solved) {
        let clock = Instant::now();
        let solve = ReconstructionParams {
            weight: params.solve.weight * peak,
            ..params.solve
        };
        if !(solve.weight.is_finite() && solve.weight > 0.0) {
            return Err(ImagingError::invalid(
                "weight",
                params.solve.weight,
                "must be positive and finite (and the adjoint estimate must not be all zero)",
            ));
        }
        for ((g, cube), y) in groups.iter().zip(cubes.iter_mut()).zip(&measurements) {
            let m = g.bins.len();
            let op = group_operator(&models[g.depth], m)?;
            let rec = Reconstructor::for_cube(op, [n, n, m], Some(norm))?;
            let r = rec.solve(y, &solve, None, &mut Monitor::new().objective_every(0))?;
            iterations += r.summary.iterations;
            *cube = r.image;
        }
        timings.solve = clock.elapsed().as_secs_f64();
    } else if let (TofMethod::Red, Some((peak, norm))) = (params.method, solved) {
        let clock = Instant::now();
        iterations = red_groups(
            camera,
            (&models, &groups),
            &mut cubes,
            &measurements,
            (peak, norm),
            &params.red,
        )?;
        timings.solve = clock.elapsed().as_secs_f64();
    }

    let clock = Instant::now();
    // The groups are consecutive runs of the gated bins, so their cubes interleave into the
    // cube of the gated bins, pixel by pixel.
    let kept = gate.bins.len();
    let gains: Vec<f64> = gate.bins.iter().map(|&t| gain_of(t)).collect();
    let mut cube = vec![T::zero(); n * n * kept];
    let mut offset = 0;
    for (g, group_cube) in groups.iter().zip(&cubes) {
        let m = g.bins.len();
        for (line, group_line) in cube.chunks_exact_mut(kept).zip(group_cube.chunks_exact(m)) {
            line[offset..offset + m].copy_from_slice(group_line);
        }
        offset += m;
    }
    // Peaks are found on the compensated cube, so that the threshold treats near and far
    // returns alike (the gain varies by 0.1 % across a 10 ps pulse at 1 m: it moves a centroid
    // by about 5 um); the energies are then converted back to the sensor's photons.
    let brightest = cube.iter().fold(0.0f64, |m, v| m.max(v.to_f64_lossy()));
    let mut range = range_image_of_bins(
        &cube,
        [n, n],
        &gate.bins,
        &RangeImageParams {
            dt_s: camera.time.dt_s,
            t0_s: camera.time.t0_s,
            min_peak: params.min_peak_fraction * brightest,
            interpolation: params.peak,
        },
    )?;
    let all_in_focus = range.energy.clone();
    for ((e, q), &r) in range
        .energy
        .iter_mut()
        .zip(range.reflectance.iter_mut())
        .zip(&range.range_m)
    {
        let gain = if params.time_gain && r > 0.0 {
            (r / params.reference_range_m).powi(2)
        } else {
            1.0
        };
        *e /= gain;
        *q = *e * r * r;
    }
    let points = range_image_to_points(
        &camera.reference_camera()?,
        &range.range_m,
        Some(&all_in_focus),
    )?;
    timings.range = clock.elapsed().as_secs_f64();
    Ok(TofReconstruction {
        gate,
        window,
        cube,
        gains,
        sweep,
        range,
        all_in_focus,
        points,
        iterations,
        timings,
    })
}

/// RED over every group, each warm-started from its scaled adjoint in `cubes`, given the
/// adjoint's brightest voxel and the norm bound of the models; returns the fixed-point iterations
/// over all groups.
fn red_groups<T: RealScalar>(
    camera: &TofClipCamera,
    (models, groups): (&[SharedOperator<T>], &[BinGroup]),
    cubes: &mut [Vec<T>],
    measurements: &[Vec<T>],
    (peak, norm): (f64, f64),
    red: &TofRedParams,
) -> Result<usize, ImagingError> {
    for (name, v) in [("red.lambda", red.lambda), ("red.sigma", red.sigma)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ImagingError::invalid(
                name,
                v,
                "must be positive and finite",
            ));
        }
    }
    if peak.is_nan() || peak <= 0.0 {
        return Err(ImagingError::invalid(
            "snapshot",
            "an adjoint estimate that is all zero",
            "holds no signal for RED",
        ));
    }
    let settings = clip_solvers::RedParams {
        lambda: red.lambda * norm * norm,
        sigma: red.sigma * peak,
        variant: clip_solvers::RedVariant::FixedPoint {
            inner: clip_solvers::CgParams {
                tol: 1e-6,
                max_iter: red.inner_iter,
            },
        },
        tol: 0.0,
        max_iter: red.max_iter,
    };
    let n = camera.n;
    let mut iterations = 0;
    for ((g, cube), y) in groups.iter().zip(cubes.iter_mut()).zip(measurements) {
        let m = g.bins.len();
        let op = group_operator(&models[g.depth], m)?;
        let denoiser = clip_priors::Bm3d::new([n, n, m])?;
        let info = clip_solvers::red(
            &op,
            y,
            &denoiser,
            cube,
            &settings,
            &mut Monitor::new().objective_every(0),
        )?;
        iterations += info.summary.iterations;
        // The scene is light: what the denoiser leaves below zero is not.
        for v in cube.iter_mut() {
            if v.to_f64_lossy() < 0.0 {
                *v = T::zero();
            }
        }
    }
    Ok(iterations)
}

/// The cube of a reconstruction over its whole window, `[n, n, window.len()]`, with the bins the
/// gate dropped as zeros (what a caller comparing with a dense truth needs).
pub fn expand_to_window<T: RealScalar>(rec: &TofReconstruction<T>) -> Vec<T> {
    let (kept, nw) = (rec.gate.bins.len(), rec.window.len());
    if kept == 0 {
        return Vec::new();
    }
    let mut out = vec![T::zero(); rec.cube.len() / kept * nw];
    for (line, full) in rec.cube.chunks_exact(kept).zip(out.chunks_exact_mut(nw)) {
        for (&v, &t) in line.iter().zip(&rec.gate.bins) {
            full[t - rec.window.start] = v;
        }
    }
    out
}

/// The snapshot summed over time, `[views, n]`: what the camera records without its streak
/// (a static CLIP measurement, no time axis).
///
/// # Errors
/// A snapshot of another length than the camera records.
pub fn time_integrated(snapshot: &[f64], camera: &TofClipCamera) -> Result<Vec<f64>, ImagingError> {
    if snapshot.len() != camera.snapshot_len() {
        return Err(ImagingError::invalid(
            "snapshot",
            snapshot.len(),
            format!("the camera records {} values", camera.snapshot_len()),
        ));
    }
    Ok(snapshot
        .chunks_exact(camera.time.bins)
        .map(|line| line.iter().sum())
        .collect())
}
