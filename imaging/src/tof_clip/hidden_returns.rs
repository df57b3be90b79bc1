//! [`hidden_returns`]: the surfaces behind each pixel's first return, which the reference view
//! cannot see and the occlusion model's layers recover from the other views.

use super::{LightFieldParams, LightFieldReconstruction, TofClipCamera};
use crate::cameras::range_image_to_points;
use crate::point_cloud::PointCloud;
use crate::ImagingError;

/// The nearest return behind each pixel's first return.
#[derive(Debug, Clone)]
pub struct HiddenReturns {
    /// Its range along the pixel's ray, metres (0: none), `[n, n]`.
    pub range_m: Vec<f64>,
    /// Its energy (the layers' units: time-gain compensated photons), `[n, n]`.
    pub energy: Vec<f64>,
    /// Those returns as points in the reference camera's frame, with their energy as
    /// reflectance.
    pub points: PointCloud,
}

impl HiddenReturns {
    /// `first` (points with reflectance, as [`reconstruct_tof`](super::reconstruct_tof) makes
    /// them) followed by these points.
    ///
    /// # Errors
    /// A cloud without reflectance beside these, which have it.
    pub fn merged_with(&self, first: &PointCloud) -> Result<PointCloud, ImagingError> {
        let mut points = first.points().to_vec();
        points.extend_from_slice(self.points.points());
        let cloud = PointCloud::new(points)?;
        match (first.reflectance(), self.points.reflectance()) {
            (Some(a), Some(b)) => cloud.with_reflectance([a, b].concat()),
            (None, None) => Ok(cloud),
            (Some(a), None) if self.points.is_empty() => cloud.with_reflectance(a.to_vec()),
            (None, Some(b)) if first.is_empty() => cloud.with_reflectance(b.to_vec()),
            _ => Err(ImagingError::invalid(
                "point cloud",
                "one with and one without reflectance",
                "cannot be merged",
            )),
        }
    }
}

/// The returns the layers of `lf` hold behind each pixel's first return: a layer voxel `(p, t)`
/// is hidden when the first pass's range `r_p` is nearer than the bin's range `r_t` by more than
/// the occlusion margin (the reference view sees the nearer surface there); the hidden return of
/// `p` is the brightest hidden voxel, if it exceeds the first pass's `min_peak_fraction` of the
/// brightest layer voxel, placed at the centroid of the hidden voxels within 3 bins of it.
///
/// # Errors
/// A reconstruction of another camera, or an invalid camera.
pub fn hidden_returns(
    lf: &LightFieldReconstruction,
    camera: &TofClipCamera,
    params: &LightFieldParams,
) -> Result<HiddenReturns, ImagingError> {
    let fp = &lf.first_pass;
    let (n, kept) = (camera.n, fp.gate.bins.len());
    if lf.layers.len() != n * n * kept || fp.range.range_m.len() != n * n {
        return Err(ImagingError::invalid(
            "light field",
            lf.layers.len(),
            format!("must hold [n, n, bins] = [{n}, {n}, {kept}] layers of this camera"),
        ));
    }
    let ranges: Vec<f64> = fp
        .gate
        .bins
        .iter()
        .map(|&t| camera.time.range_of_bin(t))
        .collect();
    let brightest = lf.layers.iter().fold(0.0f64, |m, &v| m.max(v));
    let floor = params.first_pass.min_peak_fraction * brightest;
    let mut range_m = vec![0.0; n * n];
    let mut energy = vec![0.0; n * n];
    for (p, line) in lf.layers.chunks_exact(kept).enumerate() {
        let first = fp.range.range_m[p];
        if first <= 0.0 {
            continue;
        }
        let hidden = |j: usize| ranges[j] > first + params.occlusion_margin_m;
        let peak = (0..kept)
            .filter(|&j| hidden(j))
            .max_by(|&a, &b| line[a].total_cmp(&line[b]));
        let Some(peak) = peak.filter(|&j| line[j] > floor && line[j] > 0.0) else {
            continue;
        };
        let around = peak.saturating_sub(3)..(peak + 4).min(kept);
        let (mut sum, mut weighted) = (0.0, 0.0);
        for j in around.filter(|&j| hidden(j)) {
            let w = line[j].max(0.0);
            sum += w;
            weighted += w * ranges[j];
        }
        if sum > 0.0 {
            range_m[p] = weighted / sum;
            energy[p] = sum;
        }
    }
    let points = range_image_to_points(&camera.reference_camera()?, &range_m, Some(&energy))?;
    Ok(HiddenReturns {
        range_m,
        energy,
        points,
    })
}
