//! Wavelet shrinkage against stored PyWavelets outputs (soft and hard, 2-D and 3-D), the VisuShrink
//! denoiser, cycle spinning, and the prox properties of soft shrinkage.

use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::transforms::Wavelet;
use clip_priors::{Denoiser, Prox, ThresholdKind, WaveletShrinkage};

#[test]
fn shrinkage_matches_pywavelets() {
    let text = include_str!("data/wavelet_reference.txt");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9);
    for c in lines.chunks(3) {
        let h: Vec<&str> = c[0].split_whitespace().collect();
        let wavelet: Wavelet = h[2].parse().unwrap();
        let levels: usize = h[3].parse().unwrap();
        let kind = if h[4] == "soft" {
            ThresholdKind::Soft
        } else {
            ThresholdKind::Hard
        };
        let t: f64 = h[5].parse().unwrap();
        let ndim: usize = h[6].parse().unwrap();
        let shape: Vec<usize> = h[7..7 + ndim].iter().map(|v| v.parse().unwrap()).collect();
        let x: Vec<f64> = c[1]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        let expect: Vec<f64> = c[2]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        let op = WaveletShrinkage::new(shape, wavelet, levels, kind, 1.0).unwrap();
        let mut out = vec![0.0; x.len()];
        op.shrink(&mut out, &x, t).unwrap();
        let worst = out
            .iter()
            .zip(&expect)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{}: max |diff| {worst:.2e}", h[1]);
        assert!(worst < 1e-10, "{}: {worst:e}", h[1]);
        if h[1] == "visushrink_db4" {
            // The same result through the VisuShrink denoiser at sigma = 0.1.
            let mut d = vec![0.0; x.len()];
            op.denoise(&mut d, &x, 0.1).unwrap();
            assert!(d.iter().zip(&expect).all(|(a, b)| (a - b).abs() < 1e-10));
        }
    }
}

#[test]
fn cycle_spinning_averages_shifted_shrinkages() {
    let x: Vec<f64> = random_vector(16 * 16, &mut seeded_rng(2));
    let base = WaveletShrinkage::new([16, 16], Wavelet::Haar, 2, ThresholdKind::Soft, 1.0).unwrap();
    let spun = base.clone().with_cycle_spins(2).unwrap();
    let mut one = vec![0.0; 256];
    let mut avg = vec![0.0; 256];
    spun.shrink(&mut avg, &x, 0.3).unwrap();
    // Reference: shift by (dy, dx) in {0,1}^2, shrink, shift back, average.
    let mut expect = vec![0.0; 256];
    for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        let shifted: Vec<f64> = (0..256)
            .map(|p| {
                let (i, j) = (p / 16, p % 16);
                x[((i + 16 - dy) % 16) * 16 + (j + 16 - dx) % 16]
            })
            .collect();
        base.shrink(&mut one, &shifted, 0.3).unwrap();
        for (p, e) in expect.iter_mut().enumerate() {
            let (i, j) = (p / 16, p % 16);
            *e += one[((i + dy) % 16) * 16 + (j + dx) % 16] / 4.0;
        }
    }
    assert!(avg.iter().zip(&expect).all(|(a, b)| (a - b).abs() < 1e-12));
    // A threshold of zero reconstructs perfectly, spun or not.
    spun.shrink(&mut avg, &x, 0.0).unwrap();
    assert!(avg.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-12));
}

#[test]
fn soft_shrinkage_is_the_prox_of_the_detail_l1_norm() {
    let op = WaveletShrinkage::new([16, 8], Wavelet::Db2, 2, ThresholdKind::Soft, 0.4).unwrap();
    let d = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u - v).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    for seed in 0..5 {
        let x: Vec<f64> = random_vector(128, &mut seeded_rng(seed));
        let y: Vec<f64> = random_vector(128, &mut seeded_rng(seed + 50));
        let tau = 0.5 + seed as f64 * 0.3;
        let (mut px, mut py) = (vec![0.0; 128], vec![0.0; 128]);
        op.prox(&mut px, &x, tau).unwrap();
        op.prox(&mut py, &y, tau).unwrap();
        assert!(d(&px, &py) <= d(&x, &y) * (1.0 + 1e-12));
        let obj = |z: &[f64]| tau * Prox::<f64>::value(&op, z).unwrap() + 0.5 * d(z, &x).powi(2);
        let best = obj(&px);
        for eps in [1e-4, 1e-2, 1.0] {
            let dz: Vec<f64> = random_vector(128, &mut seeded_rng(seed + 9));
            let z: Vec<f64> = px.iter().zip(&dz).map(|(a, b)| a + eps * b).collect();
            assert!(obj(&z) >= best - 1e-12);
        }
    }
    let hard = WaveletShrinkage::new([16, 8], Wavelet::Db2, 2, ThresholdKind::Hard, 0.4).unwrap();
    let mut out = vec![0.0; 128];
    assert!(hard.prox(&mut out, &[0.0; 128], 1.0).is_err());
    assert!(op.shrink(&mut out, &[f64::NAN; 128], 0.1).is_err());
    assert!(op.shrink(&mut out, &[0.0; 128], -0.1).is_err());
    assert!(WaveletShrinkage::new([15, 8], Wavelet::Db2, 2, ThresholdKind::Soft, 1.0).is_err());
    assert!(op.clone().with_cycle_spins(0).is_err());
}
