//! The catalogue of built-in operators is complete (every type of the crate that implements
//! `LinearOperator` has an entry, read from the sources) and every entry passes the full operator
//! check: at the small sizes in every precision, and at random sizes and seeds (proptest).

use std::path::Path;

use clip_operators::catalogue::{builtin, builtin_complex, builtin_real, CatalogueSizes, Entry};
use clip_operators::testing::{check_catalogue_coverage, try_check_operator, CheckOptions};
use clip_operators::Scalar;
use num_complex::Complex;
use proptest::prelude::*;

/// Every type of the crate's sources that implements `LinearOperator` (except the proptest
/// stand-in matrix of the test kit; the smart-pointer forwarding over `$ptr` drops out) has a
/// catalogue entry, and every entry's kind is such a type.
#[test]
fn every_operator_type_has_a_catalogue_entry() {
    let sizes = CatalogueSizes::small();
    let (plain, complex, real) = (
        builtin::<f64>(&sizes, 1),
        builtin_complex::<f64>(&sizes),
        builtin_real::<f64>(&sizes),
    );
    let kinds = plain
        .iter()
        .map(|e| e.kind)
        .chain(complex.iter().map(|e| e.kind))
        .chain(real.iter().map(|e| e.kind));
    check_catalogue_coverage(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        "LinearOperator",
        &["testing/strategies.rs"],
        &[
            "Compose",
            "Fft",
            "LensletArray",
            "CodedAperture",
            "PerTimeBin",
        ],
        kinds,
        "operators/src/catalogue.rs",
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

fn check_all<T: Scalar>(entries: Vec<Entry<T>>, options: &CheckOptions) -> Result<usize, String> {
    let mut n = 0;
    for e in entries {
        let op = e
            .operator
            .map_err(|err| format!("{} refused its sizes: {err}", e.label))?;
        try_check_operator(&*op, options).map_err(|f| format!("{}: {f}", e.label))?;
        n += 1;
    }
    Ok(n)
}

#[test]
fn every_entry_passes_the_operator_check_in_every_precision() {
    let sizes = CatalogueSizes::small();
    let options = CheckOptions {
        dense_limit: 1 << 14,
        ..CheckOptions::default()
    };
    // Every entry is checked in every precision it exists in (none refuses the small sizes: the
    // coverage test above proves the list complete, so no total is kept here).
    let checked = [
        check_all(builtin::<f32>(&sizes, 7), &options).unwrap(),
        check_all(builtin::<f64>(&sizes, 7), &options).unwrap(),
        check_all(builtin::<Complex<f32>>(&sizes, 7), &options).unwrap(),
        check_all(builtin::<Complex<f64>>(&sizes, 7), &options).unwrap(),
    ];
    let ffts = [
        check_all(builtin_real::<f32>(&sizes), &options).unwrap(),
        check_all(builtin_real::<f64>(&sizes), &options).unwrap(),
        check_all(builtin_complex::<f32>(&sizes), &options).unwrap(),
        check_all(builtin_complex::<f64>(&sizes), &options).unwrap(),
    ];
    assert!(
        checked.iter().chain(&ffts).all(|&n| n > 0),
        "{checked:?} {ffts:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Every entry at random sizes (multiples of 8, so that the three-level wavelets build) and
    /// random parameters (kernels, codes, diagonals from the seed).
    #[test]
    fn every_entry_passes_at_random_sizes_and_seeds(ny in 1usize..=4, nx in 1usize..=4,
                                                     bins in 1usize..=3, seed in any::<u64>()) {
        let sizes = CatalogueSizes { image: [8 * ny, 8 * nx], bins: 8 * bins };
        let options = CheckOptions { trials: 2, dense_limit: 1 << 12, ..CheckOptions::default() };
        check_all(builtin::<f64>(&sizes, seed), &options).map_err(TestCaseError::fail)?;
        check_all(builtin_complex::<f32>(&sizes), &options).map_err(TestCaseError::fail)?;
        check_all(builtin_real::<f64>(&sizes), &options).map_err(TestCaseError::fail)?;
    }
}
