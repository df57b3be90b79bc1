//! Built-in hidden scenes with their ground truth: a letter, two patches at different depths,
//! and points, voxelised onto a [`VolumeGrid`].
//!
//! Images of the volume (maximum-intensity projections) are row-major with `y` down the rows, so
//! shapes are defined in image coordinates: `u` to the right (`+x`), `w` down (`+y`).

use super::{NlosError, NlosVolume, VolumeGrid};

/// A flat shape in its own plane: a set of strokes (line segments) of a given half-thickness,
/// or a filled rectangle, in units of the shape's height.
#[derive(Debug, Clone, PartialEq)]
enum Outline {
    Strokes(Vec<[[f64; 2]; 2]>, f64),
    Rectangle(f64, f64),
}

/// A planar object of the hidden scene.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarObject {
    outline: Outline,
    /// The object's centre, `[x, y, z]` metres.
    pub centre: [f64; 3],
    /// Its height (along `y`), metres.
    pub height: f64,
    /// Its rotation about the `y` axis, degrees (0: facing the wall).
    pub tilt_deg: f64,
    /// Its albedo.
    pub albedo: f64,
}

/// The letters that [`PlanarObject::letter`] draws.
const GLYPHS: &[(char, &[[[f64; 2]; 2]])] = &[
    (
        'N',
        &[
            [[-0.35, 0.5], [-0.35, -0.5]],
            [[-0.35, -0.5], [0.35, 0.5]],
            [[0.35, 0.5], [0.35, -0.5]],
        ],
    ),
    (
        'S',
        &[
            [[0.35, -0.5], [-0.35, -0.5]],
            [[-0.35, -0.5], [-0.35, 0.0]],
            [[-0.35, 0.0], [0.35, 0.0]],
            [[0.35, 0.0], [0.35, 0.5]],
            [[0.35, 0.5], [-0.35, 0.5]],
        ],
    ),
    (
        'U',
        &[
            [[-0.35, -0.5], [-0.35, 0.5]],
            [[-0.35, 0.5], [0.35, 0.5]],
            [[0.35, 0.5], [0.35, -0.5]],
        ],
    ),
    (
        'T',
        &[[[-0.4, -0.5], [0.4, -0.5]], [[0.0, -0.5], [0.0, 0.5]]],
    ),
];

impl PlanarObject {
    /// The letter `glyph` (`N`, `S`, `U` or `T`, block capitals of strokes 0.08 of the height
    /// on each side of their centre line) of `height` metres at `centre`, turned by `tilt_deg`.
    ///
    /// # Errors
    /// A letter without a glyph, or a non-positive height.
    pub fn letter(
        glyph: char,
        centre: [f64; 3],
        height: f64,
        tilt_deg: f64,
    ) -> Result<Self, NlosError> {
        let strokes = GLYPHS
            .iter()
            .find(|(c, _)| *c == glyph)
            .map(|(_, s)| s.to_vec())
            .ok_or_else(|| NlosError::invalid("letter", glyph, "has no glyph (N, S, U, T)"))?;
        Self::checked(Outline::Strokes(strokes, 0.08), centre, height, tilt_deg)
    }

    /// A `width x height` rectangle (metres) at `centre`, turned by `tilt_deg`.
    ///
    /// # Errors
    /// A non-positive size.
    pub fn patch(
        centre: [f64; 3],
        width: f64,
        height: f64,
        tilt_deg: f64,
    ) -> Result<Self, NlosError> {
        if !(width > 0.0 && width.is_finite()) {
            return Err(NlosError::invalid("patch width", width, "must be positive"));
        }
        Self::checked(
            Outline::Rectangle(0.5 * width / height.max(f64::MIN_POSITIVE), 0.5),
            centre,
            height,
            tilt_deg,
        )
    }

    fn checked(
        outline: Outline,
        centre: [f64; 3],
        height: f64,
        tilt_deg: f64,
    ) -> Result<Self, NlosError> {
        if !(height > 0.0 && height.is_finite()) {
            return Err(NlosError::invalid(
                "object height",
                height,
                "must be positive",
            ));
        }
        if !centre.iter().all(|c| c.is_finite()) || !tilt_deg.is_finite() {
            return Err(NlosError::invalid(
                "object centre",
                format!("{centre:?}, tilt {tilt_deg}"),
                "must be finite",
            ));
        }
        Ok(PlanarObject {
            outline,
            centre,
            height,
            tilt_deg,
            albedo: 1.0,
        })
    }

    /// The object's frame: `u` across (turned about `y` by the tilt), and the unit normal that
    /// faces the wall (towards `-z` for no tilt).
    fn frame(&self) -> ([f64; 3], [f64; 3]) {
        let (s, c) = self.tilt_deg.to_radians().sin_cos();
        ([c, 0.0, -s], [-s, 0.0, -c])
    }

    /// The outline's bounding box in the object's plane, `[u_min, u_max, w_min, w_max]`, units
    /// of the height.
    fn bounds(&self) -> [f64; 4] {
        match &self.outline {
            Outline::Rectangle(hu, hw) => [-hu, *hu, -hw, *hw],
            Outline::Strokes(strokes, half) => {
                let mut b = [
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ];
                for end in strokes.iter().flatten() {
                    b = [
                        b[0].min(end[0] - half),
                        b[1].max(end[0] + half),
                        b[2].min(end[1] - half),
                        b[3].max(end[1] + half),
                    ];
                }
                b
            }
        }
    }

    /// How many [`PlanarObject::surface_elements`] a `spacing_m` grid gives at most (the cells
    /// of the outline's bounding box).
    pub fn surface_element_bound(&self, spacing_m: f64) -> f64 {
        let [u0, u1, w0, w1] = self.bounds();
        let cells = |lo: f64, hi: f64| ((hi - lo) * self.height / spacing_m).ceil().max(1.0);
        cells(u0, u1) * cells(w0, w1)
    }

    /// The object as flat surface elements of side `spacing_m` (metres): the cells of a square
    /// grid in the object's own plane whose centres lie on the outline (the midpoint rule of the
    /// surface integral), each with its centre, the normal that faces the wall, its area and the
    /// albedo. The grid follows the object, not any reconstruction grid.
    pub fn surface_elements(&self, spacing_m: f64) -> Vec<SurfaceElement> {
        let [u0, u1, w0, w1] = self.bounds();
        let (eu, normal) = self.frame();
        let du = spacing_m / self.height;
        let (nu, nw) = (
            ((u1 - u0) / du).ceil().max(1.0) as usize,
            ((w1 - w0) / du).ceil().max(1.0) as usize,
        );
        // Centre the grid on the bounding box.
        let (su, sw) = (
            0.5 * (u0 + u1) - 0.5 * nu as f64 * du,
            0.5 * (w0 + w1) - 0.5 * nw as f64 * du,
        );
        let mut out = Vec::new();
        for iw in 0..nw {
            let w = sw + (iw as f64 + 0.5) * du;
            for iu in 0..nu {
                let u = su + (iu as f64 + 0.5) * du;
                if !self.covers(u, w) {
                    continue;
                }
                let (a, b) = (u * self.height, w * self.height);
                out.push(SurfaceElement {
                    position: [
                        self.centre[0] + a * eu[0],
                        self.centre[1] + b,
                        self.centre[2] + a * eu[2],
                    ],
                    normal,
                    area_m2: spacing_m * spacing_m,
                    albedo: self.albedo,
                });
            }
        }
        out
    }

    /// Whether the point `(u, w)` of the object's plane (units of the height) is on the object.
    fn covers(&self, u: f64, w: f64) -> bool {
        match &self.outline {
            Outline::Rectangle(hu, hw) => u.abs() <= *hu && w.abs() <= *hw,
            Outline::Strokes(strokes, half) => strokes.iter().any(|[a, b]| {
                let d = [b[0] - a[0], b[1] - a[1]];
                let len2 = d[0] * d[0] + d[1] * d[1];
                let s = (((u - a[0]) * d[0] + (w - a[1]) * d[1]) / len2).clamp(0.0, 1.0);
                let (pu, pw) = (a[0] + s * d[0], a[1] + s * d[1]);
                (u - pu).powi(2) + (w - pw).powi(2) <= half * half
            }),
        }
    }
}

/// A flat piece of a hidden surface, for rendering: Lambertian, lit and seen from the side its
/// normal faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceElement {
    /// Its centre, `[x, y, z]` metres.
    pub position: [f64; 3],
    /// Its unit normal, on the side that scatters light.
    pub normal: [f64; 3],
    /// Its area, square metres.
    pub area_m2: f64,
    /// Its albedo (the fraction of light it scatters).
    pub albedo: f64,
}

/// A hidden scene: planar objects and points, voxelised by [`HiddenScene::voxelise`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HiddenScene {
    /// The planar objects.
    pub objects: Vec<PlanarObject>,
    /// Point scatterers, `([x, y, z], albedo)`.
    pub points: Vec<([f64; 3], f64)>,
}

impl HiddenScene {
    /// The albedo volume on `grid`: a voxel is on a planar object when its centre lies within half
    /// a voxel of the object's plane and its projection on the plane is on the object (tested on
    /// a 3 x 3 sub-grid of the voxel's face, so thin strokes are not lost); a point fills the voxel
    /// that contains it.
    pub fn voxelise(&self, grid: &VolumeGrid) -> NlosVolume {
        let [nz, ny, nx] = grid.dims;
        let mut values = vec![0.0f64; grid.len()];
        let h = grid.spacing;
        for obj in &self.objects {
            let (s, c) = obj.tilt_deg.to_radians().sin_cos();
            // The object's frame: u along (cos, 0, -sin) ... turned about y; w along y; normal.
            let eu = [c, 0.0, -s];
            let en = [s, 0.0, c];
            for iz in 0..nz {
                for iy in 0..ny {
                    for ix in 0..nx {
                        let v = grid.position(iz, iy, ix);
                        let d = [
                            v[0] - obj.centre[0],
                            v[1] - obj.centre[1],
                            v[2] - obj.centre[2],
                        ];
                        let off = d[0] * en[0] + d[2] * en[2];
                        let thickness = 0.5 * (h[0] * en[0].abs() + h[2] * en[2].abs());
                        if off.abs() > thickness {
                            continue;
                        }
                        let mut hits = 0;
                        for a in [-1.0, 0.0, 1.0] {
                            for b in [-1.0, 0.0, 1.0] {
                                let q = [d[0] + a * h[0] / 3.0, d[1] + b * h[1] / 3.0, d[2]];
                                let u = (q[0] * eu[0] + q[2] * eu[2]) / obj.height;
                                let w = q[1] / obj.height;
                                if obj.covers(u, w) {
                                    hits += 1;
                                }
                            }
                        }
                        if hits > 0 {
                            let i = (iz * ny + iy) * nx + ix;
                            values[i] = values[i].max(obj.albedo * hits as f64 / 9.0);
                        }
                    }
                }
            }
        }
        for &(p, a) in &self.points {
            let idx = |c: usize| ((p[c] - grid.origin[c]) / h[c]).round() as i64;
            let (ix, iy, iz) = (idx(0), idx(1), idx(2));
            if (0..nx as i64).contains(&ix)
                && (0..ny as i64).contains(&iy)
                && (0..nz as i64).contains(&iz)
            {
                values[(iz as usize * ny + iy as usize) * nx + ix as usize] += a;
            }
        }
        NlosVolume::new(*grid, values)
    }
}
