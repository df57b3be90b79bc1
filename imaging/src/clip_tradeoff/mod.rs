//! The CLIP speed-accuracy trade-off (`clip bench tradeoff`): what each second of compute buys.
//! On two fixed CLIP problems (the 7-lenslet refocused image of the built-in scene at about 18x
//! compression, and a single-pixel camera at 25 % sampling) it sweeps solver x prior x iteration
//! budget x precision, plus the adjoint approximation; on a ToF-CLIP snapshot of the built-in
//! boxes scene, the whole pipeline (`reconstruct_tof`) with the adjoint and with PDHG (TV,
//! non-negative TV), ADMM (non-negative TV) and FISTA (non-negative L1) at each budget and
//! precision, scored on the time-gain compensated transient cube against the rendered truth.
//!
//! The pipeline shape of [`demo`](crate::demo): a [`TradeoffJob`] goes through [`run_tradeoff`]
//! with a [`Progress`](crate::progress::Progress); [`write_tradeoff`] writes `tradeoff.csv` and
//! `tradeoff.png` (PSNR against time, log time axis, Pareto front marked). The NLOS trade-off is
//! [`nlos::run_nlos_tradeoff`](crate::nlos::run_nlos_tradeoff).

mod problems;
mod run;
mod sweep;
mod write;

pub use run::{run_tradeoff, TradeoffJob, TradeoffRow, TradeoffRun};
pub use write::write_tradeoff;
