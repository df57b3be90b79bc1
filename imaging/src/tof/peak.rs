//! [`sub_bin_peak`]: the position of a histogram's peak between its bins.

/// How [`sub_bin_peak`] places the peak between the bins around the largest one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PeakInterpolation {
    /// The centre of the largest bin (errors up to half a bin).
    Nearest,
    /// The vertex of the parabola through the largest bin and its two neighbours,
    /// `delta = (h_- - h_+) / (2 (h_- - 2 h_0 + h_+))`: exact for a parabola, biased towards the
    /// bin centre for a narrow pulse.
    Parabolic,
    /// The same parabola through the logarithms, `delta = (ln h_- - ln h_+) / (2 (ln h_- - 2 ln
    /// h_0 + ln h_+))`: exact for a sampled Gaussian pulse of any width, the model of a laser
    /// pulse through a Gaussian temporal response. Falls back to [`Parabolic`](Self::Parabolic)
    /// where a neighbour is not positive.
    #[default]
    Gaussian,
}

/// A histogram's peak: its position in bins (bin `k` centred at `k`) and the height there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Position in bins, within half a bin of the largest bin.
    pub position: f64,
    /// The interpolated height (the largest bin's value for [`PeakInterpolation::Nearest`]).
    pub height: f64,
}

/// The peak of `h` (values at bin centres `0, 1, ...`): the largest finite bin (the first of
/// equals), then the interpolation, its offset clamped to `[-1/2, 1/2]`. At the first or last bin,
/// or with no curvature, the largest bin's centre. `None` when `h` has no finite value above zero.
pub fn sub_bin_peak(h: &[f64], method: PeakInterpolation) -> Option<Peak> {
    let mut best: Option<(usize, f64)> = None;
    for (k, &v) in h.iter().enumerate() {
        if v.is_finite() && v > best.map_or(0.0, |b| b.1) {
            best = Some((k, v));
        }
    }
    let (k, h0) = best?;
    let nearest = Peak {
        position: k as f64,
        height: h0,
    };
    if method == PeakInterpolation::Nearest || k == 0 || k + 1 == h.len() {
        return Some(nearest);
    }
    let (hm, hp) = (h[k - 1], h[k + 1]);
    if !(hm.is_finite() && hp.is_finite()) {
        return Some(nearest);
    }
    let vertex = |a: f64, b: f64, c: f64| {
        let curvature = a - 2.0 * b + c;
        (curvature < 0.0).then(|| {
            let d = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
            (d, b - 0.25 * (a - c) * d)
        })
    };
    let gaussian = method == PeakInterpolation::Gaussian && hm > 0.0 && hp > 0.0;
    let fitted = if gaussian {
        vertex(hm.ln(), h0.ln(), hp.ln()).map(|(d, lh)| (d, lh.exp()))
    } else {
        vertex(hm, h0, hp)
    };
    Some(fitted.map_or(nearest, |(d, height)| Peak {
        position: k as f64 + d,
        height,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian(n: usize, centre: f64, sigma: f64, amp: f64) -> Vec<f64> {
        (0..n)
            .map(|k| amp * (-0.5 * ((k as f64 - centre) / sigma).powi(2)).exp())
            .collect()
    }

    #[test]
    fn the_log_parabola_is_exact_on_sampled_gaussians_and_the_others_are_bounded() {
        let mut worst_parabolic: f64 = 0.0;
        for i in 0..40 {
            let centre = 20.0 + i as f64 / 40.0;
            for sigma in [0.6, 1.0, 2.5] {
                let h = gaussian(48, centre, sigma, 3.0);
                let g = sub_bin_peak(&h, PeakInterpolation::Gaussian).unwrap();
                assert!(
                    (g.position - centre).abs() < 1e-9,
                    "{centre} {sigma}: {g:?}"
                );
                assert!((g.height - 3.0).abs() < 1e-9);
                let p = sub_bin_peak(&h, PeakInterpolation::Parabolic).unwrap();
                worst_parabolic = worst_parabolic.max((p.position - centre).abs());
                let nn = sub_bin_peak(&h, PeakInterpolation::Nearest).unwrap();
                assert!((nn.position - centre).abs() <= 0.5 + 1e-12);
            }
        }
        // The linear parabola is biased, but far below the half bin of the nearest bin.
        assert!(
            worst_parabolic > 1e-3 && worst_parabolic < 0.2,
            "{worst_parabolic}"
        );
        // Exact for a parabola.
        let h: Vec<f64> = (0..9).map(|k| 5.0 - (k as f64 - 3.3).powi(2)).collect();
        let p = sub_bin_peak(&h, PeakInterpolation::Parabolic).unwrap();
        assert!((p.position - 3.3).abs() < 1e-12 && (p.height - 5.0).abs() < 1e-12);
    }

    #[test]
    fn edges_plateaus_and_empty_histograms() {
        assert_eq!(sub_bin_peak(&[0.0, 0.0], PeakInterpolation::Gaussian), None);
        assert_eq!(
            sub_bin_peak(&[f64::NAN, -1.0], PeakInterpolation::Gaussian),
            None
        );
        assert_eq!(sub_bin_peak(&[], PeakInterpolation::Gaussian), None);
        let edge = sub_bin_peak(&[4.0, 2.0, 1.0], PeakInterpolation::Gaussian).unwrap();
        assert_eq!(edge.position, 0.0);
        let flat = sub_bin_peak(&[1.0, 1.0, 1.0], PeakInterpolation::Parabolic).unwrap();
        assert_eq!(flat.position, 0.0);
        // A zero neighbour: the Gaussian fit falls back to the parabola.
        let z = sub_bin_peak(&[0.0, 2.0, 1.0, 0.0], PeakInterpolation::Gaussian).unwrap();
        let p = sub_bin_peak(&[0.0, 2.0, 1.0, 0.0], PeakInterpolation::Parabolic).unwrap();
        assert_eq!(z, p);
        assert!(z.position > 1.0 && z.position < 1.5);
        // A NaN elsewhere does not hide the peak.
        let n = sub_bin_peak(&[f64::NAN, 1.0, 3.0, 1.0], PeakInterpolation::Gaussian).unwrap();
        assert!((n.position - 2.0).abs() < 1e-12);
    }
}
