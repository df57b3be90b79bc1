//! Strong scaling and traffic of the distributed operators and solvers, for BENCHMARKS.md:
//!
//!     cargo build --release -p clip-distributed --features mpi --example mpi_scaling
//!     RAYON_NUM_THREADS=1 mpirun --oversubscribe -np 1 target/release/examples/mpi_scaling
//!     RAYON_NUM_THREADS=1 mpirun --oversubscribe -np 2 target/release/examples/mpi_scaling
//!
//! (`--quick` for small sizes.) Rank 0 prints one table row per measurement: the median seconds
//! per iteration over 5 repetitions (each of a few iterations after one warm-up solve), and the
//! payload bytes each rank handed to MPI per iteration ([`Communicator::bytes_sent`]).
//!
//! - ToF-CLIP FISTA: `PerTimeBin(LensletArray)` on a 174 x 174 x 1016 f32 cube (the LIFT camera's
//!   size), its bins split over ranks ([`distributed_per_time_bin`]), LIFT's objective with a
//!   fixed step.
//! - CGLS with the views split over ranks ([`DistributedVStack`]): the 7 measured lenslets on a
//!   512 x 512 f64 image, rank `p` holding lenslets `p, p + P, ..`; the image on every rank.
//! - Collectives alone: the latency of a scalar sum and the rate of a vector sum.

use std::sync::Arc;
use std::time::Instant;

use clip_distributed::{distributed_per_time_bin, Communicator, DistributedVStack, MpiSession};
use clip_operators::embodiments::{measured_thetas_deg, FieldOfView, LensletArray};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{LinearOperator, SharedOperator};
use clip_priors::{LeastSquares, NonNegativeL1};
use clip_solvers::{cgls, fista, CglsParams, FistaParams, Monitor, Restart};

const REPEATS: usize = 5;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Seconds per iteration (median over repeats, the slowest rank's) and bytes per iteration of
/// `solve(iterations)`, after one warm-up solve.
fn measure(comm: &Communicator, iterations: usize, mut solve: impl FnMut(usize)) -> (f64, f64) {
    solve(1);
    let mut times = Vec::new();
    let mut bytes = 0.0;
    for _ in 0..REPEATS {
        comm.barrier();
        let before = comm.bytes_sent();
        let t = Instant::now();
        solve(iterations);
        let secs = t.elapsed().as_secs_f64();
        bytes = (comm.bytes_sent() - before) as f64 / iterations as f64;
        // The slowest rank sets the pace (nanoseconds, gathered).
        let all = comm.all_gather_usize((secs * 1e9) as usize);
        let slowest = all.iter().copied().max().unwrap_or(0) as f64 * 1e-9;
        times.push(slowest / iterations as f64);
    }
    (median(times), bytes)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let mpi = MpiSession::init().expect("MPI");
    let world = mpi.world();
    let (ranks, rank) = (world.size(), world.rank());
    let threads = rayon::current_num_threads();
    let row = |what: &str, secs: f64, bytes: f64| {
        if rank == 0 {
            println!(
                "| {what} | {ranks} | {threads} | {:.1} | {bytes:.0} |",
                secs * 1e6
            );
        }
    };
    if rank == 0 {
        println!("| measurement | ranks | threads per rank | µs per iteration | bytes sent per rank and iteration |");
        println!("|---|---|---|---|---|");
    }

    // ToF-CLIP: the bins over ranks (its vectors freed at the end of the block).
    {
        let (n, bins) = if quick { (48, 64) } else { (174, 1016) };
        let frame: SharedOperator<f32> = Arc::new(LensletArray::measured(n).expect("lenslets"));
        let a = distributed_per_time_bin(frame, bins, &world).expect("bins for every rank");
        let y: Vec<f32> = random_vector(a.range().len(), &mut seeded_rng(1 + rank as u64));
        let data = LeastSquares::new(&a, &y).expect("lengths");
        let prior = NonNegativeL1::new(0.1).expect("lambda");
        let mut x = vec![0.0f32; a.domain().len()];
        let (secs, bytes) = measure(&world, 5, |iterations| {
            x.iter_mut().for_each(|v| *v = 0.0);
            let params = FistaParams {
                step: Some(1e-3),
                backtracking: false,
                restart: Restart::Never,
                tol: 0.0,
                max_iter: iterations,
            };
            let mut monitor = Monitor::new().objective_every(0);
            fista(&data, &prior, &mut x, &params, &mut monitor).expect("FISTA");
        });
        row(
            &format!("ToF-CLIP FISTA, {n}^2 x {bins} f32, bins over ranks"),
            secs,
            bytes,
        );
    }

    // CGLS: the views over ranks, the image on every rank.
    let n = if quick { 128 } else { 512 };
    let thetas: Vec<f64> = measured_thetas_deg()
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % ranks == rank)
        .map(|(_, t)| t)
        .collect();
    let views: SharedOperator<f64> =
        Arc::new(LensletArray::new([n, n], &thetas, n, FieldOfView::Full).expect("lenslets"));
    let a = DistributedVStack::new(views, &world).expect("one domain");
    let y: Vec<f64> = random_vector(a.range().len(), &mut seeded_rng(2 + rank as u64));
    let mut x = vec![0.0f64; n * n];
    let (secs, bytes) = measure(&world, 10, |iterations| {
        x.iter_mut().for_each(|v| *v = 0.0);
        let params = CglsParams {
            max_iter: iterations,
            tol: 0.0,
            ..Default::default()
        };
        cgls(
            &a,
            &y,
            &mut x,
            &params,
            &mut Monitor::new().objective_every(0),
        )
        .expect("CGLS");
    });
    row(
        &format!("CGLS, 7 lenslets on {n}^2 f64, views over ranks"),
        secs,
        bytes,
    );

    // The collectives alone.
    let calls = 2000;
    let (secs, bytes) = measure(&world, calls, |iterations| {
        let mut s = [1.0f64; 3];
        for _ in 0..iterations {
            world.sum_f64_in_rank_order(&mut s);
            s = [1.0; 3];
        }
    });
    row("sum of 3 scalars (all-gather)", secs, bytes);
    let len = if quick { 1 << 16 } else { 1 << 22 };
    let mut v = vec![1.0f32; len];
    let mut send = vec![0.0f32; len];
    let (secs, bytes) = measure(&world, 5, |iterations| {
        for _ in 0..iterations {
            world.sum_vector_into_all(&mut v, &mut send);
        }
    });
    row(
        &format!(
            "sum of a {} MB f32 vector (reduce + broadcast)",
            (len * 4) >> 20
        ),
        secs,
        bytes,
    );
}
