//! Refocus sweeps: reconstruct the refocused image `h(d)` of a CLIP camera at a list of depths,
//! warm-starting each solve from the previous depth, and fuse the stack into an all-in-focus
//! image and a depth map.

use std::time::Instant;

use clip_operators::RealScalar;
use clip_solvers::Monitor;

use crate::clip_camera::ClipCamera;
use crate::reconstruction::{ReconstructionParams, Reconstructor, WarmStart};
use crate::ImagingError;

/// The refocused images of a sweep, with what each solve took.
#[derive(Debug, Clone)]
pub struct FocalStack<T> {
    /// Depths, metres, in sweep order.
    pub depths: Vec<f64>,
    /// `h(d)` per depth, row-major.
    pub images: Vec<Vec<T>>,
    /// Iterations per depth.
    pub iterations: Vec<usize>,
    /// Seconds per depth.
    pub seconds: Vec<f64>,
}

impl<T: RealScalar> ClipCamera<T> {
    /// Reconstructs `h(d)` at every depth from the same measurements `f`. With `warm_start`,
    /// depth `i` starts from depth `i - 1`'s image (and dual): neighbouring depths have similar
    /// solutions, so the tolerance is met in fewer iterations. `progress(i)` is called after
    /// depth `i`. `||F(d)||` is estimated once, at the first depth (shears barely change it).
    ///
    /// # Errors
    /// No depths, a depth the geometry refuses, or a solver failure.
    pub fn focal_stack(
        &self,
        f: &[T],
        depths: &[f64],
        params: &ReconstructionParams,
        warm_start: bool,
        mut progress: impl FnMut(usize),
    ) -> Result<FocalStack<T>, ImagingError> {
        if depths.is_empty() {
            return Err(ImagingError::invalid(
                "depths",
                0,
                "the sweep needs at least one depth",
            ));
        }
        let mut stack = FocalStack {
            depths: depths.to_vec(),
            images: Vec::with_capacity(depths.len()),
            iterations: Vec::with_capacity(depths.len()),
            seconds: Vec::with_capacity(depths.len()),
        };
        let mut norm = None;
        let mut warm: Option<WarmStart<T>> = None;
        for (i, &d) in depths.iter().enumerate() {
            let t = Instant::now();
            let rec = Reconstructor::new(self.model(d)?, self.image, norm)?;
            norm = Some(rec.operator_norm());
            let start = if warm_start { warm.take() } else { None };
            let out = rec.solve(f, params, start, &mut Monitor::new().objective_every(0))?;
            stack.iterations.push(out.summary.iterations);
            stack.seconds.push(t.elapsed().as_secs_f64());
            stack.images.push(out.image.clone());
            warm = Some(out.into());
            progress(i);
        }
        Ok(stack)
    }
}

/// Sums a `[layers, rows, cols]` stack over its layers (the all-in-focus image of a layered
/// reconstruction) and gives, per pixel, the index of the layer holding the most of it (a
/// depth-index map).
///
/// # Errors
/// A stack whose length is not a multiple of `pixels`, or no pixels.
pub fn flatten_layers<T: RealScalar>(
    stack: &[T],
    pixels: usize,
) -> Result<(Vec<f64>, Vec<usize>), ImagingError> {
    if pixels == 0 || stack.is_empty() || !stack.len().is_multiple_of(pixels) {
        return Err(ImagingError::invalid(
            "layer stack",
            stack.len(),
            format!("must be a positive multiple of {pixels} pixels"),
        ));
    }
    let layers = stack.len() / pixels;
    let mut sum = vec![0.0; pixels];
    let mut index = vec![0; pixels];
    for p in 0..pixels {
        let mut best = f64::NEG_INFINITY;
        for l in 0..layers {
            let v = stack[l * pixels + p].to_f64_lossy();
            sum[p] += v;
            if v.abs() > best {
                best = v.abs();
                index[p] = l;
            }
        }
    }
    Ok((sum, index))
}

/// The focus measure of an object in a refocused image: the mean of `h(d)` over the object's
/// pixels `mask`,
///
/// ```text
/// m(d) = (1 / |S|) sum_{p in S} h_p(d)
/// ```
///
/// Refocused at its own depth, an object's light lands on its own pixels; at any other depth the
/// views' shears disagree about where it is, and the solution spreads its flux into ghosts along
/// the lenslets' line directions, outside `S`. So `m(d)` peaks at the object's depth. Measures of
/// texture (gradient energy, local variance) have nothing to measure on the texture-less objects
/// CLIP images and do not peak reliably there. `NaN` for an empty mask.
///
/// # Panics
/// Never; a mask shorter or longer than the image is read up to the shorter of the two.
pub fn support_mean<T: RealScalar>(image: &[T], mask: &[bool]) -> f64 {
    let (sum, count) = image
        .iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .fold((0.0, 0usize), |(s, c), (v, _)| {
            (s + v.to_f64_lossy(), c + 1)
        });
    sum / count as f64
}

impl<T: RealScalar> FocalStack<T> {
    /// [`support_mean`] of the object `mask` at every depth of the sweep (its focus curve).
    pub fn focus_curve(&self, mask: &[bool]) -> Vec<f64> {
        self.images.iter().map(|h| support_mean(h, mask)).collect()
    }
}

/// The index of the sweep depth nearest to `depth` in dioptres (`1/d`, the unit in which the
/// views' shears change linearly).
///
/// # Errors
/// An empty sweep or a depth that is not positive.
pub fn nearest_depth_index(sweep: &[f64], depth: f64) -> Result<usize, ImagingError> {
    if depth.is_nan() || depth <= 0.0 {
        return Err(ImagingError::invalid("depth", depth, "must be positive"));
    }
    (0..sweep.len())
        .min_by(|&a, &b| {
            (1.0 / sweep[a] - 1.0 / depth)
                .abs()
                .total_cmp(&(1.0 / sweep[b] - 1.0 / depth).abs())
        })
        .ok_or_else(|| ImagingError::invalid("sweep", 0, "has no depths"))
}

/// The fraction of the pixels of `mask` whose depth index in `index` lies within `tolerance`
/// sweep steps of `truth` (`tolerance = 0`: exactly right). `NaN` for an empty mask.
pub fn depth_map_accuracy(index: &[usize], mask: &[bool], truth: usize, tolerance: usize) -> f64 {
    let (hits, count) = index
        .iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .fold((0usize, 0usize), |(h, c), (&i, _)| {
            (h + usize::from(i.abs_diff(truth) <= tolerance), c + 1)
        });
    hits as f64 / count as f64
}
