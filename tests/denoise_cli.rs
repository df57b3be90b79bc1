//! `clip denoise` end to end: each prior on .npy and PNG files against the library called
//! directly, and bad files or parameters giving an error and no output file.

use crate::common;

use std::path::{Path, PathBuf};

use clip::imaging::io::{read_array, write_npy, write_png, ArrayData, ElementType};
use clip::operators::transforms::Wavelet;
use clip::priors::{
    Bm3d, Denoiser, ThresholdKind, ThresholdMethod, WaveletBoundary, WaveletDenoise,
    WaveletShrinkage,
};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-denoise-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn clip(args: &[&str]) -> (bool, String) {
    let (code, text) = common::run_clip(args);
    (code == 0, text)
}

/// A 32 x 32 test image in [0, 1] with deterministic pseudo-noise.
fn noisy_image() -> Vec<f64> {
    (0..32 * 32)
        .map(|k| {
            let (r, c) = (k / 32, k % 32);
            let clean = if (r - 16i32).pow(2) + (c - 14i32).pow(2) < 80 {
                0.8
            } else {
                0.3
            };
            let h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
            clean + 0.1 * ((h as f64 / (1u64 << 24) as f64) - 0.5)
        })
        .collect()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn each_prior_matches_the_library_on_npy_files() {
    let d = dir("npy");
    let x = noisy_image();
    let input = d.join("in.npy");
    write_npy(
        &input,
        &ArrayData::new([32, 32], x.clone(), ElementType::F64).unwrap(),
    )
    .unwrap();
    // Wavelet: the defaults are scikit-image's (BayesShrink, symmetric extension, its levels).
    let out = d.join("wavelet.npy");
    let (ok, msg) = clip(&[
        "denoise",
        "--prior",
        "wavelet",
        "--sigma",
        "0.05",
        "--input",
        p(&input),
        "--out",
        p(&out),
    ]);
    assert!(ok, "{msg}");
    let wavelet = WaveletDenoise::new(
        [32, 32],
        Wavelet::Db4,
        None,
        WaveletBoundary::Symmetric,
        ThresholdMethod::BayesShrink,
        ThresholdKind::Soft,
    )
    .unwrap();
    let mut want = vec![0.0; x.len()];
    wavelet.denoise(&mut want, &x, Some(0.05)).unwrap();
    assert_eq!(read_array(&out).unwrap().data, want);
    // VisuShrink on the periodized transform with 4 levels is the old shrinkage.
    let (ok, msg) = clip(&[
        "denoise",
        "--prior",
        "wavelet",
        "--sigma",
        "0.05",
        "--method",
        "visu",
        "--boundary",
        "periodic",
        "--levels",
        "4",
        "--input",
        p(&input),
        "--out",
        p(&out),
    ]);
    assert!(ok, "{msg}");
    let shrink =
        WaveletShrinkage::new([32, 32], Wavelet::Db4, 4, ThresholdKind::Soft, 1.0).unwrap();
    shrink.denoise(&mut want, &x, 0.05).unwrap();
    let got = read_array(&out).unwrap().data;
    let worst = got
        .iter()
        .zip(&want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst:e}");
    // BM3D.
    let out = d.join("bm3d.npy");
    let (ok, msg) = clip(&[
        "denoise",
        "--prior",
        "bm3d",
        "--sigma",
        "0.05",
        "--input",
        p(&input),
        "--out",
        p(&out),
    ]);
    assert!(ok, "{msg}");
    Bm3d::new([32, 32])
        .unwrap()
        .denoise(&mut want, &x, 0.05)
        .unwrap();
    assert_eq!(read_array(&out).unwrap().data, want);
    // TV with a weight and a fixed iteration count.
    let out = d.join("tv.npy");
    let (ok, msg) = clip(&[
        "denoise",
        "--prior",
        "tv",
        "--sigma",
        "0.05",
        "--weight",
        "0.1",
        "--iters",
        "30",
        "--eps",
        "0",
        "--input",
        p(&input),
        "--out",
        p(&out),
    ]);
    assert!(ok, "{msg}");
    assert!(msg.contains("30 iterations"), "{msg}");
    let got = read_array(&out).unwrap();
    let tv =
        clip::priors::TotalVariation::new([32, 32], 0.1, clip::priors::TvNorm::Isotropic).unwrap();
    let params = clip::priors::TvParams {
        solver: clip::priors::TvSolver::Chambolle { eps: 0.0 },
        max_iter: 30,
    };
    tv.solve(&mut want, &x, 0.1, &params).unwrap();
    assert_eq!(got.data, want);
    assert_eq!(got.element, ElementType::F64);
}

#[test]
fn float32_input_gives_float32_output_and_png_keeps_its_depth() {
    let d = dir("types");
    let x: Vec<f64> = noisy_image().iter().map(|&v| v as f32 as f64).collect();
    let input = d.join("in32.npy");
    write_npy(
        &input,
        &ArrayData::new([32, 32], x, ElementType::F32).unwrap(),
    )
    .unwrap();
    let out = d.join("out32.npy");
    let (ok, msg) = clip(&[
        "denoise",
        "--prior",
        "bm3d",
        "--sigma",
        "0.05",
        "--input",
        p(&input),
        "--out",
        p(&out),
    ]);
    assert!(ok, "{msg}");
    assert_eq!(read_array(&out).unwrap().element, ElementType::F32);
    for element in [ElementType::U8, ElementType::U16] {
        let png_in = d.join(format!("in_{element:?}.png"));
        write_png(
            &png_in,
            &ArrayData::new([32, 32], noisy_image(), element).unwrap(),
        )
        .unwrap();
        let png_out = d.join(format!("out_{element:?}.png"));
        let (ok, msg) = clip(&[
            "denoise",
            "--prior",
            "tv",
            "--sigma",
            "0.05",
            "--input",
            p(&png_in),
            "--out",
            p(&png_out),
        ]);
        assert!(ok, "{msg}");
        let got = read_array(&png_out).unwrap();
        assert_eq!(
            (got.element, got.shape.dims()),
            (element, &[32usize, 32][..])
        );
        // Denoising smooths: the output varies less than the input.
        let var = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            v.iter().map(|x| (x - m).powi(2)).sum::<f64>()
        };
        let input = read_array(&png_in).unwrap();
        let tv_row = |a: &[f64]| a.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
        assert!(tv_row(&got.data) < tv_row(&input.data), "{element:?}");
        assert!(var(&got.data) > 0.0);
    }
}

#[test]
fn bad_files_and_parameters_fail_cleanly_without_output() {
    let d = dir("bad");
    let good = d.join("good.npy");
    write_npy(
        &good,
        &ArrayData::new([32, 32], noisy_image(), ElementType::F64).unwrap(),
    )
    .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let truncated = d.join("truncated.npy");
    std::fs::write(&truncated, &bytes[..bytes.len() - 100]).unwrap();
    let garbage = d.join("garbage.png");
    std::fs::write(&garbage, b"this is not a png").unwrap();
    let mut with_nan = noisy_image();
    with_nan[77] = f64::NAN;
    let nan = d.join("nan.npy");
    write_npy(
        &nan,
        &ArrayData::new([32, 32], with_nan, ElementType::F64).unwrap(),
    )
    .unwrap();
    let tiny = d.join("tiny.npy");
    write_npy(
        &tiny,
        &ArrayData::new([4, 4], vec![0.5; 16], ElementType::F64).unwrap(),
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "--prior",
                "bm3d",
                "--sigma",
                "0.1",
                "--input",
                p(&truncated),
            ],
            "truncated",
        ),
        (
            vec!["--prior", "tv", "--sigma", "0.1", "--input", p(&garbage)],
            "PNG",
        ),
        (
            vec!["--prior", "tv", "--sigma", "0.1", "--input", p(&nan)],
            "index 77",
        ),
        // PyWavelets' dwt_max_level(32, db4) = floor(log2(32 / 7)) = 2.
        (
            vec!["--prior", "wavelet", "--levels", "3", "--input", p(&good)],
            "must be at most 2",
        ),
        (
            vec!["--prior", "bm3d", "--sigma", "-0.1", "--input", p(&good)],
            "sigma",
        ),
        (
            vec!["--prior", "bm3d", "--sigma", "0", "--input", p(&good)],
            "sigma",
        ),
        (
            vec![
                "--prior",
                "tv",
                "--sigma",
                "0.1",
                "--weight",
                "-1",
                "--input",
                p(&good),
            ],
            "weight",
        ),
        (
            vec![
                "--prior",
                "tv",
                "--sigma",
                "0.1",
                "--iters",
                "0",
                "--input",
                p(&good),
            ],
            "iters",
        ),
        (
            vec![
                "--prior",
                "wavelet",
                "--sigma",
                "0.1",
                "--wavelet",
                "db99",
                "--input",
                p(&good),
            ],
            "db99",
        ),
        (
            vec!["--prior", "bm3d", "--sigma", "0.1", "--input", p(&tiny)],
            "block size",
        ),
        (
            vec![
                "--prior",
                "bm3d",
                "--sigma",
                "0.1",
                "--input",
                "/nonexistent/in.npy",
            ],
            "nonexistent",
        ),
    ];
    for (k, (args, expect)) in cases.into_iter().enumerate() {
        let out = d.join(format!("out{k}.npy"));
        let mut full = vec!["denoise"];
        full.extend(args);
        full.extend(["--out", p(&out)]);
        let (ok, msg) = clip(&full);
        assert!(!ok, "case {k} should fail");
        assert!(msg.contains(expect), "case {k}: {msg}");
        assert!(!out.exists(), "case {k} left an output file");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}
