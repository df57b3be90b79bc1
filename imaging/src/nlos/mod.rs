//! Non-line-of-sight (NLOS) imaging: seeing a hidden scene through the transient light it sends
//! back to a relay wall.
//!
//! - Geometry: [`RelayWall`] (a point cloud with normals: planar, tilted, disconnected, curved,
//!   or measured), [`VolumeGrid`] (the hidden volume, sized from the data's time window by
//!   [`VolumeGrid::for_path_window`]).
//! - The forward model: [`TransientModel`], volume -> transient, confocal or from one laser
//!   spot, a [`LinearOperator`](clip_operators::LinearOperator) with an exact adjoint (the
//!   back-projection), so the solvers reconstruct through it.
//! - Reconstructions: [`back_project`] and [`filtered_back_project`]; for confocal scans of a
//!   planar wall ([`ConfocalScan`], read from the LCT data by [`ConfocalScan::read_lct_mat`]) the
//!   light-cone transform ([`LightConeTransform`], O'Toole et al. 2018) and f-k migration
//!   ([`FkMigration`], Lindell et al. 2019).
//! - Validation data: [`SurfaceRenderer`] renders a [`HiddenScene`]'s transient from its
//!   geometry, independently of the model and of any voxel grid ([`NlosSimulator`]).
//! - Results: [`NlosVolume`], with maximum-intensity projections and a depth map.
//!
//! Units are metres and seconds; time converts to path length with
//! [`ROUNDED_SPEED_OF_LIGHT`](clip_operators::physics::ROUNDED_SPEED_OF_LIGHT) (3e8 m/s, the value of the published codes). The frame is described in [`geometry`].

mod backprojection;
mod confocal_scan;
mod error;
mod fk_migration;
pub mod geometry;
mod hidden_scene;
mod lct;
mod lift_phasor;
mod padded_fft;
mod phasor_field;
mod pipeline;
mod rsd;
mod scenario;
mod spectral_migration;
mod surface_renderer;
mod tradeoff;
mod transient_model;
mod virtual_wave;
mod volume;
mod wall_cube_input;

pub use backprojection::{back_project, depth_laplacian, filtered_back_project};
pub use clip_common::time_axis::TimeAxis;
pub use confocal_scan::{ConfocalScan, ScanGeometry, LCT_NATIVE_BIN_S};
pub use error::NlosError;
pub use fk_migration::{fk_migration, FkMigration};
pub use geometry::{RelayWall, VolumeGrid};
pub use hidden_scene::{HiddenScene, PlanarObject, SurfaceElement};
pub use lct::{lct, LctParams, LightConeTransform, SquaredTimeResampling};
pub use lift_phasor::{lift_phasor_backprojection, lift_phasor_data, LiftPhasorParams};
pub use phasor_field::{
    hybrid_phasor_field, phasor_field, reconstruct_from_aperture, ApertureField, PhasorFieldParams,
};
pub use pipeline::{
    reconstruct, time_domain_work, write_nlos_outputs, NlosInput, NlosJob, NlosMethod, NlosRun,
    TimeDomainWork, DEPTH_THRESHOLD, NLOS_OUTPUT_FILES, TIME_DOMAIN_PAIRS_PER_THREAD_SECOND,
};
pub use scenario::{
    NlosScenario, NlosSimulator, ScenarioSize, SceneName, WallKind, MIN_SCENARIO_SIDE,
    SCENARIO_WALL_HALF_WIDTH,
};
pub use surface_renderer::{SurfaceRenderer, MAX_SURFACE_ELEMENTS};
pub use tradeoff::{
    nlos_tradeoff_figure, run_nlos_tradeoff, volume_errors, write_nlos_tradeoff, NlosTradeRow,
    TRADE_SCENARIOS,
};
pub use transient_model::{Illumination, TransientModel};
pub use virtual_wave::{BandBin, VirtualWave, WAVELENGTH_PER_SPACING};
pub use volume::{NlosVolume, VolumeAxis};
pub use wall_cube_input::MeasuredTransient;
