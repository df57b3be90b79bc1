//! [`DemoJob`]: every setting of the main job, and [`RefocusMethod`].

use serde::{Deserialize, Serialize};

/// How the demo's focal stack is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RefocusMethod {
    /// Solve the scene once as non-negative TV layers at the sweep depths, then render the
    /// photograph focused at each depth by shift and add over the views.
    Layered,
    /// Invert `f = F(d) h` with non-negative TV at each depth, warm-started from the previous
    /// depth.
    PerDepth,
}

clip_operators::named_variants!(RefocusMethod, "refocus method", {
    Layered => "layered", "one layered solve, then each depth's photograph by shift and add",
    PerDepth => "per-depth", "one solve of the refocused-image model per depth, warm-started",
});

/// Every setting of the main job; the report echoes it, so a run can be repeated from its
/// report. `Default` is the README's setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoJob {
    /// Image side n (n x n reference image, n detector bins per lenslet), at least 16.
    pub size: usize,
    /// Photons per unit radiance (brightness; the noise falls as its square root).
    pub photons: f64,
    /// Read noise, photons.
    pub read_noise: f64,
    /// Noise seed.
    pub seed: u64,
    /// How the focal stack is made.
    pub refocus: RefocusMethod,
    /// TV weight of the layered solve.
    pub layer_weight: f64,
    /// Iteration cap of the layered solve.
    pub layer_iters: usize,
    /// Relative-change tolerance of the layered solve (0: every iteration runs).
    pub layer_tol: f64,
    /// TV weight of the per-depth solves ([`RefocusMethod::PerDepth`]).
    pub weight: f64,
    /// Iteration cap per depth ([`RefocusMethod::PerDepth`]).
    pub iters: usize,
    /// Relative-change tolerance per depth ([`RefocusMethod::PerDepth`]).
    pub tol: f64,
    /// Also run the per-depth sweep from cold starts, to measure what warm starts save
    /// ([`RefocusMethod::PerDepth`] only).
    pub compare_cold: bool,
}

impl Default for DemoJob {
    /// n = 128, 50 photons per unit radiance, 5 photons of read noise, seed 7; the layered focal
    /// stack with TV weight 0.5, solved to a relative change of 2e-4 (at most 4000 iterations;
    /// about 1900 at n = 128); per-depth solves (when chosen) with weight 5, at most 1000
    /// iterations, tolerance 1e-3. At weight 0.2 the solve does not settle in 3000 iterations and
    /// single pixels at the edge of the field of view (on the lenslets' shortest chords, where
    /// noise is least averaged) grow to 0.3.
    fn default() -> Self {
        DemoJob {
            size: 128,
            photons: 50.0,
            read_noise: 5.0,
            seed: 7,
            refocus: RefocusMethod::Layered,
            layer_weight: 0.5,
            layer_iters: 4000,
            layer_tol: 2e-4,
            weight: 5.0,
            iters: 1000,
            tol: 1e-3,
            compare_cold: false,
        }
    }
}
