//! [`Progress`]: how a pipeline tells its caller how far it is, over the [`Stage`]s it runs. The
//! command-line tool draws bars from it, a test can record it, and a caller that does not care
//! passes [`Silent`].

use std::fmt;

/// A step of a pipeline, as its progress reports name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Reading the input files.
    Read,
    /// Rectifying a streak image and cutting it into the lenslets' lines (LIFT).
    RectifyAndCut,
    /// Estimating an operator norm for the solver's step sizes.
    OperatorNorm,
    /// An iterative solve (one unit per iteration).
    Solve,
    /// Cropping, normalising and unwarping a solved cube (LIFT).
    CropAndUnwarp,
    /// Simulating the camera's measurements of a built-in scene.
    Simulate,
    /// Reconstructing the scene as fronto-parallel layers, one per sweep depth.
    LayeredSolve,
    /// Refocusing over the sweep (one unit per depth).
    Refocus,
    /// The fast adjoint approximation.
    Adjoint,
    /// Writing the output files.
    Write,
    /// A trade-off sweep's configurations (one unit per configuration).
    TradeoffSweep,
}

impl Stage {
    /// Every stage, in the order a pipeline runs them.
    pub const ALL: [Stage; 11] = [
        Stage::Read,
        Stage::RectifyAndCut,
        Stage::OperatorNorm,
        Stage::Solve,
        Stage::CropAndUnwarp,
        Stage::Simulate,
        Stage::LayeredSolve,
        Stage::Refocus,
        Stage::Adjoint,
        Stage::Write,
        Stage::TradeoffSweep,
    ];

    /// Its name in reports and progress displays (lower case, words joined by spaces).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Read => "read",
            Stage::RectifyAndCut => "rectify and cut",
            Stage::OperatorNorm => "operator norm",
            Stage::Solve => "solve",
            Stage::CropAndUnwarp => "crop and unwarp",
            Stage::Simulate => "simulate",
            Stage::LayeredSolve => "layered solve",
            Stage::Refocus => "refocus",
            Stage::Adjoint => "adjoint approximation",
            Stage::Write => "write files",
            Stage::TradeoffSweep => "trade-off sweep",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Receives a pipeline's progress: `update(stage, done, total)` with `done = 0` when `stage`
/// begins, then after each of its `total` units of work (a stage that is one call has
/// `total = 1`). Stages arrive in the pipeline's order, each at most once from `0` to `total`.
pub trait Progress {
    /// `done` of `total` units of `stage` are finished.
    fn update(&mut self, stage: Stage, done: usize, total: usize);
}

/// Ignores progress.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn update(&mut self, _stage: Stage, _done: usize, _total: usize) {}
}

/// Any `FnMut(stage, done, total)` receives progress.
impl<F: FnMut(Stage, usize, usize)> Progress for F {
    fn update(&mut self, stage: Stage, done: usize, total: usize) {
        self(stage, done, total)
    }
}
