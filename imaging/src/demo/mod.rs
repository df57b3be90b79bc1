//! The main job: the 7-lenslet CLIP camera looking at the built-in scene (a letter T at 2 m, a
//! square at 1 m and a disc at 0.5 m, texture-less, on black), simulated with photon and read
//! noise, reconstructed as a focal stack over a depth sweep, each object's depth found from its
//! focus curve, and the all-in-focus image and depth map of a layered reconstruction.
//!
//! One pipeline shape: a [`DemoJob`] (its `Default` is the README's setting) goes through
//! [`run_demo`] with a [`Progress`](crate::progress::Progress), which returns a [`DemoRun`] (the
//! arrays and the [`DemoReport`]); [`write_demo`] writes them into an
//! [`OutputFolder`](crate::io::OutputFolder).
//!
//! The focal stack comes from one of two [`RefocusMethod`]s. The default,
//! [`RefocusMethod::Layered`], solves the scene once as non-negative TV layers at the sweep
//! depths (`f = sum_j F(d_j) h_j`: the light-field model of a scene of fronto-parallel planes)
//! and renders the photograph focused at each depth by shift and add over the views
//! ([`ClipCamera::refocus_layers`](crate::clip_camera::ClipCamera::refocus_layers)): each object
//! sharp at its own depth and blurred by the row of views elsewhere.
//! [`RefocusMethod::PerDepth`] inverts the refocused-image model `f = F(d) h` at each depth
//! (the paper's shortcut to one refocused image, warm-started across the sweep): with three
//! objects at three depths and 18x compression, the objects out of focus at `d` are data that
//! no image at `d` explains, and at the default size they come out as streaks, not blur (the
//! README gives the figures).

mod job;
mod report;
mod run;
mod write;

pub use job::{DemoJob, RefocusMethod};
pub use report::{DemoReport, DepthRecord, ObjectRecord, SolverRecord, DEMO_REPORT_SCHEMA};
pub use run::{demo_memory_bytes, run_demo, DemoRun, MIN_DEMO_SIZE, OBJECT_NAMES, SWEEP_DIOPTRES};
pub use write::write_demo;
