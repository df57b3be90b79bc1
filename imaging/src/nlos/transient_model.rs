//! [`TransientModel`]: the three-bounce NLOS forward model, volume -> transient, as a
//! [`LinearOperator`] whose adjoint is the back-projection.
//!
//! Light leaves the laser spot `l` on the wall, reaches voxel `v` of the hidden volume, returns
//! to wall point `p` and is timed there (the wall-to-sensor leg is removed, as the unwarped LIFT
//! cube and the pre-rectified LCT data are). With albedo `rho_v`,
//!
//! ```text
//! y[p, t] = sum_v rho_v  w(p, v)  K(t - (|l - v| + |v - p| - d0) / bin)
//! w(p, v) = cos(n_l, v - l) cos(n_p, v - p) / (|l - v|^2 |v - p|^2)      (falloff on)
//! w(p, v) = [v in front of l and p]                                      (falloff off)
//! ```
//!
//! where `K` is the linear interpolation kernel (the path falls between two bins and is shared
//! between them), `bin` the path per bin and `d0` the path of bin 0. Confocal scanning (LCT)
//! has `l = p`: the path is `2 |v - p|` and the weight `cos^2 / |v - p|^4`. The weights are
//! recomputed in each pass (no `P x V` matrix is stored): the forward pass runs in parallel over
//! wall points, the adjoint over voxels, and both evaluate the same `w` and `K`, so the adjoint
//! is exact to rounding.

use std::sync::Arc;

use clip_operators::{LinearOperator, RealScalar, Shape};
use rayon::prelude::*;

use super::{NlosError, RelayWall, TimeAxis, VolumeGrid};

/// Where the light enters the hidden scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Illumination {
    /// Laser and detector at the same, scanned wall point (LCT, f-k).
    Confocal,
    /// One laser spot on the wall, every wall point detected (LIFT, the CLIP paper).
    Spot {
        /// The spot, metres.
        position: [f64; 3],
        /// The wall's unit normal there, towards the scene.
        normal: [f64; 3],
    },
}

/// A laser spot's position and unit normal, metres.
pub(crate) type UnitSpot = ([f64; 3], [f64; 3]);

impl Illumination {
    /// The laser spot and its unit normal (`None` for confocal scanning).
    ///
    /// # Errors
    /// A spot position or normal that is not finite, or a zero normal.
    pub(crate) fn unit_spot(&self) -> Result<Option<UnitSpot>, NlosError> {
        match *self {
            Illumination::Confocal => Ok(None),
            Illumination::Spot { position, normal } => {
                let len = (normal[0].powi(2) + normal[1].powi(2) + normal[2].powi(2)).sqrt();
                if !position.iter().chain(normal.iter()).all(|c| c.is_finite()) || len == 0.0 {
                    return Err(NlosError::invalid(
                        "laser spot",
                        format!("{position:?}, normal {normal:?}"),
                        "must be finite with a non-zero normal",
                    ));
                }
                Ok(Some((position, normal.map(|c| c / len))))
            }
        }
    }
}

/// The three-bounce transient model (see the module documentation): domain the volume
/// `[nz, ny, nx]`, range the transient `[wall points, bins]`.
#[derive(Debug, Clone)]
pub struct TransientModel {
    wall: Arc<RelayWall>,
    grid: VolumeGrid,
    illumination: Illumination,
    time: TimeAxis,
    falloff: bool,
    /// Per voxel: the laser leg's length and weight (spot illumination only).
    laser_leg: Vec<(f64, f64)>,
    domain: Shape,
    range: Shape,
}

impl TransientModel {
    /// The model of `wall`, `grid`, `illumination` and `time`; `falloff` switches the `1/r^2`
    /// and cosine terms on (a simulator) or off (plain back-projection).
    ///
    /// # Errors
    /// A spot position or normal that is not finite, or a zero normal.
    pub fn new(
        wall: Arc<RelayWall>,
        grid: VolumeGrid,
        illumination: Illumination,
        time: TimeAxis,
        falloff: bool,
    ) -> Result<Self, NlosError> {
        let laser_leg = match illumination.unit_spot()? {
            None => Vec::new(),
            Some((position, n)) => {
                let [nz, ny, nx] = grid.dims;
                let mut legs = Vec::with_capacity(grid.len());
                for iz in 0..nz {
                    for iy in 0..ny {
                        for ix in 0..nx {
                            let v = grid.position(iz, iy, ix);
                            let d = [v[0] - position[0], v[1] - position[1], v[2] - position[2]];
                            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                            let r = r2.sqrt();
                            let cos = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r.max(1e-12);
                            let w = if cos <= 0.0 {
                                0.0
                            } else if falloff {
                                cos / r2.max(1e-12)
                            } else {
                                1.0
                            };
                            legs.push((r, w));
                        }
                    }
                }
                legs
            }
        };
        let domain = Shape::from(grid.dims.to_vec());
        let range = Shape::from(vec![wall.len(), time.bins]);
        Ok(TransientModel {
            wall,
            grid,
            illumination,
            time,
            falloff,
            laser_leg,
            domain,
            range,
        })
    }

    /// The wall.
    pub fn wall(&self) -> &RelayWall {
        &self.wall
    }

    /// The voxel grid.
    pub fn grid(&self) -> &VolumeGrid {
        &self.grid
    }

    /// The time axis.
    pub fn time(&self) -> &TimeAxis {
        &self.time
    }

    /// The illumination.
    pub fn illumination(&self) -> Illumination {
        self.illumination
    }

    /// For wall point `p` and voxel index `vi` at `v`: the first bin and the weights of it and
    /// the next, or `None` when the voxel does not reach the window or faces away.
    #[inline]
    fn contribution(&self, p: usize, vi: usize, v: [f64; 3]) -> Option<(usize, f64, f64)> {
        let q = self.wall.points()[p];
        let n = self.wall.normals()[p];
        let d = [v[0] - q[0], v[1] - q[1], v[2] - q[2]];
        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let r = r2.sqrt();
        let cos = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r.max(1e-12);
        if cos <= 0.0 {
            return None;
        }
        let (path, w) = match self.illumination {
            Illumination::Confocal => {
                let w = if self.falloff {
                    cos * cos / (r2 * r2).max(1e-24)
                } else {
                    1.0
                };
                (2.0 * r, w)
            }
            Illumination::Spot { .. } => {
                let (rl, wl) = self.laser_leg[vi];
                if wl == 0.0 {
                    return None;
                }
                let w = if self.falloff {
                    wl * cos / r2.max(1e-12)
                } else {
                    1.0
                };
                (rl + r, w)
            }
        };
        let b = (path - self.time.first_path_m()) / self.time.bin_m();
        if b.is_nan() || b < 0.0 || b >= self.time.bins as f64 {
            return None;
        }
        let k = b.floor();
        let f = b - k;
        Some((k as usize, w * (1.0 - f), w * f))
    }
}

impl<T: RealScalar> LinearOperator<T> for TransientModel {
    fn domain(&self) -> &Shape {
        &self.domain
    }

    fn range(&self) -> &Shape {
        &self.range
    }

    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        let nt = self.time.bins;
        let [_, ny, nx] = self.grid.dims;
        // The voxels that hold something, with their positions: a scene is mostly empty.
        let active: Vec<(usize, [f64; 3], f64)> = (0..x.len())
            .filter_map(|vi| {
                let a = x[vi].to_f64_lossy();
                (a != 0.0).then(|| {
                    let (iz, iy, ix) = (vi / (ny * nx), (vi / nx) % ny, vi % nx);
                    (vi, self.grid.position(iz, iy, ix), a)
                })
            })
            .collect();
        // One accumulator per task (cleared per wall point), not one per wall point.
        out.par_chunks_mut(nt).enumerate().for_each_init(
            || vec![0.0f64; nt + 1],
            |acc, (p, line)| {
                acc.fill(0.0);
                for &(vi, v, a) in &active {
                    if let Some((k, w0, w1)) = self.contribution(p, vi, v) {
                        acc[k] += a * w0;
                        acc[k + 1] += a * w1;
                    }
                }
                for (o, &v) in line.iter_mut().zip(acc.iter()) {
                    *o = T::from_f64_lossy(v);
                }
            },
        );
    }

    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        let nt = self.time.bins;
        let [_, ny, nx] = self.grid.dims;
        let yf: Vec<f64> = y.iter().map(|v| v.to_f64_lossy()).collect();
        let points = self.wall.len();
        out.par_chunks_mut(nx).enumerate().for_each(|(row, line)| {
            let (iz, iy) = (row / ny, row % ny);
            for (ix, o) in line.iter_mut().enumerate() {
                let vi = row * nx + ix;
                let v = self.grid.position(iz, iy, ix);
                let mut acc = 0.0;
                for p in 0..points {
                    if let Some((k, w0, w1)) = self.contribution(p, vi, v) {
                        let s = &yf[p * nt..(p + 1) * nt];
                        acc += w0 * s[k] + if k + 1 < nt { w1 * s[k + 1] } else { 0.0 };
                    }
                }
                *o = T::from_f64_lossy(acc);
            }
        });
    }
}
