//! ToF-CLIP end to end on simulated scenes: the simulator against the refocus model, occlusion,
//! compression and light-field error, depth of field, range accuracy.

use clip_imaging::metrics::{correlation, relative_error};
use clip_imaging::nalgebra::{Point3, Vector3};
use clip_imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip_imaging::tof::{FlashScene, Patch};
use clip_imaging::tof_clip::*;
use clip_operators::embodiments::{shear, ShearKind};
use clip_operators::LinearOperator;
use clip_solvers::Monitor;

const N: usize = 48;

fn camera() -> TofClipCamera {
    TofClipCamera::prototype(N).unwrap()
}

fn time_sum(cube: &[f64], bins: usize) -> Vec<f64> {
    cube.chunks_exact(bins).map(|l| l.iter().sum()).collect()
}

/// Pixels within the inscribed circle.
fn fov_mask() -> Vec<bool> {
    let c = (N as f64 - 1.0) / 2.0;
    (0..N * N)
        .map(|p| {
            let (i, j) = ((p / N) as f64, (p % N) as f64);
            (i - c).powi(2) + (j - c).powi(2) <= (N as f64 / 2.0).powi(2)
        })
        .collect()
}

fn masked(x: &[f64], m: &[bool]) -> Vec<f64> {
    x.iter()
        .zip(m)
        .filter(|(_, &k)| k)
        .map(|(&v, _)| v)
        .collect()
}

/// The fraction of `image`'s positive energy outside `region`.
fn energy_outside(image: &[f64], region: &[bool]) -> f64 {
    let total: f64 = image.iter().map(|v| v.max(0.0)).sum();
    let out: f64 = image
        .iter()
        .zip(region)
        .filter(|(_, &r)| !r)
        .map(|(v, _)| v.max(0.0))
        .sum();
    out / total
}

/// `mask` grown by `r` pixels (a square structuring element).
fn dilate(mask: &[bool], r: usize) -> Vec<bool> {
    let mut out = vec![false; N * N];
    for (p, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
        let (i, j) = (p / N, p % N);
        for a in i.saturating_sub(r)..(i + r + 1).min(N) {
            for b in j.saturating_sub(r)..(j + r + 1).min(N) {
                out[a * N + b] = true;
            }
        }
    }
    out
}

/// Sensor noise of every test snapshot: Poisson at one photon per unit, read noise 0.5.
fn noisy(mut snapshot: Vec<f64>, seed: u64) -> Vec<f64> {
    clip_imaging::noise::SensorNoise::new(1.0, 0.5)
        .unwrap()
        .apply(&mut snapshot, seed);
    snapshot
}

/// The physics and the model agree: the time-integrated snapshot of two patches on a plane,
/// simulated by ray tracing at 8 x 8 sub-rays per pixel, against the refocus model applied to
/// the reference view's (separately rendered) image, within 3 % at the plane's depth, and worse
/// 10 % nearer or further (so the agreement is not a blur that any depth would give).
#[test]
fn the_simulator_agrees_with_the_refocus_model_on_a_plane() {
    let rendering = Rendering {
        photons_at_1m: 1000.0,
        supersample: 8,
    };
    for z in [0.8, 1.0, 1.3] {
        let scene = FlashScene::new(vec![
            Patch::new(
                Point3::new(0.01 * z, 0.005 * z, z),
                Vector3::new(0.02 * z, 0.0, 0.0),
                Vector3::new(0.0, 0.012 * z, 0.0),
                0.8,
            )
            .unwrap(),
            Patch::new(
                Point3::new(-0.02 * z, -0.01 * z, z),
                Vector3::new(0.008 * z, 0.0, 0.0),
                Vector3::new(0.0, 0.025 * z, 0.0),
                0.5,
            )
            .unwrap(),
        ]);
        let mut c = camera();
        c.time = TimeAxis::covering(z - 0.05, z + 0.05, 64).unwrap();
        let y = time_integrated(&simulate_snapshot(&c, &scene, &rendering).unwrap(), &c).unwrap();
        let h = time_sum(
            &simulate_reference_transient(&c, &scene, &rendering, 0..64).unwrap(),
            64,
        );
        let err = |d: f64| relative_error(&c.refocus_model::<f64>(d).unwrap().apply_alloc(&h), &y);
        let (at, near, far) = (err(z), err(0.9 * z), err(1.1 * z));
        assert!(at < 0.03, "plane at {z} m: {at}");
        assert!(
            near > at && far > at,
            "plane at {z} m: {near} / {at} / {far}"
        );
    }
}

/// The step sizes rest on `||F(d)||` estimated at one depth and inflated by 5 %: the norm of
/// every depth from 0.5 to 5 m stays under that.
#[test]
fn the_refocus_norm_hardly_changes_with_depth() {
    use clip_operators::analysis::{opnorm, OpNormParams};
    let c = camera();
    let p = OpNormParams::default();
    let mid = opnorm(&c.refocus_model::<f64>(1.5).unwrap(), &p).norm;
    for d in [0.5, 0.6, 0.8, 1.0, 1.2, 2.0, 3.0, 5.0] {
        let norm = opnorm(&c.refocus_model::<f64>(d).unwrap(), &p).norm;
        assert!(norm <= 1.05 * mid, "depth {d}: {norm} vs {mid}");
    }
}

/// Occlusion: the object's time bins hold the object alone. Against its truth (rendered
/// without the occluder), the image summed over the object's range window correlates better
/// than the central view's conventional image, and holds less of its energy outside the
/// object's silhouette (grown by 2 pixels), for the partial occluder and for the object hidden
/// from the central view (measured at n = 48: correlation 0.70 against 0.39 and 0.74 against
/// 0.42; energy outside 0.15 against 0.58 and 0.61 against 0.77).
#[test]
fn occluded_and_hidden_objects_come_out_of_their_time_bins() {
    let cam = camera();
    let fov = fov_mask();
    let r = Rendering::default();
    for (scene, outside_drop) in [(TofScene::Occluder, 0.3), (TofScene::Hidden, 0.1)] {
        let setup = scene.build(&cam).unwrap();
        let c = &setup.camera;
        let snap = noisy(simulate_snapshot(c, &setup.scene, &r).unwrap(), 3);
        let rec = reconstruct_tof::<f64>(&snap, c, &TofReconstructionParams::default()).unwrap();
        let kept = rec.gate.bins.len();
        let [near, far] = setup.target_ranges.unwrap();
        let in_window: Vec<usize> = (0..kept)
            .filter(|&j| (near..=far).contains(&c.time.range_of_bin(rec.gate.bins[j])))
            .collect();
        assert!(!in_window.is_empty());
        let recovered: Vec<f64> = rec
            .cube
            .chunks_exact(kept)
            .map(|l| in_window.iter().map(|&k| l[k]).sum())
            .collect();
        let all = 0..c.time.bins;
        let target = setup.target.as_ref().unwrap();
        let truth = time_sum(
            &simulate_reference_transient(c, target, &r, all.clone()).unwrap(),
            c.time.bins,
        );
        let central = time_sum(
            &simulate_reference_transient(c, &setup.scene, &r, all).unwrap(),
            c.time.bins,
        );
        let corr = |x: &[f64]| correlation(&masked(x, &fov), &masked(&truth, &fov));
        let (c_rec, c_central) = (corr(&recovered), corr(&central));
        let silhouette: Vec<bool> = truth.iter().map(|&v| v > 0.0).collect();
        let region = dilate(&silhouette, 2);
        let (out_rec, out_central) = (
            energy_outside(&recovered, &region),
            energy_outside(&central, &region),
        );
        println!(
            "{}: correlation {c_rec:.3} (central view {c_central:.3}), energy outside {out_rec:.3} (central {out_central:.3})",
            scene.name()
        );
        assert!(c_rec > c_central + 0.2, "{}", scene.name());
        assert!(out_rec < out_central - outside_drop, "{}", scene.name());
    }
}

/// Compression and the recovered light field: per bin the prototype records `7 x 125` values,
/// 17.9x fewer than one sub-aperture image and 125x fewer than the light field; on the boxes
/// scene (n = 48: 6.9x and 48x) the light field the reconstruction implies (each bin's image
/// sheared to every view) is within the bound below of the views' true transient images, inside
/// the field stops, over the solved bins (measured 0.205; the adjoint 0.615); the iterative solve
/// at least halves the adjoint's error, and the library's [`light_field_relative_error`] of
/// [`refocused_light_field`] equals this test's own sum.
#[test]
fn the_light_field_comes_back_from_a_compressed_snapshot() {
    let (vs_image, vs_field) = TofClipCamera::prototype(125).unwrap().compression();
    assert!((vs_image - 125.0 / 7.0).abs() < 1e-12 && (vs_field - 125.0).abs() < 1e-12);
    let cam = camera();
    let fov = fov_mask();
    let r = Rendering::default();
    let setup = TofScene::Boxes.build(&cam).unwrap();
    let c = &setup.camera;
    let snap = noisy(simulate_snapshot(c, &setup.scene, &r).unwrap(), 5);
    let geometry = c.view_geometry().unwrap();
    let mut errors = Vec::new();
    for method in [TofMethod::Adjoint, TofMethod::Iterative] {
        let params = TofReconstructionParams {
            method,
            ..Default::default()
        };
        let rec = reconstruct_tof::<f64>(&snap, c, &params).unwrap();
        let (nw, kept) = (rec.window.len(), rec.gate.bins.len());
        let views = simulate_view_transients(c, &setup.scene, &r, rec.window.clone()).unwrap();
        let (mut num, mut den) = (0.0, 0.0);
        for (gi, &t) in rec.gate.bins.iter().enumerate() {
            let k = t - rec.window.start;
            let d = rec.sweep.depths[rec.sweep.index[gi]];
            let h: Vec<f64> = rec
                .cube
                .chunks_exact(kept)
                .map(|l| l[gi] / rec.gains[gi])
                .collect();
            for v in 0..c.views() {
                let op = shear::<f64>([N, N], geometry.shear(v, d).unwrap(), ShearKind::Bilinear)
                    .unwrap();
                let p = op.apply_alloc(&h);
                for q in (0..N * N).filter(|&q| fov[q]) {
                    let truth = views[(v * N * N + q) * nw + k];
                    num += (p[q] - truth).powi(2);
                    den += truth * truth;
                }
            }
        }
        errors.push((num / den).sqrt());
        // The library's light field and error, against this loop.
        let field = refocused_light_field(&rec, c).unwrap();
        let library =
            light_field_relative_error(c, &rec.gate.bins, &field, rec.window.start, &views)
                .unwrap();
        assert!(
            (library - errors[errors.len() - 1]).abs() < 1e-9,
            "{library} against {errors:?}"
        );
    }
    println!(
        "light-field error: adjoint {:.3}, iterative {:.3}",
        errors[0], errors[1]
    );
    assert!(errors[1] < 0.25, "{errors:?}");
    assert!(errors[1] < 0.5 * errors[0], "{errors:?}");
}

/// The light field at 100x (n = 100, 7 x 100 measurements per bin for 7 x 100^2 light-field
/// samples), as [`reconstruct_light_field`] recovers it by default. On the occluder scene, where
/// the outer views see the box behind the post, the occlusion model (each view's visibility of each
/// layer from the first pass's range image, the layers solved again) beats one refocused image per
/// bin by the margin below (measured 0.144 against 0.190; the reference view's own true transient
/// image sheared to every view, the best a refocused image could do, is 0.132); on the hidden
/// scene it reaches the paper's 10 % (measured 0.090, first pass 0.101); on the boxes it is no
/// worse than the first pass (0.183 and 0.184, against that oracle's 0.069: the 7-angle inverse
/// problem, not the model, limits it there). Seed 5; `clip tof lightfield` prints the whole curve.
#[test]
fn the_occlusion_model_recovers_what_the_reference_view_cannot_see_at_100x() {
    let r = Rendering::default();
    for (scene, bound) in [
        (TofScene::Occluder, 0.16),
        (TofScene::Hidden, 0.10),
        (TofScene::Boxes, 0.20),
    ] {
        let setup = scene
            .build(&TofClipCamera::prototype(100).unwrap())
            .unwrap();
        let c = &setup.camera;
        assert_eq!(c.compression().1, 100.0);
        let snap = noisy(simulate_snapshot(c, &setup.scene, &r).unwrap(), 5);
        let lf = reconstruct_light_field(&snap, c, &LightFieldParams::default()).unwrap();
        let fp = &lf.first_pass;
        let views = simulate_view_transients(c, &setup.scene, &r, fp.window.clone()).unwrap();
        let error = |field: &[f64]| {
            light_field_relative_error(c, &fp.gate.bins, field, fp.window.start, &views).unwrap()
        };
        let occlusion = error(&lf.light_field);
        let refocused = error(&refocused_light_field(fp, c).unwrap());
        // The refocused model's floor: the reference view's truth, sheared bin by bin.
        let reference =
            simulate_reference_transient(c, &setup.scene, &r, fp.window.clone()).unwrap();
        let nw = fp.window.len();
        let oracle_cube: Vec<f64> = reference
            .chunks_exact(nw)
            .flat_map(|l| fp.gate.bins.iter().map(move |&t| l[t - fp.window.start]))
            .collect();
        let oracle_rec = TofReconstruction {
            cube: oracle_cube
                .chunks_exact(fp.gate.bins.len())
                .flat_map(|l| l.iter().zip(&fp.gains).map(|(v, g)| v * g))
                .collect(),
            ..fp.clone()
        };
        let oracle = error(&refocused_light_field(&oracle_rec, c).unwrap());
        println!(
            "{}: occlusion model {occlusion:.3}, first pass {refocused:.3}, refocused oracle {oracle:.3}",
            scene.name()
        );
        assert!(occlusion < bound, "{}: {occlusion}", scene.name());
        if scene == TofScene::Occluder {
            assert!(
                occlusion < refocused - 0.03,
                "{occlusion} against {refocused}"
            );
        } else {
            assert!(
                occlusion < refocused + 0.01,
                "{occlusion} against {refocused}"
            );
        }
    }
}

/// Depth of field and range on the flash-LiDAR chart (patches at 0.5, 1, 2, 3.5, 5 m): the
/// all-in-focus image correlates with each patch's truth (inside its silhouette grown by 3
/// pixels) at 0.7 or better everywhere, while the time-integrated snapshot refocused at 1 m
/// (PDHG, the same prior, 100 iterations) falls under 0.7 on every patch (its defocused
/// neighbours' ghosts cover even the patch at 1 m); and the range of every pixel on a patch is
/// within 1.5 mm RMS of the geometry at every depth (31 ps bins: 4.6 mm).
#[test]
fn the_all_in_focus_image_is_sharp_at_every_depth_and_ranges_are_millimetres() {
    let cam = camera();
    let r = Rendering::default();
    let setup = TofScene::Lidar.build(&cam).unwrap();
    let c = &setup.camera;
    let snap = noisy(simulate_snapshot(c, &setup.scene, &r).unwrap(), 7);
    let rec = reconstruct_tof::<f64>(&snap, c, &TofReconstructionParams::default()).unwrap();
    let static_y = time_integrated(&snap, c).unwrap();
    let single = {
        let op = std::sync::Arc::new(c.refocus_model::<f64>(1.0).unwrap());
        let recon = Reconstructor::new(op, [N, N], None).unwrap();
        let peak = recon
            .adjoint_estimate(&static_y)
            .iter()
            .fold(0.0f64, |m, &v| m.max(v));
        let params = ReconstructionParams {
            solver: SolverKind::Pdhg,
            prior: PriorKind::TvNonNegative,
            weight: 0.3 * peak,
            max_iter: 100,
            tol: 0.0,
        };
        recon
            .solve(
                &static_y,
                &params,
                None,
                &mut Monitor::new().objective_every(0),
            )
            .unwrap()
            .image
    };
    let (f, cc) = (c.focal_px(), (N as f64 - 1.0) / 2.0);
    for (patch, &z) in setup.scene.patches().iter().zip(&setup.object_depths) {
        let alone = FlashScene::new(vec![*patch]);
        let truth = time_sum(
            &simulate_reference_transient(c, &alone, &r, 0..c.time.bins).unwrap(),
            c.time.bins,
        );
        let silhouette: Vec<bool> = truth.iter().map(|&v| v > 0.0).collect();
        let region = dilate(&silhouette, 3);
        let focus = |x: &[f64]| correlation(&masked(x, &region), &masked(&truth, &region));
        let (aif, one) = (focus(&rec.all_in_focus), focus(&single));
        // Pixels wholly on the patch (not within one pixel of its edge).
        let outside: Vec<bool> = silhouette.iter().map(|s| !s).collect();
        let edge = dilate(&outside, 1);
        let (mut se, mut count, mut total) = (0.0, 0usize, 0usize);
        for p in (0..N * N).filter(|&p| !edge[p]) {
            total += 1;
            let range = rec.range.range_m[p];
            if range > 0.0 {
                let (x, y) = (((p % N) as f64 - cc) / f, ((p / N) as f64 - cc) / f);
                se += (range - z * (1.0 + x * x + y * y).sqrt()).powi(2);
                count += 1;
            }
        }
        let rmse_mm = 1e3 * (se / count as f64).sqrt();
        println!("patch at {z} m: focus {aif:.3} all-in-focus, {one:.3} at 1 m; range RMSE {rmse_mm:.2} mm over {count} of {total} pixels");
        assert!(aif > 0.7 && one < 0.7, "patch at {z} m: {aif} vs {one}");
        assert_eq!(count, total, "patch at {z} m: pixels without a return");
        assert!(rmse_mm < 1.5, "patch at {z} m: {rmse_mm} mm");
    }
    // The point cloud holds one point per return, in front of the camera.
    assert_eq!(rec.points.len(), rec.range.returns);
    assert!(rec.points.points().iter().all(|p| p[2] > 0.4 && p[2] < 5.3));
}

/// What the pipeline models and reports: only the gated bins are solved, each group of bins
/// at one depth, and the saving is in the result.
#[test]
fn only_the_bins_and_depths_with_signal_are_solved() {
    let setup = TofScene::Boxes.build(&camera()).unwrap();
    let c = &setup.camera;
    let snap = noisy(
        simulate_snapshot(c, &setup.scene, &Rendering::default()).unwrap(),
        9,
    );
    let rec = reconstruct_tof::<f32>(&snap, c, &TofReconstructionParams::default()).unwrap();
    let solved = rec.gate.bins.len();
    println!(
        "boxes: {solved} of {} bins solved, {} depths, window {:?}",
        c.time.bins,
        rec.sweep.depths.len(),
        rec.window
    );
    assert!(solved > 20 && solved < c.time.bins / 5, "{solved}");
    assert!(rec.sweep.depths.len() <= 6 && rec.sweep.index.len() == solved);
    // Every solved bin's depth is its range to within the sweep's step (0.1 px of parallax).
    for (&t, &i) in rec.gate.bins.iter().zip(&rec.sweep.index) {
        let dq = (1.0 / c.time.range_of_bin(t) - 1.0 / rec.sweep.depths[i]).abs();
        assert!(dq <= 0.5 * rec.sweep.dioptre_step + 1e-12);
    }
    // Only the gated bins are held; over the window, the dropped bins are zeros.
    assert_eq!(rec.cube.len(), N * N * solved);
    assert_eq!(rec.gains.len(), solved);
    let nw = rec.window.len();
    let full = expand_to_window(&rec);
    assert_eq!(full.len(), N * N * nw);
    for (line, compact) in full.chunks_exact(nw).zip(rec.cube.chunks_exact(solved)) {
        for (k, &v) in line.iter().enumerate() {
            match rec
                .gate
                .bins
                .iter()
                .position(|&t| t == rec.window.start + k)
            {
                Some(j) => assert_eq!(v, compact[j]),
                None => assert_eq!(v, 0.0),
            }
        }
    }
}

#[test]
fn bad_snapshots_and_parameters_are_refused() {
    let c = TofScene::Boxes.build(&camera()).unwrap().camera;
    let good = vec![0.0; c.snapshot_len()];
    let p = TofReconstructionParams::default();
    // Wrong length, NaN, no signal.
    assert!(reconstruct_tof::<f64>(&good[1..], &c, &p).is_err());
    let mut nan = good.clone();
    nan[17] = f64::NAN;
    let e = reconstruct_tof::<f64>(&nan, &c, &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("index 17"), "{e}");
    assert!(reconstruct_tof::<f64>(&good, &c, &p).is_err());
    // Bad parameters and cameras.
    let mut pulse = good.clone();
    pulse[40] = 5.0;
    for bad in [
        TofReconstructionParams {
            max_shear_step_px: 0.0,
            ..p
        },
        TofReconstructionParams {
            min_peak_fraction: 1.0,
            ..p
        },
        TofReconstructionParams {
            reference_range_m: f64::NAN,
            ..p
        },
    ] {
        assert!(reconstruct_tof::<f64>(&pulse, &c, &bad).is_err());
    }
    let mut huge = c.clone();
    huge.n = usize::MAX / 4;
    assert!(huge.validate().is_err());
    let mut bad_camera = c.clone();
    bad_camera.focus_m = -1.0;
    assert!(reconstruct_tof::<f64>(&pulse, &bad_camera, &p).is_err());
    assert!(simulate_snapshot(&bad_camera, &FlashScene::default(), &Rendering::default()).is_err());
    assert!(
        simulate_view_transients(&c, &FlashScene::default(), &Rendering::default(), 5..5).is_err()
    );
    assert!("teapot"
        .parse::<TofScene>()
        .unwrap_err()
        .to_string()
        .contains("boxes"));
    assert!(TimeAxis::covering(2.0, 1.0, 10).is_err());
}

/// Non-negative means non-negative: on every built-in scene, the default reconstruction (PDHG
/// with non-negative TV) and PDHG with the non-negative L1 give a cube and an all-in-focus image
/// without one negative value. PDHG applies those constraints as its primal prox; when they were
/// split terms, 40 iterations left 27.6 % of the boxes scene's cube negative (to -19).
#[test]
fn non_negative_priors_give_non_negative_cubes_on_every_scene() {
    for scene in TofScene::ALL {
        let setup = scene.build(&camera()).unwrap();
        let c = &setup.camera;
        let snap = noisy(
            simulate_snapshot(c, &setup.scene, &Rendering::default()).unwrap(),
            21,
        );
        for prior in [PriorKind::TvNonNegative, PriorKind::NonNegativeL1] {
            let defaults = TofReconstructionParams::default();
            let params = TofReconstructionParams {
                solve: ReconstructionParams {
                    prior,
                    ..defaults.solve
                },
                ..defaults
            };
            let rec = reconstruct_tof::<f64>(&snap, c, &params).unwrap();
            let cube_min = rec.cube.iter().copied().fold(f64::INFINITY, f64::min);
            let image_min = rec
                .all_in_focus
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            assert!(
                cube_min >= 0.0 && image_min >= 0.0,
                "{scene} {prior}: cube min {cube_min}, all-in-focus min {image_min}"
            );
            assert!(rec.cube.iter().any(|&v| v > 0.0), "{scene} {prior}: empty");
        }
    }
}

/// RED with BM3D, the paper's reconstruction ([`TofMethod::Red`]), on the boxes at n = 24: every
/// voxel non-negative (the adjoint's are not), and the light field it implies at most 0.6 of the adjoint's error
/// (measured 0.272 against 0.603). On these texture-less scenes non-negative TV does better
/// (`clip tof lightfield --method red` against the default).
#[test]
fn red_with_bm3d_recovers_the_light_field_better_than_the_adjoint() {
    let setup = TofScene::Boxes
        .build(&TofClipCamera::prototype(24).unwrap())
        .unwrap();
    let c = &setup.camera;
    let r = Rendering::default();
    let snap = noisy(simulate_snapshot(c, &setup.scene, &r).unwrap(), 5);
    let mut errors = Vec::new();
    for method in [TofMethod::Adjoint, TofMethod::Red] {
        let params = TofReconstructionParams {
            method,
            ..Default::default()
        };
        let rec = reconstruct_tof::<f64>(&snap, c, &params).unwrap();
        if method == TofMethod::Red {
            assert!(rec.cube.iter().all(|&v| v >= 0.0));
        }
        let views = simulate_view_transients(c, &setup.scene, &r, rec.window.clone()).unwrap();
        let field = refocused_light_field(&rec, c).unwrap();
        errors.push(
            light_field_relative_error(c, &rec.gate.bins, &field, rec.window.start, &views)
                .unwrap(),
        );
    }
    println!(
        "light-field error: adjoint {:.3}, RED {:.3}",
        errors[0], errors[1]
    );
    assert!(errors[1] < 0.6 * errors[0], "{errors:?}");
}

/// The box of the hidden scene (2.0 m, fully behind a post at 0.5 m in the reference view) in the
/// point cloud itself: the first pass's points near its depth are a few slivers, while the
/// occlusion model's hidden returns ([`hidden_returns`]) put points at its depth on most of its
/// silhouette, nearly all of them on the box (its faces grown by one pixel's footprint), and the
/// other hidden returns on the wall behind the post. Measured: 2 first-pass points on its 40-pixel
/// silhouette; 239 hidden returns, 35 at its depth (all on the box) and 204 on the wall.
#[test]
fn the_hidden_box_is_in_the_point_cloud() {
    let cam = camera();
    let r = Rendering::default();
    let setup = TofScene::Hidden.build(&cam).unwrap();
    let c = &setup.camera;
    let snap = noisy(simulate_snapshot(c, &setup.scene, &r).unwrap(), 3);
    // What `clip tof reconstruct` runs by default: the first pass's settings for both solves.
    let first_pass = TofReconstructionParams::default();
    let params = LightFieldParams {
        first_pass,
        solve: first_pass.solve,
        ..LightFieldParams::default()
    };
    let lf = reconstruct_light_field(&snap, c, &params).unwrap();
    let hidden = hidden_returns(&lf, c, &params).unwrap();
    // The box: centre (0, 0, 2.01), half sizes (0.008, 0.02, 0.01); a pixel at 2 m is
    // 2 * pitch / f wide.
    let pixel = 2.0 * c.pixel_pitch_m / c.focal_length_m;
    let on_box = |p: &[f64; 3]| {
        p[0].abs() < 0.008 + pixel && p[1].abs() < 0.02 + pixel && (p[2] - 2.01).abs() < 0.03
    };
    let near_depth = |p: &[f64; 3]| (p[2] - 2.01).abs() < 0.03;
    let silhouette =
        simulate_reference_transient(c, setup.target.as_ref().unwrap(), &r, 0..c.time.bins)
            .unwrap()
            .chunks_exact(c.time.bins)
            .filter(|l| l.iter().sum::<f64>() > 0.0)
            .count();
    let count =
        |points: &[[f64; 3]], f: &dyn Fn(&[f64; 3]) -> bool| points.iter().filter(|p| f(p)).count();
    let first = count(lf.first_pass.points.points(), &on_box);
    let behind = hidden.points.points();
    let (on, near) = (count(behind, &on_box), count(behind, &near_depth));
    // The rest lies on the wall behind the post (2.4 m), which the outer views also see.
    let wall = count(behind, &|p: &[f64; 3]| (p[2] - 2.4).abs() < 0.05);
    println!(
        "hidden box: silhouette {silhouette} px; first-pass points on it {first}; hidden returns {} (at its depth {near}, on it {on}, on the wall {wall})",
        behind.len()
    );
    assert!(
        (on + wall) * 10 >= behind.len() * 9,
        "{on} + {wall} of {}",
        behind.len()
    );
    assert!(first * 5 < silhouette, "{first} of {silhouette}");
    assert!(on * 10 >= silhouette * 7, "{on} of {silhouette}");
    assert!(on * 10 >= near * 8, "{on} of {near} at its depth");
    // The range map behind the post shows the box there.
    let on_range = hidden
        .range_m
        .iter()
        .filter(|&&r| (r - 2.0).abs() < 0.03)
        .count();
    assert!(on_range >= on, "{on_range} against {on}");
}

/// The ToF pipelines from the library, as `clip tof simulate` and `tof reconstruct` run them:
/// the boxes scene simulated (24 pixels, the prototype's 1016 bins), written, read back and
/// reconstructed by the adjoint (the first pass alone); the report says what ran, and the
/// returns lie on the scene's three surfaces (0.9, 1.1 and 1.3 m; the adjoint at 24 pixels
/// blurs them by a few bins of 0.6 mm, so 3 cm is generous and still fails a wrong gate or
/// depth sweep, whose returns fall between the surfaces or outside them).
#[test]
fn the_tof_pipelines_simulate_write_read_and_reconstruct() {
    use clip_imaging::progress::Silent;
    let job = TofSimulateJob {
        n: 24,
        ..TofSimulateJob::default()
    };
    let sim = run_tof_simulate(&job, &mut Silent).unwrap();
    assert_eq!(sim.snapshot.len(), 7 * 24 * 1016);
    assert!(sim.photons() > 0.0);
    let dir = std::env::temp_dir().join(format!("clip-tof-pipeline-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let written = write_tof_simulate(&sim, &dir).unwrap();
    let mut rec_job = TofReconstructJob::new(&written);
    rec_job.params.method = TofMethod::Adjoint;
    assert!(
        !rec_job.solves_occlusion(),
        "the adjoint is the first pass alone"
    );
    let mut heard = Vec::new();
    let run = run_tof_reconstruct(&rec_job, &mut |s, d, t| heard.push((s, d, t))).unwrap();
    std::fs::remove_dir_all(&written).unwrap();
    assert_eq!(heard, crate::READ_THEN_SOLVE);
    let r = &run.report;
    assert_eq!((r.method, r.model.as_str()), ("adjoint", "refocused"));
    assert_eq!(r.camera, sim.sidecar.camera);
    assert!(run.hidden.is_none() && r.hidden_returns.is_none());
    assert!(
        r.gate.bins.len() < r.gate.total_bins / 4,
        "{} bins",
        r.gate.bins.len()
    );
    assert!(
        r.returns > 24 * 24 / 2,
        "{} returns of 576 pixels",
        r.returns
    );
    let TofCube::F32(rec) = &run.reconstruction else {
        panic!("the adjoint solves in f32 by default")
    };
    let ranges: Vec<f64> = rec
        .range
        .range_m
        .iter()
        .copied()
        .filter(|&r| r > 0.0)
        .collect();
    let on_a_surface = ranges
        .iter()
        .filter(|&&r| [0.9, 1.1, 1.3].iter().any(|s| (r - s).abs() < 0.03))
        .count();
    assert!(
        on_a_surface as f64 > 0.9 * ranges.len() as f64,
        "{on_a_surface} of {} returns within 3 cm of a surface",
        ranges.len()
    );
}
