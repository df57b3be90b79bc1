//! Refocus sweeps: reconstruct the refocused image `h(d)` of a CLIP camera at a list of depths,
//! warm-starting each solve from the previous depth, and fuse the stack into an all-in-focus
//! image and a depth map.

use std::time::Instant;

use operators::RealScalar;
use solvers::Monitor;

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
    if pixels == 0 || stack.is_empty() || stack.len() % pixels != 0 {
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
