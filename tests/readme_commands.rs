//! Every command line of the README, run as written, in order, in one scratch folder (so a later
//! command reads what an earlier one wrote, as it does for a reader): each must exit 0 and write
//! what the README says it writes, and what it writes must be the picture it describes, never
//! noise. The checks compare with independent references wherever one exists: the authors' own
//! outputs beside the measured data (`../shared/data/*/reference`), the scene's stated geometry,
//! the clean image the noisy input was made from, the calibration rig's truth. Elsewhere a
//! structure check: the lag-1 correlation of neighbouring samples along every axis (about 0 for
//! noise, as the check of the check below measures).
//!
//! The README's commands are its indented lines `cargo run --release -- ARGS` (a trailing `# ...`
//! is a comment); `../shared/data/` becomes the measured-data folder (`CLIP_DATA_DIR` overrides
//! it). The one `mpirun` line is run by `.ci/mpi-tests`. `noisy.png` and `x.npy`, the reader's
//! own files in the README, are made here from a known clean image.

use crate::common::run_clip_in;

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use clip::imaging::io::{read_array, write_npy, write_png, ArrayData, ElementType};
use clip::imaging::measured_data::{measured_data, measured_data_dir};
use clip::imaging::metrics::correlation;
use serde_json::Value;

/// The README's command lines, in order, each once: its line number and its arguments.
fn readme_commands() -> Vec<(usize, Vec<String>)> {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("read README.md");
    let mut seen = HashSet::new();
    readme
        .lines()
        .enumerate()
        .filter_map(|(i, line)| {
            let rest = line.strip_prefix("    cargo run --release -- ")?;
            let rest = rest.split(" #").next().unwrap_or(rest);
            let args: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
            seen.insert(args.clone()).then_some((i + 1, args))
        })
        .collect()
}

/// The value after `flag` in `args`.
fn flag<'a>(args: &'a [String], flag: &str) -> Option<&'a str> {
    let i = args.iter().position(|a| a == flag)?;
    args.get(i + 1).map(String::as_str)
}

/// The correlation of every sample with its neighbour along `axis` of a C-order array of
/// `dims` (about 0 for white noise, near 1 for an image of objects).
fn lag_one_correlation(data: &[f64], dims: &[usize], axis: usize) -> f64 {
    let stride: usize = dims[axis + 1..].iter().product();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (i, &v) in data.iter().enumerate() {
        if (i / stride) % dims[axis] + 1 < dims[axis] {
            a.push(v);
            b.push(data[i + stride]);
        }
    }
    correlation(&a, &b)
}

/// Asserts that the array at `path` is finite, not constant, and structured along every axis
/// longer than 2 (lag-1 correlation above 0.5); returns it.
fn assert_structured(path: &Path, what: &str) -> ArrayData {
    let a = read_array(path).unwrap_or_else(|e| panic!("{what}: {}: {e}", path.display()));
    assert!(a.data.iter().all(|v| v.is_finite()), "{what}: non-finite");
    let dims = a.shape.dims().to_vec();
    for axis in 0..dims.len() {
        if dims[axis] > 2 {
            let c = lag_one_correlation(&a.data, &dims, axis);
            eprintln!("{what}: lag-1 correlation along axis {axis}: {c:.3}");
            assert!(c > 0.5, "{what}: axis {axis} looks like noise ({c:.3})");
        }
    }
    a
}

/// The maximum over the first axis of a C-order `[nz, ny, nx]` volume.
fn max_over_z(v: &ArrayData) -> (usize, usize, Vec<f64>) {
    let d = v.shape.dims();
    let (nz, plane) = (d[0], d[1] * d[2]);
    let mut mip = vec![f64::NEG_INFINITY; plane];
    for z in 0..nz {
        for (m, &x) in mip.iter_mut().zip(&v.data[z * plane..(z + 1) * plane]) {
            *m = m.max(x);
        }
    }
    (d[1], d[2], mip)
}

fn report(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The shared header of every report: the tool named as typed, this version, the threads, the
/// command line that ran (the README's arguments) and the seed key.
fn assert_header(r: &Value, args: &[String], what: &str) {
    let tool = r["tool"].as_str().unwrap_or_default();
    let typed = format!("clip {}", args[0]);
    assert!(tool.starts_with(&typed), "{what}: tool {tool:?}");
    assert_eq!(r["version"], env!("CARGO_PKG_VERSION"), "{what}");
    assert!(r["threads"].as_u64().is_some_and(|t| t >= 1), "{what}");
    let line: Vec<&str> = r["command_line"]
        .as_array()
        .unwrap_or_else(|| panic!("{what}: no command_line"))
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert_eq!(line.len(), args.len() + 1, "{what}: {line:?}");
    assert!(r.get("seed").is_some(), "{what}: no seed");
}

/// A 64 x 64 image of two flat rectangles (0.2 and 0.8 on 0.5) and the same with Gaussian
/// noise of sigma 0.1 (seed 3), both in [0, 1].
fn clean_and_noisy() -> (Vec<f64>, Vec<f64>) {
    let n = 64;
    let clean: Vec<f64> = (0..n * n)
        .map(|i| {
            let (r, c) = (i / n, i % n);
            if (8..28).contains(&r) && (8..40).contains(&c) {
                0.2
            } else if (34..58).contains(&r) && (20..56).contains(&c) {
                0.8
            } else {
                0.5
            }
        })
        .collect();
    let mut rng = clip::operators::random::SplitMix64::new(3);
    let noisy = clean
        .iter()
        .map(|&v| (v + 0.1 * rng.normal()).clamp(0.0, 1.0))
        .collect();
    (clean, noisy)
}

fn psnr(a: &[f64], b: &[f64]) -> f64 {
    let mse = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64;
    -10.0 * mse.log10()
}

/// The checks of one command's outputs, by what it is.
fn check(args: &[String], work: &Path, clean: &[f64], noisy: &[f64]) {
    let what = args.join(" ");
    let out = work.join(flag(args, "--out").expect("every README command names --out"));
    assert!(out.exists(), "{what}: wrote no {}", out.display());
    let sub = (args[0].as_str(), args.get(1).map(String::as_str));
    if sub == ("tof", Some("simulate")) {
        // A data file and its sidecar, which says how it was made.
        let sidecar = report(&out.join("snapshot.json"));
        assert!(sidecar["seed"].as_u64().is_some(), "{what}: {sidecar}");
    } else if sub.0 != "denoise" {
        let name = if sub.0 == "calibrate" {
            "calibration.json"
        } else {
            "report.json"
        };
        assert_header(&report(&out.join(name)), args, &what);
    }
    match sub {
        ("demo", _) => {
            // The all-in-focus image against the scene's own reference view.
            let aif = assert_structured(&out.join("all_in_focus.npy"), &what);
            let truth = read_array(&out.join("ground_truth.png")).unwrap();
            assert_eq!(aif.data.len(), truth.data.len(), "{what}");
            let c = correlation(&aif.data, &truth.data);
            eprintln!("{what}: all-in-focus against the ground truth: correlation {c:.3}");
            assert!(c > 0.9, "{what}: {c}");
        }
        ("denoise", _) => {
            let got = read_array(&out).unwrap().data;
            let (before, after) = (psnr(noisy, clean), psnr(&got, clean));
            eprintln!("{what}: PSNR {before:.1} dB -> {after:.1} dB");
            assert!(after > before + 3.0, "{what}: {before} -> {after}");
        }
        ("lift", _) => {
            let input = flag(args, "--input").unwrap();
            let name = if input.contains("/lif/") {
                "video.npy"
            } else {
                "wall_cube.npy"
            };
            let cube = assert_structured(&out.join(name), &what);
            if input.ends_with("raw_data_LetterN.mat") {
                // The time sum of the wall cube against the authors' own LIFT chain.
                let Some(r) = measured_data("lift/reference/LetterN/wall_tsum.npy") else {
                    return;
                };
                let reference = read_array(&r).unwrap();
                let d = cube.shape.dims();
                let nt = d[2];
                let sum: Vec<f64> = cube.data.chunks(nt).map(|t| t.iter().sum()).collect();
                assert_eq!(sum.len(), reference.data.len(), "{what}");
                let c = correlation(&sum, &reference.data);
                eprintln!("{what}: time sum against the authors' chain: correlation {c:.4}");
                assert!(c > 0.95, "{what}: {c}");
            }
        }
        ("nlos", Some("simulate")) => {
            assert_structured(&out.join("volume.npy"), &what);
        }
        ("nlos", _) => {
            let input = flag(args, "--input").unwrap();
            let volume = assert_structured(&out.join("volume.npy"), &what);
            let (ny, nx, mip) = max_over_z(&volume);
            let reference =
                |relative: &str| measured_data(relative).map(|p| read_array(&p).unwrap());
            let (c, bound) = if input.ends_with("data_s_u.mat") {
                let Some(r) = reference("lct/reference/data_s_u/lct_mip.npy") else {
                    return;
                };
                assert_eq!(mip.len(), r.data.len(), "{what}");
                (correlation(&mip, &r.data), 0.99)
            } else if input.ends_with("data_exit_sign.mat") {
                let Some(r) = reference("lct/reference/data_exit_sign/fk_mip_fulldepth.npy") else {
                    return;
                };
                assert_eq!(mip.len(), r.data.len(), "{what}");
                (correlation(&mip, &r.data), 0.99)
            } else {
                // LetterN's hidden volume against the MIP of the authors' phasor field on their
                // own 100 x 100 grid of 6 mm from (-0.294, -0.300) m, whose columns run along -x
                // (authors_reference.rs): clip's MIP sampled there (nearest voxel), mirrored.
                let Some(r) = reference("lift/reference/LetterN/phasor_mip.npy") else {
                    return;
                };
                let geometry = &report(&out.join("report.json"))["volume"];
                let at = |key: &str, i: usize| geometry[key][i].as_f64().unwrap();
                let sampled: Vec<f64> = (0..100 * 100)
                    .map(|k| {
                        let (row, col) = (k / 100, 99 - k % 100);
                        let (x, y) = (-0.294 + 0.006 * col as f64, -0.300 + 0.006 * row as f64);
                        let ix = ((x - at("origin_xyz_m", 0)) / at("spacing_xyz_m", 0)).round();
                        let iy = ((y - at("origin_xyz_m", 1)) / at("spacing_xyz_m", 1)).round();
                        let ix = ix.clamp(0.0, (nx - 1) as f64) as usize;
                        let iy = iy.clamp(0.0, (ny - 1) as f64) as usize;
                        mip[iy * nx + ix]
                    })
                    .collect();
                (correlation(&sampled, &r.data), 0.75)
            };
            eprintln!("{what}: MIP against the authors' release: correlation {c:.4}");
            assert!(c > bound, "{what}: {c}");
        }
        ("tof", Some("simulate")) => {
            let snapshot = read_array(&out.join("snapshot.npy")).unwrap();
            assert_eq!(snapshot.shape.dims(), &[7, 125, 1016], "{what}");
            assert!(snapshot.data.iter().sum::<f64>() > 0.0, "{what}: no light");
        }
        ("tof", Some("reconstruct")) => {
            // The boxes scene: a box at 0.9 m and a letter L at 1.1 m before a wall at 1.3 m.
            let range = assert_structured(&out.join("range.npy"), &what);
            let returns: Vec<f64> = range.data.iter().copied().filter(|&r| r > 0.0).collect();
            assert!(returns.len() * 2 > range.data.len(), "{what}: few returns");
            for surface in [0.9, 1.1, 1.3] {
                let near = returns
                    .iter()
                    .filter(|&&r| (r - surface).abs() < 0.02)
                    .count();
                eprintln!("{what}: {near} returns within 2 cm of {surface} m");
                assert!(near * 100 > returns.len(), "{what}: {surface} m missing");
            }
            let stray = returns
                .iter()
                .filter(|&&r| [0.9, 1.1, 1.3].iter().all(|s| (r - s).abs() >= 0.02))
                .count();
            assert!(stray * 20 < returns.len(), "{what}: {stray} stray returns");
        }
        ("tof", Some("lightfield")) => {
            let rows = report(&out.join("report.json"))["rows"].clone();
            let rows = rows.as_array().expect("rows");
            assert_eq!(rows.len(), 20, "{what}: four scenes at five sides");
            for row in rows {
                let (model, adjoint) = (
                    row["light_field_relative_error"].as_f64().unwrap(),
                    row["adjoint_relative_error"].as_f64().unwrap(),
                );
                assert!(model < 0.25 && model < adjoint / 2.0, "{what}: {row}");
            }
        }
        ("calibrate", _) => {
            let c = report(&out.join("calibration.json"));
            let fx = c["intrinsics"]["fx"].as_f64().unwrap();
            let fy = c["intrinsics"]["fy"].as_f64().unwrap();
            // The built-in rig's truth (fx 800, fy 790), within 5 of its standard errors.
            for (got, truth, error) in [(fx, 800.0, "fx"), (fy, 790.0, "fy")] {
                let s = c["std_errors"][error].as_f64().unwrap();
                assert!((got - truth).abs() < 5.0 * s, "{what}: {error} {got} ({s})");
            }
        }
        other => panic!("{what}: the README runs a command this test does not check: {other:?}"),
    }
}

/// The structure check tells noise from an image: on white noise its lag-1 correlation is near
/// 0 along every axis, so it fails where the README's outputs pass.
#[test]
fn the_structure_check_refuses_noise() {
    let (clean, noisy) = clean_and_noisy();
    let noise: Vec<f64> = noisy.iter().zip(&clean).map(|(n, c)| n - c).collect();
    for axis in 0..2 {
        let c = lag_one_correlation(&noise, &[64, 64], axis);
        assert!(c.abs() < 0.1, "axis {axis}: {c}");
        assert!(lag_one_correlation(&clean, &[64, 64], axis) > 0.9);
    }
}

#[test]
fn every_readme_command_runs_and_shows_what_it_describes() {
    if measured_data("lift").is_none() || measured_data("lct").is_none() {
        return;
    }
    let work = std::env::temp_dir().join(format!("clip-readme-commands-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let (clean, noisy) = clean_and_noisy();
    let image = ArrayData::new([64, 64], noisy.clone(), ElementType::U8).unwrap();
    write_png(&work.join("noisy.png"), &image).unwrap();
    let array = ArrayData::new([64, 64], noisy.clone(), ElementType::F64).unwrap();
    write_npy(&work.join("x.npy"), &array).unwrap();
    // The PNG holds 8-bit samples: compare with what was written.
    let noisy_png = read_array(&work.join("noisy.png")).unwrap().data;
    let data: PathBuf = measured_data_dir();
    let commands = readme_commands();
    assert!(commands.len() >= 15, "found {} commands", commands.len());
    for (line, args) in commands {
        let args: Vec<String> = args
            .into_iter()
            .map(|a| match a.strip_prefix("../shared/data/") {
                Some(rest) => data.join(rest).display().to_string(),
                None => a,
            })
            .collect();
        let started = std::time::Instant::now();
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, text) = run_clip_in(&work, &refs);
        eprintln!(
            "README line {line}: clip {} ({:.1} s)",
            args.join(" "),
            started.elapsed().as_secs_f64()
        );
        assert_eq!(code, 0, "README line {line}: {text}");
        let input_noisy = if flag(&args, "--input") == Some("noisy.png") {
            &noisy_png
        } else {
            &noisy
        };
        check(&args, &work, &clean, input_noisy);
    }
    let _ = std::fs::remove_dir_all(&work);
}
