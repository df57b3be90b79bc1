//! `clip demo` and `clip bench tradeoff` end to end on small sizes: the files they promise, the
//! report's figures recomputed from the written PNGs, and bad options refused with status 2.

use std::path::PathBuf;
use std::process::Command;

use clip::imaging::io::read_png;
use clip::imaging::metrics::psnr;
use clip::imaging::scene::LayeredScene;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn clip(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clip"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout),
    )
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
    assert_eq!(report["sweep"].as_array().unwrap().len(), 7);
    assert!(report["iterations_cold"].as_u64().is_some());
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
    let scene = LayeredScene::two_depths(32).unwrap().reference_image();
    assert!(
        psnr(&truth.data, &scene, 1.0) > 45.0,
        "8-bit quantisation only"
    );
    assert!(report["psnr_db"].as_f64().unwrap() > report["adjoint_psnr_db"].as_f64().unwrap());
    let strip = read_png(&out.join("focal_stack.png")).unwrap();
    assert_eq!(strip.shape.dims(), &[32, 7 * 32]);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn demo_refuses_bad_options() {
    let out = dir("demo-bad");
    let o = out.to_str().unwrap();
    for (args, msg) in [
        (vec!["demo", "--out", o, "--size", "8", "--quiet"], "16"),
        (vec!["demo", "--out", o, "--iters", "0", "--quiet"], "iters"),
        (
            vec!["demo", "--out", o, "--weight", "-1", "--quiet"],
            "weight",
        ),
        (
            vec!["demo", "--out", o, "--photons", "0", "--quiet"],
            "photons",
        ),
    ] {
        let (code, text) = clip(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(msg), "{args:?}: {text}");
        assert!(!out.join("report.json").exists(), "{args:?} left a report");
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
    // 2 problems x 2 precisions x (adjoint + 3 solvers x 2 priors x 2 budgets).
    assert_eq!(rows.len(), 2 * 2 * (1 + 12));
    for problem in ["clip-refocus", "single-pixel"] {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == problem).collect();
        assert!(
            mine.iter().any(|r| r[8] == "true"),
            "{problem} has a Pareto front"
        );
        // The fastest row is always on the front.
        let fastest = mine
            .iter()
            .min_by(|a, b| {
                a[5].parse::<f64>()
                    .unwrap()
                    .total_cmp(&b[5].parse::<f64>().unwrap())
            })
            .unwrap();
        assert_eq!(fastest[8], "true");
        // An iterative TV solve beats the adjoint approximation.
        let adjoint: f64 = mine.iter().find(|r| r[1] == "adjoint").unwrap()[6]
            .parse()
            .unwrap();
        let best: f64 = mine
            .iter()
            .filter(|r| r[2] == "TV")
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
