//! `WaveletDenoise` against scikit-image's `denoise_wavelet` (stored outputs in
//! `data/skimage_wavelet_reference.txt`, from `data/make_skimage_wavelet_reference.py`): BayesShrink
//! and VisuShrink, soft and hard, given and estimated noise levels, odd sizes (the symmetric
//! extension's folds), 2-D and 3-D, and scikit-image's default levels. Tolerance 1e-10 absolute on
//! values of order 1: both sides are f64 transforms of a few dozen taps per level, so rounding is
//! ~1e-15; anything structural (an index, a boundary rule, a threshold) moves values by > 1e-3.

use clip_operators::transforms::{SymmetricWaveletTransform, Wavelet};
use clip_operators::{LinearOperator, Shape};
use clip_priors::{ThresholdKind, ThresholdMethod, WaveletBoundary, WaveletDenoise};

struct Case {
    name: String,
    wavelet: Wavelet,
    levels: usize,
    method: ThresholdMethod,
    kind: ThresholdKind,
    sigma: Option<f64>,
    sigma_used: f64,
    shape: Vec<usize>,
    input: Vec<f64>,
    output: Vec<f64>,
}

fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

/// A `levels` line: wavelet, shape, scikit-image's default levels.
type LevelsCase = (Wavelet, Vec<usize>, usize);

fn reference() -> (Vec<Case>, Vec<LevelsCase>) {
    let text = include_str!("data/skimage_wavelet_reference.txt");
    let mut lines = text.lines();
    let (mut cases, mut levels) = (Vec::new(), Vec::new());
    while let Some(head) = lines.next() {
        let f: Vec<&str> = head.split_whitespace().collect();
        if f[0] == "levels" {
            let dims = f[2..f.len() - 1]
                .iter()
                .map(|v| v.parse().unwrap())
                .collect();
            levels.push((f[1].parse().unwrap(), dims, f[f.len() - 1].parse().unwrap()));
            continue;
        }
        let ndim: usize = f[8].parse().unwrap();
        cases.push(Case {
            name: f[1].into(),
            wavelet: f[2].parse().unwrap(),
            levels: f[3].parse().unwrap(),
            method: match f[4] {
                "BayesShrink" => ThresholdMethod::BayesShrink,
                _ => ThresholdMethod::VisuShrink,
            },
            kind: match f[5] {
                "soft" => ThresholdKind::Soft,
                _ => ThresholdKind::Hard,
            },
            sigma: (f[6] != "none").then(|| f[6].parse().unwrap()),
            sigma_used: f[7].parse().unwrap(),
            shape: f[9..9 + ndim].iter().map(|v| v.parse().unwrap()).collect(),
            input: numbers(lines.next().unwrap()),
            output: numbers(lines.next().unwrap()),
        });
    }
    (cases, levels)
}

#[test]
fn every_case_matches_scikit_image_to_1e_10() {
    let (cases, _) = reference();
    assert_eq!(cases.len(), 5);
    for c in &cases {
        let d = WaveletDenoise::new(
            c.shape.clone(),
            c.wavelet,
            Some(c.levels),
            WaveletBoundary::Symmetric,
            c.method,
            c.kind,
        )
        .unwrap();
        let mut out = vec![0.0; c.input.len()];
        let info = d.denoise(&mut out, &c.input, c.sigma).unwrap();
        assert!(
            (info.sigma - c.sigma_used).abs() < 1e-9 * c.sigma_used,
            "{}: sigma {} vs {}",
            c.name,
            info.sigma,
            c.sigma_used
        );
        assert_eq!(info.sigma_estimated, c.sigma.is_none());
        // scikit-image does not clip float input's output, and neither does clip.
        let worst = out
            .iter()
            .zip(&c.output)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-10, "{}: max difference {worst:e}", c.name);
    }
}

#[test]
fn default_levels_are_scikit_images() {
    let (_, levels) = reference();
    for (w, dims, want) in levels {
        assert_eq!(
            WaveletDenoise::default_levels(&Shape::new(dims.clone()), w),
            want,
            "{w} {dims:?}"
        );
    }
}

#[test]
fn the_symmetric_transform_reconstructs_and_its_adjoint_is_exact() {
    for (shape, w, levels) in [
        (vec![37, 50], Wavelet::Db4, 2),
        (vec![9, 8, 7], Wavelet::Haar, 1),
        (vec![5], Wavelet::Db8, 3),
    ] {
        let t = SymmetricWaveletTransform::<f64>::new(shape.clone(), w, levels).unwrap();
        let n: usize = shape.iter().product();
        let x: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let back = t.reconstruct(&t.apply_alloc(&x)).unwrap();
        let err = back
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "{shape:?} {w}: {err:e}");
        clip_operators::testing::check_operator(&t);
    }
}

#[test]
fn bad_settings_are_errors() {
    let s = Shape::new([16, 16]);
    let mk = |levels, boundary| {
        WaveletDenoise::new(
            s.clone(),
            Wavelet::Db4,
            levels,
            boundary,
            ThresholdMethod::BayesShrink,
            ThresholdKind::Soft,
        )
    };
    assert!(mk(Some(0), WaveletBoundary::Symmetric).is_err());
    assert!(mk(Some(5), WaveletBoundary::Periodization).is_err());
    let d = mk(Some(2), WaveletBoundary::Periodization).unwrap();
    let mut out = vec![0.0; 256];
    assert!(d.denoise(&mut out, &[0.0; 255], Some(0.1)).is_err());
    assert!(d.denoise(&mut out, &[f64::NAN; 256], Some(0.1)).is_err());
    assert!(d.denoise(&mut out, &[0.0; 256], Some(-1.0)).is_err());
    assert!(WaveletDenoise::new(
        Shape::new(Vec::<usize>::new()),
        Wavelet::Db4,
        None,
        WaveletBoundary::Symmetric,
        ThresholdMethod::BayesShrink,
        ThresholdKind::Soft
    )
    .is_err());
}
