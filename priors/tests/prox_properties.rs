//! Properties of the proximal operators beyond `check_prox` (which the catalogue test runs on
//! every prior): the closed-form conjugate proxes against the trait's default, the element-wise
//! claims on both sides, closed forms on hand-computed inputs, and errors for bad steps and
//! lengths.

use clip_operators::catalogue::CatalogueSizes;
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{norm_f64, RealScalar, Scalar};
use clip_priors::catalogue;
use clip_priors::PriorResult;
use clip_priors::*;
use num_complex::Complex;
use proptest::prelude::*;

/// A prior that exposes only `value` and `prox`, so `prox_conjugate` is the trait's default.
#[derive(Debug)]
struct DefaultConjugate<P>(P);

impl<T: Scalar, P: Prox<T>> Prox<T> for DefaultConjugate<P> {
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        self.0.value(x)
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        self.0.prox(out, x, tau)
    }
}

fn priors_under_test(lambda: f64, lo: f64, width: f64) -> Vec<Box<dyn Prox<Complex<f64>>>> {
    vec![
        Box::new(L1Norm::new(lambda).unwrap()),
        Box::new(SquaredL2::new(lambda + 1e-3).unwrap()),
        Box::new(L2Ball::new(lambda).unwrap()),
        Box::new(GroupL21::new(lambda, 2).unwrap()),
        Box::new(BoxConstraint::new(lo, lo + width).unwrap()),
        Box::new(BoxConstraint::non_negative()),
    ]
}

fn diff<T: Scalar>(a: &[T], b: &[T]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| (u.to_c64() - v.to_c64()).norm_sqr())
        .sum::<f64>()
        .sqrt()
}

/// The closed-form conjugate prox of every catalogue prior equals the trait's default (from
/// Moreau's identity and the prior's own prox); `check_prox` has checked Moreau's identity itself.
fn check_default_conjugate<T: Scalar>(
    entries: Vec<catalogue::Entry<T>>,
    v: &[T],
    sigma: f64,
) -> Result<(), TestCaseError> {
    let s = T::Real::from_f64_lossy(sigma);
    for e in entries {
        let p = e.prior.unwrap();
        let (mut closed, mut default) = (vec![T::zero(); e.len], vec![T::zero(); e.len]);
        p.prox_conjugate(&mut closed, &v[..e.len], s).unwrap();
        DefaultConjugate(&p)
            .prox_conjugate(&mut default, &v[..e.len], s)
            .unwrap();
        let tol = 1e-9_f64.max(e.tolerance) * (1.0 + norm_f64(&v[..e.len])) / sigma.min(1.0);
        prop_assert!(
            diff(&closed, &default) <= tol,
            "{}: closed-form conjugate differs from the default by {}",
            e.label,
            diff(&closed, &default)
        );
    }
    Ok(())
}

/// A prior claiming [`Prox::is_elementwise`] must give, on any split of its input, the split of
/// its prox (solvers then run it block by block); its gradient step too. The others are expected to
/// say no, so that a wrong claim on either side fails here.
fn check_elementwise_claim<T: Scalar>(
    p: &dyn Prox<T>,
    expected: bool,
    x: &[T],
    g: &[T],
    split: usize,
    tau: f64,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(p.is_elementwise(), expected, "{:?}", p);
    if !expected {
        return Ok(());
    }
    let n = x.len();
    let t = T::Real::from_f64_lossy(tau);
    let mut whole = vec![T::zero(); n];
    p.prox(&mut whole, x, t).unwrap();
    let mut parts = vec![T::zero(); n];
    let (a, b) = parts.split_at_mut(split);
    p.prox(a, &x[..split], t).unwrap();
    p.prox(b, &x[split..], t).unwrap();
    prop_assert!(
        whole == parts,
        "{:?}: prox of a split is not the split of the prox",
        p
    );
    let mut scratch = vec![T::zero(); n];
    p.prox_gradient_step(&mut whole, x, g, t, &mut scratch)
        .unwrap();
    let (a, b) = parts.split_at_mut(split);
    let (sa, sb) = scratch.split_at_mut(split);
    p.prox_gradient_step(a, &x[..split], &g[..split], t, sa)
        .unwrap();
    p.prox_gradient_step(b, &x[split..], &g[split..], t, sb)
        .unwrap();
    prop_assert!(whole == parts, "{:?}: gradient step of a split differs", p);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn closed_form_conjugates_equal_the_default_from_moreau(
        sigma in 1e-2f64..10.0, seed in any::<u64>()
    ) {
        let sizes = CatalogueSizes::small();
        let n = sizes.image[0] * sizes.image[1];
        let v: Vec<f64> = random_vector::<f64>(n, &mut seeded_rng(seed)).iter().map(|v| 3.0 * v).collect();
        check_default_conjugate(catalogue::builtin::<f64>(&sizes, seed), &v, sigma)?;
        check_default_conjugate(catalogue::builtin_real::<f64>(&sizes), &v, sigma)?;
        let vc: Vec<Complex<f64>> = random_vector(n, &mut seeded_rng(seed ^ 1));
        check_default_conjugate(catalogue::builtin::<Complex<f64>>(&sizes, seed), &vc, sigma)?;
    }

    #[test]
    fn elementwise_priors_split_exactly_and_the_others_say_so(
        n in 2usize..200, split_at in 0.0f64..1.0, tau in 1e-3f64..10.0, lambda in 0.0f64..3.0,
        lo in -2.0f64..1.0, width in 0.0f64..3.0, seed in any::<u64>()
    ) {
        let split = ((n as f64 * split_at) as usize).min(n);
        let x: Vec<f64> = random_vector::<f64>(n, &mut seeded_rng(seed)).iter().map(|v| 3.0 * v).collect();
        let g: Vec<f64> = random_vector(n, &mut seeded_rng(seed ^ 2));
        let real: Vec<(Box<dyn Prox<f64>>, bool)> = vec![
            (Box::new(L1Norm::new(lambda).unwrap()), true),
            (Box::new(NonNegativeL1::new(lambda).unwrap()), true),
            (Box::new(SquaredL2::new(lambda + 1e-3).unwrap()), true),
            (Box::new(BoxConstraint::new(lo, lo + width).unwrap()), true),
            (Box::new(BoxConstraint::non_negative()), true),
            (Box::new(L2Ball::new(lambda).unwrap()), false),
            (Box::new(GroupL21::new(lambda, 1).unwrap()), false),
            (Box::new(DefaultConjugate(L1Norm::new(lambda).unwrap())), false),
        ];
        for (p, expected) in &real {
            check_elementwise_claim(&**p, *expected, &x, &g, split, tau)?;
        }
        let xc: Vec<Complex<f64>> = random_vector(n, &mut seeded_rng(seed ^ 3));
        let gc: Vec<Complex<f64>> = random_vector(n, &mut seeded_rng(seed ^ 4));
        for (p, expected) in priors_under_test(lambda, lo, width).iter().zip([true, true, false, false, true, true]) {
            check_elementwise_claim(&**p, expected, &xc, &gc, split, tau)?;
        }
    }
}

#[test]
fn closed_forms_on_hand_computed_inputs() {
    let mut out = [0.0f64; 4];
    L1Norm::new(1.0)
        .unwrap()
        .prox(&mut out, &[3.0, -0.5, -2.0, 1.0], 1.0)
        .unwrap();
    assert_eq!(out, [2.0, 0.0, -1.0, 0.0]);
    let mut c = [Complex::new(0.0, 0.0); 1];
    L1Norm::new(1.0)
        .unwrap()
        .prox(&mut c, &[Complex::new(3.0, 4.0)], 1.0)
        .unwrap();
    assert!((c[0] - Complex::new(2.4, 3.2)).norm() < 1e-15); // modulus 5 -> 4, phase kept
    SquaredL2::new(2.0)
        .unwrap()
        .prox(&mut out, &[3.0, -3.0, 6.0, 0.0], 1.0)
        .unwrap();
    assert_eq!(out, [1.0, -1.0, 2.0, 0.0]);
    L2Ball::new(1.0)
        .unwrap()
        .prox(&mut out, &[3.0, 0.0, 4.0, 0.0], 1.0)
        .unwrap();
    assert!(diff(&out, &[0.6, 0.0, 0.8, 0.0]) < 1e-15);
    // Groups of 2 components: (3, 4) has norm 5, (0, 0.5) norm 0.5.
    GroupL21::new(1.0, 2)
        .unwrap()
        .prox(&mut out, &[3.0, 0.0, 4.0, 0.5], 1.0)
        .unwrap();
    assert!(diff(&out, &[2.4, 0.0, 3.2, 0.0]) < 1e-15);
    BoxConstraint::new(-1.0, 2.0)
        .unwrap()
        .prox(&mut out, &[-3.0, 0.5, 5.0, 2.0], 1.0)
        .unwrap();
    assert_eq!(out, [-1.0, 0.5, 2.0, 2.0]);
    BoxConstraint::non_negative()
        .prox(&mut out, &[-3.0, 0.5, 5.0, -0.0], 1.0)
        .unwrap();
    assert_eq!(out, [0.0, 0.5, 5.0, 0.0]);
    // The MAP denoiser of lambda ||x||_1 at sigma is the soft threshold at sigma^2 lambda.
    let d = ProxDenoiser::new(L1Norm::new(2.0).unwrap());
    d.denoise(&mut out, &[1.0, -0.1, 0.3, 0.0], 0.5).unwrap();
    assert!(diff(&out, &[0.5, 0.0, 0.0, 0.0]) < 1e-15);
    let f32_out = &mut [0.0f32; 2];
    L1Norm::new(0.25)
        .unwrap()
        .prox(f32_out, &[1.0f32, -0.125], 2.0)
        .unwrap();
    assert_eq!(*f32_out, [0.5, 0.0]);
}

#[test]
fn bad_steps_lengths_and_parameters_are_errors() {
    let p = L1Norm::new(1.0).unwrap();
    let mut out = [0.0f64; 3];
    for tau in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            p.prox(&mut out, &[1.0, 2.0, 3.0], tau).is_err(),
            "tau {tau}"
        );
        assert!(
            p.prox_conjugate(&mut out, &[1.0, 2.0, 3.0], tau).is_err(),
            "sigma {tau}"
        );
    }
    let err = p.prox(&mut out, &[1.0, 2.0], 1.0).unwrap_err();
    assert!(
        err.to_string().contains("2 versus 3") || err.to_string().contains("3 versus 2"),
        "{err}"
    );
    assert!(GroupL21::new(1.0, 2)
        .unwrap()
        .prox(&mut out, &[1.0, 2.0, 3.0], 1.0)
        .is_err());
    assert!(ProxDenoiser::new(p)
        .denoise(&mut out, &[1.0, 2.0, 3.0], 0.0)
        .is_err());
    assert!(L1Norm::new(-1.0).is_err() && L1Norm::new(f64::NAN).is_err());
    assert!(SquaredL2::new(0.0).is_err());
    assert!(L2Ball::new(-0.1).is_err());
    assert!(GroupL21::new(1.0, 0).is_err());
    assert!(BoxConstraint::new(2.0, 1.0).is_err() && BoxConstraint::new(f64::NAN, 1.0).is_err());
}
