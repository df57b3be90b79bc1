//! NLOS: the transient model's adjoint, closed forms of single returns, back-projection, LCT
//! against the published code's operators (under Octave), f-k against the Python peer, the
//! built-in scenarios, and bad input.

use std::path::PathBuf;
use std::sync::Arc;

use clip_imaging::io::{read_npy, MatFile, MatValue};
use clip_imaging::nlos::*;
use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;
use clip_operators::testing::check_operator;
use clip_operators::LinearOperator;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/nlos")
        .join(name)
}

fn small_grid() -> VolumeGrid {
    VolumeGrid::new([4, 3, 5], [-0.2, -0.1, 0.3], [0.1, 0.1, 0.08]).unwrap()
}

#[test]
fn transient_model_adjoint_is_exact_for_every_wall_and_illumination() {
    let walls = [
        RelayWall::planar(4, 0.3).unwrap(),
        RelayWall::tilted(4, 0.3, 20.0).unwrap(),
        RelayWall::cylinder(4, 0.3, 0.6).unwrap(),
        RelayWall::disconnected(5, 0.3, 0.2).unwrap(),
    ];
    let spot = Illumination::Spot {
        position: [0.05, 0.0, 0.0],
        normal: [0.0, 0.0, 1.0],
    };
    for wall in walls {
        let wall = Arc::new(wall);
        for illumination in [Illumination::Confocal, spot] {
            for falloff in [true, false] {
                let time =
                    TimeAxis::from_path_lengths(48, 0.04, 0.2, ROUNDED_SPEED_OF_LIGHT).unwrap();
                let model =
                    TransientModel::new(wall.clone(), small_grid(), illumination, time, falloff)
                        .unwrap();
                // Dense comparison included (60 x 16..20*48 entries), f64 and f32.
                let r64 = check_operator::<f64, _>(&model);
                assert!(r64.dot_error <= r64.rtol, "{r64:?}");
                let r32 = check_operator::<f32, _>(&model);
                assert!(r32.dot_error <= r32.rtol, "{r32:?}");
                // The operator is not trivially zero.
                let y = LinearOperator::<f64>::apply_alloc(&model, &vec![1.0; small_grid().len()]);
                assert!(y.iter().sum::<f64>() > 0.0);
            }
        }
    }
}

#[test]
fn measurement_operator_with_the_sensor_response_has_an_exact_adjoint() {
    let size = ScenarioSize {
        wall_side: 4,
        bins: 64,
        bin_s: 32e-12,
        voxels: 4,
    };
    for wall in WallKind::ALL {
        let s = NlosScenario::builtin(SceneName::Points, wall, size).unwrap();
        let op = s.operator(s.grid).unwrap();
        let r = check_operator::<f64, _>(op.as_ref());
        assert!(r.dot_error <= r.rtol, "{wall:?}: {r:?}");
    }
}

/// One voxel seen confocally from one wall point: the return lands at bin `2 r / bin` shared
/// linearly between its two neighbours, with weight `cos^2 / r^4` in total.
#[test]
fn single_confocal_return_matches_the_closed_form() {
    let wall = Arc::new(RelayWall::planar(3, 0.2).unwrap());
    let grid = VolumeGrid::new([1, 1, 1], [0.05, -0.03, 0.41], [0.01; 3]).unwrap();
    let time = TimeAxis::from_path_lengths(200, 0.007, 0.1, ROUNDED_SPEED_OF_LIGHT).unwrap();
    let model =
        TransientModel::new(wall.clone(), grid, Illumination::Confocal, time, true).unwrap();
    let y = LinearOperator::<f64>::apply_alloc(&model, &[2.0]);
    for (p, q) in wall.points().iter().enumerate() {
        let d = [0.05 - q[0], -0.03 - q[1], 0.41 - q[2]];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let cos = d[2] / r;
        let b = (2.0 * r - 0.1) / 0.007;
        let k = b.floor() as usize;
        let f = b - k as f64;
        let w = 2.0 * cos * cos / r.powi(4);
        let line = &y[p * 200..(p + 1) * 200];
        assert!((line[k] - w * (1.0 - f)).abs() < 1e-12 * w, "point {p}");
        assert!((line[k + 1] - w * f).abs() < 1e-12 * w, "point {p}");
        assert!((line.iter().sum::<f64>() - w).abs() < 1e-12 * w);
    }
}

/// From a laser spot: the path is `|l - v| + |v - p|`, the weight the two cosines over both
/// squared distances.
#[test]
fn single_spot_return_matches_the_closed_form() {
    let wall = Arc::new(RelayWall::cylinder(3, 0.2, -0.5).unwrap());
    let grid = VolumeGrid::new([1, 1, 1], [0.02, 0.04, 0.35], [0.01; 3]).unwrap();
    let time = TimeAxis::from_path_lengths(300, 0.005, 0.0, ROUNDED_SPEED_OF_LIGHT).unwrap();
    let laser = [-0.05, 0.01, 0.0];
    let ill = Illumination::Spot {
        position: laser,
        normal: [0.0, 0.0, 2.0],
    };
    let model = TransientModel::new(wall.clone(), grid, ill, time, true).unwrap();
    let y = LinearOperator::<f64>::apply_alloc(&model, &[1.0]);
    let v = [0.02, 0.04, 0.35];
    let dl = [v[0] - laser[0], v[1] - laser[1], v[2] - laser[2]];
    let rl = (dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2]).sqrt();
    for (p, (q, n)) in wall.points().iter().zip(wall.normals()).enumerate() {
        let d = [v[0] - q[0], v[1] - q[1], v[2] - q[2]];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let cos_p = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r;
        let w = (dl[2] / rl) * cos_p / (rl * rl * r * r);
        let b = (rl + r) / 0.005;
        let k = b.floor() as usize;
        let line = &y[p * 300..(p + 1) * 300];
        assert!((line[k] + line[k + 1] - w).abs() < 1e-12 * w, "point {p}");
        assert!(line[k] > 0.0 || line[k + 1] > 0.0);
    }
}

/// The wall normals of a cylinder are the analytic ones, `(sin a, 0, cos a)` with
/// `sin a = -u / R` for a wall bulging towards `+z`.
#[test]
fn curved_wall_normals_are_analytic() {
    let r = 0.8;
    let wall = RelayWall::cylinder(5, 0.4, r).unwrap();
    for (p, n) in wall.points().iter().zip(wall.normals()) {
        let want = [p[0] / r, 0.0, (1.0 - (p[0] / r).powi(2)).sqrt()];
        for a in 0..3 {
            assert!((n[a] - want[a]).abs() < 1e-6, "{p:?}: {n:?} vs {want:?}");
        }
        assert!((p[2] + r - (r * r - p[0] * p[0]).sqrt()).abs() < 1e-12);
    }
    // A measured grid gives the same normals from its points: inside to the chord's tilt
    // (neighbours 0.2 m apart in x are not symmetric in angle on a 0.8 m circle, < 0.01), at
    // the edges to the half-angle of one step (one-sided differences, < 0.13).
    let measured = RelayWall::from_grid(wall.points().to_vec(), 5, 5).unwrap();
    for (i, (a, b)) in measured.normals().iter().zip(wall.normals()).enumerate() {
        let tol = if i % 5 == 0 || i % 5 == 4 {
            0.13
        } else {
            0.015
        };
        assert!(
            (a[0] - b[0]).abs() < tol && (a[2] - b[2]).abs() < tol,
            "{i}: {a:?} {b:?}"
        );
    }
}

#[test]
fn lct_matches_the_published_operators_under_octave() {
    // make_lct_fixture.m: definePsf.m and resamplingOperator.m of the published code.
    let path = fixture("lct_fixture.mat");
    let scan = ConfocalScan::read_lct_mat(&path).unwrap();
    assert_eq!((scan.n, scan.nt), (8, 64));
    let mat = MatFile::read(&path).unwrap();
    let Some(MatValue::Array(vol)) = mat.get("vol") else {
        panic!("vol missing")
    };
    assert_eq!(vol.dims(), &[64, 8, 8]);
    let got = lct(&scan, LctParams::default()).unwrap();
    let peak = vol.column_major().iter().copied().fold(0.0, f64::max);
    assert!(peak > 0.0);
    let n = 8;
    let mut worst: f64 = 0.0;
    for t in 0..64 {
        for i2 in 0..n {
            for i1 in 0..n {
                let want = vol.get(&[t + 1, i2 + 1, i1 + 1]).unwrap();
                let (iy, ix) = (i2, n - 1 - i1);
                let have = got.values[(t * n + iy) * n + ix];
                worst = worst.max((have - want).abs());
            }
        }
    }
    // The filter is stored in f32 (relative rounding 6e-8); everything else is f64.
    assert!(worst < 1e-6 * peak, "worst {worst:e} of peak {peak:e}");
}

#[test]
fn fk_migration_matches_the_python_peer() {
    let input = read_npy(&fixture("fk_input.npy")).unwrap();
    let output = read_npy(&fixture("fk_output.npy")).unwrap();
    let (m, n) = (64, 16);
    assert_eq!(input.shape.dims(), &[m, n, n]);
    // Peer layout (time, y, x) -> scan layout (y, x, time).
    let mut data = vec![0.0; m * n * n];
    for t in 0..m {
        for p in 0..n * n {
            data[p * m + t] = input.data[t * n * n + p];
        }
    }
    let scan = ConfocalScan::new(data, n, m, 0.5, 160e-12).unwrap();
    // The peer ends the record abruptly, as the published code does.
    let got = FkMigration::for_scan(&scan)
        .with_end_taper(0)
        .reconstruct(&scan)
        .unwrap();
    let peak = output.data.iter().copied().fold(0.0, f64::max);
    let worst = got
        .values
        .iter()
        .zip(&output.data)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Both f64 with FFTs of different libraries: rounding of order 1e-15 relative to the
    // spectrum's largest value, squared by |.|^2.
    assert!(worst < 1e-9 * peak, "worst {worst:e} of peak {peak:e}");
}

/// LCT, f-k, BP and FBP put the point scatterers, rendered independently of the model, where
/// they are. Plain back-projection's smear towards the wall hides the farthest point (0.8 m,
/// half a voxel off every column of the 16^3 grid, so no column passes through it; on the
/// model-matched data it sat on a voxel centre): BP is held to the two nearer points, and FBP's
/// depth filter finds all three.
#[test]
fn reconstructions_find_simulated_points() {
    let size = ScenarioSize {
        wall_side: 16,
        bins: 256,
        bin_s: 32e-12,
        voxels: 16,
    };
    let s = NlosScenario::builtin(SceneName::Points, WallKind::Planar, size).unwrap();
    let y = s.simulate(NlosSimulator::Rendered, None, 1).unwrap();
    let scan = s.confocal_scan(y.clone()).unwrap();
    let truth = SceneName::Points.scene().points;
    let check_points = |name: &str, v: &NlosVolume, dz_tol: f64, count: usize| {
        // The brightest voxel near each scatterer's lateral position is at its depth.
        let [nz, ny, nx] = v.grid.dims;
        for &(p, _) in &truth[..count] {
            let ix = ((p[0] - v.grid.origin[0]) / v.grid.spacing[0]).round() as usize;
            let iy = ((p[1] - v.grid.origin[1]) / v.grid.spacing[1]).round() as usize;
            let mut best = (f64::NEG_INFINITY, 0);
            for iz in 0..nz {
                let val = v.values[(iz * ny + iy) * nx + ix];
                if val > best.0 {
                    best = (val, iz);
                }
            }
            let z = v.grid.origin[2] + best.1 as f64 * v.grid.spacing[2];
            assert!(
                (z - p[2]).abs() < dz_tol,
                "{name}: point {p:?} found at z {z}"
            );
        }
    };
    let check = |name: &str, v: &NlosVolume, dz_tol: f64| check_points(name, v, dz_tol, 3);
    check("lct", &lct(&scan, LctParams::default()).unwrap(), 0.03);
    check("fk", &fk_migration(&scan).unwrap(), 0.03);
    let model = s.model(s.grid, false).unwrap();
    check_points("bp", &back_project(&model, &y).unwrap(), 0.05, 2);
    check("fbp", &filtered_back_project(&model, &y).unwrap(), 0.05);
}

#[test]
fn bad_input_gives_clear_errors() {
    let msg = |e: NlosError| e.to_string();
    assert!(
        msg(RelayWall::new(vec![[0.0; 3]; 2], vec![[0.0, 0.0, 1.0]; 2]).unwrap_err())
            .contains("at least 3 points")
    );
    let nan = RelayWall::new(
        vec![[0.0; 3], [f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]],
        vec![[0.0, 0.0, 1.0]; 3],
    )
    .unwrap_err();
    assert!(msg(nan).contains("NaN"));
    let grid_nan = RelayWall::from_grid(
        vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, f64::NAN, 0.0],
            [1.0, 1.0, 0.0],
        ],
        2,
        2,
    )
    .unwrap_err();
    assert!(msg(grid_nan).contains("pixel (1, 0)"));
    assert!(msg(
        TimeAxis::from_path_lengths(0, 0.01, 0.0, ROUNDED_SPEED_OF_LIGHT)
            .unwrap_err()
            .into()
    )
    .contains("empty"));
    let wall = RelayWall::planar(4, 0.3).unwrap();
    assert!(
        msg(VolumeGrid::for_path_window(&wall, 1.0..1.0, 0.01, 0.0).unwrap_err()).contains("empty")
    );
    assert!(
        msg(ConfocalScan::new(vec![0.0; 10], 2, 3, 0.3, 4e-12).unwrap_err()).contains("n x n x nt")
    );
    let mut bad = vec![0.0; 2 * 2 * 3];
    bad[5] = f64::NAN;
    assert!(msg(ConfocalScan::new(bad, 2, 3, 0.3, 4e-12).unwrap_err()).contains("index 5"));
    let model = TransientModel::new(
        Arc::new(wall),
        small_grid(),
        Illumination::Confocal,
        TimeAxis::from_path_lengths(16, 0.05, 0.0, ROUNDED_SPEED_OF_LIGHT).unwrap(),
        false,
    )
    .unwrap();
    assert!(msg(back_project(&model, &[0.0; 7]).unwrap_err()).contains("wall points x bins"));
    // A MAT-file without rect_data.
    let e = ConfocalScan::read_lct_mat(&fixture("../opencv_calibration/does_not_exist.mat"));
    assert!(e.is_err());
    let e =
        ConfocalScan::read_lct_mat(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"));
    assert!(e.is_err());
}

#[test]
fn volume_for_a_path_window_holds_the_reachable_depths() {
    let wall = RelayWall::planar(8, 0.5).unwrap();
    let g = VolumeGrid::for_path_window(&wall, 0.2..2.0, 0.05, 0.1).unwrap();
    // z from just in front of the wall to half the longest path.
    assert!((g.origin[2] - 0.025).abs() < 1e-12);
    let z_last = g.origin[2] + (g.dims[0] - 1) as f64 * g.spacing[2];
    assert!(z_last <= 1.0 + 1e-12 && z_last > 1.0 - 0.05);
    // x and y over the wall plus the margin.
    assert!((g.origin[0] + 0.6).abs() < 1e-12 && g.dims[2] == 25);
}

/// The phasor tests' scenes (`wall_side`^2 wall points, 256 bins of 32 ps), their 0.2 m wave of
/// 3 cycles, and the methods' parameters (a 4 cm virtual plane, depths 0.3-1.0 m).
fn phasor_setup(
    wall_side: usize,
    depth_step: f64,
) -> (ScenarioSize, VirtualWave, PhasorFieldParams) {
    let size = ScenarioSize {
        wall_side,
        bins: 256,
        bin_s: 32e-12,
        voxels: 15,
    };
    let wave = VirtualWave::new(0.2, 3.0).unwrap();
    let params = PhasorFieldParams {
        wave,
        aperture_spacing_m: Some(0.04),
        depth_m: Some(0.3..1.0),
        depth_step_m: Some(depth_step),
    };
    (size, wave, params)
}

/// The phasor-field methods put the simulated points where they are: the RSD on the planar
/// confocal wall, the hybrid on the curved and disconnected walls (laser spot), and the LIFT
/// authors' back-projection on the curved wall.
#[test]
fn phasor_methods_find_simulated_points() {
    // The wave's envelope (sigma = 3 x 0.2 / 6 = 0.1 m) sets the depth resolution: the
    // tolerances are 0.06 m.
    let (size, wave, params) = phasor_setup(24, 0.02);
    let near = |v: &NlosVolume, truth: &NlosVolume, name: &str, tol: [f64; 2]| {
        // The brightest voxel within 0.1 m laterally and 0.15 m in depth of each point is within
        // `tol` of it (a nearer point is up to 10x brighter, so its sidelobes may outshine a
        // far point elsewhere in the column).
        // The simulated points are the truth's non-empty voxels.
        let [tz, ty, tx] = truth.grid.dims;
        let points: Vec<[f64; 3]> = (0..truth.values.len())
            .filter(|&i| truth.values[i] > 0.0)
            .map(|i| truth.grid.position(i / (ty * tx), (i / tx) % ty, i % tx))
            .collect();
        assert_eq!(points.len(), 3);
        let _ = tz;
        let [nz, ny, nx] = v.grid.dims;
        for p in points {
            let mut best = (f64::NEG_INFINITY, [0.0; 3]);
            for iz in 0..nz {
                for iy in 0..ny {
                    for ix in 0..nx {
                        let q = v.grid.position(iz, iy, ix);
                        if (q[0] - p[0]).hypot(q[1] - p[1]) < 0.1 && (q[2] - p[2]).abs() < 0.15 {
                            let val = v.values[(iz * ny + iy) * nx + ix];
                            if val > best.0 {
                                best = (val, q);
                            }
                        }
                    }
                }
            }
            let q = best.1;
            let lateral = (q[0] - p[0]).hypot(q[1] - p[1]);
            eprintln!("{name}: {p:?} found at {q:?}");
            assert!(
                lateral < tol[0] && (q[2] - p[2]).abs() < tol[1],
                "{name}: {p:?} at {q:?}"
            );
        }
    };
    let planar = NlosScenario::builtin(SceneName::Points, WallKind::Planar, size).unwrap();
    let y = planar.simulate(NlosSimulator::Rendered, None, 3).unwrap();
    let v = phasor_field(&y, &planar.wall, planar.illumination, &planar.time, &params).unwrap();
    near(&v, &planar.truth, "rsd planar confocal", [0.06, 0.06]);
    let v =
        hybrid_phasor_field(&y, &planar.wall, planar.illumination, &planar.time, &params).unwrap();
    near(&v, &planar.truth, "hybrid planar confocal", [0.06, 0.06]);
    for wall in [WallKind::Curved, WallKind::Disconnected] {
        let s = NlosScenario::builtin(SceneName::Points, wall, size).unwrap();
        let y = s.simulate(NlosSimulator::Rendered, None, 3).unwrap();
        let v = hybrid_phasor_field(&y, &s.wall, s.illumination, &s.time, &params).unwrap();
        near(&v, &s.truth, &format!("hybrid {wall:?}"), [0.06, 0.06]);
    }
    let s = NlosScenario::builtin(SceneName::Points, WallKind::Curved, size).unwrap();
    let y = s.simulate(NlosSimulator::Rendered, None, 3).unwrap();
    let lift = LiftPhasorParams {
        wave,
        voxels: [26, 26, 36],
        voxel_m: 0.02,
        origin: [0.0, 0.0, 0.3],
    };
    let v = lift_phasor_backprojection(
        &y,
        s.time.bins,
        &s.wall,
        [0.0; 3],
        s.time.bin_m(),
        0.0,
        &lift,
    )
    .unwrap();
    near(&v, &s.truth, "lift phasor curved", [0.06, 0.06]);
}

/// The trade runner: every applicable method on each scenario, finite figures; the truth
/// scores perfectly against itself and an empty volume badly.
#[test]
fn tradeoff_rows_cover_every_method_and_scenario() {
    let size = ScenarioSize {
        wall_side: 8,
        bins: 128,
        bin_s: 64e-12,
        voxels: 8,
    };
    let wave = VirtualWave::new(0.4, 3.0).unwrap();
    let mut seen = Vec::new();
    let rows = run_nlos_tradeoff(
        size,
        NlosSimulator::Rendered,
        Some(500.0),
        wave,
        &[3],
        &mut |stage, done, total| seen.push((stage, done, total)),
    )
    .unwrap();
    // Planar: 6 direct methods + FISTA; curved: 3 + FISTA; two planar scenes, one curved.
    assert_eq!(rows.len(), 7 + 7 + 4);
    // One report before the first row and one after each, counting to the total.
    assert_eq!(seen.len(), rows.len() + 1);
    let expected: Vec<_> = (0..=rows.len())
        .map(|d| (clip_imaging::progress::Stage::TradeoffSweep, d, rows.len()))
        .collect();
    assert_eq!(seen, expected);
    for r in &rows {
        assert!(
            r.seconds >= 0.0 && r.depth_rmse_m.is_finite() && r.front_psnr_db.is_finite(),
            "{r:?}"
        );
        assert!(r.voxels > 0);
    }
    nlos_tradeoff_figure(&rows).unwrap();
    let s = NlosScenario::builtin(SceneName::Letter, WallKind::Planar, size).unwrap();
    let (rmse, psnr) = volume_errors(&s.truth, &s.truth);
    assert!(rmse == 0.0 && psnr > 100.0, "{rmse} {psnr}");
    let empty = NlosVolume::new(s.truth.grid, vec![0.0; s.truth.values.len()]);
    let (_, psnr_empty) = volume_errors(&empty, &s.truth);
    assert!(psnr_empty < 20.0, "{psnr_empty}");
}

/// The phasor-field volume by its definition (the `phasor_field` module's equation), at the
/// given voxels: `|sum_j exp(i k_j |l - v|) sum_p P_j(p) exp(i kappa k_j |v - p|) / |v - p||`,
/// the wall spectra `P_j(p) = w_j DFT[h_p](bin_j) exp(-i k_j d0)` by direct sums.
fn rsd_by_definition(
    data: &[f64],
    wall: &RelayWall,
    illumination: Illumination,
    time: &TimeAxis,
    wave: &VirtualWave,
    voxels: &[[f64; 3]],
) -> Vec<f64> {
    use num_complex::Complex;
    let nt = time.bins;
    let band = wave.band(nt, time.bin_m()).unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    let spectra: Vec<Vec<Complex<f64>>> = band
        .iter()
        .map(|b| {
            data.chunks_exact(nt)
                .map(|h| {
                    let dft: Complex<f64> = h
                        .iter()
                        .enumerate()
                        .map(|(t, &x)| {
                            x * Complex::from_polar(1.0, -two_pi * (b.bin * t) as f64 / nt as f64)
                        })
                        .sum();
                    dft * b.weight * Complex::from_polar(1.0, -b.wavenumber * time.first_path_m())
                })
                .collect()
        })
        .collect();
    let (kappa, laser) = match illumination {
        Illumination::Confocal => (2.0, None),
        Illumination::Spot { position, .. } => (1.0, Some(position)),
    };
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    voxels
        .iter()
        .map(|&v| {
            let leg = laser.map_or(0.0, |l| dist(l, v));
            band.iter()
                .zip(&spectra)
                .map(|(b, p)| {
                    let field: Complex<f64> = wall
                        .points()
                        .iter()
                        .zip(p)
                        .map(|(&q, &pj)| {
                            let r = dist(v, q);
                            pj * Complex::from_polar(1.0 / r, kappa * b.wavenumber * r)
                        })
                        .sum();
                    field * Complex::from_polar(1.0, b.wavenumber * leg)
                })
                .sum::<Complex<f64>>()
                .norm()
        })
        .collect()
}

/// The RSD (planar confocal wall) and the hybrid (a curved wall, laser spot: migrated to the
/// virtual plane by the non-uniform FFT) against the definition, voxel by voxel, with the
/// angular spectrum's constant: `IDFT[DFT[a] exp(i d kz) / kz]` is `s^2 / (2 pi)` times the
/// spherical-wave sum (Weyl's integral `(i / 2 pi) int ... d^2k` as a Riemann sum over the
/// padded grid's `dk = 2 pi / (m s)`, `s` the aperture's spacing). The error is the Riemann
/// sum of the `1 / kz` singularity at the propagation circle and the dropped evanescent
/// components, plus (hybrid) the 1e-3 kernel and the voxels off the wall's sampling: measured
/// 3.2 % (RSD) and 5.8 % (hybrid) of the brightest voxel. On the planar wall at the wall's own
/// spacing the hybrid (rank-1 depth separation) must equal the RSD: measured 0.8 % of the peak.
#[test]
fn phasor_methods_equal_the_rayleigh_sommerfeld_sum() {
    let (size, wave, params) = phasor_setup(16, 0.05);
    let transient = |wall| {
        let s = NlosScenario::builtin(SceneName::Points, wall, size).unwrap();
        let mut y = s.simulate(NlosSimulator::Rendered, None, 3).unwrap();
        // Non-zero first and last bins: the methods keep the whole time axis (no window cut),
        // as the definition does.
        let peak = y.iter().copied().fold(0.0, f64::max);
        y[0] += 1e-6 * peak;
        y[size.bins - 1] += 1e-6 * peak;
        (s, y)
    };
    let (planar, yp) = transient(WallKind::Planar);
    let rsd = phasor_field(
        &yp,
        &planar.wall,
        planar.illumination,
        &planar.time,
        &params,
    )
    .unwrap();
    let (curved, yc) = transient(WallKind::Curved);
    let hybrid = hybrid_phasor_field(
        &yc,
        &curved.wall,
        curved.illumination,
        &curved.time,
        &params,
    )
    .unwrap();
    for (name, v, s, y, tol) in [
        ("rsd", &rsd, &planar, &yp, 0.05),
        ("hybrid", &hybrid, &curved, &yc, 0.08),
    ] {
        // The 24 brightest voxels and every 97th.
        let mut order: Vec<usize> = (0..v.values.len()).collect();
        order.sort_by(|&a, &b| v.values[b].total_cmp(&v.values[a]));
        let mut picked: Vec<usize> = order[..24].to_vec();
        picked.extend((0..v.values.len()).step_by(97));
        let [_, ny, nx] = v.grid.dims;
        let voxels: Vec<[f64; 3]> = picked
            .iter()
            .map(|&i| v.grid.position(i / (ny * nx), (i / nx) % ny, i % nx))
            .collect();
        let sv = v.grid.spacing[0];
        let scale = sv * sv / (2.0 * std::f64::consts::PI);
        let direct: Vec<f64> =
            rsd_by_definition(y, &s.wall, s.illumination, &s.time, &wave, &voxels)
                .iter()
                .map(|x| x * scale)
                .collect();
        let top = direct.iter().copied().fold(0.0, f64::max);
        let worst = picked
            .iter()
            .zip(&direct)
            .map(|(&i, d)| (v.values[i] - d).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: worst |method - definition| {:.4} of the brightest",
            worst / top
        );
        assert!(worst < tol * top, "{name}: {worst} of {top}");
    }
    // The hybrid on the planar wall, its virtual plane on the wall's own samples (a margin of
    // whole samples): the RSD's volume, scaled by nothing (same spacing).
    let spacing = planar.wall.points()[1][0] - planar.wall.points()[0][0];
    let aligned = PhasorFieldParams {
        aperture_spacing_m: Some(spacing),
        ..params.clone()
    };
    let h = hybrid_phasor_field(
        &yp,
        &planar.wall,
        planar.illumination,
        &planar.time,
        &aligned,
    )
    .unwrap();
    let peak = rsd.max_value();
    let [nz, ny, nx] = rsd.grid.dims;
    let [_, hy, hx] = h.grid.dims;
    let mut worst: f64 = 0.0;
    for iz in 0..nz {
        for iy in 0..ny {
            for ix in 0..nx {
                let p = rsd.grid.position(iz, iy, ix);
                let jx = ((p[0] - h.grid.origin[0]) / spacing).round() as usize;
                let jy = ((p[1] - h.grid.origin[1]) / spacing).round() as usize;
                let a = rsd.values[(iz * ny + iy) * nx + ix];
                worst = worst.max((a - h.values[(iz * hy + jy) * hx + jx]).abs());
            }
        }
    }
    eprintln!(
        "hybrid on the planar wall: worst {:.4} of the RSD's peak",
        worst / peak
    );
    assert!(worst < 0.02 * peak, "{worst} of {peak}");
}

/// `clip nlos simulate --wall curved` at its defaults: the method defaults to what the input
/// supports (the hybrid; LCT needs a confocal planar scan) and the wavelength to 2.5 wall
/// spacings on this 3.2 cm wall (LIFT's 4.8 cm would alias: it is refused, naming the shortest
/// wavelength the wall samples). The volume is not noise: each of the three scatterers' brightest
/// voxel along depth, at its lateral position, lies within 6 cm of it (the wave is 8 cm long).
#[test]
fn defaults_follow_the_input_and_the_wall_sampling() {
    let s = NlosScenario::builtin(SceneName::Points, WallKind::Curved, ScenarioSize::default())
        .unwrap();
    let y = s
        .simulate(NlosSimulator::Rendered, Some(1000.0), 1)
        .unwrap();
    let input = NlosInput::Simulated(Box::new(s), y);
    assert_eq!(NlosMethod::default_for(&input), NlosMethod::Hybrid);
    let spacing = input.wall_spacing().unwrap().unwrap();
    assert!((spacing - 1.0 / 31.0).abs() < 2e-3, "{spacing}");
    let wavelength = VirtualWave::default_wavelength_for(Some(spacing));
    assert!((wavelength - WAVELENGTH_PER_SPACING * spacing).abs() < 1e-12);
    let job = |wavelength: f64| NlosJob {
        method: NlosMethod::default_for(&input),
        wave: VirtualWave::new(wavelength, 3.0).unwrap(),
        ..NlosJob::default()
    };
    let e = reconstruct(&input, &job(0.048)).unwrap_err().to_string();
    assert!(e.contains("aliases") && e.contains("0.06"), "{e}");
    let v = reconstruct(&input, &job(wavelength)).unwrap().volume;
    let [nz, ny, nx] = v.grid.dims;
    for (p, _) in SceneName::Points.scene().points {
        let ix = ((p[0] - v.grid.origin[0]) / v.grid.spacing[0]).round() as usize;
        let iy = ((p[1] - v.grid.origin[1]) / v.grid.spacing[1]).round() as usize;
        let best = (0..nz)
            .max_by(|&a, &b| {
                v.values[(a * ny + iy) * nx + ix].total_cmp(&v.values[(b * ny + iy) * nx + ix])
            })
            .unwrap();
        let z = v.grid.origin[2] + best as f64 * v.grid.spacing[2];
        assert!((z - p[2]).abs() < 0.06, "point {p:?} found at z {z}");
    }
    // A confocal planar scan and a measured cube keep their published methods' defaults.
    let planar =
        NlosScenario::builtin(SceneName::Points, WallKind::Planar, ScenarioSize::default())
            .unwrap();
    let y = planar.simulate(NlosSimulator::Rendered, None, 1).unwrap();
    let planar_input = NlosInput::Simulated(Box::new(planar), y);
    assert_eq!(NlosMethod::default_for(&planar_input), NlosMethod::Lct);
    assert!((VirtualWave::default_wavelength_for(Some(0.01)) - 0.048).abs() < 1e-15);
}

/// The work a time-domain method announces is its grid's: wall points times voxels per pass,
/// one pass for bp and fbp, two per FISTA iteration plus one for iterative (and at most 400 for
/// the power iteration); the seconds scale with the passes and inversely with the threads. The
/// FFT and phasor methods announce none.
#[test]
fn time_domain_work_counts_the_grid_and_the_passes() {
    let size = ScenarioSize {
        wall_side: 6,
        voxels: 5,
        ..ScenarioSize::default()
    };
    let s = NlosScenario::builtin(SceneName::Points, WallKind::Planar, size).unwrap();
    let y = s.simulate(NlosSimulator::Rendered, None, 1).unwrap();
    let input = NlosInput::Simulated(Box::new(s.clone()), y);
    let job = |method, iterations| NlosJob {
        method,
        iterations,
        ..NlosJob::default()
    };
    let bp = time_domain_work(&input, &job(NlosMethod::Bp, 50))
        .unwrap()
        .unwrap();
    assert_eq!(bp.wall_points, 36);
    assert_eq!(bp.voxels, s.grid.len());
    assert_eq!((bp.passes, bp.norm_passes_at_most), (1, 0));
    let it = time_domain_work(&input, &job(NlosMethod::Iterative, 7))
        .unwrap()
        .unwrap();
    assert_eq!((it.passes, it.norm_passes_at_most), (15, 400));
    let [one, _] = bp.expected_seconds(1);
    let pairs = (36 * s.grid.len()) as f64;
    assert!((one - pairs / TIME_DOMAIN_PAIRS_PER_THREAD_SECOND).abs() < 1e-12 * one.max(1.0));
    assert!((bp.expected_seconds(2)[0] - one / 2.0).abs() < 1e-12);
    assert!(it.expected_seconds(1)[1] > it.expected_seconds(1)[0]);
    for method in [
        NlosMethod::Lct,
        NlosMethod::Fk,
        NlosMethod::Phasor,
        NlosMethod::Hybrid,
    ] {
        assert!(time_domain_work(&input, &job(method, 50))
            .unwrap()
            .is_none());
    }
}
