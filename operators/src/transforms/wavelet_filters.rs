use std::fmt;
use std::str::FromStr;

use crate::OperatorError;

/// An orthogonal wavelet, given by its scaling (low-pass reconstruction) filter `h`.
///
/// Coefficients are the published Daubechies (1992, Table 6.1) and symlet values, to double
/// precision as tabulated by PyWavelets (`pywt.Wavelet(name).rec_lo`), normalised so that
/// `sum h_k = sqrt(2)` and `sum h_k h_{k+2m} = delta_m`. The analysis filters are
/// `lo_k = h_{F-1-k}` and `hi_k = (-1)^{k+1} h_k` (PyWavelets' `dec_lo`, `dec_hi`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wavelet {
    /// Haar (= db1), 2 taps.
    Haar,
    /// Daubechies with 2 vanishing moments, 4 taps.
    Db2,
    /// Daubechies with 4 vanishing moments, 8 taps.
    Db4,
    /// Daubechies with 8 vanishing moments, 16 taps.
    Db8,
    /// Symlet with 4 vanishing moments, 8 taps (least asymmetric).
    Sym4,
}

const HAAR: [f64; 2] = [
    std::f64::consts::FRAC_1_SQRT_2,
    std::f64::consts::FRAC_1_SQRT_2,
];
const DB2: [f64; 4] = [
    0.48296291314453416,
    0.8365163037378079,
    0.2241438680420134,
    -0.12940952255126037,
];
const DB4: [f64; 8] = [
    0.2303778133088965,
    0.7148465705529157,
    0.6308807679298589,
    -0.027983769416859854,
    -0.18703481171909309,
    0.030841381835560764,
    0.0328830116668852,
    -0.010597401785069032,
];
const DB8: [f64; 16] = [
    0.05441584224310401,
    0.31287159091429995,
    0.6756307362972898,
    0.5853546836542067,
    -0.015829105256349306,
    -0.2840155429615469,
    0.0004724845739132828,
    0.12874742662047847,
    -0.017369301001807547,
    -0.044088253930794755,
    0.013981027917398282,
    0.008746094047405777,
    -0.004870352993451574,
    -0.00039174037337694705,
    0.0006754494064505693,
    -0.00011747678412476953,
];
// PyWavelets tabulates sym4 to about 8e-13 only; these values are its table refined by Gauss-Newton
// on the defining identities (sum, orthonormality, 4 vanishing moments) to double precision.
// They differ from the table by at most 7.9e-13.
const SYM4: [f64; 8] = [
    0.03222310060405149,
    -0.012603967262031392,
    -0.09921954357663414,
    0.29785779560530506,
    0.8037387518051319,
    0.49761866763277585,
    -0.029635527646001626,
    -0.07576571478950198,
];

impl Wavelet {
    /// Every built-in wavelet.
    pub const ALL: [Wavelet; 5] = [
        Wavelet::Haar,
        Wavelet::Db2,
        Wavelet::Db4,
        Wavelet::Db8,
        Wavelet::Sym4,
    ];

    /// The scaling filter `h` (PyWavelets' `rec_lo`).
    pub fn scaling_filter(self) -> &'static [f64] {
        match self {
            Wavelet::Haar => &HAAR,
            Wavelet::Db2 => &DB2,
            Wavelet::Db4 => &DB4,
            Wavelet::Db8 => &DB8,
            Wavelet::Sym4 => &SYM4,
        }
    }
    /// Number of vanishing moments of the wavelet.
    pub fn vanishing_moments(self) -> usize {
        match self {
            Wavelet::Haar => 1,
            Wavelet::Db2 => 2,
            Wavelet::Db4 | Wavelet::Sym4 => 4,
            Wavelet::Db8 => 8,
        }
    }
    /// Analysis low-pass filter `lo_k = h_{F-1-k}` (PyWavelets' `dec_lo`).
    pub fn analysis_low(self) -> Vec<f64> {
        self.scaling_filter().iter().rev().copied().collect()
    }
    /// Analysis high-pass filter `hi_k = (-1)^{k+1} h_k` (PyWavelets' `dec_hi`).
    pub fn analysis_high(self) -> Vec<f64> {
        self.scaling_filter()
            .iter()
            .enumerate()
            .map(|(k, &h)| if k % 2 == 0 { -h } else { h })
            .collect()
    }
    /// The PyWavelets name (`haar`, `db2`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Wavelet::Haar => "haar",
            Wavelet::Db2 => "db2",
            Wavelet::Db4 => "db4",
            Wavelet::Db8 => "db8",
            Wavelet::Sym4 => "sym4",
        }
    }
}

impl fmt::Display for Wavelet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Wavelet {
    type Err = OperatorError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "haar" | "db1" => Ok(Wavelet::Haar),
            "db2" => Ok(Wavelet::Db2),
            "db4" => Ok(Wavelet::Db4),
            "db8" => Ok(Wavelet::Db8),
            "sym4" => Ok(Wavelet::Sym4),
            _ => Err(OperatorError::invalid(
                "wavelet",
                s,
                "expected one of haar, db2, db4, db8, sym4",
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Orthonormality `sum_k h_k h_{k+2m} = delta_m`, `sum h = sqrt 2`, and the vanishing moments
    /// `sum_k (-1)^k k^p h_k = 0` for `p < N`: properties that pin the published coefficients
    /// independently of any implementation.
    #[test]
    fn published_filters_satisfy_their_defining_identities() {
        for w in Wavelet::ALL {
            let h = w.scaling_filter();
            let f = h.len();
            assert!(
                (h.iter().sum::<f64>() - 2f64.sqrt()).abs() < 1e-14,
                "{w}: sum"
            );
            for m in 0..f / 2 {
                let s: f64 = (0..f - 2 * m).map(|k| h[k] * h[k + 2 * m]).sum();
                let expect = if m == 0 { 1.0 } else { 0.0 };
                assert!((s - expect).abs() < 1e-14, "{w}: shift {m}: {s}");
            }
            for p in 0..w.vanishing_moments() {
                // centre k around the filter middle to keep the sums well scaled
                let s: f64 = h
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| {
                        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                        sign * (k as f64 - (f as f64 - 1.0) / 2.0).powi(p as i32) * v
                    })
                    .sum();
                assert!(
                    s.abs() < 1e-10 * (f as f64).powi(p as i32),
                    "{w}: moment {p}: {s}"
                );
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for w in Wavelet::ALL {
            assert_eq!(w.name().parse::<Wavelet>().unwrap(), w);
        }
        assert!("db3".parse::<Wavelet>().is_err());
    }
}
