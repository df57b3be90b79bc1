//! The LIFT authors' phasor-field back-projection with a coherence factor (Feng et al. 2021,
//! `NLOS_Recon_CUDA.m` and `PhasorField.cu`; `../shared/data/DATA.md` section 3.6): the reference
//! reconstruction of the LIFT wall cubes, on their measured (curved, tilted) wall.
//!
//! The wall cube (time referenced to the wall) is turned into phasor data by the
//! [`VirtualWave`]'s `cos` and `sin` kernels. Then for each voxel `v`, with the laser spot `l`,
//! `r_l = |l - v|` and, for each wall point `p`, `r_p = |p - v|`, `w_p = z_v / (r_p + 1e-6)` and
//! bin `i_p = floor((r_l + r_p) / (c dt) - delay)`, over the points with `0 < i_p < nt`:
//!
//! ```text
//! S = sum_p w_p P[p, i_p]            (complex)
//! Q_re = sum_p (w_p Re P[p, i_p])^2,  Q_im likewise,  n = 1 + (number of such points)
//! CF = sqrt((S_re^2 / Q_re / n)^2 + (S_im^2 / Q_im / n)^2)   (0 unless both Q > 1e-6)
//! I(v) = |S| CF
//! ```
//!
//! The voxel grid is the authors' (`100^3` voxels of 6 mm, the origin `(0, 0, -10 dz)`):
//! their voxel `(nx, ny, nz)` sits at `x = ox - (nx - NX/2) dx`, `y = oy + (ny - NY/2) dx`,
//! `z = oz + nz dz`. clip's grids run along `+x`, so clip's column `ix` is their `NX - 1 - nx`:
//! their figure (the transposed MIP) is clip's front view mirrored left-right. The kernel runs
//! in single precision, as the CUDA code does. (The CUDA kernel leaves `Q` uninitialised and has
//! no `nx < NX` check; here `Q` starts at 0 and only the grid is written.)

use rayon::prelude::*;

use super::virtual_wave::convolve_same;
use super::{NlosError, NlosVolume, RelayWall, VirtualWave, VolumeGrid};

/// Voxels per block of the back-projection's inner loop.
const BLOCK: usize = 256;

/// The authors' reconstruction grid and wave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftPhasorParams {
    /// The virtual wave (48 mm, 3 cycles).
    pub wave: VirtualWave,
    /// Voxels `[NX, NY, NZ]` (100 each).
    pub voxels: [usize; 3],
    /// Voxel size, metres (6 mm in all three directions).
    pub voxel_m: f64,
    /// The grid's `origin` (their `[0, 0, -10 dz]`).
    pub origin: [f64; 3],
}

impl Default for LiftPhasorParams {
    fn default() -> Self {
        LiftPhasorParams {
            wave: VirtualWave::default(),
            voxels: [100, 100, 100],
            voxel_m: 6e-3,
            origin: [0.0, 0.0, -10.0 * 6e-3],
        }
    }
}

impl LiftPhasorParams {
    /// The grid in clip's convention (`dims = [NZ, NY, NX]`, `+x` along columns).
    ///
    /// # Errors
    /// An empty axis or a voxel size that is not positive.
    pub fn grid(&self) -> Result<VolumeGrid, NlosError> {
        let [nx, ny, nz] = self.voxels;
        let d = self.voxel_m;
        VolumeGrid::new(
            [nz, ny, nx],
            [
                self.origin[0] - (nx as f64 - 1.0 - (nx / 2) as f64) * d,
                self.origin[1] - (ny / 2) as f64 * d,
                self.origin[2],
            ],
            [d; 3],
        )
    }
}

/// The phasor data `(re, im)` of `data` (`[points, nt]`), LIFT's convolution with the wave's
/// kernels, in single precision.
///
/// # Errors
/// As [`VirtualWave::lift_kernels`].
pub fn lift_phasor_data(
    data: &[f64],
    nt: usize,
    wave: &VirtualWave,
    bin_m: f64,
) -> Result<(Vec<f32>, Vec<f32>), NlosError> {
    let (cos, sin) = wave.lift_kernels(bin_m)?;
    let reversed = |k: &[f32]| k.iter().rev().map(|&v| f64::from(v)).collect::<Vec<f64>>();
    let (cos, sin) = (reversed(&cos), reversed(&sin));
    let mut re = vec![0.0f32; data.len()];
    let mut im = vec![0.0f32; data.len()];
    re.par_chunks_mut(nt)
        .zip(im.par_chunks_mut(nt))
        .zip(data.par_chunks(nt))
        .for_each_init(
            || vec![0.0; nt],
            |buf, ((r, i), series)| {
                if series.iter().all(|&v| v == 0.0) {
                    r.fill(0.0);
                    i.fill(0.0);
                    return;
                }
                convolve_same(buf, series, &cos);
                for (o, &v) in r.iter_mut().zip(buf.iter()) {
                    *o = v as f32;
                }
                convolve_same(buf, series, &sin);
                for (o, &v) in i.iter_mut().zip(buf.iter()) {
                    *o = v as f32;
                }
            },
        );
    Ok((re, im))
}

/// The authors' phasor back-projection with coherence factor of `data` (`[wall points, nt]`,
/// time referenced to the wall) measured on `wall` with the laser at `laser`, bins of `bin_m`
/// metres and the time-zero correction `delay_bins`.
///
/// # Errors
/// Data of the wrong length or with non-finite values, a non-finite laser position or delay,
/// or the errors of the wave and grid.
pub fn lift_phasor_backprojection(
    data: &[f64],
    nt: usize,
    wall: &RelayWall,
    laser: [f64; 3],
    bin_m: f64,
    delay_bins: f64,
    params: &LiftPhasorParams,
) -> Result<NlosVolume, NlosError> {
    if nt == 0 {
        return Err(NlosError::invalid(
            "time bins",
            0,
            "the time window is empty",
        ));
    }
    if data.len() != wall.len() * nt {
        return Err(NlosError::invalid(
            "wall cube",
            data.len(),
            format!(
                "must hold wall points x bins = {} x {nt} values",
                wall.len()
            ),
        ));
    }
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(NlosError::invalid(
            "wall cube",
            format!("index {i}"),
            "must be finite",
        ));
    }
    if !laser.iter().all(|c| c.is_finite()) || !delay_bins.is_finite() {
        return Err(NlosError::invalid(
            "laser / delay",
            format!("{laser:?} / {delay_bins}"),
            "must be finite",
        ));
    }
    if !(bin_m > 0.0 && bin_m.is_finite()) {
        return Err(NlosError::invalid(
            "bin",
            bin_m,
            "must be positive (metres)",
        ));
    }
    let grid = params.grid()?;
    let (re, im) = lift_phasor_data(data, nt, &params.wave, bin_m)?;
    let [_, ny, nx] = grid.dims;
    let inv_c_dt = (1.0 / bin_m) as f32;
    let delay = delay_bins as f32;
    let last = nt as f32;
    let l = [laser[0] as f32, laser[1] as f32, laser[2] as f32];
    // Wall points outer, voxels inner: one point's series (a few kB) stays in cache while a
    // slab of voxels' sums streams by (the other order misses the cache on every sample). The
    // voxels are held as separate coordinate arrays and the test is turned into a weight of 0
    // or 1, so the arithmetic vectorises; only the two sample loads are scalar.
    let slab = ny * nx;
    let mut values = vec![0.0; grid.len()];
    values
        .par_chunks_mut(slab)
        .enumerate()
        .for_each(|(iz, out)| {
            let mut vx = vec![0.0f32; slab];
            let mut vy = vec![0.0f32; slab];
            let vz = grid.origin[2] as f32 + iz as f32 * grid.spacing[2] as f32;
            let mut rl = vec![0.0f32; slab];
            for i in 0..slab {
                let v = grid.position(iz, i / nx, i % nx);
                vx[i] = v[0] as f32;
                vy[i] = v[1] as f32;
                rl[i] =
                    ((l[0] - vx[i]).powi(2) + (l[1] - vy[i]).powi(2) + (l[2] - vz).powi(2)).sqrt();
            }
            let mut s_re = vec![0.0f32; slab];
            let mut s_im = vec![0.0f32; slab];
            let mut q_re = vec![0.0f32; slab];
            let mut q_im = vec![0.0f32; slab];
            let mut counts = vec![1.0f32; slab];
            for (p, q) in wall.points().iter().enumerate() {
                let (qx, qy, qz) = (q[0] as f32, q[1] as f32, q[2] as f32);
                let dz2 = (qz - vz) * (qz - vz);
                let (sr, si) = (&re[p * nt..(p + 1) * nt], &im[p * nt..(p + 1) * nt]);
                // Blocks of voxels: first the geometry (vectorised), then the sample loads.
                let mut ks = [0u32; BLOCK];
                let mut ws = [0.0f32; BLOCK];
                for start in (0..slab).step_by(BLOCK) {
                    let len = BLOCK.min(slab - start);
                    let (bx, by, bl) = (
                        &vx[start..start + len],
                        &vy[start..start + len],
                        &rl[start..start + len],
                    );
                    for j in 0..len {
                        let rp = ((qx - bx[j]).powi(2) + (qy - by[j]).powi(2) + dz2).sqrt();
                        // floor(x) in (0, nt) is x in [1, nt); then truncation is the floor.
                        let x = (rp + bl[j]) * inv_c_dt - delay;
                        let inside = x >= 1.0 && x < last;
                        ks[j] = if inside { x as u32 } else { 0 };
                        ws[j] = if inside { vz / (rp + 1e-6) } else { 0.0 };
                    }
                    for j in 0..len {
                        let (k, w) = (ks[j] as usize, ws[j]);
                        let (a, b) = (sr[k] * w, si[k] * w);
                        let i = start + j;
                        s_re[i] += a;
                        s_im[i] += b;
                        q_re[i] += a * a;
                        q_im[i] += b * b;
                        counts[i] += if w != 0.0 { 1.0 } else { 0.0 };
                    }
                }
            }
            for (i, o) in out.iter_mut().enumerate() {
                let cf = if q_re[i] > 1e-6 && q_im[i] > 1e-6 {
                    let c_re = s_re[i] * s_re[i] / q_re[i] / counts[i];
                    let c_im = s_im[i] * s_im[i] / q_im[i] / counts[i];
                    (c_re * c_re + c_im * c_im).sqrt()
                } else {
                    0.0
                };
                *o = f64::from((s_re[i] * s_re[i] + s_im[i] * s_im[i]).sqrt() * cf);
            }
        });
    Ok(NlosVolume::new(grid, values))
}
