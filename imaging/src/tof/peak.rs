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
    /// The centroid `sum k h_k / sum h_k` over the `2 half_width + 1` bins around the largest,
    /// the window re-centred once on the first estimate. For a pulse under Poisson noise without
    /// background this is the maximum-likelihood position (the mean arrival time), so with a
    /// window of 3-4 pulse widths it comes near the Cramer-Rao bound where the 3-bin fits use
    /// only the top of the pulse; background and read noise inside the window bias it towards
    /// the window's centre. Falls back to the largest bin where the window's sum is not positive.
    Centroid {
        /// Bins on each side of the centre.
        half_width: usize,
    },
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
    if let PeakInterpolation::Centroid { half_width } = method {
        return Some(centroid(h, k, half_width).map_or(nearest, |position| Peak {
            position,
            height: h0,
        }));
    }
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

/// The centroid of the finite values of `h` within `half_width` bins of `k`, then of the window
/// around that estimate; `None` when a window's sum is not positive.
fn centroid(h: &[f64], k: usize, half_width: usize) -> Option<f64> {
    let mean_around = |c: usize| {
        let (lo, hi) = (
            c.saturating_sub(half_width),
            (c + half_width).min(h.len() - 1),
        );
        let (mut sum, mut moment) = (0.0, 0.0);
        for (i, &v) in h[lo..=hi].iter().enumerate().filter(|(_, v)| v.is_finite()) {
            sum += v;
            moment += (lo + i) as f64 * v;
        }
        (sum > 0.0).then(|| moment / sum)
    };
    let first = mean_around(k)?;
    mean_around(first.round().clamp(0.0, (h.len() - 1) as f64) as usize)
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
    fn the_centroid_finds_a_wide_pulse_and_a_square_one() {
        let method = PeakInterpolation::Centroid { half_width: 10 };
        for i in 0..20 {
            let centre = 30.0 + i as f64 / 20.0;
            let h = gaussian(64, centre, 2.5, 7.0);
            let c = sub_bin_peak(&h, method).unwrap();
            // A window of 4 sigma each side: the tails cut off unevenly pull it by < 5e-4 bins.
            assert!((c.position - centre).abs() < 5e-4, "{centre}: {c:?}");
        }
        // A flat-topped return, which no parabola fits: its middle.
        let mut square = vec![0.0; 40];
        square[10..17].iter_mut().for_each(|v| *v = 2.0);
        let c = sub_bin_peak(&square, method).unwrap();
        assert!((c.position - 13.0).abs() < 1e-12);
        // At the edge the window is cut; a non-positive window falls back to the largest bin.
        let c = sub_bin_peak(&[5.0, -9.0, 0.0], method).unwrap();
        assert_eq!(c.position, 0.0);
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
