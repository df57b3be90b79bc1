//! Total variation: scikit-image's `denoise_tv_chambolle` reproduced on stored outputs (2-D and
//! 3-D), Chambolle and FGP agreeing on the ROF minimiser, duality gaps, the prox properties, and
//! errors for bad input.

use clip_operators::testing::{random_vector, seeded_rng};
use clip_priors::{Prox, TotalVariation, TvNorm, TvParams, TvSolver};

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
        let obj = |z: &[f64]| tau * Prox::<f64>::value(&tv, z).unwrap() + 0.5 * d(z, &x).powi(2);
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
    // A 0-d array (a scalar .npy) is refused, not indexed out of bounds.
    let e = TotalVariation::new([0usize; 0], 0.5, TvNorm::Isotropic).unwrap_err();
    assert!(e.to_string().contains("0-d"), "{e}");
}

/// A noisy piecewise-constant 64 x 64 image (squares and a bar, noise 0.1 from the test kit).
fn noisy_blocks() -> (Vec<f64>, [usize; 2]) {
    let n = 64;
    let noise: Vec<f64> = random_vector(n * n, &mut seeded_rng(31));
    let x = (0..n * n)
        .map(|p| {
            let (r, c) = (p / n, p % n);
            let clean = if (10..30).contains(&r) && (12..40).contains(&c) {
                0.8
            } else if (40..52).contains(&r) {
                0.4
            } else {
                0.1
            };
            clean + 0.1 * noise[p]
        })
        .collect();
    (x, [n, n])
}

/// The ROF objective `1/2 ||u - f||^2 + w TV(u)`.
fn rof(tv: &TotalVariation, u: &[f64], f: &[f64], w: f64) -> f64 {
    let fit: f64 = u.iter().zip(f).map(|(a, b)| (a - b).powi(2)).sum();
    0.5 * fit + w * tv.tv(u)
}

/// The prox inside solvers stops on its duality gap, so its objective is within the gap tolerance
/// of the ROF minimum; scikit-image's energy-change stop (the denoiser default) can halt far
/// above it, which is why it is not the prox's default.
#[test]
fn the_prox_stops_on_its_duality_gap_near_the_rof_minimum() {
    let (f, shape) = noisy_blocks();
    let w = 0.3;
    let tv = TotalVariation::new(shape, 1.0, TvNorm::Isotropic).unwrap();
    let mut best = vec![0.0; f.len()];
    tv.solve(&mut best, &f, w, &TvParams::duality_gap(1e-8, 100_000))
        .unwrap();
    let minimum = rof(&tv, &best, &f, w);
    let mut prox = vec![0.0; f.len()];
    tv.prox(&mut prox, &f, w).unwrap(); // tau lambda = w
    let excess = rof(&tv, &prox, &f, w) / minimum - 1.0;
    assert!(
        (0.0..=TvParams::PROX_GAP_TOL).contains(&excess),
        "default prox {excess:e} above the minimum"
    );
    let mut sk = vec![0.0; f.len()];
    tv.solve(&mut sk, &f, w, &TvParams::default()).unwrap();
    let sk_excess = rof(&tv, &sk, &f, w) / minimum - 1.0;
    eprintln!(
        "energy-change stop: {:.2} % above the minimum; gap stop: {:.4} %",
        100.0 * sk_excess,
        100.0 * excess
    );
    assert!(sk_excess > 10.0 * excess, "{sk_excess} vs {excess}");
}

/// TV in f32 solves the same problem as in f64, to single precision.
#[test]
fn f32_tv_agrees_with_f64() {
    let (f, shape) = noisy_blocks();
    let f32_in: Vec<f32> = f.iter().map(|&v| v as f32).collect();
    let tv = TotalVariation::new(shape, 1.0, TvNorm::Isotropic).unwrap();
    for params in [TvParams::default(), TvParams::duality_gap(1e-4, 2000)] {
        let mut u64 = vec![0.0f64; f.len()];
        let mut u32 = vec![0.0f32; f.len()];
        let i64 = tv.solve(&mut u64, &f, 0.2, &params).unwrap();
        let i32 = tv.solve(&mut u32, &f32_in, 0.2, &params).unwrap();
        let err = u64
            .iter()
            .zip(&u32)
            .map(|(&a, &b)| (a - b as f64).abs())
            .fold(0.0, f64::max);
        // Both runs stop on their own rule; the solutions agree to the f32 rounding of ~1e-7
        // amplified by the iterations, and well inside the 1e-4 gap tolerance.
        assert!(err < 2e-4, "{params:?}: max difference {err:e}");
        assert!((i64.objective - i32.objective).abs() <= 1e-4 * i64.objective);
    }
}

/// The fused Chambolle iteration is Chambolle's projection written with the operators'
/// `Gradient` (D) and its adjoint: `u = f + D^T p`, `p <- (p - tau D u) / (1 + tau |D u| / w)`.
#[test]
fn the_fused_chambolle_iteration_is_the_gradient_operator_iteration() {
    use clip_operators::transforms::{Boundary, Gradient};
    use clip_operators::LinearOperator;
    for shape in [vec![9, 13], vec![5, 4, 6]] {
        let n: usize = shape.iter().product();
        let nd = shape.len();
        let f: Vec<f64> = random_vector(n, &mut seeded_rng(5));
        let (w, iters) = (0.35, 7);
        let tv = TotalVariation::new(shape.clone(), 1.0, TvNorm::Isotropic).unwrap();
        let params = TvParams {
            solver: TvSolver::Chambolle { eps: 0.0 },
            max_iter: iters,
        };
        let mut fused = vec![0.0; n];
        tv.solve(&mut fused, &f, w, &params).unwrap();
        let d = Gradient::new(shape.clone(), Boundary::Neumann).unwrap();
        let tau = 1.0 / (2.0 * nd as f64);
        let (mut p, mut u, mut g) = (vec![0.0; nd * n], vec![0.0; n], vec![0.0; nd * n]);
        // The returned u is the one the last iteration started from.
        for _ in 0..iters {
            d.apply_adjoint(&mut u, &p, &mut []);
            u.iter_mut().zip(&f).for_each(|(a, b)| *a += b);
            d.apply(&mut g, &u, &mut []);
            for i in 0..n {
                let m = (0..nd).map(|a| g[a * n + i].powi(2)).sum::<f64>().sqrt();
                for a in 0..nd {
                    p[a * n + i] = (p[a * n + i] - tau * g[a * n + i]) / (1.0 + tau * m / w);
                }
            }
        }
        let err = fused
            .iter()
            .zip(&u)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "{shape:?}: {err:e}");
    }
}
