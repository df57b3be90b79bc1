//! The distributed test suite, run under `mpirun` with 1, 2 and 3 ranks by `.ci/mpi-tests`:
//!
//!     cargo build --release -p clip-distributed --features mpi --example mpi_suite
//!     mpirun --oversubscribe -np 3 target/release/examples/mpi_suite
//!
//! Every rank runs every check; a check fails when it fails on any rank. Rank 0 prints one line
//! per check and the summary `mpi-suite (P ranks): N passed, M failed`; the exit status is
//! non-zero when any check failed.
//!
//! Each distributed result is compared with the single-process result of the same whole
//! problem, which every rank builds itself (the ranks' blocks come from seeds, so any rank can
//! build all of them). The tolerances:
//!
//! - operators (forward and adjoint): `1e-13` relative in f64. A vertical stack's adjoint adds the
//!   ranks' `A_p^H y_p` in MPI's reduction order instead of one after another, a change of
//!   rounding of `(P - 1) eps` relative per element at most; the block-diagonal ones compute the
//!   same bins with the same kernels.
//! - CGLS, CG, ADMM (f64): `1e-10` relative. Their steps come from inner products whose partial
//!   sums are added in another order (about `eps` relative each); on these well-conditioned
//!   problems (condition numbers of a few to a few tens) 30 iterations amplify that to about
//!   `1e-13` (measured: at most `8e-14`).
//! - FISTA and PDHG with fixed steps and no restart: their iterates do not depend on any sum, so
//!   the distributed iterates are those of one process: `1e-12` (f64), `1e-6` (f32, the wall
//!   cube) relative, and the objective within `1e-9` (its sums in another order).

use std::process::ExitCode;
use std::sync::Arc;

use clip_distributed::MpiBinSharing;
use clip_distributed::{
    check_distributed, distributed_per_time_bin, AxisSplit, Communicator, DistVector,
    DistributedHStack, DistributedVStack, MpiScalar, MpiSession, Partition, RankBlockDiag,
};
use clip_imaging::lift::{
    solve_wall_cube, solve_wall_cube_shared, BandLayout, BinSelection, LiftMeasurement, Precision,
    WallCubeParams, WallCubeSolver,
};
use clip_operators::algebra::{Dense, Identity, Stack};
use clip_operators::analysis::{opnorm, OpNormParams};
use clip_operators::embodiments::{LensletArray, PerTimeBin};
use clip_operators::testing::{random_vector, seeded_rng, CheckOptions};
use clip_operators::{distance_f64, norm_f64, Complex, LinearOperator, Scalar, SharedOperator};
use clip_priors::{L1Norm, LeastSquares, NonNegativeL1, Smooth};
use clip_solvers::{
    admm, cg, cgls, fista, AdmmParams, CgParams, CgXUpdate, CglsParams, FistaParams, Monitor,
    Restart, SolverError, SplitTerms,
};

/// Rank 0's report of the checks, each decided across all ranks.
struct Suite {
    comm: Communicator,
    passed: usize,
    failed: usize,
}

impl Suite {
    /// Runs `check` on every rank; it passes when it passes everywhere. Rank 0 prints its line.
    fn run(&mut self, name: &str, check: impl FnOnce(&Communicator) -> Result<String, String>) {
        let outcome = check(&self.comm);
        let mut failures = [f64::from(u8::from(outcome.is_err()))];
        self.comm.sum_f64_in_rank_order(&mut failures);
        let ok = failures[0] == 0.0;
        if ok {
            self.passed += 1;
        } else {
            self.failed += 1;
        }
        if self.comm.is_root() {
            match (&outcome, ok) {
                (Ok(detail), true) => println!("ok    {name}: {detail}"),
                (Ok(_), false) => println!("FAIL  {name}: failed on {} other rank(s)", failures[0]),
                (Err(e), _) => println!("FAIL  {name}: {e}"),
            }
        } else if let Err(e) = &outcome {
            eprintln!("rank {}: FAIL {name}: {e}", self.comm.rank());
        }
    }
}

/// `||a - b|| / ||b||`.
fn rel<T: Scalar>(a: &[T], b: &[T]) -> f64 {
    distance_f64(a, b) / norm_f64(b).max(f64::MIN_POSITIVE)
}

fn within(what: &str, err: f64, tol: f64) -> Result<String, String> {
    if err <= tol {
        Ok(format!("{what} {err:.2e} <= {tol:.0e}"))
    } else {
        Err(format!("{what} {err:.3e} > {tol:.0e}"))
    }
}

/// Rank `p`'s dense block: `rows(p) x cols(p)`, entries uniform in `[-1, 1)` from seed `p`.
fn dense_block<T: Scalar + faer::traits::ComplexField>(
    p: usize,
    rows: usize,
    cols: usize,
) -> SharedOperator<T> {
    let data: Vec<T> = random_vector(rows * cols, &mut seeded_rng(1000 + p as u64));
    Arc::new(Dense::from_row_major(rows, cols, &data).expect("a dense block of its own size"))
}

/// The measured 7-lenslet camera on an `n x n` image.
fn lenslets<T: clip_operators::RealScalar>(n: usize) -> SharedOperator<T> {
    Arc::new(LensletArray::measured(n).expect("the measured lenslet array"))
}

/// The whole vector (every rank: the same bits, from one seed) and this rank's part of it.
fn whole_and_part<T: MpiScalar>(
    partition: &Partition,
    comm: &Communicator,
    seed: u64,
) -> (Vec<T>, Vec<T>) {
    let whole: Vec<T> = random_vector(partition.shape().len(), &mut seeded_rng(seed));
    let part = DistVector::from_whole(&whole, partition.clone(), comm)
        .expect("a whole vector of the partition's shape")
        .local()
        .to_vec();
    (whole, part)
}

/// The whole vector from the ranks' parts, on every rank (gathered to rank 0, then broadcast).
fn gather_all<T: MpiScalar>(part: &[T], partition: &Partition, comm: &Communicator) -> Vec<T> {
    let mut v = DistVector::zeros(partition.clone(), comm);
    v.local_mut().copy_from_slice(part);
    let mut whole = v
        .gather_to_root()
        .expect("parts of the partition's lengths")
        .unwrap_or_else(|| vec![T::zero(); partition.shape().len()]);
    comm.broadcast(&mut whole);
    whole
}

/// `A x` and `A^H y` of a distributed operator against those of the whole single-process one.
fn compare_operator<T: MpiScalar>(
    dist: &dyn LinearOperator<T>,
    whole: &dyn LinearOperator<T>,
    domain: &Partition,
    range: &Partition,
    comm: &Communicator,
) -> Result<String, String> {
    let (x, x_part) = whole_and_part::<T>(domain, comm, 7);
    let (y, y_part) = whole_and_part::<T>(range, comm, 8);
    let ax = gather_all(&dist.apply_alloc(&x_part), range, comm);
    let ahy = gather_all(&dist.apply_adjoint_alloc(&y_part), domain, comm);
    let fwd = rel(&ax, &whole.apply_alloc(&x));
    let adj = rel(&ahy, &whole.apply_adjoint_alloc(&y));
    within("forward and adjoint vs one process", fwd.max(adj), 1e-13)
}

fn main() -> ExitCode {
    let mpi = match MpiSession::init() {
        Ok(m) => m,
        Err(e) => {
            eprintln!("mpi-suite: {e}");
            return ExitCode::FAILURE;
        }
    };
    let world = mpi.world();
    let ranks = world.size();
    let rank = world.rank();
    let mut suite = Suite {
        comm: world.clone(),
        passed: 0,
        failed: 0,
    };

    suite.run("scatter, broadcast and gather of whole vectors", |comm| {
        let split =
            AxisSplit::balanced([3, 7, 5].into(), 1, comm.size()).map_err(|e| e.to_string())?;
        let partition = Partition::Scatter(split);
        let whole: Vec<Complex<f32>> = random_vector(105, &mut seeded_rng(3));
        let v = DistVector::scatter_from_root(
            comm.is_root().then_some(&whole[..]),
            partition.clone(),
            comm,
        )
        .map_err(|e| e.to_string())?;
        let back = v.gather_to_root().map_err(|e| e.to_string())?;
        if comm.is_root() && back.as_deref() != Some(&whole[..]) {
            return Err("scatter then gather changed the vector".into());
        }
        let b = DistVector::scatter_from_root(
            comm.is_root().then_some(&whole[..]),
            Partition::Broadcast([105].into()),
            comm,
        )
        .map_err(|e| e.to_string())?;
        if b.local() != &whole[..] {
            return Err("a broadcast part is not the whole vector".into());
        }
        // The norm over the scattered parts is the whole vector's.
        within(
            "norm of the parts vs the whole",
            (v.norm() - norm_f64(&whole)).abs() / norm_f64(&whole),
            1e-6,
        )
    });

    suite.run(
        "a wrong whole vector on rank 0 is refused on every rank",
        |comm| {
            let partition = Partition::Scatter(
                AxisSplit::balanced([6].into(), 0, comm.size()).map_err(|e| e.to_string())?,
            );
            let short = [0.0f64; 5];
            match DistVector::scatter_from_root(
                comm.is_root().then_some(&short[..]),
                partition,
                comm,
            ) {
                Err(e) => Ok(format!("refused: {e}")),
                Ok(_) => Err("a 5-element vector was scattered as 6".into()),
            }
        },
    );

    // The verification kit across ranks.
    let opts = CheckOptions::default();
    suite.run(
        "check_distributed: PerTimeBin(lenslets) split over bins, f32 and f64",
        |comm| {
            let a32 = distributed_per_time_bin(lenslets::<f32>(16), 9, comm)
                .map_err(|e| e.to_string())?;
            let a64 = distributed_per_time_bin(lenslets::<f64>(16), 9, comm)
                .map_err(|e| e.to_string())?;
            let r32 = check_distributed(&a32, &opts).map_err(|e| e.to_string())?;
            let r64 = check_distributed(&a64, &opts).map_err(|e| e.to_string())?;
            Ok(format!(
                "dot errors {:.1e} (f32), {:.1e} (f64)",
                r32.dot_error, r64.dot_error
            ))
        },
    );
    suite.run(
        "check_distributed: DistributedVStack of dense blocks, f64 and c64",
        |comm| {
            let p = comm.rank();
            let a = DistributedVStack::new(dense_block::<f64>(p, 3 + p, 8), comm)
                .map_err(|e| e.to_string())?;
            let c = DistributedVStack::new(dense_block::<Complex<f64>>(p, 3 + p, 8), comm)
                .map_err(|e| e.to_string())?;
            let ra = check_distributed(&a, &opts).map_err(|e| e.to_string())?;
            let rc = check_distributed(&c, &opts).map_err(|e| e.to_string())?;
            Ok(format!(
                "dot errors {:.1e}, {:.1e}",
                ra.dot_error, rc.dot_error
            ))
        },
    );
    suite.run(
        "check_distributed: DistributedHStack of dense blocks, f64 and c32",
        |comm| {
            let p = comm.rank();
            let a = DistributedHStack::new(dense_block::<f64>(p, 6, 4 + p), comm)
                .map_err(|e| e.to_string())?;
            let c = DistributedHStack::new(dense_block::<Complex<f32>>(p, 6, 4 + p), comm)
                .map_err(|e| e.to_string())?;
            let ra = check_distributed(&a, &opts).map_err(|e| e.to_string())?;
            let rc = check_distributed(&c, &opts).map_err(|e| e.to_string())?;
            Ok(format!(
                "dot errors {:.1e}, {:.1e}",
                ra.dot_error, rc.dot_error
            ))
        },
    );
    suite.run(
        "check_distributed: RankBlockDiag of blocks of different shapes, f32",
        |comm| {
            let p = comm.rank();
            let a = RankBlockDiag::new(dense_block::<f32>(p, 2 + p, 5 - p.min(3)), comm)
                .map_err(|e| e.to_string())?;
            let r = check_distributed(&a, &opts).map_err(|e| e.to_string())?;
            Ok(format!("dot error {:.1e}", r.dot_error))
        },
    );
    suite.run(
        "the distributed dot test fails for a wrong adjoint",
        |comm| {
            // A vertical stack whose adjoint leaves out the other ranks' terms: correct with one
            // rank, wrong with more. With one rank, a deliberately wrong block stands in.
            #[derive(Debug)]
            struct NoSum(SharedOperator<f64>, clip_distributed::DistributedSpace);
            impl LinearOperator<f64> for NoSum {
                fn domain(&self) -> &clip_operators::Shape {
                    self.0.domain()
                }
                fn range(&self) -> &clip_operators::Shape {
                    self.0.range()
                }
                fn range_space(&self) -> &dyn clip_operators::VectorSpace {
                    &self.1
                }
                fn apply_unchecked(&self, out: &mut [f64], x: &[f64], s: &mut [f64]) {
                    self.0.apply(out, x, s)
                }
                fn apply_adjoint_unchecked(&self, out: &mut [f64], y: &[f64], s: &mut [f64]) {
                    self.0.apply_adjoint(out, y, s);
                    if self.1.communicator().size() == 1 {
                        out[0] += 1.0;
                    }
                }
            }
            let p = comm.rank();
            let op = NoSum(
                dense_block::<f64>(p, 4, 6),
                clip_distributed::DistributedSpace::new(comm),
            );
            match check_distributed(&op, &opts) {
                Err(f) => Ok(format!("caught: dot error {:.2e}", f.report.dot_error)),
                Ok(r) => Err(format!("passed with dot error {:.2e}", r.dot_error)),
            }
        },
    );

    // Distributed operators against the whole single-process ones.
    suite.run("PerTimeBin split over bins equals PerTimeBin", |comm| {
        let frame = lenslets::<f64>(12);
        let dist = distributed_per_time_bin(frame.clone(), 10, comm).map_err(|e| e.to_string())?;
        let whole = PerTimeBin::new(frame, 10).map_err(|e| e.to_string())?;
        compare_operator(
            &dist,
            &whole,
            dist.domain_partition(),
            dist.range_partition(),
            comm,
        )
    });
    suite.run("DistributedVStack equals VStack", |comm| {
        let p = comm.rank();
        let dist = DistributedVStack::new(dense_block::<f64>(p, 3 + p, 8), comm)
            .map_err(|e| e.to_string())?;
        let all: Vec<SharedOperator<f64>> =
            (0..comm.size()).map(|q| dense_block(q, 3 + q, 8)).collect();
        let whole = Stack::vertical(all).map_err(|e| e.to_string())?;
        compare_operator(
            &dist,
            &whole,
            dist.domain_partition(),
            dist.range_partition(),
            comm,
        )
    });
    suite.run("DistributedHStack equals HStack", |comm| {
        let p = comm.rank();
        let dist = DistributedHStack::new(dense_block::<f64>(p, 6, 4 + p), comm)
            .map_err(|e| e.to_string())?;
        let all: Vec<SharedOperator<f64>> =
            (0..comm.size()).map(|q| dense_block(q, 6, 4 + q)).collect();
        let whole = Stack::horizontal(all).map_err(|e| e.to_string())?;
        compare_operator(
            &dist,
            &whole,
            dist.domain_partition(),
            dist.range_partition(),
            comm,
        )
    });

    // Solvers, unchanged, on distributed operators.
    suite.run(
        "CGLS on a DistributedVStack (rows per rank) equals CGLS on the VStack",
        |comm| {
            let p = comm.rank();
            let dist = DistributedVStack::new(dense_block::<f64>(p, 20, 12), comm)
                .map_err(|e| e.to_string())?;
            let all: Vec<SharedOperator<f64>> =
                (0..comm.size()).map(|q| dense_block(q, 20, 12)).collect();
            let whole = Stack::vertical(all).map_err(|e| e.to_string())?;
            let (y, y_part) = whole_and_part::<f64>(dist.range_partition(), comm, 11);
            let params = CglsParams {
                max_iter: 30,
                tol: 0.0,
                ..Default::default()
            };
            let mut x = vec![0.0; 12];
            let info = cgls(&dist, &y_part, &mut x, &params, &mut Monitor::new())
                .map_err(|e| e.to_string())?;
            let mut x1 = vec![0.0; 12];
            let one = cgls(&whole, &y, &mut x1, &params, &mut Monitor::new())
                .map_err(|e| e.to_string())?;
            let obj =
                (info.summary.objective - one.summary.objective).abs() / one.summary.objective;
            within("solution", rel(&x, &x1).max(obj), 1e-10)
        },
    );
    suite.run(
        "CG on a RankBlockDiag of SPD blocks equals CG on the BlockDiag",
        |comm| {
            // Block p: B_p^T B_p + 12 I (12 x 12; condition number about 2), solved for b_p.
            let spd = |q: usize| -> SharedOperator<f64> {
                let b = dense_block::<f64>(q, 12, 12);
                let d = clip_operators::analysis::to_dense_row_major(b.as_ref(), false);
                let mut m = vec![0.0; 144];
                for i in 0..12 {
                    for j in 0..12 {
                        m[i * 12 + j] = (0..12).map(|k| d[k * 12 + i] * d[k * 12 + j]).sum::<f64>()
                            + if i == j { 12.0 } else { 0.0 };
                    }
                }
                Arc::new(Dense::from_row_major(12, 12, &m).expect("12 x 12"))
            };
            let dist = RankBlockDiag::new(spd(comm.rank()), comm).map_err(|e| e.to_string())?;
            let whole =
                clip_operators::algebra::Stack::block_diagonal((0..comm.size()).map(spd).collect())
                    .map_err(|e| e.to_string())?;
            let (b, b_part) = whole_and_part::<f64>(dist.range_partition(), comm, 12);
            let params = CgParams {
                max_iter: 30,
                tol: 0.0,
            };
            let mut x = vec![0.0; 12];
            cg(&dist, &b_part, &mut x, None, &params, &mut Monitor::new())
                .map_err(|e| e.to_string())?;
            let mut x1 = vec![0.0; 12 * comm.size()];
            cg(&whole, &b, &mut x1, None, &params, &mut Monitor::new())
                .map_err(|e| e.to_string())?;
            let xs = gather_all(&x, dist.domain_partition(), comm);
            within("solution", rel(&xs, &x1), 1e-10)
        },
    );
    suite.run(
        "FISTA (L1, fixed step) on PerTimeBin split over bins equals one process",
        |comm| {
            let frame = lenslets::<f64>(16);
            let bins = 10;
            let dist =
                distributed_per_time_bin(frame.clone(), bins, comm).map_err(|e| e.to_string())?;
            let whole = PerTimeBin::new(frame.clone(), bins).map_err(|e| e.to_string())?;
            let (truth, _) = whole_and_part::<f64>(dist.domain_partition(), comm, 13);
            let y = whole.apply_alloc(&truth);
            let y_part = DistVector::from_whole(&y, dist.range_partition().clone(), comm)
                .map_err(|e| e.to_string())?;
            let l = opnorm(
                frame.as_ref(),
                &OpNormParams {
                    tol: 1e-10,
                    max_iter: 2000,
                    ..Default::default()
                },
            )
            .norm;
            let params = FistaParams {
                step: Some(1.0 / (1.01 * l * l)),
                backtracking: false,
                restart: Restart::Never,
                tol: 0.0,
                max_iter: 40,
            };
            let prior = L1Norm::new(0.01).map_err(|e| e.to_string())?;
            let f = LeastSquares::new(&dist, y_part.local()).map_err(|e| e.to_string())?;
            let mut x = vec![0.0; dist.domain().len()];
            let info = fista(&f, &prior, &mut x, &params, &mut Monitor::new())
                .map_err(|e| e.to_string())?;
            let f1 = LeastSquares::new(&whole, &y).map_err(|e| e.to_string())?;
            let mut x1 = vec![0.0; whole.domain().len()];
            let one = fista(&f1, &prior, &mut x1, &params, &mut Monitor::new())
                .map_err(|e| e.to_string())?;
            let xs = gather_all(&x, dist.domain_partition(), comm);
            let obj =
                (info.summary.objective - one.summary.objective).abs() / one.summary.objective;
            if obj > 1e-9 {
                return Err(format!(
                    "objective {:.3e} vs {:.3e}",
                    info.summary.objective, one.summary.objective
                ));
            }
            within("solution", rel(&xs, &x1), 1e-12)
        },
    );
    suite.run(
        "FISTA with gradient restart on PerTimeBin split over bins equals one process",
        |comm| {
            let frame = lenslets::<f64>(12);
            let dist =
                distributed_per_time_bin(frame.clone(), 7, comm).map_err(|e| e.to_string())?;
            let whole = PerTimeBin::new(frame, 7).map_err(|e| e.to_string())?;
            let (y, y_part) = whole_and_part::<f64>(dist.range_partition(), comm, 14);
            let params = FistaParams {
                restart: Restart::Gradient,
                tol: 0.0,
                max_iter: 40,
                ..Default::default()
            };
            let prior = NonNegativeL1::new(0.05).map_err(|e| e.to_string())?;
            let f = LeastSquares::new(&dist, &y_part).map_err(|e| e.to_string())?;
            let f1 = LeastSquares::new(&whole, &y).map_err(|e| e.to_string())?;
            let l = 1.0 / f1.lipschitz();
            let params = FistaParams {
                step: Some(l),
                ..params
            };
            let mut x = vec![0.0; dist.domain().len()];
            fista(&f, &prior, &mut x, &params, &mut Monitor::new()).map_err(|e| e.to_string())?;
            let mut x1 = vec![0.0; whole.domain().len()];
            fista(&f1, &prior, &mut x1, &params, &mut Monitor::new()).map_err(|e| e.to_string())?;
            let xs = gather_all(&x, dist.domain_partition(), comm);
            within("solution", rel(&xs, &x1), 1e-10)
        },
    );
    suite.run(
        "ADMM (CG x-update) on a DistributedVStack equals one process",
        |comm| {
            let p = comm.rank();
            let dist = DistributedVStack::new(dense_block::<f64>(p, 10, 8), comm)
                .map_err(|e| e.to_string())?;
            let all: Vec<SharedOperator<f64>> =
                (0..comm.size()).map(|q| dense_block(q, 10, 8)).collect();
            let whole = Stack::vertical(all).map_err(|e| e.to_string())?;
            let (y, y_part) = whole_and_part::<f64>(dist.range_partition(), comm, 15);
            let l1 = L1Norm::new(0.1).map_err(|e| e.to_string())?;
            let terms =
                SplitTerms::single(&l1, Arc::new(Identity::new([8]))).map_err(|e| e.to_string())?;
            let params = AdmmParams {
                max_iter: 30,
                tol: 0.0,
                ..Default::default()
            };
            let inner = CgParams {
                max_iter: 50,
                tol: 1e-12,
            };
            let mut x = vec![0.0; 8];
            admm(
                Some((&dist, &y_part, 1.0)),
                &terms,
                &mut CgXUpdate::new(inner),
                &mut x,
                None,
                &params,
                &mut Monitor::new(),
            )
            .map_err(|e| e.to_string())?;
            let mut x1 = vec![0.0; 8];
            admm(
                Some((&whole, &y, 1.0)),
                &terms,
                &mut CgXUpdate::new(inner),
                &mut x1,
                None,
                &params,
                &mut Monitor::new(),
            )
            .map_err(|e| e.to_string())?;
            within("solution", rel(&x, &x1), 1e-10)
        },
    );
    suite.run(
        "a NaN in one rank's measurements stops every rank",
        |comm| {
            let p = comm.rank();
            let dist = DistributedVStack::new(dense_block::<f64>(p, 5, 4), comm)
                .map_err(|e| e.to_string())?;
            let mut y = vec![1.0; 5];
            if p + 1 == comm.size() {
                y[2] = f64::NAN;
            }
            let mut x = vec![0.0; 4];
            match cgls(
                &dist,
                &y,
                &mut x,
                &CglsParams::default(),
                &mut Monitor::new(),
            ) {
                Err(SolverError::NonFinite { index, .. }) if p + 1 == comm.size() => {
                    Ok(format!("NonFinite at {index} here"))
                }
                Err(SolverError::NonFiniteElsewhere { .. }) if p + 1 < comm.size() => {
                    Ok("NonFiniteElsewhere".into())
                }
                other => Err(format!("rank {p}: {other:?}")),
            }
        },
    );

    // A small ToF-CLIP wall cube, its time bins split over ranks, through the pipeline's solve.
    for (solver, tol) in [
        (WallCubeSolver::Fista, 1e-6),
        (WallCubeSolver::PdhgTv { tv_weight: 0.05 }, 1e-6),
    ] {
        suite.run(
            &format!("wall cube ({solver:?}, f32) split over bins equals one process"),
            |comm| {
                let (n, nt) = (24, 16);
                let angles: Vec<f64> = clip_operators::embodiments::measured_thetas_deg()
                    .iter()
                    .map(|t| t + 90.0)
                    .collect();
                let frame: SharedOperator<f64> = Arc::new(
                    clip_imaging::lift::lift_frame_model::<f64>(&angles, n, Default::default())
                        .map_err(|e| e.to_string())?,
                );
                let whole = PerTimeBin::new(frame, nt).map_err(|e| e.to_string())?;
                // A non-negative sparse cube with signal in bins 3 .. 14 only (the gate cuts the rest).
                let mut truth: Vec<f64> = random_vector(n * n * nt, &mut seeded_rng(21));
                for (i, v) in truth.iter_mut().enumerate() {
                    let t = i % nt;
                    *v = if (3..14).contains(&t) && *v > 0.6 {
                        *v
                    } else {
                        0.0
                    };
                }
                let b = whole.apply_alloc(&truth);
                let measurement = LiftMeasurement {
                    b,
                    n_img: n,
                    nt,
                    angles_deg: angles,
                    layout: BandLayout {
                        bands: Vec::new(),
                        n_img: n,
                        resample: true,
                    },
                    rows: (0..nt).collect(),
                };
                let params = WallCubeParams {
                    iterations: 30,
                    precision: Precision::F32,
                    bins: BinSelection::Auto,
                    solver,
                    ..Default::default()
                };
                let shared = solve_wall_cube_shared(
                    &measurement,
                    &params,
                    &MpiBinSharing::new(comm),
                    &mut |_| {},
                )
                .map_err(|e| e.to_string())?;
                let one = solve_wall_cube(&measurement, &params, &mut |_| {})
                    .map_err(|e| e.to_string())?;
                if shared.bins_solved != one.bins_solved {
                    return Err(format!(
                        "bins {:?} vs {:?}",
                        shared.bins_solved, one.bins_solved
                    ));
                }
                let obj = (shared.objective - one.objective).abs() / one.objective;
                let tv = (shared.total_variation - one.total_variation).abs() / one.total_variation;
                if obj.max(tv) > 1e-9 {
                    return Err(format!("objective {obj:.2e}, TV {tv:.2e} relative"));
                }
                within(
                    &format!("cube ({} bins of {nt})", one.bins_solved.len()),
                    rel(&shared.cube, &one.cube),
                    tol,
                )
            },
        );
    }

    let (passed, failed) = (suite.passed, suite.failed);
    drop(suite);
    if rank == 0 {
        println!(
            "mpi-suite ({ranks} rank{}): {passed} passed, {failed} failed",
            if ranks == 1 { "" } else { "s" }
        );
    }
    drop(world);
    drop(mpi);
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
