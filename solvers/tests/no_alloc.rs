//! Work buffers are sized once: a counting global allocator sees the same allocations for ADMM
//! with a CG x-update run for 5 and for 40 outer iterations (the inner CG runs in a workspace
//! sized in `prepare`), and none at all for a CG solve in a caller's workspace.

use std::sync::Arc;

use clip_operators::algebra::Identity;
use clip_operators::testing::{random_vector, seeded_rng, CountingAllocator};
use clip_operators::transforms::{Boundary, Gradient};
use clip_priors::GroupL21;
use clip_solvers::*;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator::new();

#[test]
fn solvers_allocate_nothing_per_iteration() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let shape = [12, 10];
        let b: Vec<f64> = random_vector(120, &mut seeded_rng(1));
        let id = Identity::new(shape);
        let l21 = GroupL21::new(0.1, 2).unwrap();
        let terms = SplitTerms::single(
            &l21,
            Arc::new(Gradient::new(shape, Boundary::Neumann).unwrap()),
        )
        .unwrap();
        let allocations = |iterations: usize| {
            let mut x = vec![0.0; 120];
            let mut x_update = CgXUpdate::new(CgParams {
                tol: 0.0,
                max_iter: 5,
            });
            let before = ALLOCATOR.count_on_this_thread();
            admm(
                Some((&id, &b, 1.0)),
                &terms,
                &mut x_update,
                &mut x,
                None,
                &AdmmParams {
                    rho: 1.0,
                    tol: 0.0,
                    max_iter: iterations,
                },
                &mut Monitor::new().objective_every(0),
            )
            .unwrap();
            ALLOCATOR.count_on_this_thread() - before
        };
        allocations(2); // warm-up (rayon, planners)
        let (few, many) = (allocations(5), allocations(40));
        assert_eq!(few, many, "ADMM allocated per outer iteration");

        let m = NormalSystem::new(Some((&id as _, 1.0)), vec![&id as _], 0.5).unwrap();
        let mut workspace = CgWorkspace::for_system(&m, None);
        let mut x = vec![0.0; 120];
        let before = ALLOCATOR.count_on_this_thread();
        cg_in(
            &m,
            &b,
            &mut x,
            None,
            &CgParams {
                tol: 0.0,
                max_iter: 20,
            },
            &mut Monitor::silent(),
            &mut workspace,
        )
        .unwrap();
        assert_eq!(
            ALLOCATOR.count_on_this_thread() - before,
            0,
            "cg_in allocated"
        );
    });
}
