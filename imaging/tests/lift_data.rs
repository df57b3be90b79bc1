//! The LIFT chain on the measured data in `../shared/data` (override with `CLIP_DATA_DIR`), against
//! DATA.md's published facts and fixtures made with LIFT's own code under GNU Octave
//! (`tests/data/lift_octave/make_lift_octave_fixtures.m`). Each test skips, saying why, when the
//! data folder is absent.

use std::path::{Path, PathBuf};

use clip_imaging::io::{IoError, MatFile, MatValue};
use clip_imaging::lift::{
    measure, rectify, BandLayout, LiftError, LiftSnapshot, StreakSidecar, CHECK_POINT_TOLERANCE_PX,
};
use clip_imaging::polyphase_resample::FilterDesign;
use clip_imaging::progress::Silent;

fn data_dir() -> Option<PathBuf> {
    let lift = clip_imaging::measured_data::measured_data("lift")?;
    lift.parent().map(Path::to_path_buf)
}

fn fixture(name: &str) -> Vec<Vec<f64>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/lift_octave")
        .join(name);
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|v| v.parse::<f64>().unwrap())
                .collect()
        })
        .collect()
}

/// LetterN's measurement (MATLAB's resampling filter), or `None` when the data is absent.
fn letter_n_measurement() -> Option<clip_imaging::lift::LiftMeasurement> {
    let dir = data_dir()?;
    let (s, side) = letter_n(&dir);
    let (m, _) = measure(
        &s,
        side.transform("streak_tform").unwrap(),
        None,
        None,
        FilterDesign::Matlab,
    )
    .unwrap();
    Some(m)
}

fn letter_n(dir: &Path) -> (LiftSnapshot, StreakSidecar) {
    let nlos = dir.join("lift/nlos");
    let snap = LiftSnapshot::read(&nlos.join("raw_data_LetterN.mat"), None).unwrap();
    let side = StreakSidecar::read(&nlos.join("raw_data_LetterN.streak_tform.json")).unwrap();
    (snap, side)
}

#[test]
fn every_sidecar_reproduces_its_worked_check_points() {
    let Some(dir) = data_dir() else { return };
    let files = [
        "lift/nlos/raw_data_LetterN.streak_tform.json",
        "lift/nlos/raw_data_Circle_Square.streak_tform.json",
        "lift/lif/DeSense_Ver_Calib_Res.streak_tform.json",
        "lift/lif/DOF_Ver_Calib_Res.streak_tform.json",
    ];
    let mut checked = 0;
    for f in files {
        let s = StreakSidecar::read(&dir.join(f)).unwrap();
        for (name, (t, points)) in &s.transforms {
            assert!(
                points.len() >= 4,
                "{f} {name}: {} check points",
                points.len()
            );
            for p in points {
                let (u, v) = t.source_location(p.x, p.y);
                let err = (u - p.u).abs().max((v - p.v).abs());
                assert!(err <= CHECK_POINT_TOLERANCE_PX, "{f} {name}: {err:e}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 32, "{checked}");
}

#[test]
fn snapshot_fields_are_read_in_their_matlab_class_and_layout() {
    let Some(dir) = data_dir() else { return };
    let (s, _) = letter_n(&dir);
    assert_eq!((s.rows, s.cols), (1016, 1344));
    let c = &s.calibration;
    assert_eq!(c.angles_deg.len(), 7);
    assert!((c.angles_deg[0] - 45.9).abs() < 1e-12 && (c.angles_deg[6] - 138.0).abs() < 1e-12);
    // sub_img_cnt is class double stored as uint16 in LetterN (DATA.md 1.2).
    assert_eq!(c.sub_image_centres[0], 170.0);
    assert_eq!(c.region_size, 173);
    assert!(c.resample);
    let w = c.wall.as_ref().unwrap();
    assert_eq!(w.grid_shape, [125, 125]);
    assert_eq!(w.receive_delay_bins, 100.0);
    assert_eq!(w.laser_pos, [0.0; 3]);
    assert!((w.camera_pos[0] - 1.338).abs() < 1e-3 && (w.camera_pos[2] + 1.415).abs() < 1e-3);
    // grid_pos(:, 1, 2) follows grid_pos(:, 1, 1) after K = 125 points in MATLAB's order: it is
    // entry [0 * 125 + 1] here, and neighbours are 8-10 mm apart (DATA.md).
    let d = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let step_p = d(w.grid_pos[0], w.grid_pos[1]);
    let step_k = d(w.grid_pos[0], w.grid_pos[125]);
    assert!((0.006..0.012).contains(&step_p), "{step_p}");
    assert!((0.006..0.012).contains(&step_k), "{step_k}");
    // Zero border of image_t: rows 201-499 (1-based) hold the data.
    let row_sum = |r: usize| s.image[r * s.cols..(r + 1) * s.cols].iter().sum::<f64>();
    assert_eq!(row_sum(199), 0.0);
    assert!(row_sum(200) > 0.0 && row_sum(498) > 0.0);
    assert_eq!(row_sum(499), 0.0);
}

#[test]
fn the_lct_files_are_served_by_the_same_reader() {
    let Some(dir) = data_dir() else { return };
    for (file, width, total) in [
        ("lct/data_s_u.mat", 0.35, 53_190_216.0),
        ("lct/data_exit_sign.mat", 0.40, 80_358_912.0),
    ] {
        let m = MatFile::read(&dir.join(file)).unwrap();
        let Some(MatValue::Array(r)) = m.get("rect_data") else {
            panic!("{file}: rect_data")
        };
        assert_eq!(r.dims(), &[64, 64, 2048]);
        assert_eq!(r.class(), clip_imaging::io::MatClass::Double);
        let sum: f64 = r.column_major().iter().sum();
        assert_eq!(sum, total, "{file}: photon counts (DATA.md table)");
        assert!(r
            .column_major()
            .iter()
            .all(|v| v.fract() == 0.0 && *v >= 0.0));
        let Some(MatValue::Array(w)) = m.get("width") else {
            panic!("{file}: width")
        };
        assert_eq!(w.column_major(), &[width]);
    }
}

#[test]
fn band_table_matches_data_md() {
    let Some(dir) = data_dir() else { return };
    let table: [(&str, [(i64, usize); 7]); 2] = [
        (
            "raw_data_LetterN.mat",
            [
                (170, 120),
                (341, 96),
                (511, 88),
                (684, 86),
                (855, 94),
                (1029, 110),
                (1208, 130),
            ],
        ),
        (
            "raw_data_Circle_Square.mat",
            [
                (164, 122),
                (338, 96),
                (509, 88),
                (683, 86),
                (854, 94),
                (1027, 106),
                (1204, 122),
            ],
        ),
    ];
    for (file, want) in table {
        let s = LiftSnapshot::read(&dir.join("lift/nlos").join(file), None).unwrap();
        let layout = BandLayout::new(&s.calibration, &s.calibration.sub_image_centres).unwrap();
        assert_eq!(layout.n_img, 174, "{file}");
        let got: Vec<(i64, usize)> = layout.bands.iter().map(|b| (b.centre, b.half)).collect();
        assert_eq!(got, want, "{file}");
    }
}

#[test]
fn rectification_matches_the_octave_reference_rows() {
    let Some(dir) = data_dir() else { return };
    let (s, side) = letter_n(&dir);
    let rect = rectify(
        &s.image,
        s.rows,
        s.cols,
        side.transform("streak_tform").unwrap(),
    );
    let want = fixture("LetterN_rectified_rows_301_304.txt");
    let scale = want.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst = 0.0f64;
    for (i, row) in want.iter().enumerate() {
        assert_eq!(row.len(), s.cols);
        for (j, &w) in row.iter().enumerate() {
            worst = worst.max((rect[(300 + i) * s.cols + j] - w).abs());
        }
    }
    // Same formula, same bilinear weights: only the rounding of the coordinates differs.
    assert!(worst <= 1e-10 * scale, "worst {worst:e} of {scale}");
}

#[test]
fn bands_match_octave_resample_with_its_filter_and_state_the_matlab_difference() {
    let Some(dir) = data_dir() else { return };
    let (s, side) = letter_n(&dir);
    let t = side.transform("streak_tform").unwrap();
    let (octave, _) = measure(&s, t, None, None, FilterDesign::Octave).unwrap();
    let (matlab, _) = measure(&s, t, None, None, FilterDesign::Matlab).unwrap();
    let (n, nt) = (octave.n_img, octave.nt);
    for k in [1usize, 4, 7] {
        let want = fixture(&format!("LetterN_band{k}_rows_301_304.txt"));
        let (mut worst, mut diff_matlab, mut scale) = (0.0f64, 0.0f64, 0.0f64);
        for (i, row) in want.iter().enumerate() {
            assert_eq!(row.len(), n);
            for (u, &w) in row.iter().enumerate() {
                let at = (k - 1) * n * nt + u * nt + 300 + i;
                worst = worst.max((octave.b[at] - w).abs());
                diff_matlab = diff_matlab.max((matlab.b[at] - w).abs());
                scale = scale.max(w.abs());
            }
        }
        // Octave's 2899-tap filter summed in another order: rounding only.
        assert!(worst <= 1e-9 * scale, "band {k}: {worst:e} of {scale}");
        // MATLAB's shorter design differs measurably but slightly from Octave's.
        eprintln!(
            "band {k}: MATLAB-design vs Octave resample max |diff| {:.3e} ({:.2} % of the band's max)",
            diff_matlab,
            100.0 * diff_matlab / scale
        );
        assert!(diff_matlab < 0.05 * scale, "band {k}: {diff_matlab:e}");
    }
}

#[test]
fn truncated_and_incomplete_files_are_typed_errors() {
    let Some(dir) = data_dir() else { return };
    let tmp = std::env::temp_dir().join(format!("clip-lift-bad-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // A truncated copy.
    let bytes = std::fs::read(dir.join("lift/nlos/raw_data_LetterN.mat")).unwrap();
    let cut = tmp.join("cut.mat");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let e = LiftSnapshot::read(&cut, None).unwrap_err();
    assert!(
        matches!(e, LiftError::Io(IoError::Corrupt { .. })),
        "truncated: {e}"
    );
    // An image with a NaN, no Calib_Res.
    let nan = tmp.join("nan.mat");
    let not_a_number = f64::NAN;
    let mat = matrw::matfile!(image_t: matrw::matvar!([[1.0, 2.0], [not_a_number, 4.0]]));
    matrw::save_matfile_v7(nan.to_str().unwrap(), mat, true).unwrap();
    let e = LiftSnapshot::read(&nan, None).unwrap_err().to_string();
    assert!(e.contains("image_t") && e.contains("not finite"), "{e}");
    let ok = tmp.join("no_calib.mat");
    let mat = matrw::matfile!(image_t: matrw::matvar!([[1.0, 2.0], [3.0, 4.0]]));
    matrw::save_matfile_v7(ok.to_str().unwrap(), mat, true).unwrap();
    let e = LiftSnapshot::read(&ok, None).unwrap_err().to_string();
    assert!(e.contains("Calib_Res is missing"), "{e}");
    // A struct without Angle.
    let partial = tmp.join("partial.mat");
    let mat = matrw::matfile!(
        image_t: matrw::matvar!([[1.0, 2.0], [3.0, 4.0]]),
        Calib_Res: matrw::matvar!({ Reg_Size: 173.0 })
    );
    matrw::save_matfile_v7(partial.to_str().unwrap(), mat, true).unwrap();
    let e = LiftSnapshot::read(&partial, None).unwrap_err().to_string();
    assert!(e.contains("Calib_Res.Angle is missing"), "{e}");
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// The README's data table lists LIFT's static spot pattern (one sensor line, 1 x 1344): the
/// light-in-flight pipeline once indexed its empty row range and panicked.
#[test]
fn a_static_one_line_snapshot_is_refused_with_the_reason() {
    let Some(dir) = data_dir() else { return };
    let path = dir.join("lift/lif/DeSense_Ver_SpotPattern.mat");
    let job = clip_imaging::lift::LiftJob::new(&path);
    let Err(e) = clip_imaging::lift::run_lift(&job, &mut Silent) else {
        panic!("a static snapshot is refused");
    };
    let e = e.to_string();
    assert!(
        e.contains("1 x 1344") && e.contains("100:3:720") && e.contains("static"),
        "{e}"
    );
}

#[test]
fn a_sidecar_of_another_schema_or_with_a_wrong_check_point_is_refused() {
    let Some(dir) = data_dir() else { return };
    let text =
        std::fs::read_to_string(dir.join("lift/nlos/raw_data_LetterN.streak_tform.json")).unwrap();
    let tmp = std::env::temp_dir().join(format!("clip-lift-sidecar-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let schema = tmp.join("schema.json");
    std::fs::write(
        &schema,
        text.replace("lift-streak-tform/1", "lift-streak-tform/9"),
    )
    .unwrap();
    let e = StreakSidecar::read(&schema).unwrap_err().to_string();
    assert!(e.contains("schema"), "{e}");
    let point = tmp.join("point.json");
    std::fs::write(&point, text.replace("-28.74768783654781", "-28.7476878")).unwrap();
    let e = StreakSidecar::read(&point).unwrap_err().to_string();
    assert!(e.contains("check point"), "{e}");
    let garbage = tmp.join("garbage.json");
    std::fs::write(&garbage, "{ not json").unwrap();
    assert!(matches!(
        StreakSidecar::read(&garbage),
        Err(LiftError::Sidecar { .. })
    ));
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// The column (1-based) of the brightest sample in each lenslet's nominal region
/// `round(sub_img_cnt) +- Reg_Size / 2`, minus `sub_img_cnt`: where the plume's apex sits
/// relative to the calibrated centre; RMS over the 7 bands.
fn apex_rms(image: &[f64], rows: usize, cols: usize, s: &LiftSnapshot) -> f64 {
    let c = &s.calibration;
    let h = (c.region_size / 2) as i64;
    let mut sq = 0.0;
    for &centre in &c.sub_image_centres {
        let mid = centre.round() as i64;
        let (mut best, mut at) = (f64::NEG_INFINITY, 0i64);
        for col in (mid - h).max(1)..=(mid + h).min(cols as i64) {
            for r in 0..rows {
                let v = image[r * cols + col as usize - 1];
                if v > best {
                    best = v;
                    at = col;
                }
            }
        }
        sq += (at as f64 - centre).powi(2);
    }
    (sq / c.sub_image_centres.len() as f64).sqrt()
}

/// `image` warped by an arbitrary output-to-input map, bilinear, zero fill.
fn warp_with(
    raw: &[f64],
    rows: usize,
    cols: usize,
    map: impl Fn(f64, f64) -> (f64, f64),
) -> Vec<f64> {
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            let (u, v) = map(c as f64 + 1.0, r as f64 + 1.0);
            out[r * cols + c] =
                clip_imaging::lift::sample_bilinear_zero_fill(raw, rows, cols, v - 1.0, u - 1.0);
        }
    }
    out
}

#[test]
fn rectification_brings_the_plume_apexes_to_the_calibrated_centres_and_wrong_variants_do_not() {
    use clip_imaging::lift::StreakTransform;
    let Some(dir) = data_dir() else { return };
    let (s, side) = letter_n(&dir);
    let t = side.transform("streak_tform").unwrap();
    let StreakTransform::Polynomial {
        a,
        b,
        norm_xy,
        norm_uv,
        ..
    } = t.clone()
    else {
        panic!("LetterN's streak_tform is polynomial")
    };
    let (rows, cols) = (s.rows, s.cols);
    let raw = apex_rms(&s.image, rows, cols, &s);
    let correct = apex_rms(&rectify(&s.image, rows, cols, t), rows, cols, &s);
    // The three wrong readings of DATA.md section 6.
    let swapped_norms = StreakTransform::polynomial(a, b, norm_uv, norm_xy).unwrap();
    let xy_uv = apex_rms(
        &rectify(&s.image, rows, cols, &swapped_norms),
        rows,
        cols,
        &s,
    );
    let swapped_ab = StreakTransform::polynomial(b, a, norm_xy, norm_uv).unwrap();
    let ab = apex_rms(&rectify(&s.image, rows, cols, &swapped_ab), rows, cols, &s);
    // The polynomial taken as the forward (raw -> rectified) map: each output pixel samples the
    // raw image where the polynomial's inverse sends it (Newton's method on P(q) = p).
    let forward = warp_with(&s.image, rows, cols, |x, y| {
        let (mut qx, mut qy) = (x, y);
        for _ in 0..8 {
            let (px, py) = t.source_location(qx, qy);
            let e = 1e-3;
            let (ax, ay) = t.source_location(qx + e, qy);
            let (bx, by) = t.source_location(qx, qy + e);
            let (j11, j21, j12, j22) = ((ax - px) / e, (ay - py) / e, (bx - px) / e, (by - py) / e);
            let det = j11 * j22 - j12 * j21;
            let (rx, ry) = (px - x, py - y);
            qx -= (j22 * rx - j12 * ry) / det;
            qy -= (-j21 * rx + j11 * ry) / det;
        }
        (qx, qy)
    });
    let fwd = apex_rms(&forward, rows, cols, &s);
    eprintln!(
        "apex RMS (px): raw {raw:.1}, correct {correct:.1}, forward-map {fwd:.1}, XY/UV swapped {xy_uv:.1}, A/B swapped {ab:.1}"
    );
    // DATA.md (an apex found by its own rule): raw 24.7, correct 8.5, forward 52.4, swapped 53.5.
    assert!((20.0..32.0).contains(&raw), "raw {raw}");
    assert!(correct < 12.0 && correct < 0.5 * raw, "correct {correct}");
    for (name, v) in [
        ("forward-map", fwd),
        ("XY/UV swapped", xy_uv),
        ("A/B swapped", ab),
    ] {
        assert!(v > raw, "{name} {v} should be worse than the raw {raw}");
    }
}

#[test]
fn clip_projection_equals_lift_rf_cylarray_to_the_interpolation_error() {
    use clip_imaging::lift::lift_frame_model;
    use clip_operators::embodiments::{FieldOfView, LensletArray, Projector};
    use clip_operators::LinearOperator;
    // No measured data needed: the fixture holds the frames and LIFT's projections of them.
    let angles = [45.9, 64.4, 77.5, 90.8, 111.8, 127.7, 138.0];
    let n = 64;
    let models = [Projector::Footprint, Projector::Linear]
        .map(|p| (p, lift_frame_model::<f64>(&angles, n, p).unwrap()));
    let flipped_thetas: Vec<f64> = angles.iter().map(|a| 90.0 - a).collect();
    let flipped = LensletArray::<f64>::new([n, n], &flipped_thetas, n, FieldOfView::Full).unwrap();
    for (frame_file, lines_file, bound) in [
        (
            "model_frame_random_64.txt",
            "model_lines_random_64.txt",
            0.02,
        ),
        ("model_frame_blobs_64.txt", "model_lines_blobs_64.txt", 0.02),
    ] {
        let frame = fixture(frame_file);
        let lines = fixture(lines_file);
        // LIFT's CPU model zeroes ((j - n/2)/n)^2 + ((i - n/2)/n)^2 >= 1/4 (1-based i, j) first.
        let mut x = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let (xi, yi) = (
                    (j as f64 + 1.0 - n as f64 / 2.0) / n as f64,
                    (i as f64 + 1.0 - n as f64 / 2.0) / n as f64,
                );
                if xi * xi + yi * yi < 0.25 {
                    x[i * n + j] = frame[i][j];
                }
            }
        }
        let relative = |y: &[f64]| {
            let (mut num, mut den) = (0.0, 0.0);
            for k in 0..7 {
                for u in 0..n {
                    let w = lines[u][k];
                    num += (y[k * n + u] - w).powi(2);
                    den += w * w;
                }
            }
            (num / den).sqrt()
        };
        let rel_flipped = relative(&flipped.apply_alloc(&x));
        let rels: Vec<f64> = models
            .iter()
            .map(|(_, m)| relative(&m.apply_alloc(&x)))
            .collect();
        if frame_file.contains("blobs") {
            // On a smooth frame the footprint is LIFT's bilinear rotate-and-sum up to rounding of
            // the sampling (0.03 % measured); the linear splat is off by its own 1.7 %.
            assert!(
                rels[0] < 0.2 * rels[1],
                "footprint {} vs linear {}",
                rels[0],
                rels[1]
            );
        }
        for ((projector, _), &rel) in models.iter().zip(&rels) {
            eprintln!("{frame_file}, {projector:?}: relative difference {rel:.4} (theta = Angle - 90), {rel_flipped:.4} (theta = 90 - Angle)");
            assert!(rel < bound, "{frame_file}, {projector:?}: {rel}");
            assert!(
                rel_flipped > 5.0 * rel,
                "{frame_file}: flipped {rel_flipped} vs {rel}"
            );
        }
    }
}

/// PDHG with TV on LetterN against LIFT's FISTA, 30 iterations each on the gated bins: the TV
/// term lowers the total variation of the wall images, keeps the cube close to FISTA's
/// (correlation), and pays for it with a bounded rise of LIFT's objective (the TV term is not in
/// it). The total variation is also checked against the `Gradient` operator's.
#[test]
fn pdhg_tv_smooths_the_wall_cube_within_a_bounded_rise_of_lifts_objective() {
    use clip_imaging::lift::{solve_wall_cube, WallCubeParams, WallCubeSolver};
    let Some(m) = letter_n_measurement() else {
        return;
    };
    let fista = solve_wall_cube(&m, &WallCubeParams::default(), &mut |_| {}).unwrap();
    let tv = solve_wall_cube(
        &m,
        &WallCubeParams {
            solver: WallCubeSolver::PdhgTv { tv_weight: 0.05 },
            ..WallCubeParams::default()
        },
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(fista.bins_solved, tv.bins_solved);
    assert_eq!(tv.iterations, 30);
    let (a, b): (Vec<f64>, Vec<f64>) = fista
        .cube
        .iter()
        .zip(&tv.cube)
        .map(|(&u, &v)| (u as f64, v as f64))
        .unzip();
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(&b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    let r = sab / (saa * sbb).sqrt();
    eprintln!(
        "FISTA: objective {:.2}, TV {:.1}; PDHG-TV: objective {:.2}, TV {:.1}; correlation {r:.3}",
        fista.objective, fista.total_variation, tv.objective, tv.total_variation
    );
    assert!(tv.total_variation < 0.5 * fista.total_variation);
    assert!(tv.objective < 1.3 * fista.objective && tv.objective > fista.objective * 0.9);
    assert!(r > 0.9, "correlation {r}");
    // The reported TV of FISTA's cube against Gradient over the wall axes of the solved bins.
    use clip_operators::transforms::{Boundary, Gradient};
    use clip_operators::LinearOperator;
    let (nn, nt, bins) = (fista.n_img, fista.nt, fista.bins_solved.clone());
    let solved: Vec<f64> = fista
        .cube
        .chunks(nt)
        .flat_map(|line| line[bins.clone()].iter().map(|&v| v as f64))
        .collect();
    let g = Gradient::with_axes([nn, nn, bins.len()], &[0, 1], Boundary::Neumann).unwrap();
    let d = g.apply_alloc(&solved);
    let (dx, dy) = d.split_at(solved.len());
    let reference: f64 = dx.iter().zip(dy).map(|(u, v)| u.hypot(*v)).sum();
    assert!((reference - fista.total_variation).abs() < 1e-3 * reference);
}

/// A `lambda` sweep warm-started from LIFT's `lambda = 0.1` cube on LetterN gets below the
/// objective of more cold iterations (measured: at `lambda = 0.05`, 15 warm iterations 156.06
/// against 30 cold 156.39; at `lambda = 0.2`, 10 warm 484.27 against 20 cold 485.35); a start of
/// another shape or with a NaN is refused.
#[test]
fn a_warm_started_lambda_sweep_beats_more_cold_iterations() {
    use clip_imaging::lift::{solve_wall_cube, solve_wall_cube_from, LiftError, WallCubeParams};
    let Some(m) = letter_n_measurement() else {
        return;
    };
    let with = |lambda: f64, iterations: usize| WallCubeParams {
        lambda: Some(lambda),
        iterations,
        ..WallCubeParams::default()
    };
    let base = solve_wall_cube(&m, &with(0.1, 30), &mut |_| {}).unwrap();
    for (lambda, warm_iters, cold_iters) in [(0.05, 15, 30), (0.2, 10, 20)] {
        let cold = solve_wall_cube(&m, &with(lambda, cold_iters), &mut |_| {}).unwrap();
        let warm = solve_wall_cube_from(&m, &with(lambda, warm_iters), &base, &mut |_| {}).unwrap();
        eprintln!(
            "lambda {lambda}: {warm_iters} warm {:.4}, {cold_iters} cold {:.4}",
            warm.objective, cold.objective
        );
        assert_eq!(warm.iterations, warm_iters);
        assert!(
            warm.objective < cold.objective,
            "lambda {lambda}: warm {} cold {}",
            warm.objective,
            cold.objective
        );
    }
    let mut wrong = base.clone();
    wrong.nt -= 1;
    let e = solve_wall_cube_from(&m, &with(0.1, 1), &wrong, &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            e,
            LiftError::Parameter {
                name: "warm start",
                ..
            }
        ),
        "{e}"
    );
    let mut nan = base;
    nan.cube[12345] = f32::NAN;
    let e = solve_wall_cube_from(&m, &with(0.1, 1), &nan, &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("element 12345"), "{e}");
}

/// What LIFT's rounded speed of light (3e8 m/s) changes on LetterN against the exact one: the
/// unwarp's per-pixel shift `round(d / (c dt))` (`clip_operators::physics` quotes these figures).
/// The exact shifts are the rounded ones' real values scaled by `3e8 / c`, each rounded: they can
/// differ by one bin only where a shift sits within 0.069 % of its size from a half bin.
#[test]
fn the_rounded_speed_of_light_moves_letter_ns_unwarp_by_at_most_one_bin() {
    use clip_imaging::lift::unwarp_shifts;
    use clip_operators::physics::{ROUNDED_SPEED_OF_LIGHT, SPEED_OF_LIGHT};
    let Some(dir) = data_dir() else { return };
    let (snap, side) = letter_n(&dir);
    let wall = snap
        .calibration
        .wall
        .as_ref()
        .expect("LetterN holds its wall");
    let dt = side.dt_ps.expect("LetterN's sidecar states dt") * 1e-12;
    let rounded = unwarp_shifts(wall, dt, ROUNDED_SPEED_OF_LIGHT).unwrap();
    let exact = unwarp_shifts(wall, dt, SPEED_OF_LIGHT).unwrap();
    assert_eq!(rounded.len(), exact.len());
    let moved = rounded.iter().zip(&exact).filter(|(a, b)| a != b).count();
    let worst = rounded
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .max()
        .unwrap_or(0);
    let largest = rounded.iter().map(|s| s.abs()).max().unwrap_or(0);
    eprintln!(
        "LetterN unwarp (dt {:.3} ps): shifts up to {largest} bins; {moved} of {} pixels move, by at most {worst} bin",
        dt * 1e12,
        rounded.len()
    );
    assert!(largest > 0, "LetterN's wall has non-zero shifts");
    assert!(worst <= 1, "a shift moved by {worst} bins");
    // Where the two differ, the real-valued shift sat next to a half bin.
    let ratio = ROUNDED_SPEED_OF_LIGHT / SPEED_OF_LIGHT;
    for (&r, &e) in rounded.iter().zip(&exact) {
        assert!(
            (e as f64 - r as f64 * ratio).abs() <= 0.5 + 0.5 * ratio + 1e-9,
            "{r} vs {e}"
        );
    }
}

/// The job's one `lambda`: `params.lambda` reaches the solve (it was overridden by a second
/// field), `None` takes the published value of the kind, and the objective moves with it.
#[test]
fn the_jobs_lambda_is_the_one_the_solve_uses() {
    use clip_imaging::lift::{run_lift, LiftJob, NLOS_LAMBDA};
    let Some(dir) = data_dir() else { return };
    let mut job = LiftJob::new(dir.join("lift/nlos/raw_data_LetterN.mat"));
    job.params.iterations = 3;
    let published = run_lift(&job, &mut Silent).unwrap();
    assert_eq!(published.lambda, NLOS_LAMBDA);
    job.params.lambda = Some(0.4);
    let chosen = run_lift(&job, &mut Silent).unwrap();
    assert_eq!(chosen.lambda, 0.4);
    assert_ne!(chosen.objective, published.objective);
}
