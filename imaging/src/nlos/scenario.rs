//! [`NlosScenario`]: the built-in NLOS experiments (a hidden scene behind a planar, curved or
//! disconnected relay wall, with its ground truth), rendered from its geometry by the
//! [`SurfaceRenderer`] or simulated through the reconstructions' [`TransientModel`]
//! ([`NlosSimulator`]).

use std::sync::Arc;

use clip_operators::algebra::Compose;
use clip_operators::embodiments::TemporalResponse;
use clip_operators::{LinearOperator, SharedOperator};

use crate::memory_budget::{bytes_of, checked_product, memory_shortfall};
use crate::noise::SensorNoise;

use super::{
    ConfocalScan, HiddenScene, Illumination, NlosError, NlosVolume, PlanarObject, RelayWall,
    SurfaceRenderer, TimeAxis, TransientModel, VolumeGrid,
};

/// The fewest wall points and voxels per side of a built-in scenario.
pub const MIN_SCENARIO_SIDE: usize = 4;

/// The built-in hidden scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneName {
    /// The letter N, 0.4 m tall, 0.6 m from the wall, turned by 20 degrees.
    Letter,
    /// Two 0.2 m square patches, at 0.5 m and 0.8 m.
    Patches,
    /// Three point scatterers at 0.45, 0.6 and 0.8 m.
    Points,
}

clip_operators::named_variants!(SceneName, "NLOS scene", {
    Letter => "letter", "the letter N, 0.4 m tall, 0.6 m away, turned by 20 degrees",
    Patches => "patches", "two 0.2 m patches at 0.5 and 0.8 m",
    Points => "points", "three points",
});

impl SceneName {
    /// The scene's objects.
    pub fn scene(self) -> HiddenScene {
        match self {
            SceneName::Letter => HiddenScene {
                // Unwrap-free: the glyph and sizes are fixed and valid.
                objects: PlanarObject::letter('N', [0.0, 0.0, 0.6], 0.4, 20.0)
                    .into_iter()
                    .collect(),
                points: Vec::new(),
            },
            SceneName::Patches => HiddenScene {
                objects: [
                    PlanarObject::patch([-0.18, -0.1, 0.5], 0.2, 0.2, 0.0),
                    PlanarObject::patch([0.18, 0.1, 0.8], 0.2, 0.2, 0.0),
                ]
                .into_iter()
                .flatten()
                .collect(),
                points: Vec::new(),
            },
            SceneName::Points => HiddenScene {
                objects: Vec::new(),
                points: vec![
                    ([-0.2, 0.15, 0.45], 1.0),
                    ([0.15, -0.1, 0.6], 1.0),
                    ([0.05, 0.2, 0.8], 1.0),
                ],
            },
        }
    }
}

/// The built-in relay walls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallKind {
    /// A plane at `z = 0`.
    Planar,
    /// A cylinder section of radius 0.8 m bulging towards the scene.
    Curved,
    /// Two panels with a 0.2 m gap.
    Disconnected,
}

clip_operators::named_variants!(WallKind, "relay wall", {
    Planar => "planar", "a plane (confocal scan, so every method applies)",
    Curved => "curved", "a cylinder section (laser spot)",
    Disconnected => "disconnected", "two panels with a gap (laser spot)",
});

/// How a built-in scenario's transient is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NlosSimulator {
    /// From the scene's geometry by the [`SurfaceRenderer`]: Lambertian surface elements finer
    /// than any reconstruction grid, the pulse at each element's exact arrival; independent of
    /// the reconstructions' model (the honest test).
    Rendered,
    /// Through the reconstructions' own [`TransientModel`] on the truth's voxels (the inverse
    /// crime: a method that inverts that model on that grid sees exactly its own data).
    ModelMatched,
}

clip_operators::named_variants!(NlosSimulator, "NLOS simulator", {
    Rendered => "rendered", "rendered from the scene's geometry, independent of every reconstruction",
    ModelMatched => "model-matched", "through the reconstructions' transient model on the truth's voxels",
});

/// The sizes of a built-in scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioSize {
    /// Wall points per side (the wall is 1 m x 1 m).
    pub wall_side: usize,
    /// Time bins.
    pub bins: usize,
    /// Bin width, seconds.
    pub bin_s: f64,
    /// Voxels per side of the ground-truth (and back-projection) volume.
    pub voxels: usize,
}

impl Default for ScenarioSize {
    /// 32 x 32 wall points, 512 bins of 16 ps (the LCT data after its two halvings), 32^3 voxels.
    fn default() -> Self {
        ScenarioSize {
            wall_side: 32,
            bins: 512,
            bin_s: 16e-12,
            voxels: 32,
        }
    }
}

/// A built-in NLOS experiment: wall, illumination, time axis, volume and ground truth.
#[derive(Debug, Clone)]
pub struct NlosScenario {
    /// The scene.
    pub scene: SceneName,
    /// The wall's kind.
    pub wall_kind: WallKind,
    /// The wall.
    pub wall: Arc<RelayWall>,
    /// Confocal for the planar wall (so LCT and f-k apply), a laser spot at the origin otherwise.
    pub illumination: Illumination,
    /// The time axis (bin 0 at zero path).
    pub time: TimeAxis,
    /// The ground-truth grid: lateral samples at the wall's `x, y`, depth 0.3 - 1.0 m.
    pub grid: VolumeGrid,
    /// The albedo on `grid`.
    pub truth: NlosVolume,
    /// The sensor's Gaussian response, standard deviation in bins.
    pub pulse_sigma_bins: f64,
    /// The side of the rendered surface elements, metres: an eighth of the wall spacing, at
    /// most half the path per bin, at least 1 mm.
    pub render_sample_m: f64,
}

/// Half the side of the built-in walls, metres.
pub const SCENARIO_WALL_HALF_WIDTH: f64 = 0.5;

impl NlosScenario {
    /// The scenario of `scene` behind `wall` at `size`.
    ///
    /// # Errors
    /// Sizes too small (fewer than 4 wall points or voxels per side, no bins) or a bin that is
    /// not positive.
    pub fn builtin(
        scene: SceneName,
        wall_kind: WallKind,
        size: ScenarioSize,
    ) -> Result<Self, NlosError> {
        if size.wall_side < MIN_SCENARIO_SIDE || size.voxels < MIN_SCENARIO_SIDE {
            return Err(NlosError::invalid(
                "scenario size",
                format!(
                    "{} wall points, {} voxels per side",
                    size.wall_side, size.voxels
                ),
                format!("needs at least {MIN_SCENARIO_SIDE} of each per side"),
            ));
        }
        // The wall's positions (3 f64 per point) and the transient `[points, bins]` of f64, clean
        // and noisy.
        let side = size.wall_side as u64;
        let per_point = (size.bins as u64)
            .checked_mul(2)
            .and_then(|b| b.checked_add(3));
        let need = per_point.and_then(|p| bytes_of(checked_product(&[side, side, p]), 8));
        if let Some(why) = memory_shortfall(need) {
            return Err(NlosError::invalid(
                "scenario size",
                format!("{0} x {0} wall points, {1} bins", size.wall_side, size.bins),
                why,
            ));
        }
        let h = SCENARIO_WALL_HALF_WIDTH;
        let wall = match wall_kind {
            WallKind::Planar => RelayWall::planar(size.wall_side, h)?,
            WallKind::Curved => RelayWall::cylinder(size.wall_side, h, 0.8)?,
            WallKind::Disconnected => RelayWall::disconnected(size.wall_side, h, 0.2)?,
        };
        let illumination = match wall_kind {
            WallKind::Planar => Illumination::Confocal,
            _ => Illumination::Spot {
                position: [0.0, 0.0, 0.0],
                normal: [0.0, 0.0, 1.0],
            },
        };
        let time = TimeAxis::new(size.bins, size.bin_s, 0.0)?.rounded();
        let n = size.voxels;
        let dxy = 2.0 * h / (n - 1) as f64;
        let dz = 0.7 / (n - 1) as f64;
        let grid = VolumeGrid::new([n, n, n], [-h, -h, 0.3], [dxy, dxy, dz])?;
        let truth = scene.scene().voxelise(&grid);
        Ok(NlosScenario {
            scene,
            wall_kind,
            wall: Arc::new(wall),
            illumination,
            time,
            grid,
            truth,
            pulse_sigma_bins: 1.5,
            render_sample_m: (2.0 * h / (size.wall_side - 1) as f64 / 8.0)
                .min(0.5 * time.bin_m())
                .max(1e-3),
        })
    }

    /// The three-bounce model on `grid` (falloff on).
    ///
    /// # Errors
    /// Never for a built-in scenario.
    pub fn model(&self, grid: VolumeGrid, falloff: bool) -> Result<TransientModel, NlosError> {
        TransientModel::new(
            self.wall.clone(),
            grid,
            self.illumination,
            self.time,
            falloff,
        )
    }

    /// The measurement operator on `grid`: the sensor response after the model.
    ///
    /// # Errors
    /// Never for a built-in scenario.
    pub fn operator(&self, grid: VolumeGrid) -> Result<SharedOperator<f64>, NlosError> {
        let model: SharedOperator<f64> = Arc::new(self.model(grid, true)?);
        if self.pulse_sigma_bins <= 0.0 {
            return Ok(model);
        }
        let response: SharedOperator<f64> = Arc::new(TemporalResponse::gaussian(
            model.range().clone(),
            self.pulse_sigma_bins,
        )?);
        Ok(Arc::new(Compose::new(response, model)?))
    }

    /// The simulated transient `[wall points, bins]` of the scene by `simulator`, with photon
    /// noise of `photons` per unit of the largest clean sample when given (seeded).
    ///
    /// # Errors
    /// A photon level that is not positive, or a rendering too large.
    pub fn simulate(
        &self,
        simulator: NlosSimulator,
        photons: Option<f64>,
        seed: u64,
    ) -> Result<Vec<f64>, NlosError> {
        let mut y = match simulator {
            NlosSimulator::Rendered => self.render()?,
            NlosSimulator::ModelMatched => {
                self.operator(self.grid)?.apply_alloc(&self.truth.values)
            }
        };
        if let Some(level) = photons {
            let peak = y.iter().copied().fold(0.0, f64::max);
            if peak > 0.0 {
                let noise = SensorNoise::new(level / peak, 0.0)?;
                noise.apply(&mut y, seed);
            }
        }
        Ok(y)
    }

    /// The clean transient rendered from the scene's geometry by the [`SurfaceRenderer`] with
    /// elements of [`NlosScenario::render_sample_m`] and the scenario's pulse.
    ///
    /// # Errors
    /// A rendering too large.
    pub fn render(&self) -> Result<Vec<f64>, NlosError> {
        SurfaceRenderer::new(self.render_sample_m, self.pulse_sigma_bins)?.render(
            &self.scene.scene(),
            &self.wall,
            self.illumination,
            &self.time,
        )
    }

    /// The transient as a [`ConfocalScan`] (planar confocal scenarios only).
    ///
    /// # Errors
    /// A non-planar or non-confocal scenario, or data of the wrong length.
    pub fn confocal_scan(&self, data: Vec<f64>) -> Result<ConfocalScan, NlosError> {
        if self.wall_kind != WallKind::Planar || self.illumination != Illumination::Confocal {
            return Err(NlosError::invalid(
                "scenario",
                self.wall_kind.name(),
                "LCT and f-k need a confocal scan of a planar wall",
            ));
        }
        let n = self.wall.grid().map_or(0, |g| g[0]);
        ConfocalScan::new(
            data,
            n,
            self.time.bins,
            SCENARIO_WALL_HALF_WIDTH,
            self.time.dt_s,
        )
    }
}
