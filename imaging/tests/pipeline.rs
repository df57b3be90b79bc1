//! Scenes, noise, metrics, the plotter, reconstructions and refocus sweeps, each against an
//! independent expectation (closed forms, statistics, brute-force references).

use std::sync::Arc;

use clip_imaging::clip_camera::ClipCamera;
use clip_imaging::focal_stack::flatten_layers;
use clip_imaging::metrics::{psnr, relative_error};
use clip_imaging::noise::SensorNoise;
use clip_imaging::plot::{pareto_front, scatter_figure, Point, ScatterPanel};
use clip_imaging::reconstruction::{
    PriorKind, ReconstructionParams, Reconstructor, SolverKind, WarmStart,
};
use clip_imaging::scene::{Layer, LayeredScene};
use clip_operators::embodiments::{
    measured_thetas_deg, FieldOfView, LensletProjection, ShearKind, ViewGeometry,
};
use clip_operators::random::SplitMix64;
use clip_operators::{LinearOperator, SharedOperator};
use clip_solvers::Monitor;

fn camera(n: usize) -> ClipCamera<f64> {
    camera_with_pitch(n, 20e-6)
}

fn camera_with_pitch(n: usize, pitch: f64) -> ClipCamera<f64> {
    let views: Vec<SharedOperator<f64>> = measured_thetas_deg()
        .into_iter()
        .map(|t| {
            Arc::new(LensletProjection::new([n, n], t, n, FieldOfView::InscribedCircle).unwrap())
                as SharedOperator<f64>
        })
        .collect();
    // f/p = 1250 px per metre of baseline per dioptre: 2.5 mm steps give 3.125 px per view at 1 m.
    let geometry = ViewGeometry::linear(7, 2.5e-3, 25e-3, pitch, f64::INFINITY).unwrap();
    ClipCamera {
        views,
        thetas_deg: measured_thetas_deg(),
        geometry,
        image: [n, n],
        shear: ShearKind::Bilinear,
        field_of_view: FieldOfView::InscribedCircle,
    }
}

fn measure(cam: &ClipCamera<f64>, scene: &LayeredScene) -> Vec<f64> {
    let lf = scene.light_field(&cam.geometry).unwrap();
    let n = cam.image[0] * cam.image[1];
    cam.views
        .iter()
        .enumerate()
        .flat_map(|(k, a)| a.apply_alloc(&lf[k * n..(k + 1) * n]))
        .collect()
}

/// In the listed order the measured angles fall steadily along the row, and 99.08 % of the
/// projection shifts a depth change causes are those of an image translation (an independent
/// least-squares fit in Python over the 7 angles gives 0.99082); the demo camera's order leaves
/// none of it to a translation. The figure is independent of the pitch (it scales `u` only).
#[test]
fn the_demo_order_of_the_lenslets_keeps_depth_observable() {
    let listed = camera(32).depth_translation_ambiguity();
    assert!((listed - 0.99082).abs() < 1e-4, "{listed}");
    assert!((camera_with_pitch(32, 7e-6).depth_translation_ambiguity() - listed).abs() < 1e-12);
    let demo = ClipCamera::<f64>::demo_lenslets(32).unwrap();
    assert!(demo.depth_translation_ambiguity() < 1e-3);
    // The same angles in every view: each view's shift is b_k cos(theta), which no common
    // translation (the same shift in every view) explains, as the views are centred.
    let same = ClipCamera::<f64>::lenslet_row(32, &[10.0; 7]).unwrap();
    assert!(same.depth_translation_ambiguity() < 1e-12);
}

#[test]
fn occlusion_compositing_and_parallax_follow_their_closed_forms() {
    let n = 16;
    let back = Layer {
        radiance: vec![0.25; n * n],
        alpha: vec![1.0; n * n],
        depth: 4.0,
    };
    let mut alpha = vec![0.0; n * n];
    let mut rad = vec![0.0; n * n];
    for p in [5 * n + 5, 5 * n + 6, 6 * n + 5] {
        alpha[p] = 1.0;
        rad[p] = 0.75;
    }
    alpha[10 * n + 10] = 0.5;
    rad[10 * n + 10] = 1.0;
    let scene = LayeredScene::new(
        [n, n],
        vec![
            back,
            Layer {
                radiance: rad,
                alpha,
                depth: 1.0,
            },
        ],
    )
    .unwrap();
    let img = scene.reference_image();
    assert_eq!(img[5 * n + 5], 0.75);
    assert_eq!(img[0], 0.25);
    assert_eq!(img[10 * n + 10], 0.5 * 1.0 + 0.5 * 0.25); // half-transparent over the background
                                                          // Views 1 m away from focus at 1/(1250 * 2.5e-3) m per pixel: an integer shift of 1 px per
                                                          // view step for the near layer, 0.25 px for the far one.
    let geometry = ViewGeometry::linear(3, 2.5e-3 / 3.125, 25e-3, 20e-6, f64::INFINITY).unwrap();
    let lf = scene.light_field(&geometry).unwrap();
    let (left, centre) = (&lf[..n * n], &lf[n * n..2 * n * n]);
    assert_eq!(centre, &img[..], "the middle view is the reference view");
    let d = geometry.shear(0, 1.0).unwrap();
    assert!((d[1] - 1.0).abs() < 1e-12, "shear {d:?}");
    // The near pixel at (5, 5) appears one column to the right in the left view.
    assert!((left[5 * n + 6] - 0.75).abs() < 1e-12);
    assert!(LayeredScene::new([n, n], vec![]).is_err());
    let bad = Layer {
        radiance: vec![0.0; 3],
        alpha: vec![1.0; 3],
        depth: 1.0,
    };
    assert!(LayeredScene::new([n, n], vec![bad]).is_err());
    let neg = Layer {
        radiance: vec![0.0; n * n],
        alpha: vec![1.0; n * n],
        depth: -1.0,
    };
    assert!(LayeredScene::new([n, n], vec![neg]).is_err());
    assert!(LayeredScene::two_depths(8).is_err());
}

#[test]
fn sensor_noise_has_poisson_and_read_statistics_and_is_reproducible() {
    let mut rng = SplitMix64::new(1);
    for mean in [0.3, 4.0, 25.0, 400.0] {
        let draws: Vec<f64> = (0..200_000).map(|_| rng.poisson(mean)).collect();
        let m = draws.iter().sum::<f64>() / draws.len() as f64;
        let v = draws.iter().map(|d| (d - m).powi(2)).sum::<f64>() / draws.len() as f64;
        // Standard error of the mean sqrt(mean / N); of the variance about mean sqrt(2 / N).
        assert!(
            (m - mean).abs() < 5.0 * (mean / 2e5).sqrt(),
            "mean {m} for {mean}"
        );
        assert!((v / mean - 1.0).abs() < 0.03, "variance {v} for {mean}");
    }
    let noise = SensorNoise::new(100.0, 3.0).unwrap();
    let clean = vec![2.0; 100_000];
    let mut a = clean.clone();
    noise.apply(&mut a, 9);
    let mut b = clean.clone();
    noise.apply(&mut b, 9);
    assert_eq!(a, b, "same seed, same noise");
    let var = a.iter().map(|v| (v - 2.0).powi(2)).sum::<f64>() / a.len() as f64;
    let want = (100.0 * 2.0 + 9.0) / 1e4; // (g v + sigma_r^2) / g^2
    assert!((var / want - 1.0).abs() < 0.03, "variance {var} vs {want}");
    assert!(SensorNoise::new(0.0, 1.0).is_err());
    assert!(SensorNoise::new(1.0, f64::NAN).is_err());
}

#[test]
fn metrics_match_their_definitions() {
    let truth = [0.0, 0.5, 1.0, 0.25];
    let x = [0.1, 0.5, 0.8, 0.25];
    let mse: f64 = (0.01 + 0.04) / 4.0;
    assert!((psnr(&x, &truth, 1.0) - 10.0 * (1.0 / mse).log10()).abs() < 1e-12);
    assert!((psnr(&x, &truth, 2.0) - 10.0 * (4.0 / mse).log10()).abs() < 1e-12);
    let want = (0.05f64 / (0.25 + 1.0 + 0.0625)).sqrt();
    assert!((relative_error(&x, &truth) - want).abs() < 1e-12);
    assert!(psnr(&truth, &truth, 1.0).is_infinite());
}

/// The library's simulation is the light-field model `blockdiag(A_k)` applied to the scene's light
/// field, plus the sensor noise: the same numbers as applying each view to its own slice by hand.
#[test]
fn the_camera_simulates_through_the_light_field_model() {
    let n = 24;
    let cam = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    assert_eq!(
        cam.geometry,
        camera_with_pitch(n, 20e-6 * 128.0 / n as f64).geometry
    );
    let scene = LayeredScene::two_depths(n).unwrap();
    let noise = SensorNoise::new(80.0, 2.0).unwrap();
    let got = cam.simulate(&scene, &noise, 9).unwrap();
    let mut want = measure(&cam, &scene);
    noise.apply(&mut want, 9);
    assert_eq!(got, want);
    // The field of view is the lenslets' inscribed circle.
    let mask = cam.field_of_view_mask();
    let c = (n as f64 - 1.0) / 2.0;
    for (p, &inside) in mask.iter().enumerate() {
        let (r, q) = ((p / n) as f64 - c, (p % n) as f64 - c);
        assert_eq!(
            inside,
            (r * r + q * q).sqrt() <= n as f64 / 2.0,
            "pixel {p}"
        );
    }
    // A scene of another size is refused.
    let small = LayeredScene::two_depths(16).unwrap();
    assert!(cam.simulate(&small, &noise, 9).is_err());
}

#[test]
fn pareto_front_and_figure() {
    // (time, quality): 0 and 2 and 3 are optimal; 1 is dominated by 0, 4 by 3.
    let pts = [(1.0, 10.0), (2.0, 9.0), (3.0, 12.0), (0.5, 5.0), (0.6, 4.0)];
    assert_eq!(pareto_front(&pts), vec![0, 2, 3]);
    let panel = ScatterPanel {
        title: "TEST".into(),
        x_label: "time (s)".into(),
        y_label: "PSNR (dB)".into(),
        points: pts
            .iter()
            .enumerate()
            .map(|(i, &(t, v))| Point {
                seconds: t,
                value: v,
                colour: [255, 0, 0],
                square: i % 2 == 0,
                filled: true,
                pareto: [0, 2, 3].contains(&i),
            })
            .collect(),
    };
    let legend = [("A".into(), [255, 0, 0]), ("B".into(), [0, 0, 255])];
    let fig = scatter_figure(&[panel], &legend, "NOTE").unwrap();
    // Some pixels are red markers and some black text or lines.
    assert!(fig.pixels().chunks(3).any(|c| c == [255, 0, 0]));
    assert!(fig.pixels().chunks(3).any(|c| c == [0, 0, 0]));
    // The legend hides no point: its entries (B's blue is no point's colour) lie right of the
    // 560-pixel panel, in the legend's own strip.
    let (w, _) = fig.size();
    let blue: Vec<u32> = fig
        .pixels()
        .chunks(3)
        .enumerate()
        .filter(|(_, c)| *c == [0, 0, 255])
        .map(|(i, _)| i as u32 % w)
        .collect();
    assert!(
        !blue.is_empty() && blue.iter().all(|&x| x >= 560),
        "{blue:?}"
    );
    let dir = std::env::temp_dir().join(format!("clip-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fig.png");
    fig.write_png(&path).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let reader = decoder.read_info().unwrap();
    assert_eq!(reader.info().color_type, png::ColorType::Rgb);
    let (w, h) = fig.size();
    assert_eq!(
        (
            reader.info().width,
            reader.info().height,
            fig.pixels().len()
        ),
        (w, h, (w * h * 3) as usize)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_solver_and_prior_improves_on_the_adjoint_of_a_single_plane() {
    let n = 32;
    let cam = camera(n);
    let scene = LayeredScene::two_depths(n).unwrap().flattened(1.0).unwrap();
    let mut f = measure(&cam, &scene);
    SensorNoise::new(200.0, 2.0).unwrap().apply(&mut f, 4);
    let truth = scene.reference_image();
    let rec = Reconstructor::new(cam.model(1.0).unwrap(), [n, n], None).unwrap();
    let adjoint = psnr(&rec.adjoint_estimate(&f), &truth, 1.0);
    for solver in [SolverKind::Fista, SolverKind::Pdhg, SolverKind::Admm] {
        for (prior, weight) in [(PriorKind::Tv, 0.3), (PriorKind::Wavelet, 0.5)] {
            let p = ReconstructionParams {
                solver,
                prior,
                weight,
                max_iter: 60,
                tol: 0.0,
            };
            let r = rec
                .solve(&f, &p, None, &mut Monitor::new().objective_every(0))
                .unwrap();
            let db = psnr(&r.image, &truth, 1.0);
            assert!(
                db > adjoint + 1.0,
                "{solver:?} {prior:?}: {db:.2} dB vs adjoint {adjoint:.2}"
            );
            assert_eq!(r.summary.iterations, 60);
        }
    }
    // Bad input is a typed error.
    let p = ReconstructionParams::default();
    assert!(rec.solve(&f[1..], &p, None, &mut Monitor::new()).is_err());
    assert!(rec
        .solve(
            &f,
            &ReconstructionParams { weight: 0.0, ..p },
            None,
            &mut Monitor::new()
        )
        .is_err());
    let mut nan = f.clone();
    nan[3] = f64::NAN;
    assert!(rec.solve(&nan, &p, None, &mut Monitor::new()).is_err());
    let short = WarmStart {
        image: vec![0.0; 3],
        dual: None,
    };
    assert!(rec.solve(&f, &p, Some(short), &mut Monitor::new()).is_err());
    let fista_stack = ReconstructionParams {
        solver: SolverKind::Fista,
        ..p
    };
    let layered =
        Reconstructor::new(cam.layered_model(&[1.0, 3.0]).unwrap(), [2, n, n], None).unwrap();
    assert!(layered
        .solve(&f, &fista_stack, None, &mut Monitor::new())
        .is_err());
}

#[test]
fn warm_starts_across_depths_save_iterations_and_change_nothing_else() {
    let n = 32;
    // The demo's parallax scaled to 32 pixels (the pitch grows as the image shrinks).
    let cam = camera_with_pitch(n, 80e-6);
    let scene = LayeredScene::two_depths(n).unwrap();
    let mut f = measure(&cam, &scene);
    SensorNoise::new(200.0, 2.0).unwrap().apply(&mut f, 5);
    let depths = [4.0, 3.0, 2.0, 1.5, 1.0, 0.8];
    let params = ReconstructionParams {
        weight: 0.3,
        max_iter: 2000,
        tol: 1e-3,
        ..Default::default()
    };
    let warm = cam.focal_stack(&f, &depths, &params, true, |_| {}).unwrap();
    let cold = cam
        .focal_stack(&f, &depths, &params, false, |_| {})
        .unwrap();
    assert_eq!(
        warm.iterations[0], cold.iterations[0],
        "the first depth starts cold either way"
    );
    let (w, c): (usize, usize) = (warm.iterations.iter().sum(), cold.iterations.iter().sum());
    assert!(
        (w as f64) < 0.8 * c as f64,
        "warm {w} vs cold {c} iterations"
    );
    // Both reach the same tolerance, so the images agree to about the tolerance.
    for (a, b) in warm.images.iter().zip(&cold.images) {
        assert!(relative_error(a, b) < 0.05, "{}", relative_error(a, b));
    }
    assert!(cam.focal_stack(&f, &[], &params, true, |_| {}).is_err());
}

#[test]
fn flatten_layers_sums_and_picks_the_dominant_layer() {
    let stack = [1.0, 0.0, 0.5, 0.2, 0.0, 2.0, 0.1, 0.1];
    let (sum, index) = flatten_layers(&stack, 4).unwrap();
    // Layer 0 is [1, 0, 0.5, 0.2], layer 1 is [0, 2, 0.1, 0.1].
    for (s, want) in sum.iter().zip([1.0, 2.0, 0.6, 0.3]) {
        assert!((s - want).abs() < 1e-15);
    }
    assert_eq!(index, vec![0, 1, 0, 0]);
    assert!(flatten_layers(&stack, 3).is_err());
}

/// LIFT's `frames.png`: one hot pixel (100) beside a lit patch (1.0) sets the scale to the patch's
/// level, not the hot pixel's (the 99.5th percentile; the old strip divided by the largest value
/// and drew the patch at 1 % of white: the outside check measured a mean of 2.7 of 255), and the
/// strip is one titled panel per frame, side by side; a blank cube still draws.
#[test]
fn lift_frames_are_scaled_to_the_light_not_to_one_hot_pixel() {
    use clip_imaging::lift::WallCubeFiles;
    let (side, nt) = (16, 8);
    let mut cube = vec![0.0f32; side * side * nt];
    for p in 0..60 {
        cube[p * nt + 3] = 1.0;
    }
    cube[200 * nt + 3] = 100.0;
    let files = WallCubeFiles {
        cube: &cube,
        side,
        nt,
    };
    assert_eq!(files.strip_scale(&[3]), 1.0);
    assert_eq!(files.strip_scale(&[0]), 1.0, "an empty frame keeps a scale");
    let dir = std::env::temp_dir().join(format!("clip-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (one, three) = (dir.join("one.png"), dir.join("three.png"));
    files.write_strip(&one, &[3], Some(4.6e-12)).unwrap();
    files.write_strip(&three, &[0, 3, 5], None).unwrap();
    // Width and height from the PNG's IHDR chunk (bytes 16-23, big-endian).
    let size = |p: &std::path::Path| {
        let b = std::fs::read(p).unwrap();
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        (be(20), be(16))
    };
    let (h1, w1) = size(&one);
    let (h3, w3) = size(&three);
    assert_eq!((h3, w3), (h1, 3 * w1));
    assert!(files.write_strip(&one, &[], None).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
