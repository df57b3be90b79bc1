//! Zhang calibration on synthetic views with known intrinsics, poses and corner noise (rendered
//! through `cameras::PinholeCamera`, not through the calibration's own projection), and the
//! refusals of degenerate input.

use clip_imaging::calibration::{
    calibrate, read_corner_file, Calibration, CalibrationError, CalibrationParams, CalibrationView,
    CornerFileRecord, RadialDistortion, SyntheticRig,
};
use clip_imaging::cameras::{Intrinsics, Pose};
use clip_imaging::io::write_json;
use clip_imaging::nalgebra::{Point2, Rotation3, Vector3};

fn errors(found: &Intrinsics, truth: &Intrinsics) -> [f64; 6] {
    let (f, t) = (found, truth);
    [
        f.focal().0 - t.focal().0,
        f.focal().1 - t.focal().1,
        f.principal_point().0 - t.principal_point().0,
        f.principal_point().1 - t.principal_point().1,
        f.distortion().0 - t.distortion().0,
        f.distortion().1 - t.distortion().1,
    ]
}

fn std_errors(c: &Calibration) -> [f64; 6] {
    let s = &c.std_errors;
    [
        s.fx,
        s.fy,
        s.cx,
        s.cy,
        s.k1.unwrap_or(0.0),
        s.k2.unwrap_or(0.0),
    ]
}

fn rotation_angle_between(a: &Pose, b: &Pose) -> f64 {
    // |R_a - R_b|_F = 2 sqrt(2) sin(angle / 2), about sqrt(2) times the angle when small
    // (the axis-angle form goes through acos of the trace, NaN at rounding above 1).
    (a.rotation().matrix() - b.rotation().matrix()).norm() / 2f64.sqrt()
}

#[test]
fn noise_free_views_give_the_true_camera_and_poses() {
    let rig = SyntheticRig {
        noise_px: 0.0,
        ..SyntheticRig::default()
    };
    let poses = rig.poses(3).unwrap();
    let views = rig.views_from(&poses, 3).unwrap();
    let c = calibrate(&views, rig.image_size, &CalibrationParams::default()).unwrap();
    assert!(c.converged);
    assert!(c.rms_px < 1e-9, "rms {}", c.rms_px);
    let e = errors(&c.intrinsics, &rig.intrinsics);
    // Rounding of a least-squares fit on pixel coordinates of ~500: 1e-9 px over 1e3 px.
    for (k, (e, scale)) in e
        .iter()
        .zip([800.0, 790.0, 322.0, 238.0, 1.0, 1.0])
        .enumerate()
    {
        assert!(e.abs() <= 1e-8 * scale, "parameter {k}: error {e}");
    }
    for (v, (found, truth)) in c.poses.iter().zip(&poses).enumerate() {
        let angle = rotation_angle_between(found, truth);
        let offset = (found.translation() - truth.translation()).norm();
        assert!(
            angle < 1e-10 && offset < 1e-11,
            "view {v}: {angle} rad, {offset} m"
        );
    }
    // The closed form alone is close, but not exact (it ignores the distortion of -0.25).
    let closed = errors(&c.closed_form, &rig.intrinsics);
    assert!(
        closed[0].abs() < 0.05 * 800.0,
        "closed-form fx error {}",
        closed[0]
    );
    println!(
        "closed-form errors (noise-free): {closed:?}; refined in {} iterations",
        c.iterations
    );
}

/// Over corner noise from 0.1 to 1 px on each coordinate: the RMS reprojection error (over
/// corners, of the distance) is the noise times `sqrt(2) sqrt(1 - p / 2N)` (the residual of a least-squares fit of `p` parameters to `2N`
/// coordinates), the parameter errors grow in proportion to the noise, and the reported standard
/// errors describe the actual errors (over 24 seeds, the errors divided by their standard errors
/// have an RMS near 1).
#[test]
fn corner_noise_from_0_1_to_1_px_gives_errors_the_standard_errors_predict() {
    let seeds = 24u64;
    println!("noise px | RMS px (expected) | |fx err| px | sd fx | |cx err| | sd cx | |k1 err| | sd k1 | z-RMS");
    let mut previous_sd = 0.0;
    for noise in [0.1, 0.25, 0.5, 1.0] {
        let rig = SyntheticRig {
            noise_px: noise,
            ..SyntheticRig::default()
        };
        let mut z2 = [0.0; 6];
        let mut mean_abs = [0.0; 6];
        let mut mean_sd = [0.0; 6];
        let mut rms_ratio = 0.0;
        for seed in 0..seeds {
            let views = rig.views(100 + seed).unwrap();
            let c = calibrate(&views, rig.image_size, &CalibrationParams::default()).unwrap();
            assert!(c.converged, "noise {noise}, seed {seed}");
            let parameters = 6 + 6 * views.len();
            let expected =
                noise * (2.0 * (1.0 - parameters as f64 / (2 * c.corners) as f64)).sqrt();
            rms_ratio += c.rms_px / expected / seeds as f64;
            let (e, sd) = (errors(&c.intrinsics, &rig.intrinsics), std_errors(&c));
            for k in 0..6 {
                z2[k] += (e[k] / sd[k]).powi(2) / seeds as f64;
                mean_abs[k] += e[k].abs() / seeds as f64;
                mean_sd[k] += sd[k] / seeds as f64;
                // No single draw beyond 5 sigma (p ~ 6e-7 each).
                assert!(
                    e[k].abs() < 5.0 * sd[k],
                    "noise {noise}, seed {seed}, parameter {k}: {} vs sd {}",
                    e[k],
                    sd[k]
                );
            }
        }
        let z_rms: Vec<f64> = z2.iter().map(|v| v.sqrt()).collect();
        println!(
            "{noise:8} | ratio {rms_ratio:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.2e} | {:.2e} | {:?}",
            mean_abs[0], mean_sd[0], mean_abs[2], mean_sd[2], mean_abs[4], mean_sd[4],
            z_rms.iter().map(|z| format!("{z:.2}")).collect::<Vec<_>>()
        );
        // The mean of 24 RMS values, each over ~1300 coordinates: within 2 % of the expectation.
        assert!(
            (rms_ratio - 1.0).abs() < 0.02,
            "noise {noise}: RMS ratio {rms_ratio}"
        );
        // A chi statistic over 24 draws: its RMS lies in [0.6, 1.45] with probability > 99 %.
        for (k, z) in z_rms.iter().enumerate() {
            assert!(
                (0.6..1.45).contains(z),
                "noise {noise}, parameter {k}: z-RMS {z}"
            );
        }
        // Standard errors proportional to the noise (the Jacobian barely moves).
        if previous_sd > 0.0 {
            let ratio = mean_sd[0] / previous_sd;
            assert!(ratio > 1.5 && ratio < 2.7, "sd fx grew {ratio}x");
        }
        previous_sd = mean_sd[0];
        // The default rig at a pixel of noise: the focal length to 0.6 % and the centre to 7 px.
        assert!(
            mean_abs[0] < 0.006 * 800.0 * noise && mean_abs[2] < 7.0 * noise,
            "{mean_abs:?}"
        );
    }
}

#[test]
fn the_distortion_models_fit_what_they_can() {
    // A distortion-free camera calibrated with each model: all find it.
    let rig = SyntheticRig {
        intrinsics: Intrinsics::new(600.0, 600.0, 319.5, 239.5).unwrap(),
        noise_px: 0.2,
        ..SyntheticRig::default()
    };
    let views = rig.views(11).unwrap();
    for model in [
        RadialDistortion::None,
        RadialDistortion::K1,
        RadialDistortion::K1K2,
    ] {
        let params = CalibrationParams {
            distortion: model,
            ..CalibrationParams::default()
        };
        let c = calibrate(&views, rig.image_size, &params).unwrap();
        assert!(
            (c.intrinsics.focal().0 - 600.0).abs() < 2.0,
            "{model:?}: {:?}",
            c.intrinsics
        );
        // 0.2 px on each coordinate: sqrt(2) 0.2 = 0.283 px per corner, less the fitted share.
        assert!(c.rms_px < 0.29, "{model:?}: {}", c.rms_px);
        assert_eq!(c.std_errors.k1.is_some(), model.terms() >= 1);
        assert_eq!(c.std_errors.k2.is_some(), model.terms() >= 2);
        if model == RadialDistortion::None {
            assert_eq!(c.intrinsics.distortion(), (0.0, 0.0));
        }
    }
    // The default camera (k1 -0.25) without a distortion model: a far worse fit.
    let rig = SyntheticRig::default();
    let views = rig.views(12).unwrap();
    let none = CalibrationParams {
        distortion: RadialDistortion::None,
        ..CalibrationParams::default()
    };
    let pinhole_only = calibrate(&views, rig.image_size, &none).unwrap();
    let full = calibrate(&views, rig.image_size, &CalibrationParams::default()).unwrap();
    assert!(
        pinhole_only.rms_px > 1.3 * full.rms_px,
        "{} vs {}",
        pinhole_only.rms_px,
        full.rms_px
    );
    assert!(
        (full.rms_px / (0.3 * 2f64.sqrt()) - 1.0).abs() < 0.1,
        "{}",
        full.rms_px
    );
}

#[test]
fn degenerate_input_is_refused_with_a_clear_error() {
    let rig = SyntheticRig {
        noise_px: 0.0,
        ..SyntheticRig::default()
    };
    let views = rig.views(5).unwrap();
    let params = CalibrationParams::default();
    // Fewer than three views.
    let e = calibrate(&views[..2], rig.image_size, &params).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrationError::TooFewViews {
                found: 2,
                needed: 3
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("at least 3"), "{e}");
    // A view whose corners are one row of the board: collinear.
    let row: Vec<usize> = (0..9).collect();
    let mut with_a_line = views.clone();
    with_a_line[4] = CalibrationView::new(
        4,
        row.iter().map(|&i| views[4].board()[i]).collect(),
        row.iter().map(|&i| views[4].image()[i]).collect(),
    )
    .unwrap();
    let e = calibrate(&with_a_line, rig.image_size, &params).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrationError::Collinear {
                view: 4,
                which: "board"
            }
        ),
        "{e}"
    );
    // NaN and infinite coordinates, mismatched lists, too few corners.
    let mut image = views[0].image().to_vec();
    image[7] = Point2::new(f64::NAN, 3.0);
    let e = CalibrationView::new(0, views[0].board().to_vec(), image).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrationError::NotFinite {
                which: "image",
                index: 7,
                ..
            }
        ),
        "{e}"
    );
    let mut board = views[0].board().to_vec();
    board[2] = Point2::new(0.0, f64::INFINITY);
    let e = CalibrationView::new(0, board, views[0].image().to_vec()).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrationError::NotFinite {
                which: "board",
                index: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = CalibrationView::new(1, views[1].board().to_vec(), views[1].image()[1..].to_vec())
        .unwrap_err();
    assert!(
        matches!(e, CalibrationError::LengthMismatch { view: 1, .. }),
        "{e}"
    );
    let e = CalibrationView::new(
        2,
        views[2].board()[..3].to_vec(),
        views[2].image()[..3].to_vec(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            CalibrationError::TooFewCorners {
                view: 2,
                found: 3,
                ..
            }
        ),
        "{e}"
    );
    // Boards all parallel to each other (one orientation, moved about): Zhang's degenerate case.
    let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.4);
    let parallel: Vec<Pose> = (0..5)
        .map(|k| {
            Pose::new(
                tilt,
                Vector3::new(-0.1 + 0.02 * k as f64, -0.06, 0.5 + 0.05 * k as f64),
            )
            .unwrap()
        })
        .collect();
    let flat_views = rig.views_from(&parallel, 1).unwrap();
    let e = calibrate(&flat_views, rig.image_size, &params).unwrap_err();
    assert!(matches!(e, CalibrationError::Degenerate { .. }), "{e}");
    // Bad parameters.
    let bad = CalibrationParams {
        tolerance: f64::NAN,
        ..params
    };
    assert!(matches!(
        calibrate(&views, rig.image_size, &bad),
        Err(CalibrationError::InvalidParameter(_))
    ));
    assert!(matches!(
        calibrate(&views, (0, 480), &params),
        Err(CalibrationError::InvalidParameter(_))
    ));
}

#[test]
fn corner_files_round_trip_and_bad_files_are_refused() {
    let dir = std::env::temp_dir().join(format!("clip-corner-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rig = SyntheticRig::default();
    let views = rig.views(21).unwrap();
    let path = dir.join("corners.json");
    write_json(&path, &CornerFileRecord::from_views(rig.image_size, &views)).unwrap();
    let file = read_corner_file(&path).unwrap();
    assert!(file.views == views, "the views changed in the file");
    assert_eq!(file.image_size, rig.image_size);
    let params = CalibrationParams::default();
    let direct = calibrate(&views, rig.image_size, &params).unwrap();
    let from_file = calibrate(&file.views, file.image_size, &params).unwrap();
    assert_eq!(direct, from_file);

    // A shared checkerboard with missed corners (null), as a detector writes it.
    let corners: Vec<String> = views[0]
        .image()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if i % 10 == 3 {
                "null".to_string()
            } else {
                format!("[{}, {}]", p.x, p.y)
            }
        })
        .collect();
    let text = format!(
        r#"{{"image_size": [640, 480], "board": {{"cols": 9, "rows": 6, "square": 0.03}},
            "views": [{{"name": "a.png", "corners": [{}]}}]}}"#,
        corners.join(", ")
    );
    let shared = dir.join("shared.json");
    std::fs::write(&shared, text).unwrap();
    let file = read_corner_file(&shared).unwrap();
    assert_eq!(file.names, ["a.png"]);
    assert_eq!(file.views[0].len(), 54 - 6);
    assert_eq!(file.views[0].board()[3], views[0].board()[4]);

    let refuse = |text: &str, needle: &str| {
        let p = dir.join("bad.json");
        std::fs::write(&p, text).unwrap();
        let e = read_corner_file(&p).unwrap_err();
        assert!(e.to_string().contains(needle), "{text}: {e}");
    };
    refuse("{", "not a valid corner JSON file");
    refuse(
        r#"{"schema": "other/2", "image_size": [4, 4], "views": []}"#,
        "schema",
    );
    refuse(
        r#"{"image_size": [4, 4], "views": [{"corners": [[1, 2]]}]}"#,
        "no board",
    );
    refuse(
        r#"{"image_size": [4, 4], "board": {"cols": 2, "rows": 2, "square": 1}, "views": [{"corners": [[1, 2]]}]}"#,
        "1 corners for a board of 4 points",
    );
    refuse(
        r#"{"image_size": [4, 4], "board": {"cols": 2, "rows": 2, "square": -1}, "views": []}"#,
        "square",
    );
    refuse(
        r#"{"image_size": [4, 4], "board": [[0,0],[1,0],[0,1],[1,1]], "views": [{"corners": [[1,1],[2,1],null,[2,2]]}]}"#,
        "3 corners",
    );
    assert!(matches!(
        read_corner_file(&dir.join("missing.json")),
        Err(CalibrationError::Io(_))
    ));
    std::fs::remove_dir_all(&dir).ok();
}

/// The pipeline's default job (the README's `clip calibrate`): the rig's truth within five
/// standard errors, the report's schema and truth filled in, and the corners it writes
/// calibrate again to the same intrinsics (a corner-file job from the folder it wrote).
#[test]
fn calibration_pipeline_default_job_and_its_corner_file() {
    use clip_imaging::calibration::{
        run_calibration, write_calibration, CalibrationJob, CALIBRATION_REPORT_SCHEMA,
    };
    use clip_imaging::io::OutputFolder;
    use clip_imaging::progress::Stage;

    let mut heard = Vec::new();
    let run = run_calibration(&CalibrationJob::default(), &mut |s: Stage, d, t| {
        heard.push((s, d, t))
    })
    .unwrap();
    assert_eq!(heard, crate::READ_THEN_SOLVE);
    let r = &run.report;
    assert_eq!(r.schema, CALIBRATION_REPORT_SCHEMA);
    let truth = r.truth.as_ref().expect("the rig's truth");
    for (err, sd, name) in [
        (truth.errors.fx, r.std_errors.fx, "fx"),
        (truth.errors.fy, r.std_errors.fy, "fy"),
        (truth.errors.cx, r.std_errors.cx, "cx"),
        (truth.errors.cy, r.std_errors.cy, "cy"),
    ] {
        assert!(
            err.abs() < 5.0 * sd,
            "{name}: error {err} px, std. error {sd} px"
        );
    }
    assert_eq!(r.views.len(), CalibrationJob::default().rig.views);

    let dir =
        std::env::temp_dir().join(format!("clip-calibration-pipeline-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let folder = OutputFolder::new(&dir).unwrap();
    write_calibration(&run, &folder).unwrap();
    let dir = folder.commit().unwrap();
    let again = run_calibration(
        &CalibrationJob {
            corners: Some(dir.join("corners.json")),
            ..CalibrationJob::default()
        },
        &mut clip_imaging::progress::Silent,
    )
    .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(again.report.truth.is_none());
    // The corner file stores the corners as JSON numbers (shortest round-trip form): the same
    // corners, so the same intrinsics to rounding.
    let (a, b) = (&again.report.intrinsics, &r.intrinsics);
    for (x, y, name) in [
        (a.fx, b.fx, "fx"),
        (a.fy, b.fy, "fy"),
        (a.cx, b.cx, "cx"),
        (a.cy, b.cy, "cy"),
    ] {
        assert!((x - y).abs() < 1e-9 * y.abs(), "{name}: {x} vs {y}");
    }
}
