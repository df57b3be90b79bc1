//! Sizes 1 x 1, non-square, odd and prime for every transform and embodiment (issue 6): each one
//! either passes the full operator check (dot test, linearity, dirty scratch, dense comparison,
//! batching) or refuses the size with a typed error, never a panic.

use clip::operators::embodiments::{
    BilinearShear, CodeKind, FieldOfView, FourierShear, HadamardPatterns, LensletArray, SinglePixel,
};
use clip::operators::testing::check_operator;
use clip::operators::transforms::{
    Boundary, ConvMode, Convolution, Divergence, Fft, FftNorm, FiniteDifference, Gradient, Wavelet,
    WaveletTransform,
};
use clip::operators::{Complex, LinearOperator, OperatorError};
use clip::priors::{Bm3d, Denoiser, Prox, TotalVariation, TvNorm};

const SHAPES: [[usize; 2]; 6] = [[1, 1], [1, 7], [7, 1], [13, 17], [31, 2], [2, 31]];

#[test]
fn every_transform_at_1x1_non_square_odd_and_prime_sizes() {
    for s in SHAPES {
        check_operator(&Fft::<f64>::all_axes(s, FftNorm::Unitary).unwrap());
        check_operator(&Fft::<f32>::all_axes(s, FftNorm::Unnormalised).unwrap());
        let kernel: Vec<Complex<f64>> = (0..9).map(|k| Complex::new(k as f64, 1.0)).collect();
        for mode in [ConvMode::Circular, ConvMode::Same] {
            check_operator(&Convolution::new(s, &kernel, [3, 3], mode.clone()).unwrap());
        }
        for b in [Boundary::Neumann, Boundary::Periodic, Boundary::Dirichlet] {
            check_operator::<f64, _>(&Gradient::new(s, b).unwrap());
            check_operator::<f64, _>(&Divergence::new(Gradient::new(s, b).unwrap()));
            check_operator::<f64, _>(&FiniteDifference::new(s, 1, b).unwrap());
        }
        // Valid differences need two samples along the axis.
        let valid = FiniteDifference::new(s, 0, Boundary::Valid);
        assert_eq!(valid.is_ok(), s[0] >= 2, "{s:?}");
        check_operator(
            &LensletArray::<f64>::new(s, &[0.0, 37.0, 90.0], 5, FieldOfView::Full).unwrap(),
        );
        check_operator(
            &LensletArray::<f32>::new(s, &[12.5], 1, FieldOfView::InscribedCircle).unwrap(),
        );
        check_operator(&BilinearShear::<f64>::new(s, [0.3, -2.7]).unwrap());
        check_operator(&FourierShear::<f64>::new(s, [0.3, -2.7]).unwrap());
        check_operator(&FourierShear::<Complex<f32>>::new(s, [1.5, 0.25]).unwrap());
        check_operator(&SinglePixel::<f64>::new(s, 3, CodeKind::PlusMinusOne, 1, 0).unwrap());
        // Wavelets need every axis divisible by 2^levels: odd and prime sizes are refused.
        let w = WaveletTransform::<f64>::new(s, Wavelet::Db2, 1);
        assert_eq!(w.is_ok(), s.iter().all(|d| d % 2 == 0), "{s:?}");
        if let Ok(w) = w {
            check_operator(&w);
        }
        // Hadamard patterns zero-pad to the next power of two: every size works, and a row index
        // beyond the padded size is refused.
        let padded = (s[0] * s[1]).next_power_of_two();
        check_operator(&HadamardPatterns::<f64>::new(s, (0..padded).step_by(2).collect()).unwrap());
        assert!(
            HadamardPatterns::<f64>::new(s, vec![padded]).is_err(),
            "{s:?}"
        );
        // TV prox on every size: finite, and a constant image is a fixed point.
        let tv = TotalVariation::new(s, 0.5, TvNorm::Isotropic).unwrap();
        let x = vec![0.25f64; s[0] * s[1]];
        let mut out = vec![0.0; x.len()];
        tv.prox(&mut out, &x, 1.0).unwrap();
        assert!(out.iter().all(|&v| (v - 0.25).abs() < 1e-12), "{s:?}");
        // BM3D needs at least one 8 x 8 block: a typed error below that.
        let mut o = vec![0.0; x.len()];
        let bm3d = Bm3d::new(s);
        let r = bm3d.and_then(|b| b.denoise(&mut o, &x, 0.1));
        assert_eq!(r.is_ok(), s.iter().all(|&d| d >= 8), "{s:?}: {r:?}");
    }
    // Empty shapes: either refused with a typed error, or a valid map between empty vectors that
    // applies (forward and adjoint) without panicking.
    fn empty_ok<L: LinearOperator<f64>>(op: Result<L, OperatorError>) {
        if let Ok(op) = op {
            assert_eq!(
                op.domain().len() * op.range().len(),
                0,
                "an empty shape gives an empty map"
            );
            let mut scratch = vec![0.0; op.scratch_len()];
            let mut out = vec![0.0; op.range().len()];
            op.apply(&mut out, &vec![0.0; op.domain().len()], &mut scratch);
            let mut back = vec![0.0; op.domain().len()];
            op.apply_adjoint(&mut back, &out, &mut scratch);
        }
    }
    // These were found to build and then panic in apply (a zero chunk size, a division by zero);
    // they are refused now.
    assert!(Fft::<f64>::all_axes([0, 3], FftNorm::Unitary).is_err());
    assert!(Gradient::new([3, 0], Boundary::Neumann).is_err());
    assert!(FiniteDifference::new([0, 3], 1, Boundary::Periodic).is_err());
    empty_ok(Gradient::new([3, 0], Boundary::Neumann));
    empty_ok(WaveletTransform::<f64>::new([0, 4], Wavelet::Haar, 1));
    empty_ok(LensletArray::<f64>::new(
        [0, 4],
        &[0.0],
        4,
        FieldOfView::Full,
    ));
    empty_ok(Convolution::<f64>::new(
        [0, 4],
        &[1.0],
        [1, 1],
        ConvMode::Same,
    ));
    assert!(LensletArray::<f64>::new([4, 4], &[0.0], 0, FieldOfView::Full).is_err());
    assert!(SinglePixel::<f64>::new([0, 3], 1, CodeKind::ZeroOne, 0, 0).is_err());
    assert!(BilinearShear::<f64>::new([3, 0], [0.0, 0.0]).is_err());
    assert!(TotalVariation::new([0, 3], 0.5, TvNorm::Isotropic).is_err());
}

/// Every entry of the operator catalogue at 1 x 1, non-square, odd and prime sizes (and 1 to 3
/// time bins): it passes the full operator check, or it refuses the sizes with a typed error;
/// never a panic. The wavelets (every axis divisible by 2^levels) and the windows that need a few
/// pixels are the expected refusals; everything else must build.
#[test]
fn every_catalogue_entry_at_odd_and_prime_sizes_passes_or_refuses() {
    use clip::operators::catalogue::{builtin, builtin_complex, CatalogueSizes};
    use clip::operators::testing::{try_check_operator, CheckOptions};
    let options = CheckOptions {
        trials: 2,
        dense_limit: 1 << 12,
        ..CheckOptions::default()
    };
    let mut built = 0;
    for (k, s) in SHAPES.iter().enumerate() {
        let sizes = CatalogueSizes {
            image: *s,
            bins: 1 + k % 3,
        };
        let outcome = |kind, label, op: Result<(), OperatorError>| (kind, label, op);
        let entries: Vec<_> = builtin::<f64>(&sizes, k as u64)
            .into_iter()
            .map(|e| outcome(e.kind, e.label, e.operator.map(|_| ())))
            .chain(
                builtin::<Complex<f32>>(&sizes, k as u64)
                    .into_iter()
                    .map(|e| outcome(e.kind, e.label, e.operator.map(|_| ()))),
            )
            .collect();
        for (kind, label, result) in entries {
            match result {
                Ok(()) => built += 1,
                Err(e) => assert!(
                    matches!(kind, "WaveletTransform" | "FiniteDifference"),
                    "{s:?}: {label} refused: {e}"
                ),
            }
        }
        for e in builtin::<f64>(&sizes, k as u64) {
            if let Ok(op) = e.operator {
                try_check_operator(&*op, &options)
                    .unwrap_or_else(|f| panic!("{s:?}, {}: {f}", e.label));
            }
        }
        for e in builtin_complex::<f32>(&sizes) {
            let op = e.operator.unwrap_or_else(|err| panic!("{s:?}: {err}"));
            try_check_operator(&*op, &options)
                .unwrap_or_else(|f| panic!("{s:?}, {}: {f}", e.label));
        }
    }
    assert!(built > 400, "only {built} entries built");
}
