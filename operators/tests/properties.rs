//! Property-based adjoint verification: random composition trees (depth up to 4) over the basic
//! operators and transforms, and the transforms over random shapes and parameters, all pass the
//! dot test. 256 cases per property and precision.

use clip_operators::testing::strategies::{build_tree, shape_strategy, tree_spec};
use clip_operators::testing::{dot_test, dot_test_tolerance, seeded_rng};
use clip_operators::transforms::*;
use clip_operators::Scalar;
use num_complex::Complex;
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        ..ProptestConfig::default()
    }
}

fn tree_passes<T: Scalar>(
    shape: &clip_operators::Shape,
    spec: &clip_operators::testing::strategies::TreeSpec,
    seed: u64,
) -> Result<(), TestCaseError> {
    let op = build_tree::<T>(spec, shape);
    let err = dot_test(&*op, &mut seeded_rng(seed));
    prop_assert!(
        err <= dot_test_tolerance::<T>(),
        "{}: dot-test error {err:e} for {} ({} -> {})",
        T::NAME,
        op.name(),
        op.domain(),
        op.range()
    );
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn every_composition_tree_passes_the_dot_test_f64(shape in shape_strategy(3, 6), spec in tree_spec(4), seed in any::<u64>()) {
        tree_passes::<f64>(&shape, &spec, seed)?;
    }

    #[test]
    fn every_composition_tree_passes_the_dot_test_c32(shape in shape_strategy(3, 6), spec in tree_spec(4), seed in any::<u64>()) {
        tree_passes::<Complex<f32>>(&shape, &spec, seed)?;
    }

    #[test]
    fn fft_passes_the_dot_test(dims in prop::collection::vec(1usize..20, 1..4), mask in any::<u8>(), unitary in any::<bool>(), seed in any::<u64>()) {
        let axes: Vec<usize> = (0..dims.len()).filter(|a| mask & (1 << a) != 0).collect();
        let norm = if unitary { FftNorm::Unitary } else { FftNorm::Unnormalised };
        let f = Fft::<f64>::new(dims, &axes, norm).unwrap();
        prop_assert!(dot_test(&f, &mut seeded_rng(seed)) < 1e-12);
    }

    #[test]
    fn convolution_passes_the_dot_test(dims in prop::collection::vec(1usize..12, 1..4), ks in prop::collection::vec(1usize..8, 3), circular in any::<bool>(), seed in any::<u64>()) {
        let kd: Vec<usize> = ks[..dims.len()].to_vec();
        let kernel: Vec<f32> = clip_operators::testing::random_vector(kd.iter().product(), &mut seeded_rng(seed));
        let mode = if circular { ConvMode::Circular } else { ConvMode::Same };
        let c = Convolution::new(dims, &kernel, kd, mode).unwrap();
        prop_assert!(dot_test(&c, &mut seeded_rng(seed ^ 1)) < 1e-5);
    }

    #[test]
    fn wavelets_pass_the_dot_test(base in prop::collection::vec(1usize..5, 1..4), levels in 0usize..4, w in 0usize..5, seed in any::<u64>()) {
        let dims: Vec<usize> = base.iter().map(|b| b << levels).collect();
        let op = WaveletTransform::<f64>::new(dims, Wavelet::ALL[w], levels).unwrap();
        prop_assert!(dot_test(&op, &mut seeded_rng(seed)) < 1e-12);
    }
}
