//! clip's calibration against OpenCV's `calibrateCamera` on the same corners.
//!
//! The fixtures in `tests/data/opencv_calibration/` were made by `make_opencv_fixture.py` beside
//! them (OpenCV 4.14, `CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3`, the model clip fits): the corners
//! are projected by OpenCV's own `projectPoints` from a camera and poses drawn with numpy, plus
//! Gaussian noise, so neither the data nor the reference comes from clip. Both libraries minimise
//! the same reprojection error, so they must reach the same minimum: the tolerances below are
//! those of two converged least-squares solvers in double precision (the minimum is flat to
//! `1e-9` of the cost), far below the parameters' standard errors.

use std::path::PathBuf;

use clip_imaging::calibration::{calibrate, read_corner_file, rotation_vector, CalibrationParams};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opencv_calibration")
        .join(name)
}

fn number(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing"))
}

#[test]
fn clip_and_opencv_reach_the_same_calibration() {
    for case in ["standard", "wide"] {
        let corners = read_corner_file(&fixture(&format!("{case}.corners.json"))).unwrap();
        let text = std::fs::read_to_string(fixture(&format!("{case}.opencv.json"))).unwrap();
        let cv: Value = serde_json::from_str(&text).unwrap();
        let c = calibrate(
            &corners.views,
            corners.image_size,
            &CalibrationParams::default(),
        )
        .unwrap();
        assert!(c.converged, "{case}");
        let (fx, fy) = c.intrinsics.focal();
        let (cx, cy) = c.intrinsics.principal_point();
        let (k1, k2) = c.intrinsics.distortion();
        let ours = [fx, fy, cx, cy, k1, k2];
        let keys = ["fx", "fy", "cx", "cy", "k1", "k2"];
        let sd = [
            c.std_errors.fx,
            c.std_errors.fy,
            c.std_errors.cx,
            c.std_errors.cy,
            c.std_errors.k1.unwrap(),
            c.std_errors.k2.unwrap(),
        ];
        let truth = &cv["truth"];
        println!("{case}: parameter | clip | OpenCV | truth | clip sd | OpenCV sd");
        for (k, key) in keys.iter().enumerate() {
            let (theirs, their_sd) = (number(&cv, key), number(&cv["sd"], key));
            println!(
                "{case}: {key} | {:.6} | {:.6} | {} | {:.4e} | {:.4e}",
                ours[k],
                theirs,
                number(truth, key),
                sd[k],
                their_sd
            );
            // The same minimum: agreement to 1e-4 of a standard error.
            assert!(
                (ours[k] - theirs).abs() <= 1e-4 * their_sd,
                "{case} {key}: clip {} OpenCV {} (sd {their_sd})",
                ours[k],
                theirs
            );
            // The same standard errors (same covariance formula): to 0.1 %.
            assert!(
                (sd[k] / their_sd - 1.0).abs() < 1e-3,
                "{case} {key}: sd {} vs {their_sd}",
                sd[k]
            );
        }
        let rms = number(&cv, "rms_px");
        println!(
            "{case}: RMS clip {:.9} px, OpenCV {rms:.9} px, {} iterations",
            c.rms_px, c.iterations
        );
        // The same minimum, clip's no higher (OpenCV stops on its parameter-change criterion a
        // little earlier: its RMS is higher by about 1e-7 of itself).
        assert!(
            c.rms_px <= rms * (1.0 + 1e-12),
            "{case}: RMS {} vs {rms}",
            c.rms_px
        );
        assert!(
            c.rms_px >= rms * (1.0 - 1e-6),
            "{case}: RMS {} vs {rms}",
            c.rms_px
        );
        for (v, pose) in c.poses.iter().enumerate() {
            let r = rotation_vector(pose);
            let t = pose.translation();
            let (cr, ct) = (&cv["rvecs"][v], &cv["tvecs"][v]);
            for a in 0..3 {
                let (rv, tv) = (cr[a].as_f64().unwrap(), ct[a].as_f64().unwrap());
                assert!(
                    (r[a] - rv).abs() < 1e-6,
                    "{case} view {v} rvec {a}: {} vs {rv}",
                    r[a]
                );
                assert!(
                    (t[a] - tv).abs() < 1e-6,
                    "{case} view {v} tvec {a}: {} vs {tv}",
                    t[a]
                );
            }
            let view_rms = cv["per_view_rms_px"][v].as_f64().unwrap();
            assert!(
                (c.view_rms_px[v] / view_rms - 1.0).abs() < 1e-5,
                "{case} view {v}: {} vs {view_rms}",
                c.view_rms_px[v]
            );
        }
    }
}
