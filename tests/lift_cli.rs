//! `clip lift` on the measured LIFT data in `../shared/data` (override with `CLIP_DATA_DIR`):
//! the wall cube of LetterN against LIFT's own reconstruction under Octave, the light-in-flight
//! video of the helical fibre, and bad inputs that must fail cleanly with nothing written. Each
//! test skips, saying why, when the data folder is absent.

use crate::common;

use std::path::{Path, PathBuf};

use clip::imaging::io::read_npy;
use clip::imaging::metrics::correlation;
use common::run_clip;

fn data_dir() -> Option<PathBuf> {
    let lift = clip::imaging::measured_data::measured_data("lift")?;
    lift.parent().map(Path::to_path_buf)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-lift-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn octave_fixture(name: &str) -> Vec<Vec<f64>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("imaging/tests/data/lift_octave")
        .join(name);
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn letter_n_wall_cube_matches_lift_under_octave_and_carries_what_nlos_needs() {
    let Some(dir) = data_dir() else { return };
    let out = out_dir("letter-n");
    let input = dir.join("lift/nlos/raw_data_LetterN.mat");
    let (status, text) = run_clip(&[
        "lift",
        "--input",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(status, 0, "{text}");
    for f in clip::imaging::lift::SnapshotKind::Nlos.output_files() {
        assert!(out.join(f).is_file(), "{f} missing: {text}");
    }
    let cube = read_npy(&out.join("wall_cube.npy")).unwrap();
    assert_eq!(cube.shape.dims(), &[125, 125, 1016]);
    assert_eq!(cube.element, clip::imaging::io::ElementType::F32);
    assert!(cube.data.iter().all(|v| (0.0..=1.0).contains(v)));
    let sidecar: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("wall_cube.json")).unwrap())
            .unwrap();
    assert_eq!(sidecar["schema"], "clip-wall-cube/1");
    assert_eq!(sidecar["dt_s"].as_f64(), Some(4.6e-12));
    assert!((sidecar["c_dt_m"].as_f64().unwrap() - 1.38e-3).abs() < 1e-12);
    assert_eq!(sidecar["grid_pos"].as_array().unwrap().len(), 125 * 125);
    assert_eq!(sidecar["receive_delay_bins"].as_f64(), Some(100.0));
    let solved = sidecar["bins_solved"].as_array().unwrap();
    let (first, end) = (solved[0].as_u64().unwrap(), solved[1].as_u64().unwrap());
    // image_t is zero outside rows 201-499; the rectification spreads the window by <= 13 bins.
    assert!(
        (185..=200).contains(&first) && (499..=515).contains(&end),
        "{first}..{end}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["iterations"], 30);
    assert!(report["stages"].as_array().unwrap().len() >= 5);

    // Against LIFT's own code (30 FISTA iterations of its CPU model under Octave, the same crop
    // and normalisation, before the unwarp). Our cube is unwarped: undo the shift per pixel.
    let shifts: Vec<i64> = sidecar["unwarp_shift_bins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    let nt = 1016usize;
    let mut camera_time = cube.data.clone();
    for (p, series) in camera_time.chunks_mut(nt).enumerate() {
        series.rotate_right(shifts[p].rem_euclid(nt as i64) as usize);
    }
    let ours_sum: Vec<f64> = camera_time.chunks(nt).map(|s| s.iter().sum()).collect();
    let octave_sum: Vec<f64> = octave_fixture("LetterN_octave_time_sum.txt")
        .into_iter()
        .flatten()
        .collect();
    assert_eq!((octave_sum.len(), ours_sum.len()), (125 * 125, 125 * 125));
    let r_sum = correlation(&ours_sum, &octave_sum);
    let peak = octave_fixture("LetterN_octave_peak_frame.txt");
    let t = peak[0][0] as usize - 1;
    let octave_frame: Vec<f64> = peak[1..].iter().flatten().copied().collect();
    let ours_frame: Vec<f64> = camera_time.chunks(nt).map(|s| s[t]).collect();
    assert_eq!(ours_frame.len(), octave_frame.len());
    let r_frame = correlation(&ours_frame, &octave_frame);
    eprintln!("correlation with LIFT under Octave: time-integrated image {r_sum:.4}, frame {t} {r_frame:.4}");
    assert!(r_sum >= 0.9, "time-integrated image correlation {r_sum}");
    assert!(r_frame >= 0.8, "peak frame correlation {r_frame}");

    // The cube as `clip nlos` reads it (MeasuredTransient::read_wall_cube through the sidecar):
    // the hybrid puts the brightest voxel on the letter, 0.18-0.31 m behind the wall, and
    // laterally within the letter's half-width (0.125 m) and a few centimetres of the laser spot
    // (the LIFT paper's geometry; measured: (-0.135, -0.075, 0.206) m, on the N's left stroke).
    let nlos = out.join("nlos");
    let (status, text) = run_clip(&[
        "nlos",
        "--input",
        out.join("wall_cube.json").to_str().unwrap(),
        "--method",
        "hybrid",
        "--quiet",
        "--out",
        nlos.to_str().unwrap(),
    ]);
    assert_eq!(status, 0, "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(nlos.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["method"], "hybrid");
    let b: Vec<f64> = report["volume"]["brightest_xyz_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    eprintln!("clip nlos on the wall cube: brightest voxel at {b:.3?} m");
    assert!(
        (0.15..0.34).contains(&b[2]) && b[0].abs() < 0.2 && b[1].abs() < 0.2,
        "{b:?}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn helical_fibre_video_shows_a_pulse_moving_along_a_connected_path() {
    let Some(dir) = data_dir() else { return };
    let out = out_dir("helix");
    let input = dir.join("lift/lif/DeSense_Ver_HelicalFiber.mat");
    let (status, text) = run_clip(&[
        "lift",
        "--input",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(status, 0, "{text}");
    // A light-in-flight video, named so (not a relay wall's cube).
    for f in clip::imaging::lift::SnapshotKind::LightInFlight.output_files() {
        assert!(out.join(f).is_file(), "{f} missing: {text}");
    }
    assert!(!out.join("wall_cube.npy").exists());
    let sidecar: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("video.json")).unwrap()).unwrap();
    assert_eq!(sidecar["cube_file"], "video.npy");
    let cube = read_npy(&out.join("video.npy")).unwrap();
    let d = cube.shape.dims().to_vec();
    // The script's rows 100:3:720 -> 207 frames; Reg_Size 182 -> N_img 182, crop 129.
    assert_eq!(d, vec![129, 129, 207]);
    let (side, nt) = (d[0], d[2]);
    let energy: Vec<f64> = (0..nt)
        .map(|t| cube.data.iter().skip(t).step_by(nt).sum())
        .collect();
    let top = energy.iter().cloned().fold(0.0, f64::max);
    // The brightest pixel (3 x 3 box-smoothed) of every frame holding a fifth of the peak energy.
    let mut path = Vec::new();
    for t in (0..nt).filter(|&t| energy[t] > 0.2 * top) {
        let at = |i: usize, j: usize| cube.data[(i * side + j) * nt + t];
        let mut best = (f64::NEG_INFINITY, 0usize, 0usize);
        for i in 1..side - 1 {
            for j in 1..side - 1 {
                let mut s = 0.0;
                for di in 0..3 {
                    for dj in 0..3 {
                        s += at(i + di - 1, j + dj - 1);
                    }
                }
                if s > best.0 {
                    best = (s, i, j);
                }
            }
        }
        path.push((best.1 as f64, best.2 as f64));
    }
    assert!(path.len() > nt / 2, "{} bright frames of {nt}", path.len());
    let steps: Vec<f64> = path
        .windows(2)
        .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
        .collect();
    let connected = steps.iter().filter(|&&s| s <= 8.0).count() as f64 / steps.len() as f64;
    let extent = |k: usize| {
        let v = path.iter().map(|p| if k == 0 { p.0 } else { p.1 });
        v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
    };
    eprintln!(
        "helical fibre: {} frames, {:.1} % of steps <= 8 px, extent {} x {} px",
        path.len(),
        100.0 * connected,
        extent(0),
        extent(1)
    );
    // Connected: the pulse moves a few pixels per frame (noise would jump across the image)...
    assert!(connected >= 0.9, "{connected}");
    // ...and travels: it covers most of the loop (a static spot would not).
    assert!(extent(0) >= 50.0 && extent(1) >= 50.0);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_files_and_parameters_fail_with_a_message_and_write_nothing() {
    let Some(dir) = data_dir() else { return };
    let letter_n = dir.join("lift/nlos/raw_data_LetterN.mat");
    let other_sidecar = dir.join("lift/nlos/raw_data_Circle_Square.streak_tform.json");
    let out = out_dir("bad");
    let o = out.to_str().unwrap();
    let i = letter_n.to_str().unwrap();
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["--input", i, "--tform", other_sidecar.to_str().unwrap()],
            1,
            "describes dataset \"Circle_Square\"",
        ),
        (
            vec!["--input", "/nonexistent/raw_data_X.mat"],
            1,
            "No such file",
        ),
        (vec!["--input", i, "--bins", "2000..3000"], 1, "bins"),
        (vec!["--input", i, "--bins", "500..200"], 2, "A < B"),
        (vec!["--input", i, "--iters", "0"], 2, "at least 1"),
        (vec!["--input", i, "--lambda", "-1"], 2, "non-negative"),
        (vec!["--input", i, "--dt-ps", "nan"], 2, "positive"),
        (
            vec!["--input", i, "--solver", "pdhg-tv", "--tv-weight", "0"],
            2,
            "positive",
        ),
        (
            vec!["--input", i, "--projector", "bilinear"],
            2,
            "footprint",
        ),
    ];
    for (args, want_status, want_text) in cases {
        let mut full = vec!["lift", "--out", o, "--quiet"];
        full.extend(&args);
        let (status, text) = run_clip(&full);
        assert_eq!(status, want_status, "{args:?}: {text}");
        assert!(text.contains(want_text), "{args:?}: {text}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

/// A truncated MAT-file and a `.npy` named `.mat`: one clean line of error, with neither the
/// parser's panic message nor its coloured box (terminal escapes) on the terminal.
#[test]
fn malformed_mat_files_give_one_plain_error_line() {
    let Some(dir) = data_dir() else { return };
    let tmp = out_dir("malformed-input");
    std::fs::create_dir_all(&tmp).unwrap();
    let bytes = std::fs::read(dir.join("lift/nlos/raw_data_LetterN.mat")).unwrap();
    let truncated = tmp.join("truncated.mat");
    std::fs::write(&truncated, &bytes[..bytes.len() / 3]).unwrap();
    let npy = tmp.join("array.mat");
    let array = clip::imaging::io::ArrayData::new(
        vec![16, 16],
        vec![0.5; 256],
        clip::imaging::io::ElementType::F64,
    )
    .unwrap();
    clip::imaging::io::write_npy(&npy, &array).unwrap();
    let out = tmp.join("out");
    let o = out.to_str().unwrap();
    for input in [&truncated, &npy] {
        let i = input.to_str().unwrap();
        let (status, text) = run_clip(&["lift", "--input", i, "--out", o, "--quiet"]);
        assert_eq!(status, 1, "{}: {text}", input.display());
        assert!(text.contains("error:"), "{}: {text}", input.display());
        assert!(
            !text.contains("panicked") && !text.contains('\u{1b}'),
            "{}: {text:?}",
            input.display()
        );
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}
