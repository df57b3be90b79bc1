//! `clip calibrate`: the built-in rig against its truth, its corner file read back, the OpenCV
//! fixture's corners, and bad input that fails cleanly with nothing written.

use crate::common;

use std::path::PathBuf;

use common::run_clip;
use serde_json::Value;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-calibrate-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn read(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_built_in_rig_calibrates_near_its_truth_and_its_corners_read_back() {
    let out = out_dir("rig");
    let (code, text) = run_clip(&[
        "calibrate",
        "--noise",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("RMS reprojection error"), "{text}");
    let report = read(&out.join("calibration.json"));
    assert_eq!(report["schema"], "clip-calibration/1");
    assert_eq!(report["views"].as_array().unwrap().len(), 12);
    // Each error within 4 of its reported standard errors.
    for key in ["fx", "fy", "cx", "cy", "k1", "k2"] {
        let e = report["truth"]["errors"][key].as_f64().unwrap();
        let sd = report["std_errors"][key].as_f64().unwrap();
        assert!(e.abs() < 4.0 * sd, "{key}: error {e}, sd {sd}");
    }
    // 0.5 px per coordinate: about 0.5 sqrt(2) = 0.71 px per corner.
    let rms = report["rms_px"].as_f64().unwrap();
    assert!((rms - 0.707).abs() < 0.05, "{rms}");
    assert_eq!(report["camera_matrix"][0][0], report["intrinsics"]["fx"]);
    // The corners it wrote calibrate to the same camera.
    let again = out_dir("again");
    let (code, text) = run_clip(&[
        "calibrate",
        "--corners",
        out.join("corners.json").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    let second = read(&again.join("calibration.json"));
    for key in ["fx", "fy", "cx", "cy", "k1", "k2"] {
        assert_eq!(
            second["intrinsics"][key], report["intrinsics"][key],
            "{key}"
        );
    }
    assert!(second.get("truth").is_none());
    assert!(!again.join("corners.json").exists());
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&again);
}

#[test]
fn the_opencv_fixture_calibrates_from_the_command_line() {
    let corners = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("imaging/tests/data/opencv_calibration/standard.corners.json");
    let (code, text) = run_clip(&["calibrate", "--corners", corners.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    // OpenCV's fx on these corners: 799.665296 (standard.opencv.json).
    assert!(text.contains("| fx (px) | 799.665"), "{text}");
    assert!(
        text.contains("14 views, 756 corners, 640 x 480 pixels"),
        "{text}"
    );
}

#[test]
fn bad_corner_files_and_flags_fail_cleanly_and_write_nothing() {
    let dir = out_dir("bad-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let cases = [
        ("{ not json", "not a valid corner JSON file"),
        (
            r#"{"image_size": [640, 480], "board": {"cols": 3, "rows": 3, "square": 0.03}, "views": [{"corners": [[1,1],[2,1],[3,1],[1,2],[2,2],[3,2],[1,3],[2,3],[3,3]]}]}"#,
            "1 views given; calibration needs at least 3",
        ),
        (
            r#"{"image_size": [640, 480], "board": {"cols": 2, "rows": 2, "square": 0.03}, "views": [{"corners": [[1,1],[2,1]]}]}"#,
            "2 corners for a board of 4 points",
        ),
    ];
    for (k, (text, needle)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{k}.json"));
        std::fs::write(&path, text).unwrap();
        let (code, msg) = run_clip(&[
            "calibrate",
            "--corners",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{msg}");
        assert!(msg.contains(needle), "{needle}: {msg}");
        assert!(!out.exists(), "{k}: output written");
    }
    let (code, msg) = run_clip(&[
        "calibrate",
        "--corners",
        dir.join("none.json").to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{msg}");
    let (code, msg) = run_clip(&["calibrate", "--noise", "-1"]);
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("non-negative"), "{msg}");
    let (code, msg) = run_clip(&["calibrate", "--views", "2"]);
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("at least 3"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}
