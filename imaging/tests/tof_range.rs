//! Flash-LiDAR range accuracy on simulated transients (issue 15, item 4): range RMSE against
//! photons per pixel and against depth, from [`simulate_transient`] (ray and pulse geometry,
//! `1/r^2`, Poisson noise) through [`range_image`] (log-parabolic sub-bin peak), against the
//! geometric truth. The yardstick is the Cramer-Rao bound of a Gaussian pulse's position with
//! `N` Poisson photons, `sigma_r = (c sigma_t / 2) / sqrt(N)`. Measured (10 ps pulse, 4 ps bins,
//! a wall at 2 m, 24 x 24 pixels): 1.20, 0.55, 0.27, 0.097 mm at 10, 100, 1e3, 1e4 photons,
//! 2.5-6.5x the bound with the 3-bin log-parabola, which uses only the top of a pulse that spans
//! about 15 bins (the test allows 8x); the windowed centroid, the maximum-likelihood position
//! without background, stays at the bound: 0.53, 0.157, 0.048, 0.0149 mm (1.11, 1.05, 1.01,
//! 0.99x; the test allows 1.6x), and 0.036-0.39 mm from 0.5 to 5 m at a fixed source power.

use clip_imaging::cameras::{Intrinsics, PinholeCamera, Pose};
use clip_imaging::noise::SensorNoise;
use clip_imaging::time_axis::TimeAxis;
use clip_imaging::tof::{
    range_image, simulate_transient, FlashScene, Patch, PeakInterpolation, RangeImageParams,
    TransientParams,
};
use clip_operators::physics::SPEED_OF_LIGHT;
use nalgebra::{Point2, Point3, Vector3};

const N: usize = 24;
const SIGMA_T: f64 = 10e-12;
const DT: f64 = 4e-12;

/// Range RMSE (metres) of a wall at `depth` whose pixels collect about `photons` each, and the
/// number of pixels with a return.
fn rmse(depth: f64, photons_at_1m: f64, seed: u64, method: PeakInterpolation) -> (f64, usize) {
    let cam = PinholeCamera::new(
        Intrinsics::from_field_of_view(N, N, 20.0).unwrap(),
        Pose::default(),
        N,
        N,
    )
    .unwrap();
    let wall = Patch::new(
        Point3::new(0.0, 0.0, depth),
        Vector3::new(10.0, 0.0, 0.0),
        Vector3::new(0.0, 10.0, 0.0),
        1.0,
    )
    .unwrap();
    let t_wall = 2.0 * depth / SPEED_OF_LIGHT;
    let params = TransientParams {
        time: TimeAxis::new(400, DT, t_wall - 100.0 * DT).unwrap(),
        pulse_sigma_s: SIGMA_T,
        photons_at_1m,
        supersample: 1,
    };
    let mut cube = simulate_transient(&cam, &FlashScene::new(vec![wall]), &params).unwrap();
    SensorNoise::new(1.0, 0.0).unwrap().apply(&mut cube, seed);
    let img = range_image(
        &cube,
        [N, N, params.time.bins],
        &RangeImageParams {
            dt_s: DT,
            t0_s: params.time.t0_s,
            min_peak: 0.5,
            interpolation: method,
        },
    )
    .unwrap();
    let mut sq = 0.0;
    for (p, &r) in img.range_m.iter().enumerate() {
        let (_, d) = cam
            .ray(&Point2::new((p % N) as f64, (p / N) as f64))
            .unwrap();
        let truth = depth / d.z;
        if r > 0.0 {
            sq += (r - truth).powi(2);
        }
    }
    ((sq / img.returns.max(1) as f64).sqrt(), img.returns)
}

/// The window of the centroid: 8 bins each side, 3.2 pulse widths.
const CENTROID: PeakInterpolation = PeakInterpolation::Centroid { half_width: 8 };

#[test]
fn range_rmse_falls_with_photons_near_the_cramer_rao_bound_and_holds_over_depth() {
    let crlb_1 = 0.5 * SPEED_OF_LIGHT * SIGMA_T; // metres, one photon
    let (mut previous, mut previous_centroid) = (f64::INFINITY, f64::INFINITY);
    for photons in [10.0, 100.0, 1e3, 1e4] {
        // photons_at_1m scaled so that the wall at 2 m gives `photons` per pixel (cos ~ 1).
        let (e, returns) = rmse(2.0, photons * 4.0, 7, PeakInterpolation::Gaussian);
        let (ec, _) = rmse(2.0, photons * 4.0, 7, CENTROID);
        let bound = crlb_1 / photons.sqrt();
        eprintln!(
            "photons {photons:>6}: range RMSE log-parabola {:.4} mm ({:.2}x), centroid {:.4} mm \
             ({:.2}x), Cramer-Rao {:.4} mm, returns {returns}",
            e * 1e3,
            e / bound,
            ec * 1e3,
            ec / bound,
            bound * 1e3,
        );
        assert_eq!(returns, N * N);
        assert!(
            e < previous && ec < previous_centroid,
            "{photons}: not falling"
        );
        assert!(
            e >= 0.8 * bound && e < 8.0 * bound,
            "{photons}: {e} against {bound}"
        );
        assert!(
            ec >= 0.8 * bound && ec < 1.6 * bound,
            "{photons}: centroid {ec} against {bound}"
        );
        (previous, previous_centroid) = (e, ec);
    }
    // Over depth at a fixed source power: photons fall as 1/r^2, and the error grows with r.
    let mut errors = Vec::new();
    for depth in [0.5, 1.0, 2.0, 5.0] {
        let (e, returns) = rmse(depth, 400.0, 11, CENTROID);
        let photons = 400.0 / (depth * depth);
        let bound = crlb_1 / photons.sqrt();
        eprintln!(
            "depth {depth} m: {photons:.0} photons, centroid range RMSE {:.4} mm ({:.2}x), returns {returns}",
            e * 1e3,
            e / bound
        );
        assert!(e < 1.6 * bound, "{depth}: {e}");
        errors.push(e);
    }
    assert!(errors[3] > errors[0], "{errors:?}");
}

/// The whole flash-LiDAR path on a box in front of a wall: transient, range image, points through
/// the intrinsics, PLY and back. Every point lies on the face of the box or on the wall (to the
/// range error), the box's front face holds the pixels it covers, and the PLY keeps it all.
#[test]
fn a_box_before_a_wall_becomes_a_point_cloud_on_their_faces() {
    use clip_imaging::cameras::range_image_to_points;
    use clip_imaging::io::{read_ply_bytes, write_ply_to, PlyFormat};
    let cam = PinholeCamera::new(
        Intrinsics::from_field_of_view(32, 32, 40.0)
            .unwrap()
            .with_distortion(-0.05, 0.0)
            .unwrap(),
        Pose::look_at(
            Point3::new(0.2, -0.1, 0.0),
            Point3::new(0.0, 0.0, 2.0),
            Vector3::new(0.0, -1.0, 0.0),
        )
        .unwrap(),
        32,
        32,
    )
    .unwrap();
    let mut scene = FlashScene::new(vec![Patch::new(
        Point3::new(0.0, 0.0, 2.5),
        Vector3::new(3.0, 0.0, 0.0),
        Vector3::new(0.0, 3.0, 0.0),
        0.9,
    )
    .unwrap()]);
    scene
        .add_box(Point3::new(0.0, 0.0, 1.8), Vector3::new(0.2, 0.2, 0.2), 0.6)
        .unwrap();
    // Ranges 1.3 ... 3.1 m (the wall's far corner is at 2.9 m).
    let params = TransientParams {
        time: TimeAxis::new(3000, DT, 2.0 * 1.3 / SPEED_OF_LIGHT).unwrap(),
        pulse_sigma_s: SIGMA_T,
        photons_at_1m: 2e4,
        supersample: 1,
    };
    let mut cube = simulate_transient(&cam, &scene, &params).unwrap();
    SensorNoise::new(1.0, 0.0).unwrap().apply(&mut cube, 3);
    let img = range_image(
        &cube,
        [32, 32, params.time.bins],
        &RangeImageParams {
            dt_s: DT,
            t0_s: params.time.t0_s,
            min_peak: 2.0,
            interpolation: CENTROID,
        },
    )
    .unwrap();
    assert_eq!(img.returns, 32 * 32);
    let cloud = range_image_to_points(&cam, &img.range_m, Some(&img.reflectance)).unwrap();
    let on_box_front =
        |p: &[f64; 3]| (p[2] - 1.6).abs() < 1e-3 && p[0].abs() <= 0.2 && p[1].abs() <= 0.2;
    let on_wall = |p: &[f64; 3]| (p[2] - 2.5).abs() < 1e-3;
    let on_box_side = |p: &[f64; 3]| {
        (p[2] - 1.8).abs() <= 0.2 + 1e-3
            && ((p[0].abs() - 0.2).abs() < 1e-3 || (p[1].abs() - 0.2).abs() < 1e-3)
    };
    let (mut front, mut wall) = (0, 0);
    for p in cloud.points() {
        assert!(on_box_front(p) || on_wall(p) || on_box_side(p), "{p:?}");
        front += on_box_front(p) as usize;
        wall += on_wall(p) as usize;
    }
    // The front face (0.4 m at 1.6 m) spans 2 atan(0.125) = 14.3 of 40 degrees: about 11 of 32
    // pixels across, some 130 in all.
    assert!(front > 80 && front < 200, "front {front}");
    assert!(wall > 700, "wall {wall}");
    let mut ply = Vec::new();
    write_ply_to(&mut ply, &cloud, PlyFormat::BinaryLittleEndian).unwrap();
    let back = read_ply_bytes(&ply, std::path::Path::new("box.ply")).unwrap();
    assert_eq!(back.points(), cloud.points());
}
