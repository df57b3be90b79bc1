//! Numerical stability at the extremes (issue 6): every case states its expectation and asserts
//! it. Scale invariance at 1e-30 and 1e+30 in f32 and f64, zero data, one and 49 views,
//! compression from 1 % to 100 %, shears far beyond the image, depth sweeps at the ends of the
//! range, sub-photon counts, condition numbers up to 1e12, and the f32-f64 gap.

use std::sync::Arc;

use clip::imaging::clip_camera::ClipCamera;
use clip::imaging::metrics::{cast, masked, psnr, relative_error};
use clip::imaging::noise::SensorNoise;
use clip::imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip::imaging::scene::LayeredScene;
use clip::operators::algebra::Diagonal;
use clip::operators::embodiments::{CodeKind, FieldOfView, LensletArray, SinglePixel};
use clip::operators::{LinearOperator, RealScalar, SharedOperator};
use clip::solvers::{cg, cgls, CgParams, CglsParams, Monitor, SolverError, StopReason};

const SOLVERS: [SolverKind; 3] = [SolverKind::Fista, SolverKind::Pdhg, SolverKind::Admm];

fn all_finite<T: RealScalar>(x: &[T]) -> bool {
    x.iter().all(|v| v.to_f64_lossy().is_finite())
}

/// A small refocus problem (32 x 32, 7 lenslets) with its truth.
fn refocus(n: usize) -> (ClipCamera<f64>, Vec<f64>, Vec<f64>) {
    let scene = LayeredScene::two_depths(n).unwrap().flattened(0.8).unwrap();
    let cam = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    let f = cam
        .simulate(&scene, &SensorNoise::new(200.0, 2.0).unwrap(), 1)
        .unwrap();
    (cam, f, scene.reference_image())
}

fn solve<T: RealScalar>(
    op: SharedOperator<T>,
    image: [usize; 2],
    f: &[T],
    solver: SolverKind,
    prior: PriorKind,
    weight: f64,
    iters: usize,
) -> Result<Vec<T>, clip::imaging::ImagingError> {
    let rec = Reconstructor::new(op, image, None)?;
    let p = ReconstructionParams {
        solver,
        prior,
        weight,
        max_iter: iters,
        tol: 0.0,
    };
    Ok(rec
        .solve(f, &p, None, &mut Monitor::new().objective_every(0))?
        .image)
}

/// TV and L1 are positively homogeneous, so `h(c f, c lambda) = c h(f, lambda)`: the iterates of
/// every solver scale exactly (FISTA and PDHG steps do not depend on the data), up to rounding.
fn check_scale<T: RealScalar>(scale: f64, tol: f64) {
    let n = 32;
    let (cam, f, _) = refocus(n);
    let cam_t = ClipCamera::<T>::demo_lenslets(n).unwrap();
    assert_eq!(cam_t.geometry, cam.geometry);
    let op = cam_t.model(0.8).unwrap();
    let f1: Vec<T> = cast(&f);
    let fs: Vec<T> = cast(&f.iter().map(|v| v * scale).collect::<Vec<_>>());
    for solver in SOLVERS {
        for prior in [PriorKind::Tv, PriorKind::Wavelet] {
            let a = solve(op.clone(), [n, n], &f1, solver, prior, 0.3, 20).unwrap();
            let b = solve(op.clone(), [n, n], &fs, solver, prior, 0.3 * scale, 20)
                .unwrap_or_else(|e| panic!("{solver:?} {prior:?} at scale {scale:e}: {e}"));
            assert!(
                all_finite(&b),
                "{solver:?} {prior:?} at {scale:e}: non-finite"
            );
            let a64: Vec<f64> = cast(&a);
            let b64: Vec<f64> = cast::<T, f64>(&b).iter().map(|v| v / scale).collect();
            let err = relative_error(&b64, &a64);
            assert!(
                err < tol,
                "{solver:?} {prior:?} {}-bit at scale {scale:e}: relative gap {err:e}",
                8 * std::mem::size_of::<T>()
            );
        }
    }
}

#[test]
fn results_scale_linearly_with_the_data_at_1e30_and_1e_minus_30() {
    // f64: rounding only. f32: about 1e-3 after 20 iterations of single-precision rounding.
    for scale in [1e-30, 1e30] {
        check_scale::<f64>(scale, 1e-9);
        check_scale::<f32>(scale, 2e-3);
    }
}

#[test]
fn all_zero_measurements_give_the_zero_image() {
    let n = 32;
    let cam = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    let op = cam.model(0.8).unwrap();
    let f = vec![0.0; op.range().len()];
    for solver in SOLVERS {
        for prior in [PriorKind::Tv, PriorKind::Wavelet] {
            let h = solve(op.clone(), [n, n], &f, solver, prior, 0.3, 30).unwrap();
            assert!(
                h.iter().all(|&v| v == 0.0),
                "{solver:?} {prior:?}: not exactly zero"
            );
        }
    }
    let rec = Reconstructor::new(op, [n, n], None).unwrap();
    assert!(rec.adjoint_estimate(&f).iter().all(|&v| v == 0.0));
}

#[test]
fn one_view_and_49_views() {
    // More views constrain more: 49 lenslet angles beat 7, which beat 1; all finite.
    let n = 32;
    let scene = LayeredScene::two_depths(n).unwrap().reference_image();
    let mut last = f64::NEG_INFINITY;
    for views in [1usize, 7, 49] {
        let thetas: Vec<f64> = (0..views)
            .map(|k| 180.0 * k as f64 / views as f64)
            .collect();
        let op: SharedOperator<f64> =
            Arc::new(LensletArray::new([n, n], &thetas, n, FieldOfView::InscribedCircle).unwrap());
        let f = op.apply_alloc(&scene);
        let h = solve(op, [n, n], &f, SolverKind::Pdhg, PriorKind::Tv, 0.05, 300).unwrap();
        let fov = FieldOfView::InscribedCircle.mask([n, n]);
        let db = psnr(&masked(&h, &fov), &masked(&scene, &fov), 1.0);
        assert!(
            db.is_finite() && db > last,
            "{views} views: {db:.2} dB after {last:.2}"
        );
        last = db;
    }
    assert!(
        last > 30.0,
        "49 noiseless views reconstruct well: {last:.2} dB"
    );
}

#[test]
fn compression_from_1_to_100_percent() {
    // Single-pixel codes at 1 %, 10 %, 50 % and 100 % of N: finite, and the error falls.
    let n = 16;
    let truth = LayeredScene::two_depths(n).unwrap().reference_image();
    let mut last = f64::INFINITY;
    for m in [3usize, 26, 128, 256] {
        let op: SharedOperator<f64> =
            Arc::new(SinglePixel::new([n, n], m, CodeKind::PlusMinusOne, 5, 0).unwrap());
        let f = op.apply_alloc(&truth);
        let h = solve(op, [n, n], &f, SolverKind::Pdhg, PriorKind::Tv, 0.01, 2000).unwrap();
        let err = relative_error(&h, &truth);
        assert!(
            err.is_finite() && err < last,
            "m = {m}: error {err} after {last}"
        );
        last = err;
    }
    assert!(
        last < 0.02,
        "full sampling nearly recovers the image: {last}"
    );
}

#[test]
fn shears_far_beyond_the_image_and_the_ends_of_the_depth_range() {
    let n = 32;
    let cam = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    // At 1 mm the shears are thousands of pixels: every view but the reference one (zero baseline)
    // sees nothing, so F(1 mm) h = [0; 0; 0; A_3 h; 0; 0; 0] exactly.
    let (_, f, truth) = refocus(n);
    let near = cam.model(1e-3).unwrap().apply_alloc(&truth);
    let reference = cam.views[3].apply_alloc(&truth);
    for (k, part) in near.chunks(n).enumerate() {
        if k == 3 {
            assert_eq!(part, &reference[..]);
        } else {
            assert!(
                part.iter().all(|&v| v == 0.0),
                "view {k} sees a shear of thousands of pixels"
            );
        }
    }
    // Solving there is legal and finite: only the reference view constrains the image.
    let h = solve(
        cam.model(1e-3).unwrap(),
        [n, n],
        &f,
        SolverKind::Pdhg,
        PriorKind::Tv,
        0.3,
        50,
    )
    .unwrap();
    assert!(all_finite(&h));
    // Infinity and 1e6 m are both legal depths and give (nearly) the same model.
    let far = solve(
        cam.model(f64::INFINITY).unwrap(),
        [n, n],
        &f,
        SolverKind::Pdhg,
        PriorKind::Tv,
        0.3,
        50,
    )
    .unwrap();
    let very_far = solve(
        cam.model(1e6).unwrap(),
        [n, n],
        &f,
        SolverKind::Pdhg,
        PriorKind::Tv,
        0.3,
        50,
    )
    .unwrap();
    assert!(all_finite(&far) && relative_error(&very_far, &far) < 1e-3);
    let stack = cam
        .focal_stack(
            &f,
            &[1e6, f64::INFINITY, 0.8, 1e-3],
            &ReconstructionParams::default(),
            true,
            |_| {},
        )
        .unwrap();
    assert!(stack.images.iter().all(|im| all_finite(im)));
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(cam.model(bad).is_err(), "depth {bad}");
    }
}

#[test]
fn sub_photon_counts_stay_finite_and_beat_the_adjoint() {
    // Mean below one photon per detector bin at gain 0.02 (bins hold about 20 units).
    let n = 32;
    let scene = LayeredScene::two_depths(n).unwrap().flattened(0.8).unwrap();
    let cam = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    let f = cam
        .simulate(&scene, &SensorNoise::new(0.02, 0.0).unwrap(), 3)
        .unwrap();
    let mean_photons = f.iter().sum::<f64>() * 0.02 / f.len() as f64;
    assert!(mean_photons < 1.0, "mean {mean_photons} photons");
    let op = cam.model(0.8).unwrap();
    // A weight matched to the noise (about 30 data units per bin) and enough iterations for the
    // dual to reach it: PDHG's dual grows by at most sigma ||K x|| per iteration.
    let h = solve(
        op.clone(),
        [n, n],
        &f,
        SolverKind::Pdhg,
        PriorKind::Tv,
        300.0,
        2000,
    )
    .unwrap();
    assert!(all_finite(&h));
    let truth = scene.reference_image();
    let adjoint = Reconstructor::new(op, [n, n], None)
        .unwrap()
        .adjoint_estimate(&f);
    let (e_tv, e_adj) = (relative_error(&h, &truth), relative_error(&adjoint, &truth));
    assert!(e_tv < 1.0 && e_tv < e_adj, "TV {e_tv} vs adjoint {e_adj}");
}

#[test]
fn condition_numbers_up_to_1e12_converge_or_say_so() {
    for cond in [1e4f64, 1e8, 1e12] {
        let n = 200;
        let d: Vec<f64> = (0..n)
            .map(|i| cond.powf(i as f64 / (n - 1) as f64))
            .collect();
        let m = Diagonal::new(d.clone(), [n]).unwrap();
        let b = vec![1.0; n];
        let mut x = vec![0.0; n];
        let info = cg(
            &m,
            &b,
            &mut x,
            None,
            &CgParams {
                tol: 1e-10,
                max_iter: 400,
            },
            &mut Monitor::new(),
        )
        .unwrap();
        assert!(all_finite(&x));
        match info.summary.stop {
            StopReason::Converged => {
                let r: f64 = d
                    .iter()
                    .zip(&x)
                    .map(|(di, xi)| (di * xi - 1.0).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    r <= 1e-9 * (n as f64).sqrt(),
                    "cond {cond:e}: residual {r:e}"
                );
            }
            // A capped run says so truthfully: its residual is still above the tolerance.
            StopReason::IterationCap => assert!(
                info.summary.primal_residual > 1e-10,
                "cond {cond:e}: capped with residual {:e}",
                info.summary.primal_residual
            ),
            StopReason::Observer => unreachable!(),
        }
        let mut y = vec![0.0; n];
        let info = cgls(
            &m,
            &b,
            &mut y,
            &CglsParams {
                tol: 1e-12,
                max_iter: 300,
                damping: 0.0,
            },
            &mut Monitor::new(),
        )
        .unwrap();
        assert!(all_finite(&y), "cgls cond {cond:e}");
        assert!(info.summary.primal_residual.is_finite());
    }
    // f32 at condition 1e12: still finite, still an answer or a reported cap.
    let d: Vec<f32> = (0..100).map(|i| 1e12f32.powf(i as f32 / 99.0)).collect();
    let m = Diagonal::new(d, [100]).unwrap();
    let mut x = vec![0.0f32; 100];
    match cg(
        &m,
        &vec![1.0f32; 100],
        &mut x,
        None,
        &CgParams {
            tol: 1e-6,
            max_iter: 300,
        },
        &mut Monitor::new(),
    ) {
        Ok(_) => assert!(all_finite(&x)),
        Err(e) => assert!(
            matches!(
                e,
                SolverError::Breakdown { .. } | SolverError::Diverged { .. }
            ),
            "{e}"
        ),
    }
}

#[test]
fn f32_against_f64_on_the_same_problem() {
    // The accuracy gap: PSNR of f32 and f64 reconstructions of the same data within 0.05 dB.
    let n = 32;
    let (cam, f, truth) = refocus(n);
    let fov = cam.field_of_view_mask();
    let op64 = cam.model(0.8).unwrap();
    let cam32 = ClipCamera::<f32>::demo_lenslets(n).unwrap();
    let op32 = cam32.model(0.8).unwrap();
    let f32s: Vec<f32> = cast(&f);
    for solver in SOLVERS {
        let h64 = solve(op64.clone(), [n, n], &f, solver, PriorKind::Tv, 0.3, 100).unwrap();
        let h32: Vec<f64> =
            cast(&solve(op32.clone(), [n, n], &f32s, solver, PriorKind::Tv, 0.3, 100).unwrap());
        let (a, b) = (
            psnr(&masked(&h64, &fov), &masked(&truth, &fov), 1.0),
            psnr(&masked(&h32, &fov), &masked(&truth, &fov), 1.0),
        );
        assert!(
            (a - b).abs() < 0.05,
            "{solver:?}: f64 {a:.3} dB, f32 {b:.3} dB"
        );
        assert!(
            relative_error(&h32, &h64) < 1e-3,
            "{solver:?}: {}",
            relative_error(&h32, &h64)
        );
    }
}
