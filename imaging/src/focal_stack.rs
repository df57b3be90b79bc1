//! Refocus sweeps: reconstruct the refocused image `h(d)` of a CLIP camera at a list of depths,
//! warm-starting each solve from the previous depth, or render it from a layered reconstruction
//! of the light field (the synthetic-aperture photograph); fuse a layer stack into an
//! all-in-focus image and a depth map; measure focus.

use std::time::Instant;

use clip_operators::embodiments::BilinearShear;
use clip_operators::{LinearOperator, RealScalar};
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

impl<T: RealScalar> ClipCamera<T> {
    /// The refocused photographs at `depths` of the light field of a layered scene: `layers` is
    /// a `[layers, rows, cols]` stack of images at `layer_depths` (the solution of
    /// [`layered_model`](Self::layered_model)), whose view `k` is `P_k = sum_j B_k(d_j) h_j`.
    /// Refocusing at `d` undoes each view's shear at `d` and averages the views (shift and add,
    /// the synthetic-aperture photograph of the camera's row of views):
    ///
    /// ```text
    /// h(d) = (1 / l) sum_k sum_j S(delta_k(d_j) - delta_k(d)) h_j
    /// ```
    ///
    /// with `S(v)` the bilinear shift by `v` pixels and `delta_k` the view's shear
    /// ([`ViewGeometry::shear`](clip_operators::embodiments::ViewGeometry::shear)). A layer at `d`
    /// comes out sharp; a layer elsewhere is the average of `l` copies spread along the baseline
    /// by `delta_k(d_j) - delta_k(d)`, the camera's depth-of-field blur. Averages of non-negative
    /// layers stay non-negative. Nothing is solved: `iterations` are 0.
    ///
    /// # Errors
    /// No depths, a stack whose length is not `layer_depths.len()` images, or a depth the
    /// geometry refuses.
    pub fn refocus_layers(
        &self,
        layers: &[T],
        layer_depths: &[f64],
        depths: &[f64],
    ) -> Result<FocalStack<T>, ImagingError> {
        let pixels = self.image[0] * self.image[1];
        if depths.is_empty() || layer_depths.is_empty() {
            return Err(ImagingError::invalid(
                "depths",
                0,
                "refocusing needs at least one layer and one depth",
            ));
        }
        if layers.len() != layer_depths.len() * pixels {
            return Err(ImagingError::invalid(
                "layer stack",
                layers.len(),
                format!("must hold {} layers of {pixels} pixels", layer_depths.len()),
            ));
        }
        let views = self.geometry.views();
        let weight = 1.0 / views as f64;
        let mut stack = FocalStack {
            depths: depths.to_vec(),
            images: Vec::with_capacity(depths.len()),
            iterations: vec![0; depths.len()],
            seconds: Vec::with_capacity(depths.len()),
        };
        let mut shifted = vec![T::zero(); pixels];
        for &d in depths {
            let t = Instant::now();
            let mut sum = vec![0.0f64; pixels];
            for (layer, &dj) in layers.chunks_exact(pixels).zip(layer_depths) {
                for k in 0..views {
                    let (a, b) = (self.geometry.shear(k, dj)?, self.geometry.shear(k, d)?);
                    let shift = BilinearShear::<T>::new(self.image, [a[0] - b[0], a[1] - b[1]])?;
                    let mut scratch = vec![T::zero(); shift.scratch_len()];
                    shift.apply(&mut shifted, layer, &mut scratch);
                    for (s, v) in sum.iter_mut().zip(&shifted) {
                        *s += weight * v.to_f64_lossy();
                    }
                }
            }
            stack
                .images
                .push(sum.into_iter().map(T::from_f64_lossy).collect());
            stack.seconds.push(t.elapsed().as_secs_f64());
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
/// views disagree about where it is, and its flux spreads outside `S` (into blur, or into ghosts
/// along the lenslets' line directions in a per-depth solve). It rewards flux that a wrong depth
/// leaves on the object, so its peaks are shallow; [`gradient_energy`], which measures the
/// object's edges, peaks more sharply on a focal stack rendered from layers. `NaN` for an empty
/// mask.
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
    /// [`support_mean`] of the object `mask` at every depth of the sweep.
    pub fn support_mean_curve(&self, mask: &[bool]) -> Vec<f64> {
        self.images.iter().map(|h| support_mean(h, mask)).collect()
    }

    /// [`gradient_energy`] in `window` at every depth of the sweep (a focus curve).
    ///
    /// # Errors
    /// A window or images of another size than `image`.
    pub fn gradient_energy_curve(
        &self,
        image: [usize; 2],
        window: &[bool],
    ) -> Result<Vec<f64>, ImagingError> {
        self.images
            .iter()
            .map(|h| gradient_energy(h, image, window))
            .collect()
    }
}

/// The gradient-energy focus measure of an image `h` (`[rows, cols]` row-major) in the window
/// `window` (a mask of the same size, typically an object's bounding box grown by a margin):
///
/// ```text
/// g = sum_{p in W} (h_{r, c+1} - h_{r, c})^2 + (h_{r+1, c} - h_{r, c})^2
/// ```
///
/// (forward differences, the last row and column contributing only what lies inside the image).
/// A sharp object has steep edges; blurred over its neighbours, the same flux changes slowly and
/// `g` falls: a 7-copy blur of an edge of height 1 spreads it over 7 steps of 1/7, `g` / 7.
/// Unlike the support mean it does not reward flux that a wrong depth leaves on the object.
/// `0` for an empty window.
///
/// # Errors
/// An image or window whose length is not `rows x cols`.
pub fn gradient_energy<T: RealScalar>(
    h: &[T],
    image: [usize; 2],
    window: &[bool],
) -> Result<f64, ImagingError> {
    let [rows, cols] = image;
    if h.len() != rows * cols || window.len() != h.len() {
        return Err(ImagingError::invalid(
            "image or window",
            format!("{} and {}", h.len(), window.len()),
            format!("must both have {rows} x {cols} pixels"),
        ));
    }
    let at = |r: usize, c: usize| h[r * cols + c].to_f64_lossy();
    let mut g = 0.0;
    for (p, _) in window.iter().enumerate().filter(|(_, &w)| w) {
        let (r, c) = (p / cols, p % cols);
        if c + 1 < cols {
            g += (at(r, c + 1) - at(r, c)).powi(2);
        }
        if r + 1 < rows {
            g += (at(r + 1, c) - at(r, c)).powi(2);
        }
    }
    Ok(g)
}

/// The bounding box of `mask` on a `[rows, cols]` image grown by `margin` pixels on every side
/// (clipped to the image), as a mask; all `false` for an empty mask.
pub fn grown_bounding_box(mask: &[bool], image: [usize; 2], margin: usize) -> Vec<bool> {
    let [rows, cols] = image;
    let (mut r0, mut r1, mut c0, mut c1) = (usize::MAX, 0, usize::MAX, 0);
    for (p, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
        let (r, c) = (p / cols.max(1), p % cols.max(1));
        r0 = r0.min(r);
        r1 = r1.max(r);
        c0 = c0.min(c);
        c1 = c1.max(c);
    }
    if r0 == usize::MAX {
        return vec![false; mask.len()];
    }
    let (r0, c0) = (r0.saturating_sub(margin), c0.saturating_sub(margin));
    let (r1, c1) = ((r1 + margin).min(rows - 1), (c1 + margin).min(cols - 1));
    (0..rows * cols)
        .map(|p| (r0..=r1).contains(&(p / cols)) && (c0..=c1).contains(&(p % cols)))
        .collect()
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
