//! The hybrid's migration of a wall point cloud to a virtual plane, in the spatial-frequency
//! domain: the plane's angular spectrum computed straight from the points by a non-uniform FFT,
//! with the depth of each point separated by a low-rank expansion.
//!
//! For one temporal frequency (propagation wavenumber `K = kappa k_j`) the field the wall sends
//! into the scene is `U(v) = sum_p P(p) exp(i K |v - p|) / |v - p|`. By Weyl's expansion of the
//! spherical wave into plane waves, for every voxel beyond the wall (`z_v > z_p`),
//!
//! ```text
//! U(v) = (i / 2 pi) int A(k) exp(i (k . v_xy + kz (z_v - z_a))) / kz d^2k,
//! A(k) = sum_p P(p) exp(-i k . (p_xy - o)) exp(-i kz (z_p - z_a)),   kz = sqrt(K^2 - |k|^2),
//! ```
//!
//! so `A` is the angular spectrum of a field on the virtual plane `z = z_a` (the wall's field
//! continued back to the plane) from which the Rayleigh-Sommerfeld step of
//! [`reconstruct_from_aperture`](super::reconstruct_from_aperture) gives every voxel, exactly up
//! to the sampling of `k` (evanescent components, `|k| > K`, are dropped: they do not reach the
//! scene). This is the CLIP paper's migration to a virtual plane; computed point by point on the
//! plane it costs `O(F N_plane N_wall)`, here `O(F (N_wall w^2 R + R N_plane log N_plane))`.
//!
//! Two steps make `A` a sum of 2-D FFTs:
//!
//! - **Depth separation.** With `delta = z_p - z_a` in `[0, D]` and `kz` in `[0, K_max]`,
//!   `exp(-i kz delta) ~ sum_r c_r(delta) phi_r(kz)` by the truncated SVD of the matrix
//!   `exp(-i kz_l delta_i)` on grids that sample both oscillations four times per period: the
//!   rank is about `2 K_max D / pi` plus a few, and the kept singular values bound the error
//!   (RMS below `1e-4` of the unit entries). Then
//!   `A(k) = sum_r phi_r(kz(k)) sum_p P(p) c_r(delta_p) exp(-i k . (p_xy - o))`, and each inner
//!   sum is a 2-D type-1 non-uniform DFT.
//! - **Non-uniform FFT** (Dutt and Rokhlin 1993; the "exponential of semicircle" kernel of
//!   Barnett, Magland and af Klinteberg, SIAM J. Sci. Comput. 41 (2019), FINUFFT): each value is
//!   spread with the kernel `psi(t) = exp(beta (sqrt(1 - (2t/w)^2) - 1))` (`w = 4` taps,
//!   `beta = 2.3 w`) onto a grid twice as fine as the plane's, the grid is transformed by FFT, and
//!   the plane's modes are divided by the kernel's Fourier transform (computed by quadrature).
//!   Relative error about `1e-3`, below the data's noise.
//!
//! The plane field is the inverse DFT of `A` on the plane's grid (period `n s`: the plane is
//! given a margin so that what the wall sends sideways does not wrap round).

use clip_operators::transforms::{FftPlan, FftPlanner};
use num_complex::Complex;
use rayon::prelude::*;

use super::rsd::{gather_columns, signed, wavenumbers};
use super::{BandBin, NlosError};

type C64 = Complex<f64>;
type C32 = Complex<f32>;

/// Taps of the spreading kernel per axis.
const TAPS: usize = 4;
/// The kernel's shape parameter, `2.30 w` (FINUFFT's choice for a grid oversampled twice).
const BETA: f64 = 2.30 * TAPS as f64;
/// The RMS error the depth separation may leave in the unit entries `exp(-i kz delta)`.
const SEPARATION_TOLERANCE: f64 = 1e-4;
/// Samples of each `phi_r(kz)` between `kz = 0` and `K_max` (linear interpolation between them:
/// `phi_r` varies on the scale `1 / D`, so the step `K_max / 2048` leaves an error below
/// `(K_max D / 2048)^2 / 8`).
const PHI_TABLE: usize = 2048;

/// The plane the wall is migrated to: samples `spacing` apart from `origin`, at `z`.
#[derive(Debug, Clone, Copy)]
pub(super) struct VirtualPlane {
    pub z: f64,
    pub origin: [f64; 2],
    pub spacing: f64,
}

/// `exp(-i kz delta) ~ sum_r c_r(delta) phi_r(kz)` for `delta` in `[0, depth]`, `kz` in
/// `[0, k_max]`.
struct DepthSeparation {
    rank: usize,
    /// The `kz_l` samples.
    kz: Vec<f64>,
    /// `V[l][r]` (the right singular vectors, row `l`).
    v: Vec<C64>,
    /// `phi_r` at `PHI_TABLE + 1` equally spaced `kz`, `[t][r]`.
    phi: Vec<C64>,
    k_max: f64,
}

impl DepthSeparation {
    fn new(depth: f64, k_max: f64) -> Self {
        let n = ((2.0 * k_max * depth / std::f64::consts::PI).ceil() as usize + 16).max(8);
        let deltas: Vec<f64> = (0..n).map(|i| depth * i as f64 / (n - 1) as f64).collect();
        let kz: Vec<f64> = (0..n).map(|l| k_max * l as f64 / (n - 1) as f64).collect();
        let a = nalgebra::DMatrix::<C64>::from_fn(n, n, |i, l| {
            C64::from_polar(1.0, -kz[l] * deltas[i])
        });
        let svd = a.svd(true, true);
        let (u, v_t) = (
            svd.u.expect("SVD with u requested"),
            svd.v_t.expect("SVD with v_t requested"),
        );
        let s = &svd.singular_values;
        let mut order: Vec<usize> = (0..s.len()).collect();
        order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
        // The RMS error of the truncation over the n^2 unit entries.
        let mut tail: f64 = s.iter().map(|x| x * x).sum();
        let mut rank = 0;
        while rank < order.len() && (tail / (n * n) as f64).sqrt() > SEPARATION_TOLERANCE {
            tail -= s[order[rank]] * s[order[rank]];
            rank += 1;
        }
        let rank = rank.max(1);
        let v: Vec<C64> = (0..n)
            .flat_map(|l| {
                let v_t = &v_t;
                order[..rank].iter().map(move |&r| v_t[(r, l)].conj())
            })
            .collect();
        // phi_r(kz) = (1 / s_r) sum_i conj(U_ir) exp(-i kz delta_i): the least-squares fit of
        // exp(-i kz delta) on the c_r (exact at the kz_l).
        let phi: Vec<C64> = (0..=PHI_TABLE)
            .flat_map(|t| {
                let k = k_max * t as f64 / PHI_TABLE as f64;
                let (u, deltas) = (&u, &deltas);
                order[..rank].iter().map(move |&r| {
                    let sum: C64 = deltas
                        .iter()
                        .enumerate()
                        .map(|(i, &d)| u[(i, r)].conj() * C64::from_polar(1.0, -k * d))
                        .sum();
                    sum / s[r]
                })
            })
            .collect();
        DepthSeparation {
            rank,
            kz,
            v,
            phi,
            k_max,
        }
    }

    /// `c_r(delta)` for every `r`, into `out`.
    fn depth_factors(&self, delta: f64, out: &mut [C64]) {
        out.fill(C64::new(0.0, 0.0));
        for (l, &k) in self.kz.iter().enumerate() {
            let e = C64::from_polar(1.0, -k * delta);
            for (o, v) in out
                .iter_mut()
                .zip(&self.v[l * self.rank..(l + 1) * self.rank])
            {
                *o += e * v;
            }
        }
    }

    /// `phi_r(kz)`, linearly interpolated, into `out`.
    fn plane_factors(&self, kz: f64, out: &mut [C64]) {
        let t = (kz / self.k_max * PHI_TABLE as f64).clamp(0.0, PHI_TABLE as f64);
        let i = (t.floor() as usize).min(PHI_TABLE - 1);
        let f = t - i as f64;
        let (a, b) = (
            &self.phi[i * self.rank..(i + 1) * self.rank],
            &self.phi[(i + 1) * self.rank..(i + 2) * self.rank],
        );
        for ((o, a), b) in out.iter_mut().zip(a).zip(b) {
            *o = a * (1.0 - f) + b * f;
        }
    }
}

/// The spreading kernel at `t` spread-grid steps from the point.
fn kernel(t: f64) -> f64 {
    let z = 2.0 * t / TAPS as f64;
    if z.abs() >= 1.0 {
        0.0
    } else {
        (BETA * ((1.0 - z * z).sqrt() - 1.0)).exp()
    }
}

/// The kernel's Fourier transform `int psi(t) exp(-2 pi i xi t) dt` at `xi` cycles per
/// spread-grid step (real: the kernel is even), by the midpoint rule on 400 panels (the kernel
/// is smooth inside its support and vanishes to `exp(-beta)` at its ends).
fn kernel_transform(xi: f64) -> f64 {
    let half = TAPS as f64 / 2.0;
    let panels = 400;
    let h = half / panels as f64;
    2.0 * (0..panels)
        .map(|i| {
            let t = (i as f64 + 0.5) * h;
            kernel(t) * (2.0 * std::f64::consts::PI * xi * t).cos()
        })
        .sum::<f64>()
        * h
}

/// The spread-grid taps of one coordinate `g` (in spread-grid steps, on a periodic grid of
/// `len`): indices and weights.
fn taps(g: f64, len: usize) -> ([usize; TAPS], [f64; TAPS]) {
    let first = (g - TAPS as f64 / 2.0).ceil();
    let mut idx = [0; TAPS];
    let mut w = [0.0; TAPS];
    for a in 0..TAPS {
        let i = first + a as f64;
        w[a] = kernel(i - g);
        idx[a] = (i as i64).rem_euclid(len as i64) as usize;
    }
    (idx, w)
}

/// The angular spectra `A_j` of the module's equation, `[band][my * mx]` on the DFT grid of
/// `modes = [my, mx]` samples of the plane's spacing (period `my s` by `mx s`: the RSD's padded
/// grid), zero outside each frequency's propagation circle, for the points' spectra
/// `spectra[p * band + j]` and the propagation factor `kappa` (`K = kappa k_j`).
///
/// The points must lie over the plane's `[ny, nx]` footprint (the spreading is periodic over
/// the modes' period, which is twice as large).
///
/// # Errors
/// A virtual plane beyond a wall point (`z_p < z_a`).
pub(super) fn migrated_spectra(
    spectra: &[C64],
    points: &[[f64; 3]],
    band: &[BandBin],
    kappa: f64,
    plane: &VirtualPlane,
    [my, mx]: [usize; 2],
) -> Result<Vec<C32>, NlosError> {
    let nb = band.len();
    let (gy, gx) = (2 * my, 2 * mx);
    let s = plane.spacing;
    if let Some(p) = points.iter().find(|p| p[2] < plane.z - 1e-12) {
        return Err(NlosError::invalid(
            "virtual plane",
            plane.z,
            format!("lies beyond the wall point {p:?}"),
        ));
    }
    let depth = points
        .iter()
        .map(|p| p[2] - plane.z)
        .fold(0.0_f64, f64::max);
    let k_max = kappa * band.iter().map(|b| b.wavenumber).fold(0.0, f64::max);
    let sep = DepthSeparation::new(depth, k_max);
    let rank = sep.rank;
    // Per point: its depth factors c_r and its spreading taps (the same for every frequency).
    let mut factors = vec![C64::new(0.0, 0.0); points.len() * rank];
    for (p, f) in points.iter().zip(factors.chunks_exact_mut(rank)) {
        sep.depth_factors(p[2] - plane.z, f);
    }
    let point_taps: Vec<_> = points
        .iter()
        .map(|p| {
            (
                taps(2.0 * (p[1] - plane.origin[1]) / s, gy),
                taps(2.0 * (p[0] - plane.origin[0]) / s, gx),
            )
        })
        .collect();
    // The spread grid's rows that hold data (the others transform to zero).
    let mut occupied = vec![false; gy];
    for (ty, _) in &point_taps {
        for &iy in &ty.0 {
            occupied[iy] = true;
        }
    }
    let occupied: Vec<usize> = (0..gy).filter(|&i| occupied[i]).collect();
    // The kernel correction of the modes, per axis.
    let correction = |n: usize, g: usize| -> Vec<f64> {
        (0..n)
            .map(|i| 1.0 / kernel_transform(signed(i, n) as f64 / g as f64))
            .collect()
    };
    let (cy, cx) = (correction(my, gy), correction(mx, gx));
    let mut planner = FftPlanner::<f32>::new();
    let (fgx, fgy): (FftPlan<f32>, FftPlan<f32>) = (planner.forward(gx), planner.forward(gy));
    let scratch_len = fgx.scratch_len().max(fgy.scratch_len());
    let (kxs, kys) = (wavenumbers(mx, s), wavenumbers(my, s));
    let mut out = vec![C32::new(0.0, 0.0); nb * my * mx];
    out.par_chunks_mut(my * mx).enumerate().for_each_init(
        || Work::new(gy * gx, rank, my * mx, gy * mx, scratch_len),
        |work, (j, out)| {
            let k = kappa * band[j].wavenumber;
            // Spread P_j(p) c_r(delta_p) for every r into rows `[iy][r][ix]` (each row of each
            // r contiguous for the first FFT pass).
            work.grid.fill(C32::new(0.0, 0.0));
            for (p, ((ty, tx), f)) in point_taps
                .iter()
                .zip(factors.chunks_exact(rank))
                .enumerate()
            {
                let value = spectra[p * nb + j];
                for (v, c) in work.values.iter_mut().zip(f) {
                    let x = value * c;
                    *v = C32::new(x.re as f32, x.im as f32);
                }
                for (&iy, &wy) in ty.0.iter().zip(&ty.1) {
                    for (r, v) in work.values.iter().enumerate() {
                        let row = &mut work.grid[(iy * rank + r) * gx..(iy * rank + r + 1) * gx];
                        let vy = v * wy as f32;
                        for (&ix, &wx) in tx.0.iter().zip(&tx.1) {
                            row[ix] += vy * wx as f32;
                        }
                    }
                }
            }
            // The first pass over the occupied rows.
            for &iy in &occupied {
                for row in work.grid[iy * rank * gx..(iy + 1) * rank * gx].chunks_exact_mut(gx) {
                    fgx.process_with_scratch(row, &mut work.scratch);
                }
            }
            // The columns and rows of the modes inside the propagation circle.
            let columns: Vec<usize> = (0..mx).filter(|&ix| kxs[ix] * kxs[ix] < k * k).collect();
            let spread_columns: Vec<usize> = columns
                .iter()
                .map(|&ix| signed(ix, mx).rem_euclid(gx as i64) as usize)
                .collect();
            let kys = &kys;
            let rows_of = |ix: usize| {
                let room = k * k - kxs[ix] * kxs[ix];
                (0..my).filter(move |&iy| kys[iy] * kys[iy] < room)
            };
            // For each r: the second pass on those columns, kept at the circle's modes.
            for r in 0..rank {
                gather_columns(
                    &work.grid,
                    r * gx,
                    rank * gx,
                    gy,
                    &spread_columns,
                    &mut work.columns,
                );
                let modes_r = &mut work.rank_modes[r * my * mx..(r + 1) * my * mx];
                for (&ix, col) in columns.iter().zip(work.columns.chunks_exact_mut(gy)) {
                    fgy.process_with_scratch(col, &mut work.scratch);
                    for iy in rows_of(ix) {
                        let row = signed(iy, my).rem_euclid(gy as i64) as usize;
                        modes_r[iy * mx + ix] = col[row];
                    }
                }
            }
            // A_j = sum_r phi_r(kz) (mode of r), corrected for the kernel.
            out.fill(C32::new(0.0, 0.0));
            for &ix in &columns {
                for iy in rows_of(ix) {
                    let m = iy * mx + ix;
                    let kz2 = k * k - kxs[ix] * kxs[ix] - kys[iy] * kys[iy];
                    sep.plane_factors(kz2.sqrt(), &mut work.phi);
                    let sum: C64 = (0..rank)
                        .map(|r| {
                            let f = work.rank_modes[r * my * mx + m];
                            work.phi[r] * C64::new(f64::from(f.re), f64::from(f.im))
                        })
                        .sum();
                    let a = sum * (cy[iy] * cx[ix]);
                    out[m] = C32::new(a.re as f32, a.im as f32);
                }
            }
        },
    );
    Ok(out)
}

/// One task's buffers, sized once (single precision: the kernel's error is 1e-3).
struct Work {
    /// The spread grid, `[iy][r][ix]`.
    grid: Vec<C32>,
    /// `P_j(p) c_r(delta_p)`.
    values: Vec<C32>,
    /// `phi_r(kz)`.
    phi: Vec<C64>,
    /// Each `r`'s grid at the modes, `[r][mode]`.
    rank_modes: Vec<C32>,
    /// One `r`'s mode columns after the first pass, `[column][iy]`.
    columns: Vec<C32>,
    scratch: Vec<C32>,
}

impl Work {
    fn new(grid: usize, rank: usize, modes: usize, columns: usize, scratch: usize) -> Self {
        let zero = C32::new(0.0, 0.0);
        Work {
            grid: vec![zero; grid * rank],
            values: vec![zero; rank],
            phi: vec![C64::new(0.0, 0.0); rank],
            rank_modes: vec![zero; modes * rank],
            columns: vec![zero; columns],
            scratch: vec![zero; scratch],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The depth separation reproduces `exp(-i kz delta)` off its sample grids.
    #[test]
    fn depth_separation_is_accurate_between_samples() {
        let sep = DepthSeparation::new(0.15, 260.0);
        let mut c = vec![C64::new(0.0, 0.0); sep.rank];
        let mut phi = c.clone();
        let mut worst: f64 = 0.0;
        for i in 0..97 {
            let delta = 0.15 * (i as f64 + 0.37) / 97.0;
            sep.depth_factors(delta, &mut c);
            for l in 0..89 {
                let kz = 260.0 * (l as f64 + 0.61) / 89.0;
                sep.plane_factors(kz, &mut phi);
                let approx: C64 = c.iter().zip(&phi).map(|(a, b)| a * b).sum();
                worst = worst.max((approx - C64::from_polar(1.0, -kz * delta)).norm());
            }
        }
        assert!(worst < 2e-3, "worst error {worst} at rank {}", sep.rank);
        assert!(sep.rank < 40, "rank {}", sep.rank);
    }

    /// A flat wall needs one term.
    #[test]
    fn a_flat_wall_has_rank_one() {
        assert_eq!(DepthSeparation::new(0.0, 200.0).rank, 1);
    }

    /// The migrated spectra equal the direct sum `A(k)` of the module's equation.
    #[test]
    fn migration_matches_the_direct_angular_spectrum() {
        let plane = VirtualPlane {
            z: -0.05,
            origin: [-0.3, -0.25],
            spacing: 0.02,
        };
        let [my, mx] = [54, 64];
        // Points scattered over the plane's footprint at depths 0..0.08 m beyond it.
        let points: Vec<[f64; 3]> = (0..150)
            .map(|i| {
                let f = i as f64;
                [
                    -0.25 + 0.5 * ((f * 0.618_034) % 1.0),
                    -0.2 + 0.4 * ((f * 0.414_214) % 1.0),
                    -0.05 + 0.08 * ((f * 0.732_051) % 1.0),
                ]
            })
            .collect();
        let band = [
            BandBin {
                bin: 3,
                wavenumber: 60.0,
                weight: 1.0,
            },
            BandBin {
                bin: 4,
                wavenumber: 90.0,
                weight: 1.0,
            },
        ];
        let spectra: Vec<C64> = (0..points.len() * 2)
            .map(|i| C64::new((i as f64 * 0.37).sin(), (i as f64 * 0.91).cos()))
            .collect();
        let modes = migrated_spectra(&spectra, &points, &band, 1.0, &plane, [my, mx]).unwrap();
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (j, b) in band.iter().enumerate() {
            let k = b.wavenumber;
            for iy in 0..my {
                for ix in 0..mx {
                    let kx = two_pi * signed(ix, mx) as f64 / (mx as f64 * plane.spacing);
                    let ky = two_pi * signed(iy, my) as f64 / (my as f64 * plane.spacing);
                    let kz2 = k * k - kx * kx - ky * ky;
                    let got = modes[j * my * mx + iy * mx + ix];
                    if kz2 <= 0.0 {
                        assert_eq!(got, C32::new(0.0, 0.0));
                        continue;
                    }
                    let kz = kz2.sqrt();
                    let direct: C64 = points
                        .iter()
                        .enumerate()
                        .map(|(p, q)| {
                            spectra[p * 2 + j]
                                * C64::from_polar(
                                    1.0,
                                    -(kx * (q[0] - plane.origin[0])
                                        + ky * (q[1] - plane.origin[1])
                                        + kz * (q[2] - plane.z)),
                                )
                        })
                        .sum();
                    let got = C64::new(f64::from(got.re), f64::from(got.im));
                    worst = worst.max((direct - got).norm());
                    scale = scale.max(direct.norm());
                }
            }
        }
        // Measured: 3.6e-4 of the largest mode (the kernel's 1e-3 class, summed over 150
        // points, in single precision).
        assert!(worst < 3e-3 * scale, "worst {worst} of {scale}");
    }
}
