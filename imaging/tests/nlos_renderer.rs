//! The independent NLOS renderer against the transient model where both are exact, against a
//! closed form for an extended surface, and against the model on the built-in scenes (close,
//! but not the same data).

use std::sync::Arc;

use clip_imaging::nlos::*;
use clip_operators::embodiments::TemporalResponse;
use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;
use clip_operators::LinearOperator;

fn spot() -> Illumination {
    Illumination::Spot {
        position: [0.05, 0.0, 0.0],
        normal: [0.0, 0.0, 1.0],
    }
}

/// The transient model (with the pulse when `sigma > 0`) of one voxel of albedo 1.
fn model_of_one_voxel(
    wall: &Arc<RelayWall>,
    grid: VolumeGrid,
    voxel: usize,
    illumination: Illumination,
    time: TimeAxis,
    sigma: f64,
) -> Vec<f64> {
    let model = TransientModel::new(wall.clone(), grid, illumination, time, true).unwrap();
    let mut x = vec![0.0; grid.len()];
    x[voxel] = 1.0;
    let y: Vec<f64> = model.apply_alloc(&x);
    if sigma == 0.0 {
        return y;
    }
    TemporalResponse::gaussian(vec![wall.len(), time.bins], sigma)
        .unwrap()
        .apply_alloc(&y)
}

/// `(sum, mean, variance)` of one wall point's line, in bins.
fn moments(line: &[f64]) -> (f64, f64, f64) {
    let s: f64 = line.iter().sum();
    let m = line
        .iter()
        .enumerate()
        .map(|(j, v)| j as f64 * v)
        .sum::<f64>()
        / s;
    let var = line
        .iter()
        .enumerate()
        .map(|(j, v)| (j as f64 - m).powi(2) * v)
        .sum::<f64>()
        / s;
    (s, m, var)
}

/// One point scatterer on a voxel centre: without a pulse the renderer and the model are the
/// same sums (the path shared between two bins), equal to rounding; with the pulse both keep
/// each wall point's energy and mean arrival, and the model's variance is the renderer's plus
/// the interpolation's `f (1 - f)`. Planar, curved and disconnected walls, confocal and spot.
#[test]
fn a_rendered_point_on_a_voxel_centre_is_the_models_voxel() {
    let grid = VolumeGrid::new([5, 4, 6], [-0.2, -0.15, 0.4], [0.08, 0.1, 0.07]).unwrap();
    let voxel = (3 * 4 + 1) * 6 + 4;
    let [_, ny, nx] = grid.dims;
    let position = grid.position(voxel / (ny * nx), (voxel / nx) % ny, voxel % nx);
    let scene = HiddenScene {
        objects: Vec::new(),
        points: vec![(position, 1.0)],
    };
    let time = TimeAxis::from_path_lengths(400, 0.006, 0.3, ROUNDED_SPEED_OF_LIGHT).unwrap();
    let walls = [
        RelayWall::planar(6, 0.4).unwrap(),
        RelayWall::cylinder(6, 0.4, 0.7).unwrap(),
        RelayWall::disconnected(6, 0.4, 0.2).unwrap(),
    ];
    let sigma = 1.5;
    for wall in walls {
        let wall = Arc::new(wall);
        for illumination in [Illumination::Confocal, spot()] {
            let exact = model_of_one_voxel(&wall, grid, voxel, illumination, time, 0.0);
            let rendered = SurfaceRenderer::new(0.01, 0.0)
                .unwrap()
                .render(&scene, &wall, illumination, &time)
                .unwrap();
            let peak = exact.iter().copied().fold(0.0, f64::max);
            assert!(peak > 0.0);
            let worst = exact
                .iter()
                .zip(&rendered)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            // The same products of square roots and cosines in another order: rounding.
            assert!(
                worst < 1e-12 * peak,
                "{illumination:?}: {worst:e} of {peak:e}"
            );

            let model = model_of_one_voxel(&wall, grid, voxel, illumination, time, sigma);
            let rendered = SurfaceRenderer::new(0.01, sigma)
                .unwrap()
                .render(&scene, &wall, illumination, &time)
                .unwrap();
            let nt = time.bins;
            let mut lit = 0;
            for p in 0..wall.len() {
                let (a, b) = (
                    &model[p * nt..(p + 1) * nt],
                    &rendered[p * nt..(p + 1) * nt],
                );
                let (sa, ma, va) = moments(a);
                if sa == 0.0 {
                    assert!(b.iter().all(|v| *v == 0.0), "point {p} lit in one only");
                    continue;
                }
                lit += 1;
                let (sb, mb, vb) = moments(b);
                // The arrival's fractional bin, from the model's mean (the interpolation and
                // the symmetric kernel keep it).
                let f = ma - ma.floor();
                assert!(
                    (sa - sb).abs() < 1e-12 * sa,
                    "point {p}: energy {sa} vs {sb}"
                );
                // The renderer's Gaussian is cut at 4 sigma around the exact arrival, the
                // model's at whole bins: tails of about 6e-5 of the energy, which move the mean
                // by under 2e-3 bins and the variance by under 1e-2 bins^2.
                assert!((ma - mb).abs() < 2e-3, "point {p}: mean {ma} vs {mb}");
                assert!(
                    (va - vb - f * (1.0 - f)).abs() < 1e-2,
                    "point {p}: variance {va} vs {vb} + {}",
                    f * (1.0 - f)
                );
            }
            assert!(lit > wall.len() / 2, "{illumination:?}: {lit} lit points");
        }
    }
}

/// A 0.2 m square Lambertian patch 0.5 m straight ahead of a confocal wall point: paths up to
/// the inscribed disc's rim come from whole annuli, where the energy arriving within radius `r`
/// is `rho z^4 / 3 (z^-6 - r^-6)` (`rho / pi` times `cos^4 / r^4` over the annulus
/// `2 pi r dr`). With no pulse, the sum of bins `0..=K` is that energy averaged over the fractional
/// bins `K..K+1` (the two-bin split is a ramp in the cumulative sum).
#[test]
fn a_rendered_patch_matches_the_closed_form_of_its_annuli() {
    let (z, half, rho) = (0.5, 0.1, 0.7);
    let mut patch = PlanarObject::patch([0.0, 0.0, z], 2.0 * half, 2.0 * half, 0.0).unwrap();
    patch.albedo = rho;
    let scene = HiddenScene {
        objects: vec![patch],
        points: Vec::new(),
    };
    let wall = RelayWall::new(
        vec![[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.3, 0.0]],
        vec![[0.0, 0.0, 1.0]; 3],
    )
    .unwrap();
    let time = TimeAxis::from_path_lengths(60, 0.0005, 0.995, ROUNDED_SPEED_OF_LIGHT).unwrap();
    let y = SurfaceRenderer::new(0.0005, 0.0)
        .unwrap()
        .render(&scene, &wall, Illumination::Confocal, &time)
        .unwrap();
    let cumulative = |s: f64| {
        let r = 0.5 * (time.first_path_m() + s * time.bin_m());
        if r <= z {
            0.0
        } else {
            rho * z.powi(4) / 3.0 * (z.powi(-6) - r.powi(-6))
        }
    };
    let rim = (2.0 * (z * z + half * half).sqrt() - time.first_path_m()) / time.bin_m();
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    for (k, v) in y[..time.bins].iter().enumerate() {
        sum += v;
        if (k + 1) as f64 >= rim {
            break;
        }
        // Simpson's rule on the closed form over the bin (smooth there: error ~1e-12).
        let n = 200;
        let h = 1.0 / n as f64;
        let mut avg = cumulative(k as f64) + cumulative(k as f64 + 1.0);
        for i in 1..n {
            avg += if i % 2 == 1 { 4.0 } else { 2.0 } * cumulative(k as f64 + i as f64 * h);
        }
        avg *= h / 3.0;
        if avg > 0.0 {
            worst = worst.max((sum - avg).abs() / avg);
            checked += 1;
        }
    }
    eprintln!("patch: {checked} cumulative bins, worst relative error {worst:.2e}");
    assert!(checked >= 20, "{checked}");
    // Half-millimetre elements by the midpoint rule: the ramp's kinks cross cells, an error of
    // order the cell over the annulus width, under 1e-3 of the energy.
    assert!(worst < 1e-3, "worst {worst:e}");
}

/// On the built-in scenes the rendered transient is close to the model-matched one (same scene,
/// so strongly correlated) but not the same data: the surfaces are Lambertian elements off the
/// voxel grid, with the pulse at each element's own arrival.
#[test]
fn rendered_scenes_are_close_to_the_model_but_not_its_data() {
    let size = ScenarioSize {
        wall_side: 12,
        bins: 256,
        bin_s: 32e-12,
        voxels: 12,
    };
    for (scene, wall) in TRADE_SCENARIOS {
        let s = NlosScenario::builtin(scene, wall, size).unwrap();
        let a = s.simulate(NlosSimulator::Rendered, None, 1).unwrap();
        let b = s.simulate(NlosSimulator::ModelMatched, None, 1).unwrap();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let corr = dot / (norm(&a) * norm(&b));
        // Least-squares scale of b onto a, then the relative difference left.
        let scale = dot / norm(&b).powi(2);
        let diff: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - scale * y).collect();
        let rel = norm(&diff) / norm(&a);
        eprintln!(
            "{} / {}: correlation {corr:.4}, relative difference {rel:.3}",
            scene.name(),
            wall.name()
        );
        assert!(a.iter().all(|v| v.is_finite() && *v >= 0.0));
        // Measured 0.82-0.86 and 0.51-0.58 (12^3 voxels of 91 mm: the model's transient is a
        // sum of separate voxel arrivals, the rendering's a smooth surface integral).
        assert!(corr > 0.75, "{corr}");
        assert!(rel > 0.25, "{rel}");
    }
}

#[test]
fn bad_renderer_parameters_are_refused() {
    assert!(SurfaceRenderer::new(0.0, 1.0).is_err());
    assert!(SurfaceRenderer::new(f64::NAN, 1.0).is_err());
    assert!(SurfaceRenderer::new(0.01, -1.0).is_err());
    let s = NlosScenario::builtin(SceneName::Letter, WallKind::Planar, ScenarioSize::default())
        .unwrap();
    let err = SurfaceRenderer::new(1e-6, 1.0)
        .unwrap()
        .render(&s.scene.scene(), &s.wall, s.illumination, &s.time)
        .unwrap_err()
        .to_string();
    assert!(err.contains("surface elements"), "{err}");
}
