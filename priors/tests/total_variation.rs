//! Total variation: scikit-image's `denoise_tv_chambolle` reproduced on stored outputs (2-D and
//! 3-D), Chambolle and FGP agreeing on the ROF minimiser, duality gaps, the prox properties, and
//! errors for bad input.

use operators::testing::{random_vector, seeded_rng};
use priors::{Prox, TotalVariation, TvNorm, TvParams, TvSolver};

struct Case {
    name: String,
    weight: f64,
    eps: f64,
    max_iter: usize,
    shape: Vec<usize>,
    input: Vec<f64>,
    output: Vec<f64>,
}

fn reference_cases() -> Vec<Case> {
    let text = include_str!("data/tv_reference.txt");
    let lines: Vec<&str> = text.lines().collect();
    let nums = |l: &str| -> Vec<f64> { l.split_whitespace().map(|v| v.parse().unwrap()).collect() };
    lines
        .chunks(3)
        .map(|c| {
            let h: Vec<&str> = c[0].split_whitespace().collect();
            let ndim: usize = h[5].parse().unwrap();
            Case {
                name: h[1].to_string(),
                weight: h[2].parse().unwrap(),
                eps: h[3].parse().unwrap(),
                max_iter: h[4].parse().unwrap(),
                shape: h[6..6 + ndim].iter().map(|v| v.parse().unwrap()).collect(),
                input: nums(c[1]),
                output: nums(c[2]),
            }
        })
        .collect()
}

#[test]
fn chambolle_reproduces_scikit_image() {
    let cases = reference_cases();
    assert_eq!(cases.len(), 4);
    for c in cases {
        let tv = TotalVariation::new(c.shape.clone(), 1.0, TvNorm::Isotropic).unwrap();
        let mut out = vec![0.0; c.input.len()];
        let params = TvParams {
            solver: TvSolver::Chambolle { eps: c.eps },
            max_iter: c.max_iter,
        };
        let info = tv.solve(&mut out, &c.input, c.weight, &params).unwrap();
        let worst = out
            .iter()
            .zip(&c.output)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "{}: {} iterations, max |diff| {worst:.2e}, gap {:.2e}",
            c.name, info.iterations, info.duality_gap
        );
        // Same iteration in the same order; only summation order differs (f64 rounding).
        assert!(worst < 1e-10, "{}: max abs difference {worst:e}", c.name);
        if c.eps == 0.0 {
            assert_eq!(info.iterations, c.max_iter);
        }
    }
}

#[test]
fn chambolle_and_fgp_reach_the_same_rof_minimiser() {
    for (shape, norm) in [
        (vec![20, 17], TvNorm::Isotropic),
        (vec![20, 17], TvNorm::Anisotropic),
        (vec![5, 8, 9], TvNorm::Isotropic),
    ] {
        let n: usize = shape.iter().product();
        let f: Vec<f64> = random_vector(n, &mut seeded_rng(1));
        let tv = TotalVariation::new(shape.clone(), 1.0, norm).unwrap();
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let ia = tv
            .solve(
                &mut a,
                &f,
                0.3,
                &TvParams {
                    solver: TvSolver::Chambolle { eps: 0.0 },
                    max_iter: 3000,
                },
            )
            .unwrap();
        let ib = tv
            .solve(
                &mut b,
                &f,
                0.3,
                &TvParams {
                    solver: TvSolver::Fgp { gap_tol: 1e-7 },
                    max_iter: 20000,
                },
            )
            .unwrap();
        let diff = a
            .iter()
            .zip(&b)
            .map(|(u, v)| (u - v).abs())
            .fold(0.0, f64::max);
        println!(
            "{shape:?} {norm:?}: objective {:.4}, Chambolle gap {:.1e} ({} it), FGP gap {:.1e} ({} it), max |diff| {diff:.1e}",
            ib.objective, ia.duality_gap, ia.iterations, ib.duality_gap, ib.iterations
        );
        // Strong convexity (modulus 1): ||u - u*||^2 / 2 <= gap, so both are within sqrt(2 gap).
        let bound = (2.0 * ia.duality_gap).sqrt() + (2.0 * ib.duality_gap).sqrt();
        assert!(diff <= bound + 1e-12, "{diff} > {bound}");
        assert!(
            ib.converged,
            "FGP gap {} of {}",
            ib.duality_gap, ib.objective
        );
        assert!(ib.duality_gap <= 1e-7 * ib.objective);
        assert!(
            ia.duality_gap < 1e-4 * ia.objective,
            "Chambolle gap {} of {}",
            ia.duality_gap,
            ia.objective
        );
    }
}

#[test]
fn tv_prox_is_nonexpansive_and_optimal() {
    let shape = vec![12, 11];
    let n = 132;
    let tv = TotalVariation::new(shape, 0.7, TvNorm::Isotropic)
        .unwrap()
        .with_params(TvParams {
            solver: TvSolver::Fgp { gap_tol: 1e-12 },
            max_iter: 20000,
        });
    for seed in 0..4 {
        let x: Vec<f64> = random_vector(n, &mut seeded_rng(seed));
        let y: Vec<f64> = random_vector(n, &mut seeded_rng(seed + 100));
        let tau = 0.2 + seed as f64;
        let (mut px, mut py) = (vec![0.0; n], vec![0.0; n]);
        tv.prox(&mut px, &x, tau).unwrap();
        tv.prox(&mut py, &y, tau).unwrap();
        let d = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(u, v)| (u - v).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        assert!(d(&px, &py) <= d(&x, &y) * (1.0 + 1e-6));
        let obj = |z: &[f64]| tau * Prox::<f64>::value(&tv, z) + 0.5 * d(z, &x).powi(2);
        let best = obj(&px);
        for eps in [1e-3, 1e-1] {
            let dz: Vec<f64> = random_vector(n, &mut seeded_rng(seed + 7));
            let z: Vec<f64> = px.iter().zip(&dz).map(|(a, b)| a + eps * b).collect();
            assert!(
                obj(&z) >= best - 1e-9,
                "perturbation {eps} lowers the objective"
            );
        }
    }
    // A constant image has zero TV and is its own prox.
    let c = vec![0.4f32; 132];
    let mut out = vec![0.0f32; 132];
    tv.prox(&mut out, &c, 5.0).unwrap();
    assert!(out.iter().all(|&v| (v - 0.4).abs() < 1e-6));
}

#[test]
fn bad_input_is_an_error() {
    let tv = TotalVariation::new([4, 4], 1.0, TvNorm::Isotropic).unwrap();
    let mut out = vec![0.0; 16];
    let mut f = vec![0.0; 16];
    assert!(tv.solve(&mut out, &f, -1.0, &TvParams::default()).is_err());
    assert!(tv
        .solve(&mut out, &f[..15], 1.0, &TvParams::default())
        .is_err());
    f[3] = f64::NAN;
    assert!(tv.solve(&mut out, &f, 1.0, &TvParams::default()).is_err());
    f[3] = 0.0;
    let bad = TvParams {
        solver: TvSolver::Chambolle { eps: -1.0 },
        max_iter: 10,
    };
    assert!(tv.solve(&mut out, &f, 1.0, &bad).is_err());
    assert!(tv.prox(&mut out, &f, 0.0).is_err());
    assert!(TotalVariation::new([4, 4], -0.5, TvNorm::Isotropic).is_err());
    assert!(TotalVariation::new([0, 4], 0.5, TvNorm::Isotropic).is_err());
}
