//! [`ConfocalScan`]: a confocal transient scan of a planar wall (laser and detector at the same
//! wall point), as LCT and f-k migration need it, and the reader of the LCT MAT-files.

use std::path::Path;

use crate::io::{IoError, MatFile, MatValue};

use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;

use super::{NlosError, RelayWall};

/// Photon counts `data[(iy * n + ix) * nt + t]` of a confocal scan over an `n x n` grid of the
/// planar wall `z = 0`, `x[ix]` and `y[iy]` each `linspace(-half_width, half_width, n)`; bin `t`
/// holds light whose round trip wall -> scene -> wall is `t c bin_s` long (time zero at the wall,
/// the direct reflection at bin 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ConfocalScan {
    /// `[n, n, nt]`, time innermost.
    pub data: Vec<f64>,
    /// Points per side.
    pub n: usize,
    /// Time bins.
    pub nt: usize,
    /// Half the side of the scanned square, metres.
    pub half_width: f64,
    /// Bin width, seconds.
    pub bin_s: f64,
}

impl ConfocalScan {
    /// A scan of `data` (`[n, n, nt]`).
    ///
    /// # Errors
    /// A length that is not `n * n * nt`, `n < 2`, no time bins, a non-finite or negative count
    /// (naming its index), or a half-width or bin width that is not positive and finite.
    pub fn new(
        data: Vec<f64>,
        n: usize,
        nt: usize,
        half_width: f64,
        bin_s: f64,
    ) -> Result<Self, NlosError> {
        if n < 2 {
            return Err(NlosError::invalid(
                "scan side",
                n,
                "needs at least 2 x 2 points",
            ));
        }
        if nt == 0 {
            return Err(NlosError::invalid(
                "time bins",
                nt,
                "the time window is empty",
            ));
        }
        if data.len() != n * n * nt {
            return Err(NlosError::invalid(
                "scan data",
                data.len(),
                format!("must hold n x n x nt = {n} x {n} x {nt} values"),
            ));
        }
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(NlosError::invalid(
                "scan data",
                format!("index {i}: {}", data[i]),
                "must be finite",
            ));
        }
        if !(half_width > 0.0 && half_width.is_finite()) {
            return Err(NlosError::invalid(
                "half width",
                half_width,
                "must be positive (metres)",
            ));
        }
        if !(bin_s > 0.0 && bin_s.is_finite()) {
            return Err(NlosError::invalid(
                "bin width",
                bin_s,
                "must be positive (seconds)",
            ));
        }
        Ok(ConfocalScan {
            data,
            n,
            nt,
            half_width,
            bin_s,
        })
    }

    /// Reads an LCT MAT-file (O'Toole, Lindell, Wetzstein 2018): `rect_data` (`N x N x M`
    /// counts, 4 ps bins) and `width` (the half-width, metres).
    ///
    /// MATLAB's `rect_data(i1, i2, t)` becomes `data[iy, ix, t]` with `iy = i2 - 1` and
    /// `ix = N - i1`: the orientation of LCT's own figures (`cnlos_reconstruction.m` shows `dim2`
    /// as rows and `dim1`, flipped, as columns), so a maximum-intensity projection written as a
    /// row-major image reads as published.
    ///
    /// # Errors
    /// A missing or malformed variable (named), a non-square scan, or the errors of
    /// [`new`](Self::new).
    pub fn read_lct_mat(path: &Path) -> Result<Self, NlosError> {
        let mat = MatFile::read(path)?;
        let field =
            |name: &str, reason: String| NlosError::from(IoError::field(path, name, reason));
        let rect = match mat.get("rect_data") {
            Some(MatValue::Array(a)) => a,
            Some(other) => {
                return Err(field(
                    "rect_data",
                    format!("must be a numeric array, is a {}", other.kind()),
                ))
            }
            None => return Err(field("rect_data", "is missing".into())),
        };
        let dims = rect.dims();
        if dims.len() != 3 || dims[0] != dims[1] || dims[0] < 2 || dims[2] == 0 {
            return Err(field(
                "rect_data",
                format!("must be N x N x M with N >= 2, has size {dims:?}"),
            ));
        }
        if rect.is_complex() {
            return Err(field("rect_data", "must be real".into()));
        }
        let width = match mat.get("width") {
            Some(MatValue::Array(a)) if a.len() == 1 => a.column_major()[0],
            Some(_) => return Err(field("width", "must be a scalar".into())),
            None => return Err(field("width", "is missing".into())),
        };
        let (n, nt) = (dims[0], dims[2]);
        let cm = rect.column_major();
        let mut data = vec![0.0; n * n * nt];
        for t in 0..nt {
            for i2 in 0..n {
                for i1 in 0..n {
                    let v = cm[i1 + n * (i2 + n * t)];
                    let (iy, ix) = (i2, n - 1 - i1);
                    data[(iy * n + ix) * nt + t] = v;
                }
            }
        }
        if let Some(i) = data.iter().position(|v| !v.is_finite() || *v < 0.0) {
            return Err(field(
                "rect_data",
                format!(
                    "holds {} at index {i}; counts must be finite and >= 0",
                    data[i]
                ),
            ));
        }
        ConfocalScan::new(data, n, nt, width, LCT_NATIVE_BIN_S)
    }

    /// The scan with adjacent time bins summed `2^halvings` at a time (LCT's downsampling; a
    /// trailing odd bin is dropped at each halving).
    ///
    /// # Errors
    /// Halvings that leave no bin.
    pub fn downsampled(&self, halvings: u32) -> Result<Self, NlosError> {
        let mut s = self.clone();
        for _ in 0..halvings {
            let nt = s.nt / 2;
            if nt == 0 {
                return Err(NlosError::invalid(
                    "downsampling",
                    halvings,
                    format!("leaves no time bin of {}", self.nt),
                ));
            }
            let mut data = vec![0.0; s.n * s.n * nt];
            for (p, line) in data.chunks_exact_mut(nt).enumerate() {
                let src = &s.data[p * s.nt..(p + 1) * s.nt];
                for (t, v) in line.iter_mut().enumerate() {
                    *v = src[2 * t] + src[2 * t + 1];
                }
            }
            s = ConfocalScan {
                data,
                n: s.n,
                nt,
                half_width: s.half_width,
                bin_s: 2.0 * s.bin_s,
            };
        }
        Ok(s)
    }

    /// Sets the first `bins` bins to zero (LCT's `z_trim`: removes the direct reflection).
    pub fn trim_direct(&mut self, bins: usize) {
        let b = bins.min(self.nt);
        for line in self.data.chunks_exact_mut(self.nt) {
            line[..b].fill(0.0);
        }
    }

    /// The published LCT preprocessing (`cnlos_reconstruction.m`): two halvings of the time axis
    /// (4 ps to 16 ps) and the first 600 native bins (150 after) set to zero.
    ///
    /// # Errors
    /// A scan with fewer than 4 bins.
    pub fn published_lct_preprocessing(&self) -> Result<Self, NlosError> {
        let mut s = self.downsampled(PUBLISHED_HALVINGS)?;
        s.trim_direct(rounded_halvings(
            PUBLISHED_Z_TRIM_NATIVE_BINS,
            PUBLISHED_HALVINGS,
        ));
        Ok(s)
    }

    /// The depth slices the published figures show for a scan preprocessed by
    /// [`published_lct_preprocessing`](Self::published_lct_preprocessing): from `z_offset`
    /// (native bins, halved and rounded as the code does; 800 for `data_s_u`, 600 for
    /// `data_exit_sign`) over `round(M 2 width / (range / 2))` slices, clamped to the volume.
    pub fn published_display_window(&self, z_offset_native: usize) -> std::ops::Range<usize> {
        let z0 = rounded_halvings(z_offset_native, PUBLISHED_HALVINGS).min(self.nt - 1);
        let len =
            (self.nt as f64 * 2.0 * self.half_width / (0.5 * self.range_m())).round() as usize;
        z0..(z0 + len.max(1)).min(self.nt)
    }

    /// The scan's size, half-width and bin.
    pub fn geometry(&self) -> ScanGeometry {
        ScanGeometry {
            n: self.n,
            nt: self.nt,
            half_width: self.half_width,
            bin_s: self.bin_s,
        }
    }

    /// Path length per bin, `c bin_s` metres (round trip).
    pub fn bin_m(&self) -> f64 {
        ROUNDED_SPEED_OF_LIGHT * self.bin_s
    }

    /// The longest round trip the window holds, `nt c bin_s` (LCT's `range`).
    pub fn range_m(&self) -> f64 {
        self.nt as f64 * self.bin_m()
    }

    /// The scanned wall: [`RelayWall::planar`] of this scan.
    ///
    /// # Errors
    /// Never for a valid scan.
    pub fn wall(&self) -> Result<RelayWall, NlosError> {
        RelayWall::planar(self.n, self.half_width)
    }

    /// The time series of wall point `(iy, ix)`.
    pub fn series(&self, iy: usize, ix: usize) -> &[f64] {
        let p = iy * self.n + ix;
        &self.data[p * self.nt..(p + 1) * self.nt]
    }
}

/// What a planned LCT or f-k migration is built for: the scan's size, half-width and bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanGeometry {
    /// Points per side.
    pub n: usize,
    /// Time bins.
    pub nt: usize,
    /// Half the side of the scanned square, metres.
    pub half_width: f64,
    /// Bin width, seconds.
    pub bin_s: f64,
}

impl ScanGeometry {
    /// `Ok` when `scan` has this geometry (`what` names the planned transform in the error).
    ///
    /// # Errors
    /// A scan of another geometry, naming both.
    pub fn check(&self, scan: &ConfocalScan, what: &str) -> Result<(), NlosError> {
        if scan.geometry() == *self {
            return Ok(());
        }
        Err(NlosError::invalid(
            "scan",
            format!(
                "{} x {} x {}, width {} m, bin {} s",
                scan.n, scan.n, scan.nt, scan.half_width, scan.bin_s
            ),
            format!(
                "this {what} is for {} x {} x {}, width {} m, bin {} s",
                self.n, self.n, self.nt, self.half_width, self.bin_s
            ),
        ))
    }
}

/// Halvings of the time axis in the published LCT processing (`K = 2`).
pub const PUBLISHED_HALVINGS: u32 = 2;

/// Native bins zeroed by the published LCT processing (`z_trim = 600`).
pub const PUBLISHED_Z_TRIM_NATIVE_BINS: usize = 600;

/// `v` halved `k` times with MATLAB's `round` (halves away from zero) after each halving.
fn rounded_halvings(v: usize, k: u32) -> usize {
    let mut x = v as f64;
    for _ in 0..k {
        x = (x / 2.0).round();
    }
    x as usize
}

/// The native bin of the LCT SPAD data, 4 ps (`bin_resolution` in `cnlos_reconstruction.m`).
pub const LCT_NATIVE_BIN_S: f64 = 4e-12;
