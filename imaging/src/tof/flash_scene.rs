//! [`FlashScene`]: texture-less patches lit by a flash laser co-located with a pinhole camera,
//! and their transient images from ray and pulse geometry ([`simulate_transient`]).

use nalgebra::{Point2, Point3, Vector3};

use super::pulse::PulseKernel;
use clip_operators::physics::SPEED_OF_LIGHT;

use crate::cameras::PinholeCamera;
use crate::time_axis::TimeAxis;
use crate::ImagingError;

/// A flat rectangle `{c + alpha a + beta b : |alpha|, |beta| <= 1}` (`a` and `b` its orthogonal
/// half-axes, metres) of diffuse reflectance `albedo` in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    centre: Point3<f64>,
    half_a: Vector3<f64>,
    half_b: Vector3<f64>,
    normal: Vector3<f64>,
    /// `1 / |a|^2` and `1 / |b|^2`, for the hit test of every ray.
    inverse_lengths_sq: (f64, f64),
    albedo: f64,
}

impl Patch {
    /// The rectangle with centre `centre` and half-axes `half_a`, `half_b`.
    ///
    /// # Errors
    /// Coordinates that are not finite, half-axes that are zero or not orthogonal (to 1e-9 of
    /// their lengths), an albedo outside `[0, 1]`.
    pub fn new(
        centre: Point3<f64>,
        half_a: Vector3<f64>,
        half_b: Vector3<f64>,
        albedo: f64,
    ) -> Result<Self, ImagingError> {
        let finite = centre
            .iter()
            .chain(half_a.iter())
            .chain(half_b.iter())
            .all(|c| c.is_finite());
        let (la, lb) = (half_a.norm(), half_b.norm());
        if !finite || la == 0.0 || lb == 0.0 || half_a.dot(&half_b).abs() > 1e-9 * la * lb {
            return Err(ImagingError::invalid(
                "patch",
                format!("centre {centre:?}, half-axes {half_a:?}, {half_b:?}"),
                "needs finite coordinates and two non-zero orthogonal half-axes",
            ));
        }
        if !(0.0..=1.0).contains(&albedo) {
            return Err(ImagingError::invalid("albedo", albedo, "must be in [0, 1]"));
        }
        Ok(Patch {
            centre,
            half_a,
            half_b,
            normal: half_a.cross(&half_b) / (la * lb),
            inverse_lengths_sq: (1.0 / (la * la), 1.0 / (lb * lb)),
            albedo,
        })
    }

    /// The distance `s > 0` along the unit ray `o + s d` to the patch, if it hits it.
    fn hit(&self, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
        let nd = self.normal.dot(d);
        if nd.abs() < 1e-12 {
            return None;
        }
        let s = self.normal.dot(&(self.centre - o)) / nd;
        if s.is_nan() || s <= 0.0 {
            return None;
        }
        let q = o + d * s - self.centre;
        let alpha = q.dot(&self.half_a) * self.inverse_lengths_sq.0;
        let beta = q.dot(&self.half_b) * self.inverse_lengths_sq.1;
        (alpha.abs() <= 1.0 && beta.abs() <= 1.0).then_some(s)
    }
}

/// Patches in world coordinates (boxes are six patches, [`FlashScene::add_box`]); rays that miss
/// them all see nothing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FlashScene {
    patches: Vec<Patch>,
}

impl FlashScene {
    /// A scene of `patches`.
    pub fn new(patches: Vec<Patch>) -> Self {
        FlashScene { patches }
    }

    /// Adds the six faces of the axis-aligned box `centre +- half` (half-sizes in metres).
    ///
    /// # Errors
    /// As [`Patch::new`].
    pub fn add_box(
        &mut self,
        centre: Point3<f64>,
        half: Vector3<f64>,
        albedo: f64,
    ) -> Result<(), ImagingError> {
        let axes = [
            Vector3::new(half.x, 0.0, 0.0),
            Vector3::new(0.0, half.y, 0.0),
            Vector3::new(0.0, 0.0, half.z),
        ];
        for k in 0..3 {
            let (a, b) = (axes[(k + 1) % 3], axes[(k + 2) % 3]);
            for sign in [-1.0, 1.0] {
                self.patches
                    .push(Patch::new(centre + axes[k] * sign, a, b, albedo)?);
            }
        }
        Ok(())
    }

    /// The patches.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// The nearest hit of a unit ray: its distance and the patch.
    pub(crate) fn first_hit(&self, o: &Point3<f64>, d: &Vector3<f64>) -> Option<(f64, &Patch)> {
        self.patches
            .iter()
            .filter_map(|p| p.hit(o, d).map(|s| (s, p)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}

/// Settings of [`simulate_transient`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientParams {
    /// The transient's time bins (bin `b` centred at `t0_s + b dt_s` after the pulse left).
    pub time: TimeAxis,
    /// Standard deviation of the laser pulse convolved with the sensor's temporal response
    /// (modelled as one Gaussian), seconds.
    pub pulse_sigma_s: f64,
    /// Expected photons a pixel collects from a unit-albedo patch facing it at 1 m.
    pub photons_at_1m: f64,
    /// Sub-rays per pixel along each axis (the truth is finer than the pixel grid).
    pub supersample: usize,
}

impl Default for TransientParams {
    /// 1016 bins of 4 ps from 3.3 ns (ranges 0.5-1.1 m), a 10 ps pulse, 1000 photons at 1 m,
    /// 4 x 4 sub-rays per pixel.
    fn default() -> Self {
        TransientParams {
            time: TimeAxis {
                bins: 1016,
                dt_s: 4e-12,
                t0_s: 3.3e-9,
                speed_of_light: SPEED_OF_LIGHT,
            },
            pulse_sigma_s: 10e-12,
            photons_at_1m: 1000.0,
            supersample: 4,
        }
    }
}

/// One sub-ray's return, as [`trace_returns`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Return {
    /// The pixel (row-major index) the sub-ray belongs to.
    pub pixel: usize,
    /// Its pixel coordinates `(u, v)` (column, row; pixel centres at integers).
    pub u: f64,
    /// See `u`.
    pub v: f64,
    /// Expected photons.
    pub photons: f64,
    /// Source to surface to camera, seconds.
    pub seconds: f64,
}

/// Where the flash comes from.
#[derive(Debug, Clone, Copy)]
pub enum FlashSource<'a> {
    /// At the camera's centre: every surface the camera sees is lit.
    CoLocated,
    /// Spread over these points (a diffused source), each carrying an equal share of the power;
    /// a point is lit by the samples it sees (shadows tested against the scene).
    Samples(&'a [Point3<f64>]),
}

/// How far off its surface a shadow ray starts, metres (so that it cannot hit that surface).
const SHADOW_OFFSET_M: f64 = 1e-6;

/// Traces `supersample^2` sub-rays per pixel of `camera` (uniform over the pixel's square),
/// those with `keep(u, v)` true, and reports every lit return to `sink`: a sub-ray that hits a
/// patch at `P` (albedo `a`, normal `n`) lit by a source sample `L` at distance `r_L` (direction
/// `d_L`) returns
///
/// ```text
/// photons_at_1m a |n . d_L| / r_L^2 / supersample^2 / samples     at   t = (r_L + |P - C|) / c
/// ```
///
/// (a Lambertian surface: what a pixel collects does not depend on its distance to the camera).
pub fn trace_returns(
    camera: &PinholeCamera,
    scene: &FlashScene,
    source: FlashSource<'_>,
    photons_at_1m: f64,
    supersample: usize,
    keep: impl Fn(f64, f64) -> bool,
    mut sink: impl FnMut(Return),
) {
    let (width, height) = camera.size();
    let s = supersample;
    let per_ray = photons_at_1m / (s * s) as f64;
    for pixel in 0..width * height {
        let (i, j) = (pixel / width, pixel % width);
        for a in 0..s {
            for b in 0..s {
                let u = j as f64 - 0.5 + (b as f64 + 0.5) / s as f64;
                let v = i as f64 - 0.5 + (a as f64 + 0.5) / s as f64;
                if !keep(u, v) {
                    continue;
                }
                let Ok((o, d)) = camera.ray(&Point2::new(u, v)) else {
                    continue;
                };
                let Some((r, patch)) = scene.first_hit(&o, &d) else {
                    continue;
                };
                match source {
                    FlashSource::CoLocated => sink(Return {
                        pixel,
                        u,
                        v,
                        photons: per_ray * patch.albedo * patch.normal.dot(&d).abs() / (r * r),
                        seconds: 2.0 * r / SPEED_OF_LIGHT,
                    }),
                    FlashSource::Samples(points) => {
                        let hit = o + d.into_inner() * r;
                        let share = per_ray / points.len() as f64;
                        for l in points {
                            let to_source = l - hit;
                            let r_l = to_source.norm();
                            let d_l = to_source / r_l;
                            // From just off the surface, so that it cannot shadow itself.
                            let shadowed = scene
                                .first_hit(&(hit + d_l * SHADOW_OFFSET_M), &d_l)
                                .is_some_and(|(s, _)| s < r_l - SHADOW_OFFSET_M);
                            if shadowed || r_l <= 0.0 {
                                continue;
                            }
                            sink(Return {
                                pixel,
                                u,
                                v,
                                photons: share * patch.albedo * patch.normal.dot(&d_l).abs()
                                    / (r_l * r_l),
                                seconds: (r_l + r) / SPEED_OF_LIGHT,
                            });
                        }
                    }
                }
            }
        }
    }
}

/// The most sub-rays per pixel side a simulation takes: 64, so 4096 per pixel (the default is 3).
/// The tracing time grows with its square; beyond this a run takes hours for no visible change.
pub const MAX_SUPERSAMPLE: usize = 64;

impl TransientParams {
    /// `Err` unless these settings can be simulated (see [`simulate_transient`]'s errors).
    ///
    /// # Errors
    /// The first setting out of range, named.
    pub fn check(&self) -> Result<(), ImagingError> {
        let p = self;
        p.time.check()?;
        if p.supersample == 0 {
            return Err(ImagingError::invalid(
                "supersample",
                p.supersample,
                "must be at least 1",
            ));
        }
        if p.supersample > MAX_SUPERSAMPLE {
            return Err(ImagingError::invalid(
                "supersample",
                p.supersample,
                format!(
                "must be at most {MAX_SUPERSAMPLE} ({} sub-rays per pixel; the time grows with \
                 its square)",
                MAX_SUPERSAMPLE * MAX_SUPERSAMPLE
            ),
            ));
        }
        if !(p.pulse_sigma_s.is_finite() && p.pulse_sigma_s > 0.0) {
            return Err(ImagingError::invalid(
                "pulse_sigma_s",
                p.pulse_sigma_s,
                "must be positive and finite",
            ));
        }
        if !(p.photons_at_1m.is_finite() && p.photons_at_1m >= 0.0) {
            return Err(ImagingError::invalid(
                "photons_at_1m",
                p.photons_at_1m,
                "must be non-negative and finite",
            ));
        }
        Ok(())
    }
}

/// The clean transient image, in expected photons, `[height, width, bins]` (time innermost): each
/// of a pixel's `supersample^2` sub-rays (uniform over the pixel's square) that hits a patch at
/// distance `r` with incidence cosine `|n . d|` adds
///
/// ```text
/// photons_at_1m albedo |n . d| / r^2 / supersample^2
/// ```
///
/// photons in a Gaussian pulse of standard deviation `pulse_sigma_s` centred at `t = 2 r / c`
/// (its bin samples normalised to sum 1, so the photons are kept even for a pulse narrower than a
/// bin; bins outside the window lose theirs). Source and camera are co-located (a flash LiDAR),
/// so there is no shadow the camera sees. Add noise with [`SensorNoise`](crate::noise::SensorNoise)
/// at one photon per unit.
///
/// # Errors
/// Zero bins or sub-rays, `dt_s` or `pulse_sigma_s` not positive and finite, `t0_s` not finite,
/// `photons_at_1m` negative or not finite.
pub fn simulate_transient(
    camera: &PinholeCamera,
    scene: &FlashScene,
    params: &TransientParams,
) -> Result<Vec<f64>, ImagingError> {
    params.check()?;
    let p = params;
    let (width, height) = camera.size();
    let (bins, dt_s, t0_s) = (p.time.bins, p.time.dt_s, p.time.t0_s);
    let mut cube = vec![0.0; width * height * bins];
    let mut pulse = PulseKernel::new(p.pulse_sigma_s / dt_s)?;
    trace_returns(
        camera,
        scene,
        FlashSource::CoLocated,
        p.photons_at_1m,
        p.supersample,
        |_, _| true,
        |ret| {
            let line = &mut cube[ret.pixel * bins..(ret.pixel + 1) * bins];
            pulse.deposit(line, (ret.seconds - t0_s) / dt_s, ret.photons);
        },
    );
    Ok(cube)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cameras::{Intrinsics, Pose};

    fn camera(n: usize) -> PinholeCamera {
        PinholeCamera::new(
            Intrinsics::from_field_of_view(n, n, 30.0).unwrap(),
            Pose::default(),
            n,
            n,
        )
        .unwrap()
    }

    /// A fronto-parallel plane at 2 m: every pixel's photons follow `albedo cos / r^2` and its
    /// pulse sits at `2 r / c`, with `r` the centre ray's range (one sub-ray).
    #[test]
    fn a_plane_gives_the_radiometry_and_timing_of_its_geometry() {
        let cam = camera(8);
        let plane = Patch::new(
            Point3::new(0.0, 0.0, 2.0),
            Vector3::new(3.0, 0.0, 0.0),
            Vector3::new(0.0, 3.0, 0.0),
            0.8,
        )
        .unwrap();
        let scene = FlashScene::new(vec![plane]);
        let params = TransientParams {
            time: TimeAxis::new(600, 5e-12, 12.5e-9).unwrap(),
            pulse_sigma_s: 15e-12,
            photons_at_1m: 1e4,
            supersample: 1,
        };
        let cube = simulate_transient(&cam, &scene, &params).unwrap();
        for pixel in 0..64 {
            let (_, d) = cam
                .ray(&Point2::new((pixel % 8) as f64, (pixel / 8) as f64))
                .unwrap();
            let r = 2.0 / d.z;
            let expected = 1e4 * 0.8 * d.z / (r * r);
            let line = &cube[pixel * 600..(pixel + 1) * 600];
            let total: f64 = line.iter().sum();
            assert!((total - expected).abs() < 1e-9 * expected, "pixel {pixel}");
            let mean: f64 = line
                .iter()
                .enumerate()
                .map(|(k, v)| k as f64 * v)
                .sum::<f64>()
                / total;
            let centre = (2.0 * r / SPEED_OF_LIGHT - params.time.t0_s) / params.time.dt_s;
            assert!(
                (mean - centre).abs() < 1e-6,
                "pixel {pixel}: {mean} vs {centre}"
            );
        }
    }

    #[test]
    fn the_nearest_patch_hides_the_one_behind_and_boxes_have_six_faces() {
        let cam = camera(4);
        let mut scene = FlashScene::new(vec![Patch::new(
            Point3::new(0.0, 0.0, 3.0),
            Vector3::new(5.0, 0.0, 0.0),
            Vector3::new(0.0, 5.0, 0.0),
            1.0,
        )
        .unwrap()]);
        scene
            .add_box(Point3::new(0.0, 0.0, 2.0), Vector3::new(2.0, 2.0, 0.1), 0.5)
            .unwrap();
        assert_eq!(scene.patches().len(), 7);
        let params = TransientParams {
            time: TimeAxis::new(1200, 20e-12, 0.0).unwrap(),
            ..TransientParams::default()
        };
        let cube = simulate_transient(&cam, &scene, &params).unwrap();
        // The box's front face at 1.9 m: all photons before the wall's 3 m return.
        let wall_bin = (2.0 * 3.0 / SPEED_OF_LIGHT / 20e-12) as usize;
        for line in cube.chunks_exact(1200) {
            assert!(line[..wall_bin - 50].iter().sum::<f64>() > 0.0);
            assert!(line[wall_bin - 50..].iter().sum::<f64>() < 1e-12);
        }
        assert!(Patch::new(
            Point3::origin(),
            Vector3::x(),
            Vector3::new(1.0, 1.0, 0.0),
            0.5
        )
        .is_err());
        assert!(Patch::new(Point3::origin(), Vector3::x(), Vector3::y(), 1.5).is_err());
        for bad in [
            TransientParams {
                time: TimeAxis {
                    bins: 0,
                    ..params.time
                },
                ..params
            },
            TransientParams {
                time: TimeAxis {
                    dt_s: -1.0,
                    ..params.time
                },
                ..params
            },
            TransientParams {
                pulse_sigma_s: f64::NAN,
                ..params
            },
            TransientParams {
                photons_at_1m: -1.0,
                ..params
            },
        ] {
            assert!(simulate_transient(&cam, &scene, &bad).is_err());
        }
    }
}
