//! The catalogue of every built-in prior: one list, built at any image size, that the prox
//! tests, the no-allocation test and the property tests iterate over, as the operators'
//! catalogue is for operators.
//!
//! Adding a prior to clip is its file plus one entry here; a test reads the crate's sources and
//! fails when a type that implements [`Prox`] has no entry.
//!
//! ```
//! use clip_operators::catalogue::CatalogueSizes;
//! use clip_priors::catalogue::builtin;
//! let entries = builtin::<f64>(&CatalogueSizes::small(), 1);
//! assert!(entries.iter().any(|e| e.kind == "GroupL21"));
//! for e in &entries {
//!     assert!(e.prior.is_ok(), "{}: {:?}", e.label, e.prior.as_ref().err());
//! }
//! ```

use clip_operators::catalogue::{kind_of, CatalogueSizes};
use clip_operators::random::Xoshiro256PlusPlus;
use clip_operators::transforms::Wavelet;
use clip_operators::{RealScalar, Scalar};

use crate::{
    ApproximationBand, BoxConstraint, GroupL21, L1Data, L1Norm, L2Ball, L2Data, NonNegativeL1,
    PriorError, Prox, SeparableSum, SquaredL2, ThresholdKind, TotalVariation, TvNorm, TvParams,
    WaveletL1, WaveletShrinkage,
};

/// One configuration of one built-in prior.
#[derive(Debug)]
pub struct Entry<T: Scalar> {
    /// The type that implements [`Prox`], derived from the prior's type (what the coverage test
    /// matches).
    pub kind: &'static str,
    /// What this configuration is (`"TotalVariation isotropic"`).
    pub label: String,
    /// The length of the vectors it acts on at these sizes.
    pub len: usize,
    /// Relative accuracy of its prox: the precision's for closed forms, the stopping rule's for
    /// a prox computed by an iteration (what `check_prox` may be asked to hold).
    pub tolerance: f64,
    /// The prior, or why these sizes are refused (a wavelet on an odd size).
    pub prior: Result<Box<dyn Prox<T>>, PriorError>,
}

/// A list being built: `add` records a result under its label, its kind derived from its type.
struct Builder<T: Scalar> {
    entries: Vec<Entry<T>>,
}

impl<T: Scalar> Builder<T> {
    fn add<P: Prox<T> + 'static>(
        &mut self,
        label: &str,
        len: usize,
        tolerance: f64,
        prior: Result<P, PriorError>,
    ) {
        self.entries.push(Entry {
            kind: kind_of::<P>(),
            label: label.to_string(),
            len,
            tolerance,
            prior: prior.map(|p| Box::new(p) as Box<dyn Prox<T>>),
        });
    }
}

/// The closed forms' tolerance (`check_prox` raises it to `1000 eps` of the precision).
const EXACT: f64 = 1e-9;

/// The halves of a [`SeparableSum`] entry: `0.4 ||z_1||_1 + indicator(z_2 >= 0)`, static so that
/// the sum can borrow them for as long as the entry lives.
static HALF_L1: L1Norm = L1Norm { lambda: 0.4 };
static HALF_NON_NEGATIVE: BoxConstraint = BoxConstraint {
    lo: 0.0,
    hi: f64::INFINITY,
};

/// Every built-in prior that takes real and complex vectors, at `sizes` (vectors of one image's
/// pixels), with random data (`y` of the data terms) drawn from `seed`. The priors of real images
/// only: see [`builtin_real`].
pub fn builtin<T: Scalar>(sizes: &CatalogueSizes, seed: u64) -> Vec<Entry<T>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let n = sizes.image[0] * sizes.image[1];
    let mut b = Builder {
        entries: Vec::new(),
    };
    b.add("L1Norm", n, EXACT, L1Norm::new(0.7));
    b.add("SquaredL2", n, EXACT, SquaredL2::new(1.3));
    b.add("L2Ball", n, EXACT, L2Ball::new(2.0));
    b.add("GroupL21, pairs", n, EXACT, GroupL21::new(0.6, 2));
    b.add(
        "BoxConstraint [-0.5, 1]",
        n,
        EXACT,
        BoxConstraint::new(-0.5, 1.0),
    );
    b.add(
        "BoxConstraint x >= 0",
        n,
        EXACT,
        Ok(BoxConstraint::non_negative()),
    );
    b.add(
        "L1Data",
        n,
        EXACT,
        L1Data::new(rng.uniform_vector::<T>(n), 0.8),
    );
    b.add(
        "L2Data",
        n,
        EXACT,
        L2Data::new(rng.uniform_vector::<T>(n), 1.7),
    );
    b.add(
        "WaveletL1 db2, 1 level",
        n,
        EXACT,
        WaveletL1::<T>::new(
            sizes.image,
            Wavelet::Db2,
            1,
            0.3,
            ApproximationBand::Penalised,
        ),
    );
    let half = n / 2;
    b.add(
        "SeparableSum(L1Norm, x >= 0)",
        n,
        EXACT,
        SeparableSum::new(vec![
            (half, &HALF_L1 as &dyn Prox<T>),
            (n - half, &HALF_NON_NEGATIVE as &dyn Prox<T>),
        ]),
    );
    b.entries
}

/// The priors of real vectors only (TV and wavelet shrinkage, priors of real images; the
/// non-negative L1 norm, whose domain is real), at `sizes`.
pub fn builtin_real<R: RealScalar>(sizes: &CatalogueSizes) -> Vec<Entry<R>> {
    let n = sizes.image[0] * sizes.image[1];
    let mut b = Builder {
        entries: Vec::new(),
    };
    b.add("NonNegativeL1", n, EXACT, NonNegativeL1::new(0.5));
    // TV's prox is an iteration: run to a tight duality gap, and held to that accuracy.
    let tight = TvParams::duality_gap(1e-10, 20_000);
    for (label, norm) in [
        ("TotalVariation isotropic", TvNorm::Isotropic),
        ("TotalVariation anisotropic", TvNorm::Anisotropic),
    ] {
        b.add(
            label,
            n,
            1e-5,
            TotalVariation::new(sizes.image, 0.2, norm).map(|tv| tv.with_params(tight)),
        );
    }
    b.add(
        "WaveletShrinkage db2, 1 level, soft",
        n,
        1e-7,
        WaveletShrinkage::new(sizes.image, Wavelet::Db2, 1, ThresholdKind::Soft, 0.4),
    );
    b.entries
}
