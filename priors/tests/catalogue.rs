//! The catalogue of built-in priors is complete (every type of the crate that implements `Prox`
//! has an entry, read from the sources), every entry passes `check_prox` in every precision it
//! exists in, at the small sizes and at random sizes and seeds (proptest), and the priors whose
//! prox is a closed form allocate nothing.

use clip_priors::PriorResult;
use std::path::Path;

use clip_operators::catalogue::CatalogueSizes;
use clip_operators::testing::{
    check_catalogue_coverage, random_vector, seeded_rng, CountingAllocator,
};
use clip_operators::Scalar;
use clip_priors::catalogue::{builtin, builtin_real, Entry};
use clip_priors::testing::{check_prox, ProxCheckOptions};
use num_complex::Complex;
use proptest::prelude::*;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator::new();

/// Every type of the crate's sources that implements `Prox` (the smart-pointer forwarding over
/// `$ptr` drops out, and so does `ProxDenoiser`, whose `Prox` is a bound) has a catalogue entry,
/// and every entry's kind is such a type.
#[test]
fn every_prior_type_has_a_catalogue_entry() {
    let sizes = CatalogueSizes::small();
    let (any, real) = (builtin::<f64>(&sizes, 1), builtin_real::<f64>(&sizes));
    let kinds = any
        .iter()
        .map(|e| e.kind)
        .chain(real.iter().map(|e| e.kind));
    check_catalogue_coverage(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        "Prox",
        &[],
        &["L1Norm", "TotalVariation", "SeparableSum", "WaveletL1"],
        kinds,
        "priors/src/catalogue.rs",
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

fn check_all<T: Scalar>(
    entries: Vec<Entry<T>>,
    options: &ProxCheckOptions,
) -> Result<usize, String> {
    let mut n = 0;
    for e in entries {
        let prior = e
            .prior
            .map_err(|err| format!("{} refused its sizes: {err}", e.label))?;
        let options = ProxCheckOptions {
            tolerance: options.tolerance.max(e.tolerance),
            ..*options
        };
        check_prox(&*prior, e.len, &options).map_err(|f| format!("{}: {f}", e.label))?;
        n += 1;
    }
    Ok(n)
}

#[test]
fn every_entry_passes_check_prox_in_every_precision() {
    let sizes = CatalogueSizes::small();
    let options = ProxCheckOptions::default();
    let checked = [
        check_all(builtin::<f32>(&sizes, 7), &options).unwrap(),
        check_all(builtin::<f64>(&sizes, 7), &options).unwrap(),
        check_all(builtin::<Complex<f32>>(&sizes, 7), &options).unwrap(),
        check_all(builtin::<Complex<f64>>(&sizes, 7), &options).unwrap(),
        check_all(builtin_real::<f32>(&sizes), &options).unwrap(),
        check_all(builtin_real::<f64>(&sizes), &options).unwrap(),
    ];
    assert!(checked.iter().all(|&n| n > 0), "{checked:?}");
}

/// The kit can fail: a prior whose conjugate is off by a sign, or whose prox expands, is caught
/// with its measured figure.
#[test]
fn check_prox_flags_a_wrong_conjugate_and_an_expansive_map() {
    use clip_priors::{L1Norm, Prox};
    #[derive(Debug)]
    struct WrongConjugate(L1Norm);
    impl Prox<f64> for WrongConjugate {
        fn value_unchecked(&self, x: &[f64]) -> PriorResult<f64> {
            self.0.value(x)
        }
        fn prox_unchecked(&self, out: &mut [f64], x: &[f64], t: f64) -> PriorResult {
            self.0.prox(out, x, t)
        }
        fn prox_conjugate_unchecked(&self, out: &mut [f64], v: &[f64], s: f64) -> PriorResult {
            self.0.prox_conjugate(out, v, s)?;
            out.iter_mut().for_each(|o| *o = -*o);
            Ok(())
        }
    }
    #[derive(Debug)]
    struct Doubling;
    impl Prox<f64> for Doubling {
        fn value_unchecked(&self, _x: &[f64]) -> PriorResult<f64> {
            Ok(0.0)
        }
        fn prox_unchecked(&self, out: &mut [f64], x: &[f64], _t: f64) -> PriorResult {
            out.iter_mut().zip(x).for_each(|(o, &v)| *o = 2.0 * v);
            Ok(())
        }
    }
    let options = ProxCheckOptions::default();
    let err = check_prox(&WrongConjugate(L1Norm::new(0.5).unwrap()), 30, &options).unwrap_err();
    assert!(err.contains("Moreau"), "{err}");
    let err = check_prox(&Doubling, 30, &options).unwrap_err();
    assert!(
        err.contains("Moreau") || err.contains("non-expansive"),
        "{err}"
    );
}

/// The closed-form priors' prox, conjugate prox and gradient step allocate nothing once the
/// caller's buffers exist (one-thread pool, this thread's count). The priors that allocate are
/// named, and must still allocate, so the list cannot go stale.
#[test]
fn closed_form_priors_allocate_nothing() {
    // Iterative or transform-based proxes, and the priors whose conjugate is Moreau's default.
    let allocating = [
        "WaveletL1 db2, 1 level",
        "TotalVariation isotropic",
        "TotalVariation anisotropic",
        "WaveletShrinkage db2, 1 level, soft",
    ];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let sizes = CatalogueSizes::small();
        let entries = builtin::<f64>(&sizes, 3)
            .into_iter()
            .chain(builtin_real::<f64>(&sizes));
        let mut free = 0;
        for e in entries {
            let prior = e.prior.expect("small sizes build");
            let x: Vec<f64> = random_vector(e.len, &mut seeded_rng(1));
            let g: Vec<f64> = random_vector(e.len, &mut seeded_rng(2));
            let (mut out, mut scratch) = (vec![0.0; e.len], vec![0.0; e.len]);
            let mut run = || {
                prior.prox(&mut out, &x, 0.7).unwrap();
                prior.prox_conjugate(&mut out, &x, 0.7).unwrap();
                prior
                    .prox_gradient_step(&mut out, &x, &g, 0.7, &mut scratch)
                    .unwrap();
            };
            run(); // warm-up (rayon)
            let before = ALLOCATOR.count_on_this_thread();
            run();
            let allocations = ALLOCATOR.count_on_this_thread() - before;
            if allocating.contains(&e.label.as_str()) {
                assert!(
                    allocations > 0,
                    "{} no longer allocates: drop it from the list",
                    e.label
                );
            } else {
                assert_eq!(allocations, 0, "{} allocated", e.label);
                free += 1;
            }
        }
        assert!(free >= 10, "only {free} priors checked");
    });
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// Every entry at random sizes (multiples of 2, for the wavelets and the pairs of GroupL21) and
    /// random data from the seed.
    #[test]
    fn every_entry_passes_at_random_sizes_and_seeds(ny in 1usize..=12, nx in 1usize..=12,
                                                     seed in any::<u64>()) {
        let sizes = CatalogueSizes { image: [2 * ny, 2 * nx], bins: 8 };
        let options = ProxCheckOptions { trials: 2, seed, ..ProxCheckOptions::default() };
        check_all(builtin::<f64>(&sizes, seed), &options).map_err(TestCaseError::fail)?;
        check_all(builtin::<Complex<f32>>(&sizes, seed), &options).map_err(TestCaseError::fail)?;
        check_all(builtin_real::<f64>(&sizes), &options).map_err(TestCaseError::fail)?;
    }
}
