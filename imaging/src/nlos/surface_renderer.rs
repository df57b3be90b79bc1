//! [`SurfaceRenderer`]: transients of a hidden scene rendered from its geometry, independently
//! of the reconstructions' [`TransientModel`](super::TransientModel) and of any voxel grid, so
//! that a method is scored on data it did not generate (no inverse crime).
//!
//! Each planar object is cut into flat Lambertian surface elements of side `s` in its own plane
//! ([`PlanarObject::surface_elements`](super::PlanarObject::surface_elements)), several times
//! finer than the wall spacing and the path per bin. Element `e` (centre `v`, normal `n_v`
//! facing the wall, area `A`, albedo `rho`) lit from the laser spot `l` (normal `n_l`) and seen
//! from wall point `p` (normal `n_p`) adds
//!
//! ```text
//! E(p, e) = rho A / pi  cos(n_l, v - l) cos(n_v, l - v) cos(n_v, p - v) cos(n_p, v - p)
//!           / (|v - l|^2 |v - p|^2)
//! ```
//!
//! (the Lambertian BRDF `rho / pi` with the cosines at both ends of both legs; any cosine that
//! is not positive gives nothing) at the path `|l - v| + |v - p|`; confocally (`l = p`) the path
//! is `2 |v - p|` and `E = rho A / pi cos^2(n_p, v - p) cos^2(n_v, p - v) / |v - p|^4`. A point
//! scatterer of albedo `a` is isotropic: `E = a cos(n_l, v - l) cos(n_p, v - p) / (|v - l|^2
//! |v - p|^2)`, which is the transient model's weight of a voxel of albedo `a` at `v`.
//!
//! The sensor's response is the pulse evaluated at the exact arrival, not a kernel on bins: with
//! `b = (path - d0) / bin` the fractional bin, bin `j` gets `E g(j - b) / sum_k g(k - b)` for
//! `g(t) = exp(-t^2 / (2 sigma^2))` over `|j - b| <= 4 sigma` (bins outside the window are
//! lost); with no pulse (`sigma = 0`) the path is shared between the two bins it falls between.
//! The reconstructions' model instead interpolates the path onto the bins and then convolves
//! with a pulse sampled at whole bins: both keep each contribution's energy and mean arrival,
//! and the model's variance is larger by the interpolation's `f (1 - f)` (`f` the fractional
//! part of `b`), which the tests check.
//!
//! Not modelled (as in the transient model): occlusion between hidden objects, inter-reflections
//! in the hidden scene, and the wall-to-sensor leg.

use rayon::prelude::*;

use crate::memory_budget::{bytes_of, checked_product, memory_shortfall};

use super::{HiddenScene, Illumination, NlosError, RelayWall, TimeAxis};

/// The most surface elements one rendering takes (about 200 MB of them).
pub const MAX_SURFACE_ELEMENTS: f64 = 4e6;

/// Renders transients of a [`HiddenScene`] from its geometry (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceRenderer {
    sample_m: f64,
    pulse_sigma_bins: f64,
}

/// One scatterer of the rendering: position, the normal of a surface element (`None` for an
/// isotropic point) and its weight (`rho A / pi` or the point's albedo).
struct Scatterer {
    position: [f64; 3],
    normal: Option<[f64; 3]>,
    weight: f64,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl SurfaceRenderer {
    /// A renderer with surface elements of side `sample_m` metres and a Gaussian pulse of
    /// standard deviation `pulse_sigma_bins` bins (0: no pulse).
    ///
    /// # Errors
    /// A sample side that is not positive and finite, or a pulse width that is negative or not
    /// finite.
    pub fn new(sample_m: f64, pulse_sigma_bins: f64) -> Result<Self, NlosError> {
        if !(sample_m > 0.0 && sample_m.is_finite()) {
            return Err(NlosError::invalid(
                "surface sample",
                sample_m,
                "must be positive and finite (metres)",
            ));
        }
        if !(pulse_sigma_bins >= 0.0 && pulse_sigma_bins.is_finite()) {
            return Err(NlosError::invalid(
                "pulse width",
                pulse_sigma_bins,
                "must be zero or positive and finite (bins)",
            ));
        }
        Ok(SurfaceRenderer {
            sample_m,
            pulse_sigma_bins,
        })
    }

    /// The side of the surface elements, metres.
    pub fn sample_m(&self) -> f64 {
        self.sample_m
    }

    /// The transient `[wall points, bins]` of `scene` seen from `wall` under `illumination` on
    /// the time axis `time`.
    ///
    /// # Errors
    /// More than [`MAX_SURFACE_ELEMENTS`] surface elements, a transient too large for the
    /// memory, or a laser spot that is not finite or has a zero normal.
    pub fn render(
        &self,
        scene: &HiddenScene,
        wall: &RelayWall,
        illumination: Illumination,
        time: &TimeAxis,
    ) -> Result<Vec<f64>, NlosError> {
        let elements: f64 = scene
            .objects
            .iter()
            .map(|o| o.surface_element_bound(self.sample_m))
            .sum();
        if elements > MAX_SURFACE_ELEMENTS {
            return Err(NlosError::invalid(
                "surface sample",
                self.sample_m,
                format!(
                    "gives about {elements:.2e} surface elements, more than {MAX_SURFACE_ELEMENTS:.0e}"
                ),
            ));
        }
        let need = bytes_of(checked_product(&[wall.len() as u64, time.bins as u64]), 8);
        if let Some(why) = memory_shortfall(need) {
            return Err(NlosError::invalid(
                "transient",
                format!("{} wall points x {} bins", wall.len(), time.bins),
                why,
            ));
        }
        let spot = illumination.unit_spot()?;
        let mut scatterers: Vec<Scatterer> = Vec::new();
        for object in &scene.objects {
            for e in object.surface_elements(self.sample_m) {
                scatterers.push(Scatterer {
                    position: e.position,
                    normal: Some(e.normal),
                    weight: e.albedo * e.area_m2 / std::f64::consts::PI,
                });
            }
        }
        for &(position, albedo) in &scene.points {
            scatterers.push(Scatterer {
                position,
                normal: None,
                weight: albedo,
            });
        }
        // The laser leg of each scatterer: its length and weight (spot illumination only).
        let laser_legs: Vec<(f64, f64)> = match spot {
            None => Vec::new(),
            Some((l, nl)) => scatterers
                .iter()
                .map(|s| {
                    let d = [
                        s.position[0] - l[0],
                        s.position[1] - l[1],
                        s.position[2] - l[2],
                    ];
                    let r = dot(d, d).sqrt();
                    let cos_l = dot(d, nl) / r;
                    let cos_v = s.normal.map_or(1.0, |n| -dot(d, n) / r);
                    let w = if cos_l > 0.0 && cos_v > 0.0 {
                        s.weight * cos_l * cos_v / (r * r)
                    } else {
                        0.0
                    };
                    (r, w)
                })
                .collect(),
        };
        let nt = time.bins;
        let pulse = Pulse::new(self.pulse_sigma_bins);
        let mut out = vec![0.0f64; wall.len() * nt];
        out.par_chunks_mut(nt).enumerate().for_each(|(p, line)| {
            let q = wall.points()[p];
            let np = wall.normals()[p];
            for (i, s) in scatterers.iter().enumerate() {
                // From the wall point to the scatterer.
                let d = [
                    s.position[0] - q[0],
                    s.position[1] - q[1],
                    s.position[2] - q[2],
                ];
                let r2 = dot(d, d);
                let r = r2.sqrt();
                let cos_p = dot(d, np) / r;
                let cos_v = s.normal.map_or(1.0, |n| -dot(d, n) / r);
                if !(cos_p > 0.0 && cos_v > 0.0) {
                    continue;
                }
                let (path, energy) = match spot {
                    None => (2.0 * r, s.weight * (cos_p * cos_v).powi(2) / (r2 * r2)),
                    Some(_) => {
                        let (rl, wl) = laser_legs[i];
                        (rl + r, wl * cos_p * cos_v / r2)
                    }
                };
                if energy > 0.0 {
                    pulse.deposit(line, (path - time.first_path_m()) / time.bin_m(), energy);
                }
            }
        });
        Ok(out)
    }
}

/// The sensor's pulse on the bins: a Gaussian at the exact arrival, or the two-bin split.
struct Pulse {
    sigma: f64,
    /// `exp(-1 / sigma^2)`: the ratio of consecutive ratios of the Gaussian's samples.
    step_ratio: f64,
}

impl Pulse {
    fn new(sigma: f64) -> Self {
        Pulse {
            sigma,
            step_ratio: if sigma > 0.0 {
                (-1.0 / (sigma * sigma)).exp()
            } else {
                0.0
            },
        }
    }

    /// Adds `energy` arriving at fractional bin `b` to `line`.
    fn deposit(&self, line: &mut [f64], b: f64, energy: f64) {
        let nt = line.len() as f64;
        if !b.is_finite() {
            return;
        }
        if self.sigma == 0.0 {
            if b < 0.0 || b >= nt {
                return;
            }
            let k = b.floor();
            let f = b - k;
            let k = k as usize;
            line[k] += energy * (1.0 - f);
            if k + 1 < line.len() {
                line[k + 1] += energy * f;
            }
            return;
        }
        let half = 4.0 * self.sigma;
        let (first, last) = ((b - half).ceil(), (b + half).floor());
        if last < 0.0 || first >= nt {
            return;
        }
        // g(j - b) for j = first..=last by the recurrence g(t + 1) = g(t) ratio(t), ratio(t + 1)
        // = ratio(t) exp(-1 / sigma^2): three exponentials per deposit.
        let two_var = 2.0 * self.sigma * self.sigma;
        let t0 = first - b;
        let g0 = (-(t0 * t0) / two_var).exp();
        let ratio0 = (-(2.0 * t0 + 1.0) / two_var).exp();
        let count = (last - first) as usize + 1;
        let (mut g, mut ratio, mut total) = (g0, ratio0, 0.0);
        for _ in 0..count {
            total += g;
            g *= ratio;
            ratio *= self.step_ratio;
        }
        let scale = energy / total;
        let (mut g, mut ratio) = (g0, ratio0);
        for k in 0..count {
            let j = first + k as f64;
            if j >= 0.0 && j < nt {
                line[j as usize] += scale * g;
            }
            g *= ratio;
            ratio *= self.step_ratio;
        }
    }
}
