//! `clip demo` and `clip bench tradeoff` end to end on small sizes: the files they promise, the
//! report's figures recomputed from the written files, the demo's refocusing shown by each
//! object's focus curve and the depth map, and bad options refused with status 2 before anything
//! is written.

use crate::common;

use std::path::PathBuf;

use clip::imaging::io::{read_npy, read_png};
use clip::imaging::metrics::psnr;
use clip::imaging::scene::LayeredScene;

use common::run_clip as clip;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-demo-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn demo_writes_its_report_and_images() {
    let out = dir("demo");
    let o = out.to_str().unwrap();
    let (code, text) = clip(&[
        "demo",
        "--out",
        o,
        "--size",
        "32",
        "--quiet",
        "--compare-cold",
        "--layer-iters",
        "100",
    ]);
    assert_eq!(code, 0, "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    for key in ["psnr_db", "relative_error", "seconds", "compression"] {
        assert!(
            report[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            report[key]
        );
    }
    // 7 lenslets of 32 bins over 32 x 32 pixels.
    assert!((report["compression"].as_f64().unwrap() - 1024.0 / 224.0).abs() < 1e-12);
    assert_eq!(report["sweep"].as_array().unwrap().len(), 9);
    assert!(report["iterations_cold"].as_u64().is_some());
    // What reproduces the run, as fields.
    assert_eq!(report["seed"].as_u64(), Some(7));
    assert_eq!(report["photons"].as_f64(), Some(50.0));
    assert_eq!(report["read_noise"].as_f64(), Some(5.0));
    assert_eq!(report["size"].as_u64(), Some(32));
    assert_eq!(report["refocus"]["max_iter"].as_u64(), Some(1000));
    assert_eq!(report["all_in_focus"]["max_iter"].as_u64(), Some(100));
    assert!(report["threads"].as_u64().is_some_and(|t| t >= 1));
    assert!(report["tool"].as_str().unwrap().starts_with("clip "));
    // The measurements and the refocused stack as arrays.
    let f = read_npy(&out.join("measurements.npy")).unwrap();
    assert_eq!(f.shape.dims(), &[7, 32]);
    let stack = read_npy(&out.join("refocus_stack.npy")).unwrap();
    assert_eq!(stack.shape.dims(), &[9, 32, 32]);
    let depth_map = read_npy(&out.join("depth_map_m.npy")).unwrap();
    assert!(depth_map.data.iter().all(|&d| (0.4..=4.0).contains(&d)));
    // The per-object focus curve is the support mean of the stack written beside it.
    let masks = LayeredScene::three_objects(32).unwrap().visible_masks();
    for (o, mask) in report["objects"].as_array().unwrap().iter().zip(&masks) {
        let curve = o["focus_curve"].as_array().unwrap();
        for (d, c) in curve.iter().enumerate() {
            let h = &stack.data[d * 1024..(d + 1) * 1024];
            let mean = h
                .iter()
                .zip(mask)
                .filter(|(_, &m)| m)
                .map(|(v, _)| v)
                .sum::<f64>()
                / mask.iter().filter(|&&m| m).count() as f64;
            assert!((c.as_f64().unwrap() - mean).abs() < 1e-12, "{o}");
        }
    }
    // The summary line counts what ran.
    assert!(!text.contains("+ -"), "{text}");
    assert!(text.contains("from cold starts"), "{text}");
    for f in [
        "ground_truth.png",
        "adjoint_near.png",
        "all_in_focus.png",
        "depth_index.png",
        "focal_stack.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // The ground truth PNG is the scene, and the reported PSNR beats the adjoint's.
    let truth = read_png(&out.join("ground_truth.png")).unwrap();
    let scene = LayeredScene::three_objects(32).unwrap().reference_image();
    assert!(
        psnr(&truth.data, &scene, 1.0) > 45.0,
        "8-bit quantisation only"
    );
    assert!(report["psnr_db"].as_f64().unwrap() > report["adjoint_psnr_db"].as_f64().unwrap());
    let strip = read_png(&out.join("focal_stack.png")).unwrap();
    assert_eq!(strip.shape.dims(), &[32, 9 * 32]);
    std::fs::remove_dir_all(&out).ok();
}

/// The demo shows refocusing: each object's focus measure (the mean of `h(d)` over its pixels)
/// peaks over the sweep at its true depth, within one sweep step (0.25 dioptres), and the layered
/// depth map puts at least 90 % of each object's pixels within one step of its depth. At n = 64
/// the peaks land at 2.00, 1.00 and 0.44 m for objects at 2, 1 and 0.5 m and the depth map is
/// 100 % within one step; at n = 128 the peaks are exact (README).
#[test]
fn the_demo_refocuses_each_object_at_its_own_depth() {
    let out = dir("demo-focus");
    let (code, text) = clip(&[
        "demo",
        "--out",
        out.to_str().unwrap(),
        "--size",
        "64",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let sweep: Vec<f64> = report["sweep"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["dioptres"].as_f64().unwrap())
        .collect();
    let objects = report["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 3);
    let mut peaks = Vec::new();
    for o in objects {
        let true_dioptres = 1.0 / o["depth_m"].as_f64().unwrap();
        let curve: Vec<f64> = o["focus_curve"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let peak = (0..curve.len())
            .max_by(|&a, &b| curve[a].total_cmp(&curve[b]))
            .unwrap();
        assert!(
            (sweep[peak] - true_dioptres).abs() <= 0.25 + 1e-9,
            "{}: focus peaks at {} D, the object is at {true_dioptres} D: {curve:?}",
            o["name"],
            sweep[peak]
        );
        // In focus it stands out: the peak is well above the curve's far end.
        let lowest = curve.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(curve[peak] > 1.1 * lowest, "{}: {curve:?}", o["name"]);
        let within = o["depth_map_within_one_step"].as_f64().unwrap();
        assert!(within >= 0.9, "{}: depth map {within}", o["name"]);
        assert!(o["psnr_refocused_db"].as_f64().unwrap().is_finite());
        peaks.push(peak);
    }
    // Three objects, three distinct focus depths, ordered far to near.
    assert!(peaks[0] < peaks[1] && peaks[1] < peaks[2], "{peaks:?}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn demo_refuses_bad_options() {
    let out = dir("demo-bad");
    let o = out.to_str().unwrap();
    // Usage errors: status 2, the flag named, nothing created (not even the folder).
    let mut cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--iters", "0"], "--iters"),
        (vec!["--weight", "-1"], "--weight"),
        (vec!["--photons", "0"], "--photons"),
        (vec!["--photons", "nan"], "--photons"),
        (vec!["--read-noise", "-1"], "--read-noise"),
    ];
    // Negative numbers get the same message as other bad values, not "unexpected argument".
    for flag in ["--iters", "--size", "--seed", "--layer-iters"] {
        cases.push((vec![flag, "-1"], flag));
    }
    cases.push((vec!["--tol", "-1"], "--tol"));
    for (extra, flag) in cases {
        let mut args = vec!["demo", "--out", o, "--quiet"];
        args.extend(&extra);
        let (code, text) = clip(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(flag), "{args:?}: {text}");
        assert!(!text.contains("unexpected argument"), "{args:?}: {text}");
        assert!(!out.exists(), "{args:?} created the output folder");
    }
    // Runtime refusals: status 1, a clear message, nothing created.
    for (size, msg) in [
        ("8", "at least 16"),
        ("100000000000", "memory"),
        ("100000", "memory"),
    ] {
        let (code, text) = clip(&["demo", "--out", o, "--quiet", "--size", size]);
        assert_eq!(code, 1, "--size {size}: {text}");
        assert!(text.contains(msg), "--size {size}: {text}");
        assert!(!text.contains("panicked"), "--size {size}: {text}");
        assert!(!out.exists(), "--size {size} created the output folder");
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn tradeoff_writes_a_table_and_a_figure() {
    let out = dir("tradeoff");
    let o = out.to_str().unwrap();
    let (code, text) = clip(&["bench", "tradeoff", "--quick", "--repeats", "1", "--out", o]);
    assert_eq!(code, 0, "{text}");
    let csv = std::fs::read_to_string(out.join("tradeoff.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "problem,solver,prior,precision,iterations,seconds,psnr_db,relative_error,pareto"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 2 problems x 2 precisions x (adjoint + 3 solvers x 2 priors x 2 budgets), and ToF-CLIP:
    // 2 precisions x (adjoint + 4 solver-prior pairs x 2 budgets).
    assert_eq!(rows.len(), 2 * 2 * (1 + 12) + 2 * (1 + 8));
    for problem in ["clip-refocus", "single-pixel", "tof-clip"] {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == problem).collect();
        assert!(
            mine.iter().any(|r| r[8] == "true"),
            "{problem} has a Pareto front"
        );
        // The fastest row is always on the front. The front is decided on the unrounded
        // times; should two rows print the same time, one of them is on it.
        let seconds = |r: &&Vec<&str>| r[5].parse::<f64>().unwrap();
        let fastest = mine.iter().map(seconds).fold(f64::INFINITY, f64::min);
        assert!(
            mine.iter()
                .filter(|r| seconds(r) == fastest)
                .any(|r| r[8] == "true"),
            "{problem}: no row at the fastest time {fastest} s is on the front"
        );
        // An iterative TV solve beats the adjoint approximation.
        let adjoint: f64 = mine.iter().find(|r| r[1] == "adjoint").unwrap()[6]
            .parse()
            .unwrap();
        let best: f64 = mine
            .iter()
            .filter(|r| r[2].starts_with("TV"))
            .map(|r| r[6].parse::<f64>().unwrap())
            .fold(f64::MIN, f64::max);
        assert!(best > adjoint + 1.0, "{problem}: {best} vs {adjoint}");
    }
    let png = std::fs::File::open(out.join("tradeoff.png")).unwrap();
    let info = png::Decoder::new(std::io::BufReader::new(png))
        .read_info()
        .unwrap();
    assert_eq!(info.info().color_type, png::ColorType::Rgb);
    std::fs::remove_dir_all(&out).ok();
}
