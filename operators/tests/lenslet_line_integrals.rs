//! The lenslet projector against exact line integrals: a sum of Gaussian blobs sampled on the
//! pixel grid projects, in the continuum, to a sum of 1-D Gaussians, so the detector bin `u`
//! (width 1, centred at `u`) should receive
//!
//! ```text
//! p(u) = sum_b a_b 2 pi s_b^2 [Phi((u + 1/2 - u_b) / s_b) - Phi((u - 1/2 - u_b) / s_b)],
//! u_b = x_b cos(theta) + y_b sin(theta) + (n_det - 1) / 2
//! ```
//!
//! (the blob's mass `a 2 pi s^2`, spread over the bins). Both projectors' relative errors per
//! angle are printed and bounded. The linear splat's is largest near +-45 degrees, where a pixel's
//! true footprint (a trapezoid of width |cos| + |sin| = 1.41) is furthest from the splat's unit
//! triangle; the footprint projector models that trapezoid, and what is left of its error is the
//! image's own discretisation (pixel boxes for a smooth blob: a blur of variance 1/12 at every
//! angle), the same at 0 degrees, where both projectors coincide.

use clip_operators::embodiments::{FieldOfView, LensletArray, Projector};
use clip_operators::LinearOperator;

/// The standard normal CDF via erf (Abramowitz-Stegun 7.1.26 is too coarse; use the series).
fn phi(x: f64) -> f64 {
    0.5 * (1.0 + erf(x / std::f64::consts::SQRT_2))
}

/// erf by its Taylor series for |x| < 3 and the continued fraction tail beyond (1e-15).
fn erf(x: f64) -> f64 {
    let a = x.abs();
    let v = if a < 3.0 {
        let mut term = a;
        let mut sum = a;
        let mut k = 0.0;
        loop {
            k += 1.0;
            term *= -a * a / k;
            let add = term / (2.0 * k + 1.0);
            sum += add;
            if add.abs() < 1e-17 {
                break;
            }
        }
        sum * 2.0 / std::f64::consts::PI.sqrt()
    } else {
        // erfc continued fraction (Lentz), converges fast for a >= 3.
        let mut f = a;
        for k in (1..60).rev() {
            f = a + (k as f64 / 2.0) / f;
        }
        1.0 - (-a * a).exp() / (f * std::f64::consts::PI.sqrt())
    };
    v.copysign(x)
}

/// The worst relative error over the angles, with a per-angle report.
fn worst_error(projector: Projector) -> (f64, String) {
    let n = 96;
    let det = 136;
    let blobs = [
        (-12.0, 8.0, 3.0, 1.0),
        (10.0, -6.0, 2.0, 0.7),
        (4.0, 15.0, 4.0, 0.5),
    ];
    let mut x = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            let (xc, yc) = (
                j as f64 - (n as f64 - 1.0) / 2.0,
                (n as f64 - 1.0) / 2.0 - i as f64,
            );
            for &(bx, by, s, a) in &blobs {
                x[i * n + j] +=
                    a * (-((xc - bx).powi(2) + (yc - by).powi(2)) / (2.0 * s * s)).exp();
            }
        }
    }
    let mut worst: f64 = 0.0;
    let mut report = Vec::new();
    for theta in [
        0.0, 12.5, 25.6, 34.0, 40.0, 44.0, 45.0, 48.0, 60.0, 77.5, 90.0, -44.1,
    ] {
        let op = LensletArray::<f64>::with_projector(
            [n, n],
            &[theta],
            det,
            FieldOfView::Full,
            projector,
        )
        .unwrap();
        let y = op.apply_alloc(&x);
        let (c, s) = (f64::to_radians(theta).cos(), f64::to_radians(theta).sin());
        let (mut num, mut den) = (0.0, 0.0);
        for (u, &yu) in y.iter().enumerate() {
            let mut p = 0.0;
            for &(bx, by, sb, a) in &blobs {
                let ub = bx * c + by * s + (det as f64 - 1.0) / 2.0;
                p += a
                    * 2.0
                    * std::f64::consts::PI
                    * sb
                    * sb
                    * (phi((u as f64 + 0.5 - ub) / sb) - phi((u as f64 - 0.5 - ub) / sb));
            }
            num += (yu - p).powi(2);
            den += p * p;
        }
        let rel = (num / den).sqrt();
        report.push(format!("{theta}: {:.2} %", 100.0 * rel));
        worst = worst.max(rel);
    }
    (worst, report.join(", "))
}

#[test]
fn both_projectors_against_exact_gaussian_line_integrals() {
    let (linear, linear_report) = worst_error(Projector::Linear);
    let (footprint, footprint_report) = worst_error(Projector::Footprint);
    eprintln!("linear splat vs exact line integrals: {linear_report}");
    eprintln!("footprint vs exact line integrals: {footprint_report}");
    // The pixel-driven splat: a few per cent at worst (near 45 degrees, 6.6 % measured).
    assert!(linear > 0.03 && linear < 0.08, "linear worst {linear}");
    // The footprint: within 1 % at every angle (0.44 % measured), and well below the splat.
    assert!(footprint < 0.01, "footprint worst {footprint}");
    assert!(footprint < linear / 5.0);
}
