//! BM3D against the `bm3d` package (PSNR on a reproducible problem), the cube variant against
//! slice-by-slice filtering, determinism across thread counts, invariances and bad input.
//!
//! The problem is defined in closed form here and in `benches/bm3d_reference.py`, which also
//! produced `data/bm3d_reference.txt` (the package's PSNRs): regenerate with
//! `$PY benches/bm3d_reference.py synthetic > priors/tests/data/bm3d_reference.txt`.

use clip_operators::ParameterError;
use clip_priors::{Bm3d, Bm3dParams, Bm3dStages, Denoiser, PriorError};

/// splitmix64 of `z` (the reference script's hash): one step of the generator started at `z`.
fn splitmix64(z: u64) -> u64 {
    clip_operators::random::SplitMix64::new(z).next_u64()
}

/// The Irwin-Hall normal of the reference script: 12 hashed uniforms minus 6 (bit-identical to
/// the Python, which sums the same doubles in the same order).
fn hash_normal(seed: u64, index: u64) -> f64 {
    let mut total = 0.0;
    for k in 0..12 {
        let u = splitmix64(
            seed.wrapping_mul(0x100_0000_01B3)
                .wrapping_add(index * 12 + k),
        );
        total += (u >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    }
    total - 6.0
}

fn synthetic_scene(n: usize) -> Vec<f64> {
    let mut img = vec![0.0; n * n];
    for r in 0..n {
        for c in 0..n {
            let (y, x) = (r as f64 / n as f64, c as f64 / n as f64);
            let mut v = 0.25 + 0.3 * x * y;
            if (x - 0.3).powi(2) + (y - 0.35).powi(2) < 0.04 {
                v = 0.85;
            }
            if (x - 0.7).powi(2) + (y - 0.7).powi(2) < 0.02 {
                v = 0.1;
            }
            if 0.55 < x && x < 0.9 && 0.15 < y && y < 0.3 {
                v = 0.6 + 0.3 * if (c / 3) % 2 == 0 { 1.0 } else { -1.0 };
            }
            img[r * n + c] = v;
        }
    }
    img
}

/// The natural-statistics scene of the reference script: 24 hashed plane waves with a 1/f
/// amplitude spectrum plus a soft-edged disc.
fn natural_scene(n: usize) -> Vec<f64> {
    use std::f64::consts::PI;
    let waves: Vec<(f64, f64, f64, f64)> = (0..24u64)
        .map(|k| {
            let h = splitmix64(0xC0FFEE + k);
            let u = (h & 31) as f64 - 15.0;
            let v = ((h >> 5) & 31) as f64 - 15.0;
            let phase = (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * 2.0 * PI;
            (u, v, phase, 0.12 / (u * u + v * v).sqrt().max(1.0))
        })
        .collect();
    let mut img = vec![0.0; n * n];
    for r in 0..n {
        for c in 0..n {
            let (y, x) = (r as f64 / n as f64, c as f64 / n as f64);
            let mut val = 0.45;
            for &(u, v, phase, amp) in &waves {
                val += amp * (2.0 * PI * (u * x + v * y) + phase).cos();
            }
            let d = (c as f64 - 0.6 * n as f64).hypot(r as f64 - 0.4 * n as f64);
            val += 0.25 / (1.0 + (d - 0.22 * n as f64).exp());
            img[r * n + c] = val;
        }
    }
    img
}

fn noisy(clean: &[f64], sigma: f64, seed: u64) -> Vec<f64> {
    clean
        .iter()
        .enumerate()
        .map(|(i, &v)| v + sigma * hash_normal(seed, i as u64))
        .collect()
}

fn psnr(clean: &[f64], est: &[f64]) -> f64 {
    let mse = clean
        .iter()
        .zip(est)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / clean.len() as f64;
    10.0 * (1.0 / mse).log10()
}

/// (scene, sigma on the 8-bit scale, seed, PSNR of the noisy input, PSNR of bm3d's output).
fn reference_rows() -> Vec<(String, f64, u64, f64, f64)> {
    include_str!("data/bm3d_reference.txt")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].to_string(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
                f[4].parse().unwrap(),
            )
        })
        .collect()
}

/// clip's PSNR minus the package's, per (scene, sigma), checking the inputs agree.
fn psnr_gaps(scene: &str, second_stage_must_help: bool) -> Vec<(f64, f64)> {
    let n = 96;
    let clean = match scene {
        "natural" => natural_scene(n),
        _ => synthetic_scene(n),
    };
    let bm3d = Bm3d::new([n, n]).unwrap();
    let rows: Vec<_> = reference_rows()
        .into_iter()
        .filter(|r| r.0 == scene)
        .collect();
    assert_eq!(rows.len(), 3, "{scene}");
    rows.into_iter()
        .map(|(_, sigma8, seed, psnr_noisy, psnr_peer)| {
            let sigma = sigma8 / 255.0;
            let z = noisy(&clean, sigma, seed);
            // The input is the peer's input: its PSNR agrees to the printed digits.
            assert!(
                (psnr(&clean, &z) - psnr_noisy).abs() < 1e-5,
                "{scene} {sigma8}"
            );
            let mut out = vec![0.0; z.len()];
            bm3d.denoise(&mut out, &z, sigma).unwrap();
            let ours = psnr(&clean, &out);
            // The second stage improves on the first, which improves on the input.
            let mut basic = vec![0.0; z.len()];
            bm3d.denoise_stages(&mut basic, &z, sigma, Bm3dStages::HardThreshold)
                .unwrap();
            if second_stage_must_help {
                assert!(ours > psnr(&clean, &basic), "{scene} {sigma8}");
            }
            assert!(psnr(&clean, &basic) > psnr_noisy + 3.0, "{scene} {sigma8}");
            (sigma8, ours - psnr_peer)
        })
        .collect()
}

#[test]
fn psnr_is_within_0_3_db_of_the_bm3d_package_on_a_natural_scene() {
    // Measured: -0.16, -0.04, -0.56 dB at sigma 10, 25, 50. At sigma 50 the package does
    // better than the published algorithm with the 'np' parameters (on the camera image the gap
    // is 0.09 dB at 256 x 256 and 0.10 dB at 512 x 512, see examples/bm3d_compare.rs); the
    // sigma-50 bound guards that known gap against regressions.
    for (sigma8, gap) in psnr_gaps("natural", true) {
        let bound = if sigma8 < 40.0 { -0.3 } else { -0.7 };
        assert!(gap > bound, "sigma {sigma8}: clip - bm3d = {gap:.3} dB");
    }
}

#[test]
fn the_known_gap_on_a_hard_edged_cartoon_does_not_grow() {
    // On piecewise-constant scenes with sharp curved edges the package does better than this
    // implementation of the published algorithm (measured: -1.09, -0.49, -0.75 dB at sigma 10,
    // 25, 50; there the Wiener stage even loses 0.1 dB to the basic estimate at sigma 10); the
    // bound guards against regressions, it is not the 0.3 dB goal.
    for (sigma8, gap) in psnr_gaps("cartoon", false) {
        assert!(gap > -1.2, "sigma {sigma8}: clip - bm3d = {gap:.3} dB");
    }
}

#[test]
fn the_cube_variant_beats_slice_by_slice_filtering_on_a_static_stack() {
    // Four noisy copies of one scene, slices innermost ([rows, cols, slices]).
    let (n, k, sigma) = (48, 4, 40.0 / 255.0);
    let clean = synthetic_scene(n);
    let mut cube = vec![0.0; n * n * k];
    let mut clean_cube = vec![0.0; n * n * k];
    for s in 0..k {
        let slice = noisy(&clean, sigma, 10 + s as u64);
        for p in 0..n * n {
            cube[p * k + s] = slice[p];
            clean_cube[p * k + s] = clean[p];
        }
    }
    let mut joint = vec![0.0; cube.len()];
    let info = Bm3d::new([n, n, k])
        .unwrap()
        .denoise_stages(&mut joint, &cube, sigma, Bm3dStages::All)
        .unwrap();
    assert_eq!(info.reference_blocks[0], k * 15 * 15);
    let single = Bm3d::new([n, n]).unwrap();
    let mut separate = vec![0.0; cube.len()];
    for s in 0..k {
        let slice: Vec<f64> = (0..n * n).map(|p| cube[p * k + s]).collect();
        let mut out = vec![0.0; n * n];
        single.denoise(&mut out, &slice, sigma).unwrap();
        for p in 0..n * n {
            separate[p * k + s] = out[p];
        }
    }
    let (pj, ps) = (psnr(&clean_cube, &joint), psnr(&clean_cube, &separate));
    assert!(pj > ps + 1.0, "joint {pj:.2} dB, slice by slice {ps:.2} dB");
}

#[test]
fn the_strong_noise_matching_prefilter_denoises() {
    // Dabov et al.'s prefilter (off by default: it measured worse against the package).
    let n = 64;
    let clean = natural_scene(n);
    let sigma = 60.0 / 255.0;
    let z = noisy(&clean, sigma, 4);
    let mut p = Bm3dParams::default();
    p.hard.prefilter = Some(clip_priors::MatchingPrefilter {
        prefilter_above: 40.0,
        prefilter_lambda: 2.0,
    });
    let plain = Bm3d::new([n, n]).unwrap();
    let pre = plain.clone().with_params(p).unwrap();
    let (mut a, mut b) = (vec![0.0; z.len()], vec![0.0; z.len()]);
    plain.denoise(&mut a, &z, sigma).unwrap();
    pre.denoise(&mut b, &z, sigma).unwrap();
    assert_ne!(a, b, "the prefilter changes the matches");
    assert!(psnr(&clean, &b) > psnr(&clean, &z) + 8.0);
    assert!((psnr(&clean, &b) - psnr(&clean, &a)).abs() < 1.0);
}

#[test]
fn results_are_bit_identical_across_thread_counts() {
    let n = 64;
    let z = noisy(&synthetic_scene(n), 0.1, 7);
    let bm3d = Bm3d::new([n, n]).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![0.0; z.len()];
        pool.install(|| bm3d.denoise(&mut out, &z, 0.1).unwrap());
        out
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}

#[test]
fn scaling_the_data_noise_and_range_together_scales_the_result() {
    let n = 40;
    let z = noisy(&synthetic_scene(n), 0.1, 3);
    let mut base = vec![0.0; z.len()];
    Bm3d::new([n, n])
        .unwrap()
        .denoise(&mut base, &z, 0.1)
        .unwrap();
    for (a, b) in [(1e-30, 0.0), (255.0, 7.0), (1e30, -1e30)] {
        let params = Bm3dParams {
            data_range: a,
            ..Bm3dParams::default()
        };
        let bm3d = Bm3d::new([n, n]).unwrap().with_params(params).unwrap();
        let scaled: Vec<f64> = z.iter().map(|v| a * v + b).collect();
        let mut out = vec![0.0; z.len()];
        bm3d.denoise(&mut out, &scaled, 0.1 * a).unwrap();
        for (o, r) in out.iter().zip(&base) {
            // f32 working precision, relative to the data scale (and to the offset).
            let tol = 1e-5 * a.abs().max(b.abs());
            assert!(
                (o - (a * r + b)).abs() <= tol,
                "a {a}: {o} vs {}",
                a * r + b
            );
        }
    }
}

#[test]
fn f32_and_f64_inputs_agree() {
    let n = 40;
    let z = noisy(&synthetic_scene(n), 0.08, 5);
    let z32: Vec<f32> = z.iter().map(|&v| v as f32).collect();
    let bm3d = Bm3d::new([n, n]).unwrap();
    let (mut o64, mut o32) = (vec![0.0f64; z.len()], vec![0.0f32; z.len()]);
    bm3d.denoise(&mut o64, &z, 0.08).unwrap();
    bm3d.denoise(&mut o32, &z32, 0.08f32).unwrap();
    let worst = o64
        .iter()
        .zip(&o32)
        .map(|(a, &b)| (a - b as f64).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "{worst}");
}

#[test]
fn bad_input_gives_typed_errors() {
    let n = 16;
    let bm3d = Bm3d::new([n, n]).unwrap();
    let x = vec![0.5; n * n];
    let mut out = vec![0.0; n * n];
    for sigma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            bm3d.denoise(&mut out, &x, sigma),
            Err(PriorError::InvalidParameter(ParameterError {
                name: "sigma",
                ..
            }))
        ));
    }
    let mut bad = x.clone();
    bad[37] = f64::NAN;
    assert_eq!(
        bm3d.denoise(&mut out, &bad, 0.1),
        Err(PriorError::NonFinite {
            context: "Bm3d::denoise input",
            index: 37
        })
    );
    assert!(matches!(
        bm3d.denoise(&mut out, &x[1..], 0.1),
        Err(PriorError::LengthMismatch { .. })
    ));
    assert!(Bm3d::new([7, 40]).is_err(), "smaller than a block");
    assert!(Bm3d::new([40]).is_err(), "rank 1");
    assert!(Bm3d::new([8, 8, 2, 2]).is_err(), "rank 4");
    let mut p = Bm3dParams::default();
    p.hard.max_group = 12;
    assert!(Bm3d::new([n, n]).unwrap().with_params(p).is_err());
    let mut p = Bm3dParams::default();
    p.wiener.search_window = 38;
    assert!(Bm3d::new([n, n]).unwrap().with_params(p).is_err());
    let mut p = Bm3dParams::default();
    p.hard.block_size = 4; // bior1.5 is tabulated for 8 x 8 only
    assert!(Bm3d::new([n, n]).unwrap().with_params(p).is_err());
    let mut p = Bm3dParams::default();
    p.hard.prefilter = Some(clip_priors::MatchingPrefilter {
        prefilter_above: 0.0,
        prefilter_lambda: f64::NAN,
    });
    assert!(Bm3d::new([n, n]).unwrap().with_params(p).is_err());
    // A constant image is returned unchanged (the group DC survives, everything else is zero).
    bm3d.denoise(&mut out, &x, 0.1).unwrap();
    assert!(out.iter().all(|&v| (v - 0.5).abs() < 1e-12));
}
