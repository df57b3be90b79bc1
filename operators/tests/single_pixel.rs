//! Single-pixel embodiments: seeded on-the-fly codes against their explicit matrix, code
//! statistics, the measured coverage of the "7 codes per view" claim, and Hadamard patterns against
//! the closed-form Sylvester matrix.

use clip_operators::analysis::to_dense;
use clip_operators::embodiments::{fwht, CodeKind, HadamardPatterns, SinglePixel};
use clip_operators::testing::{check_operator, random_vector, seeded_rng};
use clip_operators::LinearOperator;
use num_complex::Complex;

#[test]
fn single_pixel_codes_pass_the_operator_check() {
    for kind in [CodeKind::ZeroOne, CodeKind::PlusMinusOne] {
        check_operator(&SinglePixel::<f64>::new([5, 7], 9, kind, 1, 0).unwrap());
        check_operator(&SinglePixel::<f32>::new([16, 16], 70, kind, 2, 3).unwrap());
        check_operator(&SinglePixel::<Complex<f64>>::new([1, 1], 1, kind, 3, 0).unwrap());
        check_operator(&SinglePixel::<f32>::new([13, 11], 7, kind, 4, 6).unwrap());
    }
}

#[test]
fn the_fast_paths_equal_the_explicit_code_matrix() {
    for kind in [CodeKind::ZeroOne, CodeKind::PlusMinusOne] {
        let op = SinglePixel::<f64>::new([9, 15], 12, kind, 99, 2).unwrap();
        let dense = to_dense(&op);
        for r in 0..12 {
            for (p, &bit) in op.code(r).iter().enumerate() {
                let expect = match (kind, bit) {
                    (_, true) => 1.0,
                    (CodeKind::ZeroOne, false) => 0.0,
                    (CodeKind::PlusMinusOne, false) => -1.0,
                };
                assert_eq!(dense[(r, p)], expect, "code {r}, pixel {p}");
            }
        }
    }
}

#[test]
fn explicit_codes_equal_their_dense_matrix_and_pass_the_check() {
    // 320 pixels (five full code words) and 135 (two words and a 7-pixel tail).
    for image in [[16, 20], [9, 15]] {
        let n = image[0] * image[1];
        let m = 11;
        let bits: Vec<bool> = (0..m * n)
            .map(|i| (i * 2_654_435_761usize) % 7 < 3)
            .collect();
        for kind in [CodeKind::ZeroOne, CodeKind::PlusMinusOne] {
            let op = SinglePixel::<f64>::from_codes(image, &bits, kind).unwrap();
            let dense = to_dense(&op);
            for r in 0..m {
                for p in 0..n {
                    let want = match (kind, bits[r * n + p]) {
                        (_, true) => 1.0,
                        (CodeKind::ZeroOne, false) => 0.0,
                        (CodeKind::PlusMinusOne, false) => -1.0,
                    };
                    assert_eq!(dense[(r, p)], want, "code {r}, pixel {p}");
                }
            }
            check_operator(&op);
            check_operator(&SinglePixel::<f32>::from_codes(image, &bits, kind).unwrap());
        }
    }
    assert!(SinglePixel::<f64>::from_codes([4, 4], &[true; 17], CodeKind::ZeroOne).is_err());
    assert!(SinglePixel::<f64>::from_codes([4, 4], &[], CodeKind::ZeroOne).is_err());
    assert!(SinglePixel::<f64>::from_codes([0, 4], &[true; 4], CodeKind::ZeroOne).is_err());
}

#[test]
fn codes_are_reproducible_balanced_and_distinct_per_view() {
    let a = SinglePixel::<f64>::new([64, 64], 32, CodeKind::ZeroOne, 5, 0).unwrap();
    let b = SinglePixel::<f64>::new([64, 64], 32, CodeKind::ZeroOne, 5, 0).unwrap();
    let c = SinglePixel::<f64>::new([64, 64], 32, CodeKind::ZeroOne, 5, 1).unwrap();
    let x: Vec<f64> = random_vector(64 * 64, &mut seeded_rng(1));
    assert_eq!(a.apply_alloc(&x), b.apply_alloc(&x));
    let n = 64 * 64;
    let mut ones = 0usize;
    let mut agree = 0usize;
    for r in 0..32 {
        let (ca, cc) = (a.code(r), c.code(r));
        ones += ca.iter().filter(|&&v| v).count();
        agree += ca.iter().zip(&cc).filter(|(u, v)| u == v).count();
    }
    // Each count is binomial(32 n, 1/2): 5 sigma = 5 sqrt(32 n / 4).
    let total = 32 * n;
    let five_sigma = 5.0 * (total as f64 / 4.0).sqrt();
    assert!(
        (ones as f64 - total as f64 / 2.0).abs() < five_sigma,
        "{ones} ones of {total}"
    );
    assert!(
        (agree as f64 - total as f64 / 2.0).abs() < five_sigma,
        "views agree on {agree}"
    );
}

/// The CLIP paper: about 7 binary-code measurements per view cover every pixel with high
/// probability. Measured here on the 125 x 125 reference image for 1..10 codes per view.
#[test]
fn coverage_of_random_binary_codes_per_view() {
    let n = 125 * 125;
    println!("codes/view  coverage   1 - 2^-m   P(all covered, one view)");
    for m in 1..=10 {
        let op = SinglePixel::<f64>::new([125, 125], m, CodeKind::ZeroOne, 2022, 0).unwrap();
        let cov = op.coverage();
        let q = 1.0 - 0.5f64.powi(m as i32);
        let sigma = (q * (1.0 - q) / n as f64).sqrt();
        println!(
            "{m:>10}  {cov:.6}  {q:.6}  {:.3e}",
            (n as f64 * q.ln()).exp()
        );
        assert!(
            (cov - q).abs() < 5.0 * sigma + 1e-12,
            "m = {m}: {cov} vs {q}"
        );
    }
    // Seven views of seven codes: a pixel is missed only if all 49 codes miss it.
    let views = SinglePixel::<f64>::views([125, 125], 7, 7, CodeKind::ZeroOne, 2022).unwrap();
    let codes: Vec<Vec<bool>> = views
        .iter()
        .flat_map(|v| (0..7).map(move |r| v.code(r)))
        .collect();
    let covered = (0..n).filter(|&p| codes.iter().any(|c| c[p])).count();
    println!("7 views x 7 codes: {covered} of {n} pixels covered");
    assert_eq!(covered, n);
}

#[test]
fn fwht_equals_the_sylvester_matrix() {
    let n = 16;
    let x: Vec<Complex<f64>> = random_vector(n, &mut seeded_rng(4));
    let mut y = x.clone();
    fwht(&mut y);
    for (i, &yi) in y.iter().enumerate() {
        let expect: Complex<f64> = (0..n)
            .map(|j| {
                let s = if (i & j).count_ones() % 2 == 0 {
                    1.0
                } else {
                    -1.0
                };
                x[j] * s
            })
            .sum();
        assert!((yi - expect).norm() < 1e-12);
    }
    // H H = N I
    fwht(&mut y);
    for (u, v) in y.iter().zip(&x) {
        assert!((u / n as f64 - v).norm() < 1e-12);
    }
    let mut big: Vec<f64> = random_vector(1 << 16, &mut seeded_rng(5));
    let orig = big.clone();
    fwht(&mut big);
    fwht(&mut big);
    for (u, v) in big.iter().zip(&orig) {
        assert!((u / 65536.0 - v).abs() < 1e-12);
    }
}

#[test]
#[should_panic(expected = "power-of-two")]
fn fwht_rejects_other_lengths() {
    fwht(&mut [1.0f64, 2.0, 3.0]);
}

#[test]
fn hadamard_patterns_are_selected_sylvester_rows() {
    let rows = vec![0, 5, 31, 17, 8, 2];
    let op = HadamardPatterns::<f64>::new([5, 6], rows.clone()).unwrap();
    assert_eq!(op.padded_len(), 32);
    check_operator(&op);
    check_operator(&HadamardPatterns::<f32>::first([7, 9], 40).unwrap());
    check_operator(&HadamardPatterns::<Complex<f32>>::first([1, 1], 1).unwrap());
    let dense = to_dense(&op);
    for (r, &row) in rows.iter().enumerate() {
        for p in 0..30 {
            let s = if (row & p).count_ones() % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            assert_eq!(dense[(r, p)], s);
        }
    }
    // A complete set on a power-of-two image: A^T A = N I.
    let full = HadamardPatterns::<f64>::first([4, 8], 32).unwrap();
    let x: Vec<f64> = random_vector(32, &mut seeded_rng(6));
    let back = full.apply_adjoint_alloc(&full.apply_alloc(&x));
    for (u, v) in back.iter().zip(&x) {
        assert!((u / 32.0 - v).abs() < 1e-12);
    }
    assert!(HadamardPatterns::<f64>::new([5, 6], vec![32]).is_err());
    assert!(HadamardPatterns::<f64>::new([5, 6], vec![]).is_err());
    assert!(SinglePixel::<f64>::new([0, 6], 3, CodeKind::ZeroOne, 0, 0).is_err());
    assert!(SinglePixel::<f64>::new([2, 6], 0, CodeKind::ZeroOne, 0, 0).is_err());
}
