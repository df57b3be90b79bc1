//! Time-of-flight operators on (x, y, t) cubes: per-bin application of image operators (fast and
//! fallback paths), time-gain compensation, the temporal instrument response against direct sums,
//! time gating, and the assembled ToF-CLIP chain.

use std::sync::Arc;

use clip_operators::algebra::Compose;
use clip_operators::embodiments::{
    BilinearShear, LensletArray, PerTimeBin, TemporalResponse, TimeGain, TimeGate,
};
use clip_operators::physics::SPEED_OF_LIGHT;
use clip_operators::testing::{check_operator, random_vector, seeded_rng};
use clip_operators::transforms::{ConvMode, Convolution};
use clip_operators::{LinearOperator, SharedOperator};
use num_complex::Complex;

/// `op` applied to every bin of `cube` (`[.., nt]`) one slice at a time.
fn bin_by_bin(op: &dyn LinearOperator<f64>, cube: &[f64], nt: usize, adjoint: bool) -> Vec<f64> {
    let n_in = cube.len() / nt;
    let n_out = if adjoint {
        op.domain().len()
    } else {
        op.range().len()
    };
    let mut out = vec![0.0; n_out * nt];
    for t in 0..nt {
        let slice: Vec<f64> = (0..n_in).map(|p| cube[p * nt + t]).collect();
        let r = if adjoint {
            op.apply_adjoint_alloc(&slice)
        } else {
            op.apply_alloc(&slice)
        };
        for (q, v) in r.into_iter().enumerate() {
            out[q * nt + t] = v;
        }
    }
    out
}

#[test]
fn per_time_bin_matches_slice_by_slice_for_fast_and_fallback_operators() {
    let nt = 13;
    let k: Vec<f64> = random_vector(9, &mut seeded_rng(1));
    let ops: Vec<SharedOperator<f64>> = vec![
        Arc::new(BilinearShear::new([6, 7], [0.4, -1.3]).unwrap()),
        Arc::new(Convolution::new([6, 7], &k, [3, 3], ConvMode::Same).unwrap()),
        Arc::new(LensletArray::measured(7).unwrap()),
    ];
    for op in ops {
        let tof = PerTimeBin::new(op.clone(), nt).unwrap();
        check_operator(&tof);
        let x: Vec<f64> = random_vector(tof.domain().len(), &mut seeded_rng(2));
        let y: Vec<f64> = random_vector(tof.range().len(), &mut seeded_rng(3));
        for (u, v) in tof
            .apply_alloc(&x)
            .iter()
            .zip(bin_by_bin(&*op, &x, nt, false))
        {
            assert!((u - v).abs() < 1e-12, "{}", op.name());
        }
        for (u, v) in tof
            .apply_adjoint_alloc(&y)
            .iter()
            .zip(bin_by_bin(&*op, &y, nt, true))
        {
            assert!((u - v).abs() < 1e-12, "{}", op.name());
        }
    }
    check_operator(
        &PerTimeBin::<Complex<f32>>::new(
            Arc::new(BilinearShear::new([5, 5], [2.5, 0.5]).unwrap()),
            4,
        )
        .unwrap(),
    );
    assert!(
        PerTimeBin::<f64>::new(Arc::new(BilinearShear::new([2, 2], [0.0, 0.0]).unwrap()), 0)
            .is_err()
    );
}

#[test]
fn time_gain_compensates_the_inverse_square_fall_off() {
    let (dt, t0) = (1e-10, 2e-10);
    let g = TimeGain::<f64>::range_power([3, 2, 8], dt, t0, 2.0).unwrap();
    check_operator(&g);
    // A point at range r returns 1/r^2 of the light at bin t with c (t dt - t0) / 2 = r.
    let mut cube = vec![0.0; 3 * 2 * 8];
    for (p, v) in cube.iter_mut().enumerate() {
        let t = p % 8;
        let r = SPEED_OF_LIGHT * (t as f64 * dt - t0) / 2.0;
        *v = if r > 0.0 { 5.0 / (r * r) } else { 0.0 };
    }
    for (p, v) in g.apply_alloc(&cube).iter().enumerate() {
        let expect = if p % 8 > 2 { 5.0 } else { 0.0 };
        assert!((v - expect).abs() < 1e-12, "bin {}: {v}", p % 8);
    }
    assert!(TimeGain::<f64>::new([4, 3], &[1.0, 2.0]).is_err());
    assert!(TimeGain::<f64>::new([4, 2], &[1.0, f64::INFINITY]).is_err());
    assert!(TimeGain::<f64>::new([4, 2], &[1.0, -1.0]).is_err());
    assert!(TimeGain::<f64>::range_power([4, 2], 0.0, 0.0, 2.0).is_err());
}

/// Direct 'same' convolution along the last axis, independent of the implementation.
fn direct_time_conv(x: &[f64], nt: usize, k: &[f64], c: usize) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    for (row, o) in x.chunks(nt).zip(out.chunks_mut(nt)) {
        for (t, ot) in o.iter_mut().enumerate() {
            for (j, &kj) in k.iter().enumerate() {
                let s = t as i64 + c as i64 - j as i64;
                if (0..nt as i64).contains(&s) {
                    *ot += kj * row[s as usize];
                }
            }
        }
    }
    out
}

#[test]
fn temporal_response_equals_direct_convolution_short_and_long() {
    for (taps, centre, nt) in [
        (5, 1, 40),
        (1, 0, 7),
        (31, 30, 20),
        (64, 10, 100),
        (129, 64, 50),
    ] {
        let k: Vec<f64> = random_vector(taps, &mut seeded_rng(taps as u64));
        let op = TemporalResponse::new([3, 4, nt], &k, centre).unwrap();
        check_operator(&op);
        let x: Vec<f64> = random_vector(12 * nt, &mut seeded_rng(9));
        for (u, v) in op
            .apply_alloc(&x)
            .iter()
            .zip(direct_time_conv(&x, nt, &k, centre))
        {
            assert!((u - v).abs() < 1e-11, "{taps} taps");
        }
    }
    let k32: Vec<Complex<f32>> = random_vector(70, &mut seeded_rng(4));
    check_operator(&TemporalResponse::new([2, 3, 90], &k32, 35).unwrap());
    let gauss = TemporalResponse::<f64>::gaussian([2, 64], 2.5).unwrap();
    check_operator(&gauss);
    // A unit impulse far from the edges keeps its mass.
    let mut x = vec![0.0; 128];
    x[30] = 1.0;
    let s: f64 = gauss.apply_alloc(&x).iter().sum();
    assert!((s - 1.0).abs() < 1e-12);
    assert!(TemporalResponse::<f64>::new([4, 8], &[1.0, 2.0], 2).is_err());
    assert!(TemporalResponse::<f64>::new([4, 8], &[f64::NAN], 0).is_err());
    assert!(TemporalResponse::<f64>::gaussian([4, 8], 0.0).is_err());
}

#[test]
fn time_gating_keeps_the_bins_that_hold_signal() {
    let nt = 12;
    let mut cube = vec![0.0f64; 4 * nt];
    for p in 0..4 {
        for t in 3..7 {
            cube[p * nt + t] = (p + t) as f64;
        }
    }
    cube[2 * nt + 9] = 1e-3; // a faint bin
    let gate = TimeGate::from_signal([2, 2, nt], &cube, 0.0).unwrap();
    assert_eq!(gate.bins(), &[3, 4, 5, 6, 9]);
    let strong = TimeGate::from_signal([2, 2, nt], &cube, 0.01).unwrap();
    assert_eq!(strong.bins(), &[3, 4, 5, 6]);
    assert_eq!(strong.range().dims(), &[2, 2, 4]);
    check_operator(&gate);
    check_operator(&TimeGate::<f32>::window([3, 5, 20], 4, 11).unwrap());
    // Gating then un-gating loses nothing where the signal is.
    let back = strong.apply_adjoint_alloc(&strong.apply_alloc(&cube));
    for (t, (u, v)) in back.iter().zip(&cube).enumerate() {
        if t % nt != 9 {
            assert_eq!(u, v);
        }
    }
    assert!(TimeGate::<f64>::new([2, 5], vec![3, 2]).is_err());
    assert!(TimeGate::<f64>::new([2, 5], vec![5]).is_err());
    assert!(TimeGate::<f64>::new([2, 5], vec![]).is_err());
    assert!(TimeGate::from_signal([2, 5], &[f64::NAN; 10], 0.0).is_err());
}

#[test]
fn the_tof_clip_chain_composes() {
    // Scene cube -> time gate -> instrument response -> 7 lenslets per bin.
    let (n, nt) = (9, 30);
    let gate = TimeGate::<f64>::window([n, n, nt], 5, 25).unwrap();
    let irf = TemporalResponse::gaussian([n, n, 20], 1.5).unwrap();
    let lenslets = PerTimeBin::new(Arc::new(LensletArray::measured(n).unwrap()), 20).unwrap();
    let chain = Compose::new(
        Arc::new(lenslets),
        Arc::new(Compose::new(Arc::new(irf), Arc::new(gate)).unwrap()),
    )
    .unwrap();
    assert_eq!(chain.range().dims(), &[7, n, 20]);
    check_operator(&chain);
}
