//! Built-in scenes: [`LayeredScene`], fronto-parallel layers at known depths with occlusion, and
//! its light field as the views of a [`ViewGeometry`] see it.

use clip_operators::embodiments::{BilinearShear, ViewGeometry};
use clip_operators::LinearOperator;

use crate::ImagingError;

/// One fronto-parallel layer: radiance and opacity over the image, at a depth in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Radiance, row-major `[rows, cols]`.
    pub radiance: Vec<f64>,
    /// Opacity in `[0, 1]` (1: occludes everything behind it).
    pub alpha: Vec<f64>,
    /// Depth, metres.
    pub depth: f64,
}

/// Layers ordered far to near over a `[rows, cols]` image; nearer layers occlude farther ones
/// ("over" compositing of premultiplied radiance).
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredScene {
    shape: [usize; 2],
    layers: Vec<Layer>,
}

fn disc(r: f64, c: f64, cy: f64, cx: f64, radius: f64) -> f64 {
    // Anti-aliased edge one pixel wide.
    let d = ((r - cy).powi(2) + (c - cx).powi(2)).sqrt();
    (radius + 0.5 - d).clamp(0.0, 1.0)
}

fn rect(r: f64, c: f64, r0: f64, r1: f64, c0: f64, c1: f64) -> f64 {
    let inside = |v: f64, lo: f64, hi: f64| (v - lo + 0.5).min(hi - v + 0.5).clamp(0.0, 1.0);
    inside(r, r0, r1) * inside(c, c0, c1)
}

/// Depth (metres) and radiance of the objects of [`LayeredScene::three_objects`], far to near.
const THREE_OBJECTS: [(f64, f64); 3] = [(2.0, 0.8), (1.0, 0.6), (0.5, 0.95)];

impl LayeredScene {
    /// Layers over `shape`, far to near.
    ///
    /// # Errors
    /// No layers, an empty shape, a layer of the wrong size, opacity outside `[0, 1]`, a
    /// non-finite value or a depth that is not positive.
    pub fn new(shape: [usize; 2], layers: Vec<Layer>) -> Result<Self, ImagingError> {
        let n = shape[0] * shape[1];
        if n == 0 {
            return Err(ImagingError::invalid(
                "shape",
                format!("{shape:?}"),
                "has no pixels",
            ));
        }
        if layers.is_empty() {
            return Err(ImagingError::invalid(
                "layers",
                0,
                "needs at least one layer",
            ));
        }
        for l in &layers {
            if l.radiance.len() != n || l.alpha.len() != n {
                return Err(ImagingError::invalid(
                    "layer size",
                    l.radiance.len(),
                    format!("must be {n} for {shape:?}"),
                ));
            }
            if l.radiance.iter().any(|v| !v.is_finite())
                || l.alpha.iter().any(|a| !(0.0..=1.0).contains(a))
            {
                return Err(ImagingError::invalid(
                    "layer",
                    l.depth,
                    "radiance must be finite and opacity in [0, 1]",
                ));
            }
            if l.depth.is_nan() || l.depth <= 0.0 {
                return Err(ImagingError::invalid("depth", l.depth, "must be positive"));
            }
        }
        Ok(LayeredScene { shape, layers })
    }

    /// The demo scene on `n x n` (`n >= 16`): a textured background plane at 3 m (vertical bands and a
    /// triangle) behind two objects at 0.8 m (a bright disc and a bar), all inside the inscribed
    /// circle that the lenslets see. Piecewise constant with anti-aliased edges.
    ///
    /// # Errors
    /// `n < 16`.
    pub fn two_depths(n: usize) -> Result<Self, ImagingError> {
        if n < 16 {
            return Err(ImagingError::invalid(
                "n",
                n,
                "the demo scene needs n >= 16",
            ));
        }
        let s = n as f64 / 128.0;
        let mut bg = vec![0.0; n * n];
        let mut fg = vec![0.0; n * n];
        let mut alpha = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let (r, c) = (i as f64, j as f64);
                // Vertical bands: they move with the horizontal parallax of the views.
                let band = if ((c / (20.0 * s)).floor() as i64) % 2 == 0 {
                    0.25
                } else {
                    0.45
                };
                // A triangle with its apex up, lower left.
                let tri =
                    if r > 70.0 * s && r < 110.0 * s && (c - 40.0 * s).abs() < (r - 70.0 * s) * 0.6
                    {
                        0.35
                    } else {
                        0.0
                    };
                bg[i * n + j] = band + tri;
                let d = disc(r, c, 42.0 * s, 48.0 * s, 17.0 * s);
                let b = rect(r, c, 60.0 * s, 100.0 * s, 78.0 * s, 96.0 * s);
                let a = d.max(b);
                alpha[i * n + j] = a;
                fg[i * n + j] = if d >= b { 0.95 } else { 0.7 };
            }
        }
        LayeredScene::new(
            [n, n],
            vec![
                Layer {
                    radiance: bg,
                    alpha: vec![1.0; n * n],
                    depth: 3.0,
                },
                Layer {
                    radiance: fg,
                    alpha,
                    depth: 0.8,
                },
            ],
        )
    }

    /// The scene of `clip demo` on `n x n` (`n >= 16`): three texture-less objects of constant
    /// radiance on a black background, each at its own depth, all inside the inscribed circle
    /// that the lenslets see (anti-aliased edges):
    ///
    /// | object | depth | radiance | where |
    /// |---|---|---|---|
    /// | the letter T | 2 m | 0.8 | upper right |
    /// | a square | 1 m | 0.6 | lower right |
    /// | a disc | 0.5 m | 0.95 | left |
    ///
    /// The depths are 0.5, 1 and 2 dioptres, so with the demo camera the outermost views see the
    /// objects 4.7, 9.4 and 18.8 pixels apart at `n = 128` (the parallax scales with `n`). The
    /// objects do not overlap in the reference view; [`visible_masks`](Self::visible_masks) gives
    /// each one's pixels.
    ///
    /// # Errors
    /// `n < 16`.
    pub fn three_objects(n: usize) -> Result<Self, ImagingError> {
        if n < 16 {
            return Err(ImagingError::invalid(
                "n",
                n,
                "the demo scene needs n >= 16",
            ));
        }
        let s = n as f64 / 128.0;
        let object = |k: usize| -> Vec<f64> {
            (0..n * n)
                .map(|p| {
                    let (r, c) = ((p / n) as f64, (p % n) as f64);
                    match k {
                        // T: a bar and a stem.
                        0 => rect(r, c, 30.0 * s, 38.0 * s, 70.0 * s, 100.0 * s).max(rect(
                            r,
                            c,
                            38.0 * s,
                            70.0 * s,
                            81.0 * s,
                            89.0 * s,
                        )),
                        1 => rect(r, c, 78.0 * s, 102.0 * s, 68.0 * s, 92.0 * s),
                        _ => disc(r, c, 60.0 * s, 38.0 * s, 14.0 * s),
                    }
                })
                .collect()
        };
        let layers = THREE_OBJECTS
            .iter()
            .enumerate()
            .map(|(k, &(depth, radiance))| Layer {
                radiance: vec![radiance; n * n],
                alpha: object(k),
                depth,
            })
            .collect();
        LayeredScene::new([n, n], layers)
    }

    /// For every layer (far to near), the pixels where it is what the reference view sees: its
    /// opacity is above 1/2 and no nearer layer's is. For [`three_objects`](Self::three_objects),
    /// each object's pixels.
    pub fn visible_masks(&self) -> Vec<Vec<bool>> {
        let n = self.shape[0] * self.shape[1];
        (0..self.layers.len())
            .map(|k| {
                (0..n)
                    .map(|p| {
                        self.layers[k].alpha[p] > 0.5
                            && self.layers[k + 1..].iter().all(|l| l.alpha[p] <= 0.5)
                    })
                    .collect()
            })
            .collect()
    }

    /// A single plane at `depth` with the radiance of this scene's reference view (for problems
    /// whose ground truth is one refocused image).
    pub fn flattened(&self, depth: f64) -> Result<Self, ImagingError> {
        let n = self.shape[0] * self.shape[1];
        LayeredScene::new(
            self.shape,
            vec![Layer {
                radiance: self.reference_image(),
                alpha: vec![1.0; n],
                depth,
            }],
        )
    }

    /// Image shape `[rows, cols]`.
    pub fn shape(&self) -> [usize; 2] {
        self.shape
    }

    /// The layers, far to near.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// The image seen from the reference viewpoint (no parallax): the all-in-focus ground truth.
    pub fn reference_image(&self) -> Vec<f64> {
        self.composite(|l| (l.radiance.clone(), l.alpha.clone()))
    }

    /// Opacity of the nearest layer: 1 where the near objects are (for region metrics).
    pub fn nearest_alpha(&self) -> &[f64] {
        &self.layers[self.layers.len() - 1].alpha
    }

    fn composite(&self, mut layer: impl FnMut(&Layer) -> (Vec<f64>, Vec<f64>)) -> Vec<f64> {
        let n = self.shape[0] * self.shape[1];
        let mut out = vec![0.0; n];
        for l in &self.layers {
            let (rad, a) = layer(l);
            for ((o, &v), &al) in out.iter_mut().zip(&rad).zip(&a) {
                *o = al * v + (1.0 - al) * *o;
            }
        }
        out
    }

    /// The sub-aperture image of every view of `geometry` (`[l, rows, cols]` stacked): each layer
    /// moved by its own shear `delta_k(depth)` (bilinear), then composited far to near.
    ///
    /// # Errors
    /// A shear parameter the geometry refuses.
    pub fn light_field(&self, geometry: &ViewGeometry) -> Result<Vec<f64>, ImagingError> {
        let n = self.shape[0] * self.shape[1];
        let mut out = Vec::with_capacity(geometry.views() * n);
        for k in 0..geometry.views() {
            let mut err = None;
            let view = self.composite(|l| {
                let shifted = geometry
                    .shear(k, l.depth)
                    .and_then(|d| BilinearShear::<f64>::new(self.shape, d));
                match shifted {
                    Ok(op) => {
                        // Premultiplied radiance and opacity move together.
                        let pre: Vec<f64> = l
                            .radiance
                            .iter()
                            .zip(&l.alpha)
                            .map(|(v, a)| v * a)
                            .collect();
                        let moved = op.apply_alloc(&pre);
                        let a = op.apply_alloc(&l.alpha);
                        let rad = moved
                            .iter()
                            .zip(&a)
                            .map(|(&m, &al)| if al > 1e-12 { m / al } else { 0.0 })
                            .collect();
                        (rad, a.iter().map(|v| v.clamp(0.0, 1.0)).collect())
                    }
                    Err(e) => {
                        err = Some(e);
                        (vec![0.0; n], vec![0.0; n])
                    }
                }
            });
            if let Some(e) = err {
                return Err(e.into());
            }
            out.extend(view);
        }
        Ok(out)
    }
}
