//! `clip nlos`: a built-in simulated scene through the planar and curved walls, the LCT data
//! from the command line, and bad input failing cleanly without writing anything.

use crate::common;

use std::path::PathBuf;

use common::run_clip;
use serde_json::Value;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-nlos-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn report(dir: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

#[test]
fn simulated_points_reconstruct_with_every_planar_method() {
    for method in ["lct", "fk", "bp", "fbp", "phasor"] {
        let out = out_dir(method);
        let mut args = vec![
            "nlos",
            "simulate",
            "--scene",
            "points",
            "--wall",
            "planar",
            "--wall-points",
            "12",
            "--photons",
            "0",
            "--method",
            method,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        // The wave is the phasor field's; the other methods refuse the flag.
        if method == "phasor" {
            args.extend(["--wavelength", "0.25"]);
        }
        let (code, text) = run_clip(&args);
        assert_eq!(code, 0, "{method}: {text}");
        for f in [
            "volume.npy",
            "mip_z.png",
            "mip_y.png",
            "mip_x.png",
            "depth.npy",
            "depth.png",
        ] {
            assert!(out.join(f).is_file(), "{method}: {f} missing");
        }
        let r = report(&out);
        assert_eq!(r["method"], method);
        // The brightest voxel is one of the three points (x, y within 0.12 m, z within 0.1 m).
        let b: Vec<f64> = r["volume"]["brightest_xyz_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let points = [[-0.2, 0.15, 0.45], [0.15, -0.1, 0.6], [0.05, 0.2, 0.8]];
        assert!(
            points
                .iter()
                .any(|p| (p[0] - b[0]).hypot(p[1] - b[1]) < 0.12 && (p[2] - b[2]).abs() < 0.1),
            "{method}: brightest at {b:?}"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn the_curved_wall_takes_the_hybrid_and_refuses_lct() {
    let out = out_dir("hybrid");
    let args = |method: &'static str, out: &PathBuf| {
        vec![
            "nlos".to_string(),
            "simulate".into(),
            "--scene".into(),
            "points".into(),
            "--wall".into(),
            "curved".into(),
            "--wall-points".into(),
            "12".into(),
            "--method".into(),
            method.into(),
            "--quiet".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
        ]
    };
    let a = args("hybrid", &out);
    let (code, text) = run_clip(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{text}");
    assert!(out.join("report.json").is_file());
    let bad = out_dir("lct-curved");
    let a = args("lct", &bad);
    let (code, text) = run_clip(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("confocal scan of a planar wall"), "{text}");
    assert!(!bad.exists());
    let _ = std::fs::remove_dir_all(&out);
}

/// A flag the method would ignore is refused: a usage error (exit 2, before anything is read)
/// when `--method` names it, a clean error when the input's default method would ignore it.
#[test]
fn a_flag_the_method_ignores_is_refused() {
    let out = out_dir("ignored");
    let o = out.to_str().unwrap();
    for (args, code, expect) in [
        (
            vec![
                "nlos",
                "--input",
                "missing.mat",
                "--method",
                "lct",
                "--wavelength",
                "0.1",
            ],
            2,
            "--wavelength is an option of phasor and hybrid; --method lct would ignore it",
        ),
        (
            vec![
                "nlos",
                "--input",
                "missing.mat",
                "--method",
                "phasor",
                "--voxel",
                "0.01",
            ],
            2,
            "--voxel is an option of bp, fbp and iterative",
        ),
        (
            vec!["nlos", "simulate", "--method", "bp", "--snr", "2"],
            2,
            "--snr is an option of lct; --method bp would ignore it",
        ),
        (
            vec!["nlos", "simulate", "--wall-points", "6", "--iters", "3"],
            1,
            "this input's default method is lct, which would ignore it",
        ),
    ] {
        let mut args = args.clone();
        args.extend(["--out", o]);
        let (got, text) = run_clip(&args);
        assert_eq!(got, code, "{args:?}: {text}");
        assert!(text.contains(expect), "{args:?}: {text}");
        assert!(!out.exists());
    }
}

#[test]
fn bad_input_fails_cleanly_and_writes_nothing() {
    let out = out_dir("bad");
    let o = out.to_str().unwrap();
    let (code, text) = run_clip(&["nlos", "--input", "/no/such/file.mat", "--out", o]);
    assert_eq!(code, 1, "{text}");
    assert!(!out.exists());
    let (code, text) = run_clip(&["nlos", "--input", "notes.txt", "--out", o]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("LCT .mat file or a wall cube"), "{text}");
    let (code, _) = run_clip(&["nlos", "--input", "x.mat", "--method", "nope", "--out", o]);
    assert_eq!(code, 2);
    let (code, _) = run_clip(&["nlos", "simulate", "--wavelength", "-1", "--out", o]);
    assert_eq!(code, 2);
    // Fewer wall points than a scenario takes: a usage error naming the minimum.
    let (code, text) = run_clip(&["nlos", "simulate", "--wall-points", "3", "--out", o]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("at least 4"), "{text}");
    // A missing --input is a usage error, reported before anything runs.
    let (code, text) = run_clip(&["nlos", "--out", o]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--input"), "{text}");
    assert!(!out.exists());
}

#[test]
fn lct_data_from_the_command_line() {
    let Some(data) = clip::imaging::measured_data::measured_data("lct/data_s_u.mat") else {
        return;
    };
    let out = out_dir("su");
    let (code, text) = run_clip(&[
        "nlos",
        "--input",
        data.to_str().unwrap(),
        "--method",
        "lct",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    let r = report(&out);
    assert_eq!(r["volume"]["dims_zyx"][0], 512);
    // The brightest voxel is on the S, about 0.6 m from the wall.
    let z = r["volume"]["brightest_xyz_m"][2].as_f64().unwrap();
    assert!((0.5..0.75).contains(&z), "brightest at z {z}");
    let _ = std::fs::remove_dir_all(&out);
}

/// `clip bench nlos` at a small size, on both simulators: the default wavelength follows the
/// wall (the flag's old fixed 0.12 m was refused at 16 wall points and below), every row is
/// labelled with its data, and the two kinds of data give different figures.
#[test]
fn bench_nlos_runs_on_rendered_and_model_matched_data() {
    let mut psnr = Vec::new();
    for simulator in ["rendered", "model-matched"] {
        let out = out_dir(&format!("bench-{simulator}"));
        let (code, text) = run_clip(&[
            "bench",
            "nlos",
            "--wall-points",
            "6",
            "--iters",
            "3",
            "--simulator",
            simulator,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{text}");
        assert!(text.starts_with(&format!("data: {simulator}")), "{text}");
        let csv = std::fs::read_to_string(out.join("nlos_tradeoff.csv")).unwrap();
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        // Planar: 6 direct methods + FISTA, twice; curved: 3 + FISTA.
        assert_eq!(rows.len(), 7 + 7 + 4, "{csv}");
        let mut column = Vec::new();
        for row in &rows {
            let cells: Vec<&str> = row.split(',').collect();
            assert_eq!(cells[0], simulator, "{row}");
            let db: f64 = cells[7].parse().unwrap();
            assert!(db.is_finite(), "{row}");
            column.push(db);
        }
        psnr.push(column);
        assert!(out.join("nlos_tradeoff.png").is_file());
        let _ = std::fs::remove_dir_all(&out);
    }
    assert_ne!(psnr[0], psnr[1]);
}
