//! The catalogue of built-in operators is complete (every type of the crate that implements
//! `LinearOperator` has an entry, read from the sources) and every entry passes the full operator
//! check: at the small sizes in every precision, and at random sizes and seeds (proptest).

use std::collections::BTreeSet;
use std::path::Path;

use clip_operators::catalogue::{builtin, builtin_complex, builtin_real, CatalogueSizes, Entry};
use clip_operators::testing::{implementors_in_sources, try_check_operator, CheckOptions};
use clip_operators::Scalar;
use num_complex::Complex;
use proptest::prelude::*;

/// Type names `X` of every `impl .. LinearOperator<..> for X` in the crate's sources, except the
/// proptest stand-in matrix of the test kit (the smart-pointer forwarding over `$ptr` drops out).
fn operator_types_in_sources() -> BTreeSet<String> {
    implementors_in_sources(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        "LinearOperator",
        &["testing/strategies.rs"],
    )
    .expect("read the sources")
}

#[test]
fn every_operator_type_has_a_catalogue_entry() {
    let sizes = CatalogueSizes::small();
    let kinds: BTreeSet<String> = builtin::<f64>(&sizes, 1)
        .iter()
        .map(|e| e.kind.to_string())
        .chain(
            builtin_complex::<f64>(&sizes)
                .iter()
                .map(|e| e.kind.to_string()),
        )
        .chain(
            builtin_real::<f64>(&sizes)
                .iter()
                .map(|e| e.kind.to_string()),
        )
        .collect();
    let types = operator_types_in_sources();
    // The scan must see the crate's operators (a broken scan must not pass vacuously).
    for known in [
        "Compose",
        "Fft",
        "LensletArray",
        "CodedAperture",
        "PerTimeBin",
    ] {
        assert!(
            types.contains(known),
            "the source scan missed {known}: {types:?}"
        );
    }
    let missing: Vec<&String> = types.iter().filter(|t| !kinds.contains(*t)).collect();
    assert!(
        missing.is_empty(),
        "operators without a catalogue entry (add one line to operators/src/catalogue.rs): {missing:?}"
    );
    let stale: Vec<&String> = kinds.iter().filter(|k| !types.contains(*k)).collect();
    assert!(
        stale.is_empty(),
        "catalogue kinds that are no operator type: {stale:?}"
    );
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
