//! The geometry of an NLOS measurement: the relay wall as a point cloud with normals
//! ([`RelayWall`]) and the hidden volume's voxel grid ([`VolumeGrid`]).
//!
//! One frame for everything: metres, the wall near the `z = 0` plane, the hidden scene on the
//! `+z` side (the side every wall normal points to). This is the frame of the LCT data (a planar
//! wall at `z = 0`, the scene at `z > 0`) and of LIFT's `grid_pos` (origin at the laser spot, the
//! reconstruction volume at `Z` from -0.06 to 0.53 m).

use std::ops::Range;

use super::lct::matlab_linspace;
use super::NlosError;

/// The relay wall: the points the detector sees (and, confocally, the laser scans), each with
/// the unit normal pointing into the hidden scene.
///
/// Wall points are the rows of the transient data: sample `[p, t]` of a transient was recorded at
/// `points()[p]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RelayWall {
    points: Vec<[f64; 3]>,
    normals: Vec<[f64; 3]>,
    grid: Option<[usize; 2]>,
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|c| c.is_finite())
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `n` turned to the hidden side (`z >= 0`).
fn towards_scene(n: [f64; 3]) -> [f64; 3] {
    if n[2] < 0.0 {
        [-n[0], -n[1], -n[2]]
    } else {
        n
    }
}

impl RelayWall {
    /// A wall of `points` with `normals` (any non-zero length; they are normalised).
    ///
    /// # Errors
    /// Fewer than 3 points, lists of different lengths, a non-finite coordinate, or a zero
    /// normal, each naming the point.
    pub fn new(points: Vec<[f64; 3]>, normals: Vec<[f64; 3]>) -> Result<Self, NlosError> {
        if points.len() < 3 {
            return Err(NlosError::invalid(
                "wall points",
                points.len(),
                "a relay wall needs at least 3 points",
            ));
        }
        if normals.len() != points.len() {
            return Err(NlosError::invalid(
                "wall normals",
                normals.len(),
                format!("must be one per wall point ({})", points.len()),
            ));
        }
        if let Some(i) = points.iter().position(|p| !finite3(p)) {
            return Err(NlosError::invalid(
                "wall point",
                format!("{i}: {:?}", points[i]),
                "must be finite (NaN or infinite position)",
            ));
        }
        let mut unit = Vec::with_capacity(normals.len());
        for (i, n) in normals.iter().enumerate() {
            let len = norm3(*n);
            if !finite3(n) || len == 0.0 || !len.is_finite() {
                return Err(NlosError::invalid(
                    "wall normal",
                    format!("{i}: {n:?}"),
                    "must be finite and non-zero",
                ));
            }
            unit.push([n[0] / len, n[1] / len, n[2] / len]);
        }
        Ok(RelayWall {
            points,
            normals: unit,
            grid: None,
        })
    }

    /// Points sampled on a `rows x cols` grid of the function `point(u, v)`, `u, v` in
    /// `[-half_width, half_width]` (`u` along columns), normals from the cross product of the
    /// grid's tangents, turned to `+z`.
    fn sampled(
        rows: usize,
        cols: usize,
        half_width: f64,
        point: impl Fn(f64, f64) -> [f64; 3],
    ) -> Result<Self, NlosError> {
        if rows * cols < 3 || rows == 0 || cols == 0 {
            return Err(NlosError::invalid(
                "wall grid",
                format!("{rows} x {cols}"),
                "a relay wall needs at least 3 points",
            ));
        }
        if !(half_width > 0.0 && half_width.is_finite()) {
            return Err(NlosError::invalid(
                "wall half-width",
                half_width,
                "must be positive and finite (metres)",
            ));
        }
        let us = matlab_linspace(-half_width, half_width, cols);
        let vs = matlab_linspace(-half_width, half_width, rows);
        let h = 1e-6 * half_width;
        let mut points = Vec::with_capacity(rows * cols);
        let mut normals = Vec::with_capacity(rows * cols);
        for &v in &vs {
            for &u in &us {
                points.push(point(u, v));
                let du = sub3(point(u + h, v), point(u - h, v));
                let dv = sub3(point(u, v + h), point(u, v - h));
                normals.push(towards_scene(cross3(du, dv)));
            }
        }
        let mut wall = RelayWall::new(points, normals)?;
        wall.grid = Some([rows, cols]);
        Ok(wall)
    }

    /// The planar wall of LCT: `n x n` points on `z = 0`, `x` and `y` each
    /// `linspace(-half_width, half_width, n)`, point `[iy * n + ix]` at `(x[ix], y[iy], 0)`,
    /// normals `+z`.
    ///
    /// # Errors
    /// `n < 2` or a half-width that is not positive and finite.
    pub fn planar(n: usize, half_width: f64) -> Result<Self, NlosError> {
        Self::check_side(n)?;
        Self::sampled(n, n, half_width, |u, v| [u, v, 0.0])
    }

    /// The planar wall turned by `tilt_deg` about the `y` axis: `(u cos a, v, -u sin a)`.
    ///
    /// # Errors
    /// As [`planar`](Self::planar), or a tilt of 80 degrees or more.
    pub fn tilted(n: usize, half_width: f64, tilt_deg: f64) -> Result<Self, NlosError> {
        Self::check_side(n)?;
        if tilt_deg.is_nan() || tilt_deg.abs() >= 80.0 {
            return Err(NlosError::invalid(
                "wall tilt",
                tilt_deg,
                "must be below 80 degrees",
            ));
        }
        let (s, c) = tilt_deg.to_radians().sin_cos();
        Self::sampled(n, n, half_width, move |u, v| [u * c, v, -u * s])
    }

    /// A cylinder section with its axis along `y`: `z = -sign(R) (|R| - sqrt(R^2 - u^2))`. With
    /// `radius > 0` the wall's centre line bulges towards the scene (the edges bend back to
    /// `z < 0`); with `radius < 0` it is concave (the edges come forward to `z > 0`).
    ///
    /// # Errors
    /// As [`planar`](Self::planar), or `|radius|` not above the half-width.
    pub fn cylinder(n: usize, half_width: f64, radius: f64) -> Result<Self, NlosError> {
        Self::check_side(n)?;
        if !(radius.is_finite() && radius.abs() > half_width) {
            return Err(NlosError::invalid(
                "wall radius",
                radius,
                format!("|radius| must exceed the half-width {half_width} m"),
            ));
        }
        let r = radius;
        Self::sampled(n, n, half_width, move |u, v| {
            let sag = r.abs() - (r * r - u * u).sqrt();
            [u, v, if r > 0.0 { -sag } else { sag }]
        })
    }

    /// Two planar panels with a gap: the planar `n x n` wall without the points whose
    /// `|x| < gap / 2` (a doorway or a pillar between two walls).
    ///
    /// # Errors
    /// As [`planar`](Self::planar), or a gap that leaves fewer than 3 points.
    pub fn disconnected(n: usize, half_width: f64, gap: f64) -> Result<Self, NlosError> {
        let full = Self::planar(n, half_width)?;
        if !(gap >= 0.0 && gap.is_finite()) {
            return Err(NlosError::invalid("wall gap", gap, "must be >= 0 (metres)"));
        }
        let keep: Vec<usize> = (0..full.len())
            .filter(|&i| full.points[i][0].abs() >= 0.5 * gap)
            .collect();
        let points = keep.iter().map(|&i| full.points[i]).collect();
        let normals = keep.iter().map(|&i| full.normals[i]).collect();
        RelayWall::new(points, normals)
    }

    /// A measured wall on a `rows x cols` pixel grid (LIFT's `grid_pos`, row-major
    /// `points[K * cols + P]`), normals by central differences of the grid, turned to `+z`.
    ///
    /// # Errors
    /// A count that is not `rows * cols`, fewer than 3 points, a non-finite position (naming the
    /// pixel), or a degenerate grid (coincident neighbours).
    pub fn from_grid(points: Vec<[f64; 3]>, rows: usize, cols: usize) -> Result<Self, NlosError> {
        if points.len() != rows * cols {
            return Err(NlosError::invalid(
                "wall grid",
                format!("{} points", points.len()),
                format!("must be rows x cols = {rows} x {cols}"),
            ));
        }
        if rows < 2 || cols < 2 {
            return Err(NlosError::invalid(
                "wall grid",
                format!("{rows} x {cols}"),
                "normals need at least 2 x 2 points",
            ));
        }
        if let Some(i) = points.iter().position(|p| !finite3(p)) {
            return Err(NlosError::invalid(
                "wall point",
                format!("pixel ({}, {}): {:?}", i / cols, i % cols, points[i]),
                "must be finite (NaN or infinite position)",
            ));
        }
        let at = |r: usize, c: usize| points[r * cols + c];
        let mut normals = Vec::with_capacity(points.len());
        for r in 0..rows {
            for c in 0..cols {
                let (c0, c1) = (c.saturating_sub(1), (c + 1).min(cols - 1));
                let (r0, r1) = (r.saturating_sub(1), (r + 1).min(rows - 1));
                normals.push(towards_scene(cross3(
                    sub3(at(r, c1), at(r, c0)),
                    sub3(at(r1, c), at(r0, c)),
                )));
            }
        }
        let mut wall = RelayWall::new(points, normals)?;
        wall.grid = Some([rows, cols]);
        Ok(wall)
    }

    fn check_side(n: usize) -> Result<(), NlosError> {
        if n < 2 {
            return Err(NlosError::invalid(
                "wall side",
                n,
                "a wall grid needs at least 2 x 2 points",
            ));
        }
        Ok(())
    }

    /// Number of wall points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a wall has at least 3 points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points, metres.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// The unit normals, towards the hidden scene.
    pub fn normals(&self) -> &[[f64; 3]] {
        &self.normals
    }

    /// `[rows, cols]` when the points are a grid (row-major), `None` for a point list.
    pub fn grid(&self) -> Option<[usize; 2]> {
        self.grid
    }

    /// The sampling pitch of a grid wall: the median distance between neighbouring points along
    /// its rows and its columns, metres; `None` for a point list or a grid of one point.
    pub fn grid_spacing(&self) -> Option<f64> {
        let [rows, cols] = self.grid?;
        let p = &self.points;
        let mut steps: Vec<f64> = Vec::with_capacity(2 * p.len());
        for r in 0..rows {
            for c in 0..cols {
                let i = r * cols + c;
                if c + 1 < cols {
                    steps.push(norm3(sub3(p[i + 1], p[i])));
                }
                if r + 1 < rows {
                    steps.push(norm3(sub3(p[i + cols], p[i])));
                }
            }
        }
        let middle = steps.len() / 2;
        if steps.is_empty() {
            return None;
        }
        Some(*steps.select_nth_unstable_by(middle, f64::total_cmp).1)
    }

    /// The bounding box, `[min, max]` per coordinate.
    pub fn bounds(&self) -> [[f64; 2]; 3] {
        let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
        for p in &self.points {
            for a in 0..3 {
                b[a][0] = b[a][0].min(p[a]);
                b[a][1] = b[a][1].max(p[a]);
            }
        }
        b
    }
}

/// A regular voxel grid of the hidden volume: `dims = [nz, ny, nx]` (row-major, `x` fastest),
/// voxel `(iz, iy, ix)` centred at `origin + (ix dx, iy dy, iz dz)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeGrid {
    /// `[nz, ny, nx]`.
    pub dims: [usize; 3],
    /// Centre of voxel `(0, 0, 0)`, `[x, y, z]` metres.
    pub origin: [f64; 3],
    /// `[dx, dy, dz]`, metres (positive).
    pub spacing: [f64; 3],
}

impl VolumeGrid {
    /// A grid of `dims = [nz, ny, nx]` voxels.
    ///
    /// # Errors
    /// An empty axis, a non-positive or non-finite spacing, or a non-finite origin.
    pub fn new(dims: [usize; 3], origin: [f64; 3], spacing: [f64; 3]) -> Result<Self, NlosError> {
        if dims.contains(&0) {
            return Err(NlosError::invalid(
                "volume dims",
                format!("{dims:?}"),
                "every axis needs at least one voxel",
            ));
        }
        if !spacing.iter().all(|s| *s > 0.0 && s.is_finite()) {
            return Err(NlosError::invalid(
                "voxel spacing",
                format!("{spacing:?}"),
                "must be positive and finite (metres)",
            ));
        }
        if !finite3(&origin) {
            return Err(NlosError::invalid(
                "volume origin",
                format!("{origin:?}"),
                "must be finite",
            ));
        }
        Ok(VolumeGrid {
            dims,
            origin,
            spacing,
        })
    }

    /// The volume that can hold the scene for a wall and a window of path lengths: `x` and `y`
    /// over the wall's bounding box (plus `margin` metres each side), `z` from just in front of
    /// the wall to half the longest path (a three-bounce path from a wall near `z = 0` to a voxel
    /// at depth `z` is at least `2 z` long), with cubic voxels of `voxel` metres.
    ///
    /// # Errors
    /// An empty or non-finite path window, a non-positive voxel, or a volume above 512 voxels
    /// along an axis (a voxel far too small for the wall).
    pub fn for_path_window(
        wall: &RelayWall,
        path_m: Range<f64>,
        voxel: f64,
        margin: f64,
    ) -> Result<Self, NlosError> {
        if !(path_m.start.is_finite() && path_m.end.is_finite() && path_m.end > path_m.start) {
            return Err(NlosError::invalid(
                "time window",
                format!("{:?} m", path_m),
                "the window of path lengths is empty",
            ));
        }
        if !(voxel > 0.0 && voxel.is_finite()) {
            return Err(NlosError::invalid(
                "voxel",
                voxel,
                "must be positive (metres)",
            ));
        }
        let b = wall.bounds();
        let z0 = b[2][1] + 0.5 * voxel;
        let z1 = b[2][0] + 0.5 * path_m.end;
        if z1 <= z0 {
            return Err(NlosError::invalid(
                "time window",
                format!("{:?} m", path_m),
                "no path in the window reaches beyond the wall",
            ));
        }
        // The tolerance keeps a span of exactly k voxels from losing one to rounding.
        let count = |lo: f64, hi: f64| ((hi - lo) / voxel + 1e-9).floor() as usize + 1;
        let (x0, x1) = (b[0][0] - margin, b[0][1] + margin);
        let (y0, y1) = (b[1][0] - margin, b[1][1] + margin);
        let dims = [count(z0, z1), count(y0, y1), count(x0, x1)];
        if dims.iter().any(|&d| d > 512) {
            return Err(NlosError::invalid(
                "voxel",
                voxel,
                format!("gives {dims:?} voxels; use a larger voxel"),
            ));
        }
        VolumeGrid::new(dims, [x0, y0, z0], [voxel; 3])
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// Always false: every axis has a voxel.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The centre of voxel `(iz, iy, ix)`, `[x, y, z]` metres.
    pub fn position(&self, iz: usize, iy: usize, ix: usize) -> [f64; 3] {
        [
            self.origin[0] + ix as f64 * self.spacing[0],
            self.origin[1] + iy as f64 * self.spacing[1],
            self.origin[2] + iz as f64 * self.spacing[2],
        ]
    }

    /// The coordinates of the voxel centres along axis `a` of `[z, y, x]` (0: z, 1: y, 2: x).
    pub fn axis(&self, a: usize) -> Vec<f64> {
        let c = 2 - a;
        (0..self.dims[a])
            .map(|i| self.origin[c] + i as f64 * self.spacing[c])
            .collect()
    }
}
