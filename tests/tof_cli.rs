//! `clip tof simulate` and `clip tof reconstruct` on every built-in scene at a small size: the
//! files each writes, what they hold (the range image against the scene's geometry, the PLY
//! read back), and bad inputs that fail cleanly with nothing written.

use crate::common;

use std::path::PathBuf;

use clip::imaging::io::{read_npy, read_ply};
use common::run_clip;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-tof-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn every_scene_simulates_and_reconstructs_into_its_files() {
    for scene in ["boxes", "occluder", "hidden", "lidar"] {
        let snap = out_dir(&format!("snap-{scene}"));
        let rec = out_dir(&format!("rec-{scene}"));
        let (code, out) = run_clip(&[
            "tof",
            "simulate",
            "--scene",
            scene,
            "--n",
            "32",
            "--bins",
            "512",
            "--quiet",
            "--out",
            snap.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{scene}: {out}");
        let array = read_npy(&snap.join("snapshot.npy")).unwrap();
        assert_eq!(array.shape.dims(), [7, 32, 512]);
        assert!(snap.join("snapshot.json").is_file());
        // The folder `tof simulate` wrote stands for its snapshot.npy: one scene reads it so.
        let input = if scene == "lidar" {
            snap.clone()
        } else {
            snap.join("snapshot.npy")
        };
        let (code, out) = run_clip(&[
            "tof",
            "reconstruct",
            "--input",
            input.to_str().unwrap(),
            "--quiet",
            "--out",
            rec.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{scene}: {out}");
        for f in clip::imaging::tof_clip::RECONSTRUCTION_FILES {
            assert!(rec.join(f).is_file(), "{scene}: {f} missing");
        }
        for f in clip::imaging::tof_clip::HIDDEN_RETURN_FILES {
            assert!(rec.join(f).is_file(), "{scene}: {f} missing");
        }
        let range = read_npy(&rec.join("range.npy")).unwrap();
        let behind = read_npy(&rec.join("range_behind.npy")).unwrap();
        let cloud = read_ply(&rec.join("points.ply")).unwrap();
        // One point per first return, then one per return behind it (the occlusion model).
        let first = range.data.iter().filter(|&&r| r > 0.0).count();
        let hidden = behind.data.iter().filter(|&&r| r > 0.0).count();
        assert!(
            behind
                .data
                .iter()
                .zip(&range.data)
                .all(|(&b, &r)| b == 0.0 || b > r),
            "{scene}: a return behind lies before the first"
        );
        let returns = first + hidden;
        assert_eq!(cloud.len(), returns, "{scene}");
        assert_eq!(
            read_ply(&rec.join("points_ascii.ply")).unwrap().len(),
            returns
        );
        assert!(cloud.reflectance().is_some());
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(rec.join("report.json")).unwrap())
                .unwrap();
        assert!(
            report["gate"]["bins"].as_array().unwrap().len() < 512 / 4,
            "{scene}"
        );
        assert_eq!(report["hidden_returns"], hidden, "{scene}");
        // The CLI's spellings, never Rust's (`Iterative`, `Pdhg`, `TvNonNegative`).
        assert_eq!(
            [&report["method"], &report["solver"], &report["prior"]],
            ["iterative", "pdhg", "tv-nonneg"],
            "{scene}"
        );
        assert_eq!(report["tool"], "clip tof reconstruct");
        // The boxes scene's wall at 1.3 m fills the field around the objects: the commonest
        // range is the wall's (a pixel's ray is at most 0.2 % longer than its depth).
        if scene == "boxes" {
            let on_wall = range
                .data
                .iter()
                .filter(|&&r| (r - 1.3).abs() < 0.004)
                .count();
            assert!(
                on_wall * 3 > first,
                "{on_wall} of {first} first returns on the wall"
            );
        }
        // The hidden box (2.01 m, half sizes 8 x 20 mm, behind the post in the reference view)
        // is in the point cloud with the occlusion model (measured 15 points at n = 32) and not
        // without it (1).
        if scene == "hidden" {
            let on_box = |cloud: &clip::imaging::point_cloud::PointCloud| {
                cloud
                    .points()
                    .iter()
                    .filter(|p| {
                        (p[2] - 2.01).abs() < 0.03 && p[0].abs() < 0.012 && p[1].abs() < 0.024
                    })
                    .count()
            };
            let flat = out_dir("rec-hidden-refocused");
            let (code, out) = run_clip(&[
                "tof",
                "reconstruct",
                "--model",
                "refocused",
                "--input",
                snap.to_str().unwrap(),
                "--quiet",
                "--out",
                flat.to_str().unwrap(),
            ]);
            assert_eq!(code, 0, "{out}");
            assert!(!flat.join("range_behind.npy").exists());
            let without = on_box(&read_ply(&flat.join("points.ply")).unwrap());
            let with = on_box(&cloud);
            assert!(
                with >= 10 && without <= 3,
                "{with} points on the box, {without} without"
            );
            let _ = std::fs::remove_dir_all(&flat);
        }
        let _ = std::fs::remove_dir_all(&snap);
        let _ = std::fs::remove_dir_all(&rec);
    }
}

#[test]
fn bad_inputs_fail_cleanly_and_write_nothing() {
    let rec = out_dir("bad-rec");
    // A missing snapshot.
    let (code, out) = run_clip(&[
        "tof",
        "reconstruct",
        "--input",
        "/nonexistent/snapshot.npy",
        "--quiet",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("snapshot.json"), "{out}");
    assert!(!rec.exists());
    // A snapshot whose sidecar promises another camera.
    let snap = out_dir("bad-snap");
    let (code, _) = run_clip(&[
        "tof",
        "simulate",
        "--n",
        "16",
        "--bins",
        "128",
        "--quiet",
        "--out",
        snap.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    let sidecar = snap.join("snapshot.json");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    std::fs::write(&sidecar, text.replacen("\"n\": 16", "\"n\": 17", 1)).unwrap();
    let (code, out) = run_clip(&[
        "tof",
        "reconstruct",
        "--input",
        snap.join("snapshot.npy").to_str().unwrap(),
        "--quiet",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("shape"), "{out}");
    assert!(!rec.exists());
    // Values outside their range are usage errors.
    for args in [
        &["tof", "simulate", "--scene", "teapot", "--out", "x"][..],
        &["tof", "simulate", "--photons", "-1", "--out", "x"][..],
        &[
            "tof",
            "reconstruct",
            "--input",
            "a.npy",
            "--weight",
            "0",
            "--out",
            "x",
        ][..],
        &[
            "tof",
            "reconstruct",
            "--input",
            "a.npy",
            "--iters",
            "0",
            "--out",
            "x",
        ][..],
    ] {
        let (code, out) = run_clip(args);
        assert_eq!(code, 2, "{args:?}: {out}");
    }
    let _ = std::fs::remove_dir_all(&snap);
}

/// `clip tof lightfield` on two scenes at n = 24 writes its three files; report.json holds one
/// row per scene with the compression (24x: 7 x 24 measurements per bin for 7 x 24^2 light-field
/// samples) and the light-field errors, and the iterative first pass beats the adjoint on each.
#[test]
fn lightfield_reports_the_error_at_each_compression() {
    let out = out_dir("lightfield");
    let (code, text) = run_clip(&[
        "tof",
        "lightfield",
        "--scene",
        "boxes,occluder",
        "--n",
        "24",
        "--iters",
        "60",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    for f in ["report.json", "curve.csv", "curve.png"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["tool"], "clip tof lightfield");
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, scene) in rows.iter().zip(["boxes", "occluder"]) {
        assert_eq!(row["scene"], scene);
        assert_eq!(row["compression"], 24.0);
        let e = row["light_field_relative_error"].as_f64().unwrap();
        let first = row["refocused_relative_error"].as_f64().unwrap();
        let adjoint = row["adjoint_relative_error"].as_f64().unwrap();
        println!("{scene}: light field {e:.3}, first pass {first:.3}, adjoint {adjoint:.3}");
        assert!(e > 0.0 && e < 0.5 && first < 0.5, "{row}");
        assert!(first < 0.6 * adjoint, "{row}");
    }
    let csv = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let _ = std::fs::remove_dir_all(&out);
}
