use std::fmt;

use crate::analysis::{opnorm, to_dense_row_major, OpNorm, OpNormParams};
use crate::testing::dot::{normalising_norm, RANGE_STREAM};
use crate::testing::{
    dot_test_tolerance, dot_test_with_norm, random_scalar, random_vector, seeded_rng, TestRng,
};
use crate::{LinearOperator, RealScalar, Scalar, Shape, VectorSpace};

/// Settings of [`try_check_operator`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// Relative tolerance; `None` picks [`dot_test_tolerance`] of the precision.
    pub rtol: Option<f64>,
    /// Number of random dot tests (the worst one is reported).
    pub trials: usize,
    /// Materialise `A` and `A^H` and compare them entrywise when `|domain| * |range|` is at most this.
    pub dense_limit: usize,
    /// Seed of the random vectors.
    pub seed: u64,
    /// Power-iteration settings for `||A||`.
    pub opnorm: OpNormParams,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            rtol: None,
            trials: 3,
            dense_limit: 1 << 16,
            seed: 0xc11b,
            opnorm: OpNormParams {
                tol: 1e-4,
                max_iter: 100,
                seed: 0x5eed,
            },
        }
    }
}

/// What [`try_check_operator`] measured; every error is relative to `||A|| ||x||` (and `||y||`).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// The operator's name.
    pub name: String,
    /// Its domain.
    pub domain: Shape,
    /// Its range.
    pub range: Shape,
    /// Precision name (`f32`, `f64`, `c32`, `c64`).
    pub precision: &'static str,
    /// The tolerance the errors were held to.
    pub rtol: f64,
    /// Worst dot-test error `|<Ax,y> - <x,A^H y>| / (||A|| ||x|| ||y||)`.
    pub dot_error: f64,
    /// `||A(a x + b z) - a A x - b A z|| / (||A|| (|a| ||x|| + |b| ||z||))`.
    pub linearity_error: f64,
    /// Largest change from running `apply`/`apply_adjoint` with NaN-filled scratch and output, and
    /// from the allocating wrappers, relative to `||A|| ||x||`.
    pub rerun_error: f64,
    /// `max |A^H - (A)^H|` entrywise over `||A||`, when the operator was small enough to materialise.
    pub dense_error: Option<f64>,
    /// Largest difference between [`LinearOperator::apply_batch`] (and its adjoint) on
    /// [`BATCH_CHECK_SIZE`] interleaved inputs, run with NaN-filled scratch and output, and the
    /// bin-by-bin application, relative to `||A||` times the input norm.
    pub batch_error: f64,
    /// Whether `apply` and `apply_adjoint` refused (panicked on) an output one element too long:
    /// the provided checked methods do; an implementation that overrides them might not.
    pub refuses_wrong_lengths: bool,
    /// The operator norm estimate used for the normalisation.
    pub opnorm: OpNorm,
    /// The operator's declared [`norm_bound`](LinearOperator::norm_bound), if any; checked
    /// against the estimate (a lower bound on `||A||`).
    pub norm_bound: Option<f64>,
}

/// Batch size of the batched-application check (not a multiple of any chunk width).
pub const BATCH_CHECK_SIZE: usize = 3;

/// Compares the batched application with bin-by-bin application in both directions.
fn batch_error<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    rng: &mut TestRng,
    scale_norm: f64,
) -> f64 {
    let b = BATCH_CHECK_SIZE;
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let mut batch_scratch = dirty::<T>(op.batch_scratch_len(b));
    let mut worst: f64 = 0.0;
    for adjoint in [false, true] {
        let (n_in, n_out) = if adjoint {
            (op.range().len(), op.domain().len())
        } else {
            (op.domain().len(), op.range().len())
        };
        // A stream of its own for the inputs (see `dot_test_with_norm`).
        let seed = rng.next_u64() ^ if adjoint { RANGE_STREAM } else { 0 };
        let xs: Vec<T> = random_vector(n_in * b, &mut seeded_rng(seed));
        let (space_in, space_out) = if adjoint {
            (op.range_space(), op.domain_space())
        } else {
            (op.domain_space(), op.range_space())
        };
        let mut batched = dirty::<T>(n_out * b);
        if adjoint {
            op.apply_adjoint_batch(&mut batched, &xs, b, &mut batch_scratch);
        } else {
            op.apply_batch(&mut batched, &xs, b, &mut batch_scratch);
        }
        let mut single_in = vec![T::zero(); n_in];
        let mut single_out = vec![T::zero(); n_out];
        let mut expect = vec![T::zero(); n_out * b];
        for k in 0..b {
            for (p, v) in single_in.iter_mut().enumerate() {
                *v = xs[p * b + k];
            }
            if adjoint {
                op.apply_adjoint(&mut single_out, &single_in, &mut scratch);
            } else {
                op.apply(&mut single_out, &single_in, &mut scratch);
            }
            for (q, &v) in single_out.iter().enumerate() {
                expect[q * b + k] = v;
            }
        }
        let scale = scale_norm * space_in.norm(&xs);
        worst = worst.max(rel_diff(space_out, &batched, &expect, scale));
    }
    worst
}

thread_local! {
    /// Set while this thread runs the expected panics of [`refuses_wrong_lengths`].
    static EXPECTING_PANIC: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, which is expected to panic, without the panic hook printing its message (and, with
/// `RUST_BACKTRACE` set, a backtrace). The hook installed once wraps the previous one and stays
/// silent only on the thread and for the time of the call; every other panic prints as before.
fn panics_quietly(f: impl FnOnce()) -> bool {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !EXPECTING_PANIC.with(|e| e.get()) {
                previous(info);
            }
        }));
    });
    EXPECTING_PANIC.with(|e| e.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    EXPECTING_PANIC.with(|e| e.set(false));
    result.is_err()
}

/// Whether `apply` and `apply_adjoint` panic when the output is one element too long.
fn refuses_wrong_lengths<T: Scalar, L: LinearOperator<T> + ?Sized>(op: &L) -> bool {
    let (n, m) = (op.domain().len(), op.range().len());
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let (x, y) = (vec![T::zero(); n], vec![T::zero(); m]);
    let mut wrong_out = vec![T::zero(); m + 1];
    let mut wrong_back = vec![T::zero(); n + 1];
    let forward = panics_quietly(|| op.apply(&mut wrong_out, &x, &mut scratch));
    let adjoint = panics_quietly(|| op.apply_adjoint(&mut wrong_back, &y, &mut scratch));
    forward && adjoint
}

/// A failed check: the report and what was out of tolerance (large, but only built on failure).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckFailure {
    /// Everything that was measured.
    pub report: CheckReport,
    /// The failed criteria, in words.
    pub failures: Vec<String>,
}

impl fmt::Display for CheckFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "operator {} ({} -> {}, {}) failed: {}",
            self.report.name,
            self.report.domain,
            self.report.range,
            self.report.precision,
            self.failures.join("; ")
        )
    }
}

impl std::error::Error for CheckFailure {}

/// Runs every check of [`try_check_operator`] with the default options and panics with the failures.
///
/// This is the one call an operator's tests make. It returns the report so tests can print it.
///
/// # Panics
/// When any criterion exceeds the precision's tolerance (see [`dot_test_tolerance`]).
#[track_caller]
pub fn check_operator<T: Scalar, L: LinearOperator<T> + ?Sized>(op: &L) -> CheckReport {
    match try_check_operator(op, &CheckOptions::default()) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

fn dirty<T: Scalar>(n: usize) -> Vec<T> {
    let nan = <T::Real as num_traits::Float>::nan();
    vec![T::from_parts(nan, nan); n]
}

/// `||a - b|| / scale`, the norm over the whole vector of `space`.
fn rel_diff<T: Scalar>(space: &dyn VectorSpace, a: &[T], b: &[T], scale: f64) -> f64 {
    let d: f64 = a
        .iter()
        .zip(b)
        .map(|(&u, &v)| (u.to_c64() - v.to_c64()).norm_sqr())
        .sum::<f64>();
    let d = space.sum(d).sqrt();
    if d == 0.0 {
        0.0
    } else if d.is_nan() {
        f64::INFINITY
    } else {
        d / scale.max(f64::MIN_POSITIVE)
    }
}

/// Checks that `op` is a linear operator with an exact adjoint, within the precision's tolerance:
///
/// 1. dot test `|<Ax,y> - <x,A^H y>| <= rtol ||A|| ||x|| ||y||` on `trials` random pairs;
/// 2. linearity `A(a x + b z) = a A x + b A z`;
/// 3. a rerun with NaN-filled scratch and output buffers gives the same result (no reads of
///    uninitialised scratch, every output written), as do the allocating wrappers;
/// 4. every output is finite;
/// 5. for small operators, the materialised `A^H` equals the conjugate transpose of the materialised
///    `A` entrywise, and `A x` equals the dense product;
/// 6. the batched application ([`LinearOperator::apply_batch`] and its adjoint, batch innermost) of
///    [`BATCH_CHECK_SIZE`] inputs with NaN-filled scratch and output equals applying the operator to
///    each input in turn;
/// 7. `apply` and `apply_adjoint` refuse an output of the wrong length (they panic, as the
///    provided checked methods do; these expected panics are caught and not printed);
/// 8. a declared [`norm_bound`](LinearOperator::norm_bound) holds: the power-iteration estimate,
///    which approaches `||A||` from below, does not exceed it by more than `rtol`.
#[allow(clippy::result_large_err)]
pub fn try_check_operator<T: Scalar, L: LinearOperator<T> + ?Sized>(
    op: &L,
    options: &CheckOptions,
) -> Result<CheckReport, CheckFailure> {
    let rtol = options.rtol.unwrap_or_else(dot_test_tolerance::<T>);
    let norm = opnorm(op, &options.opnorm);
    let scale_norm = normalising_norm::<T>(norm.norm);
    let mut rng = seeded_rng(options.seed);
    let (n, m) = (op.domain().len(), op.range().len());
    let mut failures = Vec::new();

    let dot_error = (0..options.trials.max(1))
        .map(|_| dot_test_with_norm(op, norm.norm, &mut rng))
        .fold(0.0, f64::max);
    if dot_error.is_nan() || dot_error > rtol {
        failures.push(format!("dot test error {dot_error:.3e} > {rtol:.1e}"));
    }

    // Domain- and range-sized vectors from streams of their own (see `dot_test_with_norm`).
    let (domain, range) = (op.domain_space(), op.range_space());
    let seed = rng.next_u64();
    let mut domain_rng = seeded_rng(seed);
    let x: Vec<T> = random_vector(n, &mut domain_rng);
    let z: Vec<T> = random_vector(n, &mut domain_rng);
    let y: Vec<T> = random_vector(m, &mut seeded_rng(seed ^ RANGE_STREAM));
    let (a, b): (T, T) = (random_scalar(&mut rng), random_scalar(&mut rng));
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let mut ax = vec![T::zero(); m];
    let mut az = vec![T::zero(); m];
    let mut comb = vec![T::zero(); m];
    op.apply(&mut ax, &x, &mut scratch);
    op.apply(&mut az, &z, &mut scratch);
    let xz: Vec<T> = x.iter().zip(&z).map(|(&u, &v)| a * u + b * v).collect();
    op.apply(&mut comb, &xz, &mut scratch);
    let expect: Vec<T> = ax.iter().zip(&az).map(|(&u, &v)| a * u + b * v).collect();
    let lin_scale = scale_norm
        * (a.modulus().to_f64_lossy() * domain.norm(&x)
            + b.modulus().to_f64_lossy() * domain.norm(&z));
    let linearity_error = rel_diff(range, &comb, &expect, lin_scale);
    if linearity_error > rtol {
        failures.push(format!(
            "linearity error {linearity_error:.3e} > {rtol:.1e}"
        ));
    }

    let mut aty = vec![T::zero(); n];
    op.apply_adjoint(&mut aty, &y, &mut scratch);
    let finite = ax.iter().chain(&aty).all(|v| v.is_finite_value());
    if range.sum(f64::from(u8::from(!finite))) > 0.0 {
        failures.push("non-finite output for finite input".to_string());
    }
    let mut dirty_scratch = dirty::<T>(op.scratch_len());
    let mut ax2 = dirty::<T>(m);
    let mut aty2 = dirty::<T>(n);
    op.apply(&mut ax2, &x, &mut dirty_scratch);
    op.apply_adjoint(&mut aty2, &y, &mut dirty_scratch);
    let fwd_scale = scale_norm * domain.norm(&x);
    let adj_scale = scale_norm * range.norm(&y);
    let rerun_error = [
        rel_diff(range, &ax, &ax2, fwd_scale),
        rel_diff(domain, &aty, &aty2, adj_scale),
        rel_diff(range, &ax, &op.apply_alloc(&x), fwd_scale),
        rel_diff(domain, &aty, &op.apply_adjoint_alloc(&y), adj_scale),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    if rerun_error > rtol {
        failures.push(format!(
            "rerun with dirty scratch/output or allocating wrapper differs by {rerun_error:.3e}"
        ));
    }

    let dense_error =
        (options.dense_limit > 0 && n.saturating_mul(m) <= options.dense_limit).then(|| {
            let fwd = to_dense_row_major(op, false); // m x n
            let adj = to_dense_row_major(op, true); // n x m
            let mut worst: f64 = 0.0;
            for i in 0..m {
                for j in 0..n {
                    let d = (adj[j * m + i].to_c64() - fwd[i * n + j].to_c64().conj()).norm();
                    worst = worst.max(if d.is_nan() { f64::INFINITY } else { d });
                }
            }
            let dense_ax: Vec<T> = (0..m)
                .map(|i| (0..n).map(|j| fwd[i * n + j] * x[j]).sum())
                .collect();
            let prod = rel_diff(range, &dense_ax, &ax, fwd_scale);
            let entry = if worst == 0.0 {
                0.0
            } else {
                worst / scale_norm
            };
            entry.max(prod)
        });
    if let Some(e) = dense_error {
        if e > rtol {
            failures.push(format!(
                "dense adjoint/product mismatch {e:.3e} > {rtol:.1e}"
            ));
        }
    }

    let batch_error = batch_error(op, &mut rng, scale_norm);
    if batch_error > rtol {
        failures.push(format!(
            "apply_batch / apply_adjoint_batch differ from bin-by-bin application by {batch_error:.3e}"
        ));
    }

    let refuses = refuses_wrong_lengths(op);
    if !refuses {
        failures.push(
            "apply or apply_adjoint accepted an output of the wrong length (do not override the \
             checked methods: implement apply_unchecked and apply_adjoint_unchecked)"
                .to_string(),
        );
    }

    let norm_bound = op.norm_bound();
    if let Some(bound) = norm_bound {
        if norm.norm.is_nan() || norm.norm > bound * (1.0 + rtol) {
            failures.push(format!(
                "declared norm bound {bound:.6e} is below the estimated norm {:.6e}",
                norm.norm
            ));
        }
    }

    let report = CheckReport {
        name: op.name(),
        domain: op.domain().clone(),
        range: op.range().clone(),
        precision: T::NAME,
        rtol,
        dot_error,
        linearity_error,
        rerun_error,
        dense_error,
        batch_error,
        refuses_wrong_lengths: refuses,
        opnorm: norm,
        norm_bound,
    };
    if failures.is_empty() {
        Ok(report)
    } else {
        Err(CheckFailure { report, failures })
    }
}
