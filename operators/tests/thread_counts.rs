//! Every catalogue operator at sizes above every parallel threshold (arrays of more than
//! `2^15` values, so the FFTs, convolutions and lenslet kernels split their work) and at 1 to 4
//! threads: no panic (a zero-length split once panicked in `clip verify`), and the same result
//! as on one thread, forward and adjoint, to the rounding of f32 sums taken in another order.

use clip_operators::catalogue::{builtin, builtin_complex, builtin_real, CatalogueSizes, Entry};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{norm_f64, Scalar};
use proptest::prelude::*;

/// `(A x, A^H y)` on a pool of `threads` workers.
fn apply_both<T: Scalar>(
    op: &dyn clip_operators::LinearOperator<T>,
    x: &[T],
    y: &[T],
    threads: usize,
) -> (Vec<T>, Vec<T>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool");
    pool.install(|| {
        let mut scratch = vec![T::zero(); op.scratch_len()];
        let mut ax = vec![T::zero(); op.range().len()];
        let mut ahy = vec![T::zero(); op.domain().len()];
        op.apply(&mut ax, x, &mut scratch);
        op.apply_adjoint(&mut ahy, y, &mut scratch);
        (ax, ahy)
    })
}

fn relative_gap<T: Scalar>(a: &[T], b: &[T]) -> f64 {
    let d: f64 = a
        .iter()
        .zip(b)
        .map(|(u, v)| (u.to_c64() - v.to_c64()).norm_sqr())
        .sum::<f64>()
        .sqrt();
    d / norm_f64(a).max(f64::MIN_POSITIVE)
}

fn check_all<T: Scalar>(
    entries: Vec<Entry<T>>,
    threads: usize,
    seed: u64,
) -> Result<usize, String> {
    let mut checked = 0;
    for e in entries {
        let op = e
            .operator
            .map_err(|err| format!("{} refused its sizes: {err}", e.label))?;
        let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(seed));
        let y: Vec<T> = random_vector(op.range().len(), &mut seeded_rng(seed ^ 1));
        let (ax1, ahy1) = apply_both(&*op, &x, &y, 1);
        let (axk, ahyk) = apply_both(&*op, &x, &y, threads);
        // f32 sums of up to ~10^6 terms in another order: a few units of 1e-6 relative.
        for (what, gap) in [
            ("forward", relative_gap(&ax1, &axk)),
            ("adjoint", relative_gap(&ahy1, &ahyk)),
        ] {
            if gap.is_nan() || gap > 1e-5 {
                return Err(format!(
                    "{}: the {what} on {threads} threads differs from one thread by {gap:.2e}",
                    e.label
                ));
            }
        }
        checked += 1;
    }
    Ok(checked)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// 36 864 to 39 936 pixels (above the FFTs' 2^15-value threshold), 2 to 4 threads.
    #[test]
    fn every_entry_agrees_across_thread_counts_above_the_parallel_thresholds(
        rows in 0usize..3, threads in 2usize..=4, seed in any::<u64>()
    ) {
        let sizes = CatalogueSizes { image: [192 + 8 * rows, 192], bins: 16 };
        let n = check_all(builtin::<f32>(&sizes, seed), threads, seed).map_err(TestCaseError::fail)?
            + check_all(builtin_complex::<f32>(&sizes), threads, seed).map_err(TestCaseError::fail)?
            + check_all(builtin_real::<f32>(&sizes), threads, seed).map_err(TestCaseError::fail)?;
        prop_assert!(n > 50, "only {} operators checked", n);
    }
}
