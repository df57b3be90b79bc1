//! `clip demo` and `clip bench tradeoff` end to end on small sizes: the files they promise, the
//! report's figures recomputed from the written files, and bad options refused with status 2
//! before anything is written. That the demo refocuses, at its default size, is tested through
//! the library (`imaging/tests/demo.rs`).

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
        "--refocus",
        "per-depth",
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
    let job = &report["job"];
    assert_eq!(job["seed"].as_u64(), Some(7));
    assert_eq!(job["photons"].as_f64(), Some(50.0));
    assert_eq!(job["read_noise"].as_f64(), Some(5.0));
    assert_eq!(job["size"].as_u64(), Some(32));
    assert_eq!(job["refocus"].as_str(), Some("per-depth"));
    assert_eq!(report["schema"].as_str(), Some("clip.demo.report/2"));
    assert_eq!(report["refocus"]["max_iter"].as_u64(), Some(1000));
    assert_eq!(report["all_in_focus"]["max_iter"].as_u64(), Some(100));
    assert!(report["threads"].as_u64().is_some_and(|t| t >= 1));
    assert_eq!(report["tool"].as_str(), Some("clip demo"));
    assert_eq!(report["version"].as_str(), Some(env!("CARGO_PKG_VERSION")));
    assert_eq!(report["seed"].as_u64(), Some(7));
    let command_line = report["command_line"].as_array().unwrap();
    assert!(command_line.iter().any(|a| a == "demo"), "{command_line:?}");
    assert_eq!(report["all_in_focus"]["solver"].as_str(), Some("pdhg"));
    assert_eq!(report["all_in_focus"]["prior"].as_str(), Some("tv-nonneg"));
    // The measurements and the refocused stack as arrays.
    let f = read_npy(&out.join("measurements.npy")).unwrap();
    assert_eq!(f.shape.dims(), &[7, 32]);
    let stack = read_npy(&out.join("refocus_stack.npy")).unwrap();
    assert_eq!(stack.shape.dims(), &[9, 32, 32]);
    let depth_map = read_npy(&out.join("depth_map_m.npy")).unwrap();
    assert!(depth_map.data.iter().all(|&d| (0.4..=4.0).contains(&d)));
    // The per-object support-mean curve is that of the stack written beside it.
    let masks = LayeredScene::three_objects(32).unwrap().visible_masks();
    for (o, mask) in report["objects"].as_array().unwrap().iter().zip(&masks) {
        let curve = o["support_mean_curve"].as_array().unwrap();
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
    // depth_index.png is a map in metres with a colour bar: an RGB figure wider than the image.
    let png = std::fs::read(out.join("depth_index.png")).unwrap();
    let width = u32::from_be_bytes([png[16], png[17], png[18], png[19]]);
    assert!(
        png[25] == 2 && width > 2 * 32,
        "colour type {}, width {width}",
        png[25]
    );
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
    // Exactly the files the report lists.
    let mut written: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    written.sort();
    let mut listed: Vec<String> = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    listed.sort();
    assert_eq!(written, listed);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn the_layered_demo_needs_no_per_depth_solves() {
    let out = dir("demo-layered");
    let (code, text) = clip(&[
        "demo",
        "--out",
        out.to_str().unwrap(),
        "--size",
        "32",
        "--quiet",
        "--layer-iters",
        "100",
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("9 depths rendered from 9 layers"), "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["refocus_method"].as_str(), Some("layered"));
    assert!(report["refocus"].is_null());
    assert_eq!(report["iterations_warm"].as_u64(), Some(0));
    let stack = read_npy(&out.join("refocus_stack.npy")).unwrap();
    assert!(stack.data.iter().all(|&v| v >= 0.0));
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
    cases.push((vec!["--refocus", "sideways"], "per-depth"));
    // Below the scene's smallest side: a usage error too, before anything runs.
    cases.push((vec!["--size", "15"], "at least 16"));
    cases.push((vec!["--compare-cold"], "--refocus per-depth"));
    for (extra, flag) in cases {
        let mut args = vec!["demo", "--out", o, "--quiet"];
        args.extend(&extra);
        let (code, text) = clip(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(flag), "{args:?}: {text}");
        assert!(!text.contains("unexpected argument"), "{args:?}: {text}");
        assert!(!out.exists(), "{args:?} created the output folder");
    }
    // Runtime refusals (the memory the machine has): status 1, a clear message, nothing created.
    for (size, msg) in [("100000000000", "memory"), ("100000", "memory")] {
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

/// `clip --help` and `clip demo --help` describe the scene the demo runs: every object's depth
/// (from the library's scene, not a copy) is in both texts.
#[test]
fn help_describes_the_demo_scene() {
    let scene = LayeredScene::three_objects(64).unwrap();
    for args in [&["--help"][..], &["demo", "--help"][..]] {
        let (code, text) = common::run_clip(args);
        assert_eq!(code, 0, "{text}");
        for layer in scene.layers() {
            let depth = format!("{} m", layer.depth);
            assert!(
                text.contains(&depth),
                "{args:?} does not say {depth}: {text}"
            );
        }
        assert!(!text.contains("two-depth"), "{text}");
    }
}
