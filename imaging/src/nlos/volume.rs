//! [`NlosVolume`]: a reconstructed hidden volume on its [`VolumeGrid`], with the views a user
//! looks at (maximum-intensity projections, a depth map).

use super::VolumeGrid;

/// A reconstructed (or true) hidden volume: `values[(iz * ny + iy) * nx + ix]` on `grid`.
#[derive(Debug, Clone, PartialEq)]
pub struct NlosVolume {
    /// The voxel grid.
    pub grid: VolumeGrid,
    /// The values, row-major `[nz, ny, nx]`.
    pub values: Vec<f64>,
}

/// An axis of the volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VolumeAxis {
    /// Depth, away from the wall.
    Z,
    /// Vertical on the wall.
    Y,
    /// Horizontal on the wall.
    X,
}

impl NlosVolume {
    /// The volume of `values` on `grid`.
    ///
    /// # Panics
    /// If `values.len()` is not `grid.len()` (a bug of the caller, not of the data).
    pub fn new(grid: VolumeGrid, values: Vec<f64>) -> Self {
        assert_eq!(values.len(), grid.len(), "NlosVolume: values vs grid");
        NlosVolume { grid, values }
    }

    /// The maximum-intensity projection along `axis`: `[ny, nx]` along `Z` (the view from the
    /// wall), `[nz, nx]` along `Y` (from above), `[nz, ny]` along `X` (from the side). Returns
    /// `(rows, cols, values)`.
    pub fn max_projection(&self, axis: VolumeAxis) -> (usize, usize, Vec<f64>) {
        let [nz, ny, nx] = self.grid.dims;
        let (rows, cols) = match axis {
            VolumeAxis::Z => (ny, nx),
            VolumeAxis::Y => (nz, nx),
            VolumeAxis::X => (nz, ny),
        };
        let mut out = vec![f64::NEG_INFINITY; rows * cols];
        for iz in 0..nz {
            for iy in 0..ny {
                let line = &self.values[(iz * ny + iy) * nx..(iz * ny + iy + 1) * nx];
                for (ix, &v) in line.iter().enumerate() {
                    let o = match axis {
                        VolumeAxis::Z => iy * nx + ix,
                        VolumeAxis::Y => iz * nx + ix,
                        VolumeAxis::X => iz * ny + iy,
                    };
                    if v > out[o] {
                        out[o] = v;
                    }
                }
            }
        }
        (rows, cols, out)
    }

    /// The depth map seen from the wall, `[ny, nx]`: the `z` (metres) of each column's brightest
    /// voxel, `NaN` where that voxel is below `threshold` times the volume's maximum (no object).
    pub fn depth_map(&self, threshold: f64) -> Vec<f64> {
        let [nz, ny, nx] = self.grid.dims;
        let peak = self.max_value();
        let zs = self.grid.axis(0);
        let mut best = vec![(f64::NEG_INFINITY, 0usize); ny * nx];
        for iz in 0..nz {
            for (o, &v) in self.values[iz * ny * nx..(iz + 1) * ny * nx]
                .iter()
                .enumerate()
            {
                if v > best[o].0 {
                    best[o] = (v, iz);
                }
            }
        }
        best.iter()
            .map(|&(v, iz)| {
                if peak > 0.0 && v >= threshold * peak {
                    zs[iz]
                } else {
                    f64::NAN
                }
            })
            .collect()
    }

    /// The largest value (0 for an all-non-positive volume).
    pub fn max_value(&self) -> f64 {
        self.values.iter().copied().fold(0.0, f64::max)
    }

    /// The position `[x, y, z]` (metres) of the brightest voxel.
    pub fn argmax_position(&self) -> [f64; 3] {
        let [_, ny, nx] = self.grid.dims;
        let mut best = (f64::NEG_INFINITY, 0);
        for (i, &v) in self.values.iter().enumerate() {
            if v > best.0 {
                best = (v, i);
            }
        }
        let i = best.1;
        self.grid.position(i / (ny * nx), (i / nx) % ny, i % nx)
    }

    /// The sub-volume of the depth slices `z_range` (indices), the grid's origin moved with it.
    pub fn depth_slices(&self, z_range: std::ops::Range<usize>) -> NlosVolume {
        let [nz, ny, nx] = self.grid.dims;
        let z0 = z_range.start.min(nz - 1);
        let z1 = z_range.end.clamp(z0 + 1, nz);
        let mut grid = self.grid;
        grid.dims[0] = z1 - z0;
        grid.origin[2] += z0 as f64 * grid.spacing[2];
        NlosVolume {
            grid,
            values: self.values[z0 * ny * nx..z1 * ny * nx].to_vec(),
        }
    }
}
