//! Determinism (issue 6): the same inputs and seeds give bit-identical results on one thread, and
//! results across 1, 2 and 3 threads agree. The solvers' reductions are sequential and the
//! operators' parallel loops write disjoint outputs, so the agreement is in fact bit-for-bit; the
//! test asserts that, and would report the size of any difference.

use std::sync::Arc;

use clip::imaging::clip_camera::ClipCamera;
use clip::imaging::noise::SensorNoise;
use clip::imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip::imaging::scene::LayeredScene;
use clip::operators::embodiments::{CodeKind, SinglePixel};
use clip::operators::{LinearOperator, SharedOperator};
use clip::solvers::Monitor;

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn runs() -> Vec<Vec<f64>> {
    let n = 32;
    let scene = LayeredScene::two_depths(n).unwrap().flattened(0.8).unwrap();
    let cam = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    let f = cam
        .simulate(&scene, &SensorNoise::new(100.0, 3.0).unwrap(), 42)
        .unwrap();
    let refocus = Reconstructor::new(cam.model(0.8).unwrap(), [n, n], None).unwrap();
    let spc: SharedOperator<f64> =
        Arc::new(SinglePixel::new([n, n], 256, CodeKind::PlusMinusOne, 9, 0).unwrap());
    let g = spc.apply_alloc(&scene.reference_image());
    let single = Reconstructor::new(spc, [n, n], None).unwrap();
    let mut out = vec![f.clone()];
    for (rec, data) in [(&refocus, &f), (&single, &g)] {
        for solver in [SolverKind::Fista, SolverKind::Pdhg, SolverKind::Admm] {
            for prior in [PriorKind::Tv, PriorKind::Wavelet] {
                let p = ReconstructionParams {
                    solver,
                    prior,
                    weight: 0.3,
                    max_iter: 25,
                    tol: 0.0,
                };
                out.push(
                    rec.solve(data, &p, None, &mut Monitor::new().objective_every(0))
                        .unwrap()
                        .image,
                );
            }
        }
    }
    out
}

#[test]
fn same_seed_same_bits_on_one_thread_and_across_thread_counts() {
    let one = in_pool(1, runs);
    let again = in_pool(1, runs);
    assert_eq!(one, again, "one thread, twice: bit-identical");
    for threads in [2, 3] {
        let other = in_pool(threads, runs);
        for (k, (a, b)) in one.iter().zip(&other).enumerate() {
            let worst = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert_eq!(
                worst, 0.0,
                "run {k} on {threads} threads differs by up to {worst:e}"
            );
        }
    }
}
