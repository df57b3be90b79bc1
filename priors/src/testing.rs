//! The priors' verification kit (feature `testing`): [`check_prox`] tests a [`Prox`] against the
//! properties every proximal operator of a closed convex function has, the way
//! `clip_operators::testing::check_operator` tests a linear operator, so a new prior gets them for
//! free by one entry in [`crate::catalogue`].
//!
//! ```
//! use clip_priors::testing::{check_prox, ProxCheckOptions};
//! use clip_priors::L1Norm;
//! let report = check_prox::<f64>(&L1Norm::new(0.5).unwrap(), 40, &ProxCheckOptions::default()).unwrap();
//! assert!(report.moreau_residual < 1e-12);
//! ```

use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{norm_f64, RealScalar, Scalar};
use num_traits::Float;

use crate::prox::gradient_step;
use crate::Prox;

/// How [`check_prox`] tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProxCheckOptions {
    /// Random points per property.
    pub trials: usize,
    /// Relative tolerance of the identities and inequalities, at least `1000 eps` of the
    /// precision (a prox computed by an iteration, as TV's, needs its own stop's accuracy).
    pub tolerance: f64,
    /// Seed of the random points.
    pub seed: u64,
}

impl Default for ProxCheckOptions {
    /// 3 trials, tolerance `1e-9`, seed 1.
    fn default() -> Self {
        ProxCheckOptions {
            trials: 3,
            tolerance: 1e-9,
            seed: 1,
        }
    }
}

/// The worst figures [`check_prox`] measured (each relative, as compared with its tolerance).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProxCheckReport {
    /// `max ||prox_{t f}(v) + t prox_{f*/t}(v/t) - v|| / (1 + ||v||)` (Moreau's identity).
    pub moreau_residual: f64,
    /// `max (||P x - P y||^2 - Re<P x - P y, x - y>) / ||x - y||^2` (firm non-expansiveness: at
    /// most 0 for an exact prox).
    pub firm_nonexpansive_excess: f64,
    /// `max (phi(p) - phi(p + e d)) / (1 + ||v||)^2` over perturbations `e d` of the prox point
    /// `p` of `phi(z) = t f(z) + ||z - v||^2 / 2` (at most 0 for an exact prox), for `f` and for
    /// the scaled and shifted `a f(. - b)`.
    pub optimality_excess: f64,
}

/// Checks that `prior`, on vectors of length `len`, behaves as the prox of a closed convex
/// function:
///
/// 1. **refusals**: a step `0`, `-1`, NaN or infinity is an error for `prox`, `prox_conjugate`
///    and `prox_gradient_step`, and so are slices of mismatched lengths (and of any length other
///    than [`Prox::input_len`] when the prior has one);
/// 2. **Moreau's identity** `prox_{t f}(v) + t prox_{f*/t}(v / t) = v` at steps 0.3, 1 and 4;
/// 3. **firm non-expansiveness** `||P x - P y||^2 <= Re<P x - P y, x - y>` on random pairs;
/// 4. **optimality** of the prox point against [`Prox::value`]: `t f(p) + ||p - v||^2 / 2` is no
///    larger at `p + e d` for random directions `d` and `e` in `1e-4, 1e-2, 1`; and the same for
///    the prox of the scaled and shifted function `h(z) = a f(z - b)`, which the rule
///    `prox_{t h}(v) = b + prox_{a t f}(v - b)` takes to the step `a t` at the point `v - b`;
/// 5. **the gradient step** `prox_gradient_step(z, g, t)` gives the bits of `prox(z - t g, t)`;
/// 6. **the element-wise claim**: when [`Prox::is_elementwise`], the prox of a split input is
///    the split of the prox, to the bit.
///
/// # Errors
/// The first property that fails, with the measured figure.
pub fn check_prox<T: Scalar>(
    prior: &dyn Prox<T>,
    len: usize,
    options: &ProxCheckOptions,
) -> Result<ProxCheckReport, String> {
    let name = prior.name();
    let fail = |what: String| Err(format!("{name}: {what}"));
    let eps = <T::Real as Float>::epsilon().to_f64_lossy();
    let tol = options.tolerance.max(1e3 * eps);
    let real = |v: f64| T::Real::from_f64_lossy(v);
    let mut rng = seeded_rng(options.seed);
    let mut report = ProxCheckReport::default();
    let mut point = |scale: f64| -> Vec<T> {
        random_vector::<T>(len, &mut rng)
            .into_iter()
            .map(|v| v.scale(real(scale)))
            .collect()
    };

    // 1. Refusals.
    let x = point(3.0);
    let mut out = vec![T::zero(); len];
    let mut scratch = vec![T::zero(); len];
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let t = real(bad);
        if prior.prox(&mut out, &x, t).is_ok()
            || prior.prox_conjugate(&mut out, &x, t).is_ok()
            || prior
                .prox_gradient_step(&mut out, &x, &x, t, &mut scratch)
                .is_ok()
        {
            return fail(format!("accepted the step {bad}"));
        }
    }
    let longer = vec![T::zero(); len + 1];
    let mut out_longer = vec![T::zero(); len + 1];
    if prior.prox(&mut out_longer, &x, real(1.0)).is_ok()
        || prior.prox_conjugate(&mut out_longer, &x, real(1.0)).is_ok()
    {
        return fail(format!(
            "accepted an output of {} for {len} inputs",
            len + 1
        ));
    }
    if prior.input_len().is_some()
        && (prior.prox(&mut out_longer, &longer, real(1.0)).is_ok() || prior.value(&longer).is_ok())
    {
        return fail(format!("accepted {} elements for its {len}", len + 1));
    }

    let diff = |a: &[T], b: &[T]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u.to_c64() - v.to_c64()).norm_sqr())
            .sum::<f64>()
            .sqrt()
    };
    let prox = |v: &[T], t: f64| -> Result<Vec<T>, String> {
        let mut p = vec![T::zero(); v.len()];
        prior
            .prox(&mut p, v, real(t))
            .map_err(|e| format!("{name}: prox refused a valid input: {e}"))?;
        Ok(p)
    };

    for trial in 0..options.trials {
        let v = point(3.0);
        let scale = 1.0 + norm_f64(&v);
        // 2. Moreau's identity (the prox at step 1 is kept for the next check).
        let mut px = Vec::new();
        for t in [0.3, 1.0, 4.0] {
            let p = prox(&v, t)?;
            let scaled: Vec<T> = v.iter().map(|z| z.scale(real(1.0 / t))).collect();
            let mut conj = vec![T::zero(); len];
            prior
                .prox_conjugate(&mut conj, &scaled, real(1.0 / t))
                .map_err(|e| format!("{name}: prox_conjugate refused a valid input: {e}"))?;
            let recon: Vec<T> = p
                .iter()
                .zip(&conj)
                .map(|(&a, &b)| a + b.scale(real(t)))
                .collect();
            let r = diff(&recon, &v) / scale;
            report.moreau_residual = report.moreau_residual.max(r);
            if !within(r, tol) {
                return fail(format!("Moreau's identity off by {r:.3e} at step {t}"));
            }
            if t == 1.0 {
                px = p;
            }
        }
        // 3. Firm non-expansiveness.
        let y = point(3.0);
        let py = prox(&y, 1.0)?;
        let (mut sq, mut inner) = (0.0, 0.0);
        for i in 0..len {
            let dp = px[i].to_c64() - py[i].to_c64();
            let dx = v[i].to_c64() - y[i].to_c64();
            sq += dp.norm_sqr();
            inner += (dp.conj() * dx).re;
        }
        let excess = (sq - inner) / diff(&v, &y).powi(2).max(f64::MIN_POSITIVE);
        report.firm_nonexpansive_excess = report.firm_nonexpansive_excess.max(excess);
        if !within(excess, tol) {
            return fail(format!(
                "not firmly non-expansive: ||Px - Py||^2 exceeds <Px - Py, x - y> by {excess:.3e}"
            ));
        }
        // 4. Optimality, of f and of the scaled and shifted h = a f(. - b): by the rule
        //    prox_{t h}(v) = b + prox_{a t f}(v - b), the prox point of h is that of f at the step
        //    a t and the point v - b, where it is checked (in the shifted variable, so an
        //    indicator's boundary is not blurred by rounding `(p + b) - b`).
        let (a, b) = (1.5 + trial as f64, point(1.0));
        for (step, shifted) in [
            (0.7, v.clone()),
            (0.7 * a, v.iter().zip(&b).map(|(&z, &s)| z - s).collect()),
        ] {
            let p = prox(&shifted, step)?;
            let objective = |z: &[T]| -> Result<f64, String> {
                let f = prior
                    .value(z)
                    .map_err(|e| format!("{name}: value refused a valid input: {e}"))?;
                Ok(step * f + 0.5 * diff(z, &shifted).powi(2))
            };
            let best = objective(&p)?;
            if !best.is_finite() {
                return fail("the prox point lies outside the function's domain".into());
            }
            for e in [1e-4, 1e-2, 1.0] {
                let d = point(e);
                let z: Vec<T> = p.iter().zip(&d).map(|(&u, &w)| u + w).collect();
                let excess = (best - objective(&z)?) / (scale * scale);
                report.optimality_excess = report.optimality_excess.max(excess);
                if !within(excess, tol) {
                    return fail(format!(
                        "the prox point at step {step} is not the minimiser: a step of {e} \
                         lowers the objective by {excess:.3e}"
                    ));
                }
            }
        }
        // 5. The gradient step.
        let g = point(1.0);
        let t = 0.9;
        let mut step = vec![T::zero(); len];
        prior
            .prox_gradient_step(&mut step, &v, &g, real(t), &mut scratch)
            .map_err(|e| format!("{name}: prox_gradient_step refused a valid input: {e}"))?;
        let mut moved = vec![T::zero(); len];
        gradient_step(&mut moved, &v, &g, real(t));
        if step != prox(&moved, t)? {
            return fail("prox_gradient_step differs from prox(z - t g)".into());
        }
        // 6. The element-wise claim.
        if prior.is_elementwise() && len > 1 {
            let at = len / 3;
            let whole = prox(&v, t)?;
            let mut parts = prox(&v[..at], t)?;
            parts.extend(prox(&v[at..], t)?);
            if whole != parts {
                return fail("claims to be element-wise, but the prox of a split differs".into());
            }
        }
    }
    Ok(report)
}

/// `value <= tol`, and `false` for NaN (a NaN figure fails the check).
fn within(value: f64, tol: f64) -> bool {
    value <= tol
}
