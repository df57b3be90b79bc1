//! [`reconstruct_light_field`]: the ToF-CLIP light field (every view's transient image) from one
//! snapshot, with the occlusions that a first pass reveals, and [`light_field_relative_error`],
//! its error against the views' true transient images.

use std::sync::Arc;

use clip_operators::algebra::{Compose, Diagonal, Stack};
use clip_operators::embodiments::{
    shear, FieldOfView, LensletArray, PerTimeBin, Projector, ShearKind, ViewGeometry,
};
use clip_operators::{LinearOperator, SharedOperator};
use clip_solvers::Monitor;

use super::reconstruct::{bin_groups, group_measurements, BinGroup};
use super::{reconstruct_tof, TofClipCamera, TofReconstruction, TofReconstructionParams};
use crate::memory_budget::{bytes_of, checked_product, memory_shortfall};
use crate::reconstruction::{
    PriorKind, ReconstructionParams, Reconstructor, SolverKind, WarmStart,
};
use crate::ImagingError;

/// How the light field is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightFieldModel {
    /// Each bin is one image `h_t` of the reference view and view `k` sees `B_k(d_t) h_t`: what
    /// [`reconstruct_tof`] recovers. A view cannot see what the reference does not.
    Refocused,
    /// Each bin is one layer `h_t` of the surfaces at its range, in the reference frame, holding
    /// also what only some views see; view `k` sees `B_k(d_t) (V_k(t) h_t)`, where the visibility
    /// `V_k(t)` is 0 where a nearer surface (from the first pass's range image) hides the layer
    /// from view `k`. The layers are solved again under that model.
    Occlusion,
}

clip_operators::named_variants!(LightFieldModel, "light-field model", {
    Occlusion => "occlusion", "per-view visibility from the first pass, layers solved again",
    Refocused => "refocused", "one refocused image per bin, sheared to every view",
});

/// Settings of [`reconstruct_light_field`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightFieldParams {
    /// The first pass ([`reconstruct_tof`]), whose range image gives the occluders.
    pub first_pass: TofReconstructionParams,
    /// The model.
    pub model: LightFieldModel,
    /// A surface hides a layer from a view only when it is nearer by more than this, metres (a
    /// surface must not hide itself across the bins of its own pulse, and the mixed or noisy
    /// pixels of the first pass's range image, which lie between surfaces, must not hide the
    /// surface behind them).
    pub occlusion_margin_m: f64,
    /// The second solve of [`LightFieldModel::Occlusion`], warm-started from the first pass; its
    /// `weight` is relative to the first pass's brightest voxel.
    pub solve: ReconstructionParams,
}

impl Default for LightFieldParams {
    /// A first pass longer than [`reconstruct_tof`]'s default (PDHG, non-negative TV at 1.0 of
    /// the adjoint's peak, 300 iterations, tolerance 1e-4: the light field needs the images
    /// themselves, the range only their peaks), the occlusion model with a 10 cm margin, and a
    /// second solve with the same prior at 1.0 of the first pass's peak for 300 iterations.
    fn default() -> Self {
        let solve = ReconstructionParams {
            solver: SolverKind::Pdhg,
            prior: PriorKind::TvNonNegative,
            weight: 1.0,
            max_iter: 300,
            tol: 1e-4,
        };
        LightFieldParams {
            first_pass: TofReconstructionParams {
                solve,
                ..TofReconstructionParams::default()
            },
            model: LightFieldModel::Occlusion,
            occlusion_margin_m: 0.1,
            solve,
        }
    }
}

/// A reconstructed light field.
#[derive(Debug, Clone)]
pub struct LightFieldReconstruction {
    /// The first pass.
    pub first_pass: TofReconstruction<f64>,
    /// Each gated bin's layer in the reference frame, `[n, n, kept]` (time innermost, gain
    /// compensated as the first pass's cube): the first pass's cube under
    /// [`LightFieldModel::Refocused`].
    pub layers: Vec<f64>,
    /// The light field over the gated bins, `[views, n, n, kept]` (time innermost, photons).
    pub light_field: Vec<f64>,
    /// Measurements per bin against light-field samples per bin: `l n^2 / (l n) = n`.
    pub compression: f64,
    /// Iterations of the second solve over all groups (0 under the refocused model).
    pub iterations: usize,
}

/// Reconstructs the light field of a ToF-CLIP snapshot: a first pass ([`reconstruct_tof`]), then,
/// under [`LightFieldModel::Occlusion`], each group of bins (one depth `d`) solved again under
///
/// ```text
/// y[k, ., t] = A_k B_k(d) (V_k h_t),   V_k(x) = prod_{j : d_j < d - margin} (1 - B(s_k(d_j) - s_k(d)) O_j)(x)
/// ```
///
/// where `O_j` is 1 on the reference pixels whose first-pass range lies at sweep depth `d_j`, and
/// `s_k(d)` is view `k`'s shear: a point `x` of the layer is seen by view `k` at `x + s_k(d)`,
/// where the occluder point `x + s_k(d) - s_k(d_j)` of depth `d_j` would also land. The light
/// field is then `L_k(t) = B_k(d) (V_k h_t)`, gain undone.
///
/// # Errors
/// As [`reconstruct_tof`], a margin that is negative or not finite, a light field larger than the
/// memory available, or a solver failure.
pub fn reconstruct_light_field(
    snapshot: &[f64],
    camera: &TofClipCamera,
    params: &LightFieldParams,
) -> Result<LightFieldReconstruction, ImagingError> {
    if !(params.occlusion_margin_m.is_finite() && params.occlusion_margin_m >= 0.0) {
        return Err(ImagingError::invalid(
            "occlusion_margin_m",
            params.occlusion_margin_m,
            "must be non-negative and finite",
        ));
    }
    let first_pass = reconstruct_tof::<f64>(snapshot, camera, &params.first_pass)?;
    let (n, views) = (camera.n, camera.views());
    let kept = first_pass.gate.bins.len();
    // The light field and the layers, in f64.
    let need = bytes_of(
        checked_product(&[views as u64 + 1, (n * n) as u64, kept as u64]),
        8,
    );
    if let Some(why) = memory_shortfall(need) {
        return Err(ImagingError::invalid(
            "light field",
            format!("{views} views x {n} x {n} pixels x {kept} bins"),
            why,
        ));
    }
    if params.model == LightFieldModel::Refocused {
        return Ok(LightFieldReconstruction {
            light_field: refocused_light_field(&first_pass, camera)?,
            layers: first_pass.cube.clone(),
            first_pass,
            compression: camera.compression().1,
            iterations: 0,
        });
    }
    let geometry = camera.view_geometry()?;
    let groups = bin_groups(&first_pass.gate.bins, &first_pass.sweep.index);
    let depths = &first_pass.sweep.depths;
    let occupancy = occupancy_by_depth(&first_pass.range.range_m, depths);
    let mut layers = first_pass.cube.clone();
    let mut iterations = 0;
    let mut offset = 0;
    let peak = first_pass.cube.iter().fold(0.0f64, |m, &v| m.max(v));
    let gain_of = |t: usize| params.first_pass.bin_gain(camera, t);
    let mut light_field = vec![0.0; views * n * n * kept];
    for g in &groups {
        let m = g.bins.len();
        let d = depths[g.depth];
        let visibility = (0..views)
            .map(|k| {
                visibility(
                    &geometry,
                    k,
                    d,
                    depths,
                    &occupancy,
                    n,
                    params.occlusion_margin_m,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut cube: Vec<f64> = layers
            .chunks_exact(kept)
            .flat_map(|l| l[offset..offset + m].iter().copied())
            .collect();
        if visibility.iter().any(Option::is_some) {
            let op = masked_model(camera, &geometry, d, &visibility, m)?;
            let y = group_measurements::<f64>(snapshot, camera.time.bins, &g.bins, &gain_of);
            let rec = Reconstructor::for_cube(op, [n, n, m], None)?;
            let solve = ReconstructionParams {
                weight: params.solve.weight * peak,
                ..params.solve
            };
            let warm = WarmStart {
                image: cube,
                dual: None,
            };
            let r = rec.solve(
                &y,
                &solve,
                Some(warm),
                &mut Monitor::new().objective_every(0),
            )?;
            iterations += r.summary.iterations;
            cube = r.image;
            for (line, group_line) in layers.chunks_exact_mut(kept).zip(cube.chunks_exact(m)) {
                line[offset..offset + m].copy_from_slice(group_line);
            }
        }
        write_group_light_field(
            &mut light_field,
            &cube,
            g,
            offset,
            kept,
            &first_pass.gains[offset..offset + m],
            &geometry,
            d,
            &visibility,
            n,
        )?;
        offset += m;
    }
    Ok(LightFieldReconstruction {
        first_pass,
        layers,
        light_field,
        compression: camera.compression().1,
        iterations,
    })
}

/// The light field a reconstruction implies under [`LightFieldModel::Refocused`]: each gated
/// bin's image sheared to every view at its group's depth, gain undone,
/// `[views, n, n, kept]`.
///
/// # Errors
/// An invalid camera, or a reconstruction of another camera.
pub fn refocused_light_field(
    rec: &TofReconstruction<f64>,
    camera: &TofClipCamera,
) -> Result<Vec<f64>, ImagingError> {
    let geometry = camera.view_geometry()?;
    let (n, views, kept) = (camera.n, camera.views(), rec.gate.bins.len());
    if rec.cube.len() != n * n * kept || rec.gains.len() != kept {
        return Err(ImagingError::invalid(
            "reconstruction",
            rec.cube.len(),
            format!("must hold [n, n, bins] = [{n}, {n}, {kept}] values of this camera"),
        ));
    }
    let mut light_field = vec![0.0; views * n * n * kept];
    let mut offset = 0;
    for g in bin_groups(&rec.gate.bins, &rec.sweep.index) {
        let m = g.bins.len();
        let cube: Vec<f64> = rec
            .cube
            .chunks_exact(kept)
            .flat_map(|l| l[offset..offset + m].iter().copied())
            .collect();
        write_group_light_field(
            &mut light_field,
            &cube,
            &g,
            offset,
            kept,
            &rec.gains[offset..offset + m],
            &geometry,
            rec.sweep.depths[g.depth],
            &vec![None; views],
            n,
        )?;
        offset += m;
    }
    Ok(light_field)
}

/// For each sweep depth, 1 on the reference pixels whose range (0: no return) is nearest to it
/// in dioptres.
fn occupancy_by_depth(range_m: &[f64], depths: &[f64]) -> Vec<Vec<f64>> {
    let mut occupancy = vec![vec![0.0; range_m.len()]; depths.len()];
    for (p, &r) in range_m.iter().enumerate() {
        if r.is_nan() || r <= 0.0 {
            continue;
        }
        let nearest = depths
            .iter()
            .enumerate()
            .min_by(|a, b| {
                let da = (1.0 / a.1 - 1.0 / r).abs();
                let db = (1.0 / b.1 - 1.0 / r).abs();
                da.total_cmp(&db)
            })
            .map(|(j, _)| j);
        if let Some(j) = nearest {
            occupancy[j][p] = 1.0;
        }
    }
    occupancy
}

/// View `k`'s visibility of the layer at depth `d`, in the reference frame (`None`: all visible).
fn visibility(
    geometry: &ViewGeometry,
    k: usize,
    d: f64,
    depths: &[f64],
    occupancy: &[Vec<f64>],
    n: usize,
    margin: f64,
) -> Result<Option<Vec<f64>>, ImagingError> {
    let here = geometry.shear(k, d)?;
    let mut visible: Option<Vec<f64>> = None;
    for (&dj, o) in depths.iter().zip(occupancy) {
        if dj >= d - margin || o.iter().all(|&v| v == 0.0) {
            continue;
        }
        let there = geometry.shear(k, dj)?;
        let moved = shear::<f64>(
            [n, n],
            [there[0] - here[0], there[1] - here[1]],
            ShearKind::Bilinear,
        )?
        .apply_alloc(o);
        let v = visible.get_or_insert_with(|| vec![1.0; n * n]);
        for (v, c) in v.iter_mut().zip(&moved) {
            *v *= 1.0 - c.clamp(0.0, 1.0);
        }
    }
    Ok(visible)
}

/// `PerTimeBin([A_1 B_1(d) V_1; ..; A_l B_l(d) V_l], m)`: the group's model with each view's
/// visibility, the shear moved onto the detector as in [`TofClipCamera::refocus_model`].
fn masked_model(
    camera: &TofClipCamera,
    geometry: &ViewGeometry,
    d: f64,
    visibility: &[Option<Vec<f64>>],
    m: usize,
) -> Result<SharedOperator<f64>, ImagingError> {
    let n = camera.n;
    let parts = camera
        .thetas_deg
        .iter()
        .zip(visibility)
        .enumerate()
        .map(
            |(k, (&theta, v))| -> Result<SharedOperator<f64>, ImagingError> {
                let lenslet: SharedOperator<f64> = Arc::new(LensletArray::with_view_shifts(
                    [n, n],
                    &[theta],
                    n,
                    FieldOfView::InscribedCircle,
                    Projector::Footprint,
                    &[geometry.shear(k, d)?],
                )?);
                Ok(match v {
                    None => lenslet,
                    Some(v) => Arc::new(Compose::new(
                        lenslet,
                        Arc::new(Diagonal::new(v.clone(), [n, n])?),
                    )?),
                })
            },
        )
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Arc::new(PerTimeBin::new(
        Arc::new(Stack::vertical(parts)?),
        m,
    )?))
}

/// Writes `L_k(t) = B_k(d) (V_k h_t) / gain_t` of a group's bins into the light field.
#[allow(clippy::too_many_arguments)]
fn write_group_light_field(
    light_field: &mut [f64],
    cube: &[f64],
    group: &BinGroup,
    offset: usize,
    kept: usize,
    gains: &[f64],
    geometry: &ViewGeometry,
    d: f64,
    visibility: &[Option<Vec<f64>>],
    n: usize,
) -> Result<(), ImagingError> {
    let m = group.bins.len();
    for (k, v) in visibility.iter().enumerate() {
        let op = shear::<f64>([n, n], geometry.shear(k, d)?, ShearKind::Bilinear)?;
        for (i, gain) in gains.iter().enumerate() {
            let mut h: Vec<f64> = cube.chunks_exact(m).map(|l| l[i] / gain).collect();
            if let Some(v) = v {
                h.iter_mut().zip(v).for_each(|(h, v)| *h *= v);
            }
            let seen = op.apply_alloc(&h);
            for (q, s) in seen.iter().enumerate() {
                light_field[(k * n * n + q) * kept + offset + i] = *s;
            }
        }
    }
    Ok(())
}

/// `||L - L_true|| / ||L_true||` over the views, the pixels inside the lenslets' inscribed circle
/// and the gated bins: `light_field` is `[views, n, n, bins.len()]` and `truth` the views' true
/// transient images `[views, n, n, window]` over `window_start..window_start + window`
/// ([`simulate_view_transients`](super::simulate_view_transients)).
///
/// # Errors
/// Lengths that do not fit, a bin outside the window, or a truth without energy there.
pub fn light_field_relative_error(
    camera: &TofClipCamera,
    bins: &[usize],
    light_field: &[f64],
    window_start: usize,
    truth: &[f64],
) -> Result<f64, ImagingError> {
    let (n, views, kept) = (camera.n, camera.views(), bins.len());
    let pixels = views * n * n;
    if light_field.len() != pixels * kept || pixels == 0 || !truth.len().is_multiple_of(pixels) {
        return Err(ImagingError::invalid(
            "light field",
            format!("{} and {} values", light_field.len(), truth.len()),
            format!("must be [views, n, n, bins] = [{views}, {n}, {n}, {kept}] and [{views}, {n}, {n}, window]"),
        ));
    }
    let window = truth.len() / pixels;
    if let Some(&t) = bins
        .iter()
        .find(|&&t| t < window_start || t >= window_start + window)
    {
        return Err(ImagingError::invalid(
            "bins",
            t,
            format!(
                "must lie in the truth's window {window_start}..{}",
                window_start + window
            ),
        ));
    }
    let centre = (n as f64 - 1.0) / 2.0;
    let radius2 = (n as f64 / 2.0).powi(2);
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..views {
        for q in 0..n * n {
            let (i, j) = ((q / n) as f64, (q % n) as f64);
            if (i - centre).powi(2) + (j - centre).powi(2) > radius2 {
                continue;
            }
            let p = k * n * n + q;
            for (b, &t) in bins.iter().enumerate() {
                let truth = truth[p * window + t - window_start];
                num += (light_field[p * kept + b] - truth).powi(2);
                den += truth * truth;
            }
        }
    }
    if den.is_nan() || den <= 0.0 {
        return Err(ImagingError::invalid(
            "truth",
            "no energy in the gated bins",
            "cannot normalise the error",
        ));
    }
    Ok((num / den).sqrt())
}
