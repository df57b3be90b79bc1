//! clip against outputs of the authors' own code (`../shared/data/lift/reference` and
//! `../shared/data/lct/reference`, made by code this project did not write; their READMEs say how):
//!
//! - LetterN's wall cube by `clip lift` against LIFT's `LIFT_NLOS_VOL_Recon.m` chain under Octave
//!   (30 FISTA iterations, lambda 0.1, then `nlos_unwarp`): the wall's time-MIP and time sum, the
//!   per-bin total and the 5 x 5 x 4 block-mean cube;
//! - the phasor field on that cube (`lift_phasor_backprojection`, the authors' method) against
//!   the MIP of their `PhasorField.cu` kernel, in their display convention;
//! - `s_u` and `exit_sign` by clip's LCT and f-k against the LCT release (O'Toole et al.) and the
//!   f-k release (Lindell et al.), both unmodified, in the LCT release's display window.
//!
//! Each figure is a correlation with the reference; each bound is one that the same comparison
//! made with a mirrored or shifted copy of clip's output fails, which each test checks as well.

use std::path::PathBuf;

use clip_imaging::io::read_npy;
use clip_imaging::lift::{run_lift, LiftJob, LiftRun};
use clip_imaging::measured_data::measured_data;
use clip_imaging::metrics::correlation;
use clip_imaging::nlos::*;
use clip_imaging::progress::Silent;

/// A reference array (C order, as `read_npy` returns Fortran-order files too) and its shape.
fn reference(relative: &str) -> Option<(Vec<usize>, Vec<f64>)> {
    let path = measured_data(relative)?;
    let a = read_npy(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Some((a.shape.dims().to_vec(), a.data))
}

/// The four maps the LIFT reference holds, of a cube read through `value(k, p, t)`.
struct WallMaps {
    /// `[K, P]`: maximum over time.
    time_mip: Vec<f64>,
    /// `[K, P]`: sum over time.
    time_sum: Vec<f64>,
    /// `[t]`: sum over the wall.
    bin_total: Vec<f64>,
    /// `[K/5, P/5, t/4]`: block means.
    coarse: Vec<f64>,
}

/// Wall pixels per coarse block side and time bins per coarse block (the reference's).
const BLOCK_PIXELS: usize = 5;
const BLOCK_BINS: usize = 4;

fn wall_maps(side: usize, nt: usize, value: impl Fn(usize, usize, usize) -> f64) -> WallMaps {
    let (cs, ct) = (side / BLOCK_PIXELS, nt / BLOCK_BINS);
    let mut maps = WallMaps {
        time_mip: vec![0.0; side * side],
        time_sum: vec![0.0; side * side],
        bin_total: vec![0.0; nt],
        coarse: vec![0.0; cs * cs * ct],
    };
    let per_block = (BLOCK_PIXELS * BLOCK_PIXELS * BLOCK_BINS) as f64;
    for k in 0..side {
        for p in 0..side {
            let pixel = k * side + p;
            for t in 0..nt {
                let v = value(k, p, t);
                maps.time_mip[pixel] = maps.time_mip[pixel].max(v);
                maps.time_sum[pixel] += v;
                maps.bin_total[t] += v;
                if k / BLOCK_PIXELS < cs && p / BLOCK_PIXELS < cs && t / BLOCK_BINS < ct {
                    let b = ((k / BLOCK_PIXELS) * cs + p / BLOCK_PIXELS) * ct + t / BLOCK_BINS;
                    maps.coarse[b] += v / per_block;
                }
            }
        }
    }
    maps
}

/// The correlations of `maps` with the reference's, in the order time-MIP, time sum, per-bin
/// total, block means.
fn correlations(maps: &WallMaps, reference: &WallMaps) -> [f64; 4] {
    [
        correlation(&maps.time_mip, &reference.time_mip),
        correlation(&maps.time_sum, &reference.time_sum),
        correlation(&maps.bin_total, &reference.bin_total),
        correlation(&maps.coarse, &reference.coarse),
    ]
}

/// The authors' LetterN outputs, or `None` (skipped) without the data.
fn lift_reference() -> Option<WallMaps> {
    let dir = "lift/reference/LetterN";
    let (s1, time_mip) = reference(&format!("{dir}/wall_tmip.npy"))?;
    let (s2, time_sum) = reference(&format!("{dir}/wall_tsum.npy"))?;
    let (s3, bin_total) = reference(&format!("{dir}/wall_bin_total.npy"))?;
    let (s4, coarse) = reference(&format!("{dir}/wall_coarse.npy"))?;
    assert_eq!(
        (s1, s2, s3, s4),
        (
            vec![125, 125],
            vec![125, 125],
            vec![1016],
            vec![25, 25, 254]
        )
    );
    Some(WallMaps {
        time_mip,
        time_sum,
        bin_total,
        coarse,
    })
}

/// LetterN's wall cube by the published pipeline (`clip lift`'s defaults).
fn letter_n_cube() -> Option<(PathBuf, LiftRun)> {
    let path = measured_data("lift/nlos/raw_data_LetterN.mat")?;
    let run = run_lift(&LiftJob::new(&path), &mut Silent).unwrap();
    Some((path, run))
}

const NAMES: [&str; 4] = ["time-MIP", "time sum", "per-bin total", "block means"];

/// clip's LetterN cube against the authors' chain. Measured correlations: 0.9930 (time-MIP),
/// 0.9955 (time sum), 0.9997 (per-bin total), 0.9945 (block means); a copy mirrored left-right
/// (P reversed) reaches 0.79, 0.81, 0.9997 (a sum over the wall cannot see it) and 0.24, a copy
/// one block later (5 pixels, 8 bins) 0.92, 0.94, 0.9960 and 0.86: each fails its bound. The
/// cube sums to 68 780 against the authors' 84 036 (both min/max normalised): clip's cube is
/// about 18 % darker between its extremes, which the correlations do not see.
#[test]
fn letter_n_wall_cube_matches_the_authors_lift_chain() {
    let Some(reference) = lift_reference() else {
        return;
    };
    let Some((_, run)) = letter_n_cube() else {
        return;
    };
    let (side, nt) = (run.side, run.nt);
    assert_eq!((side, nt), (125, 1016));
    let cube = &run.cube;
    let at = |k: usize, p: usize, t: usize| f64::from(cube[(k * side + p) * nt + t]);
    let ours = correlations(&wall_maps(side, nt, at), &reference);
    let mirrored = correlations(
        &wall_maps(side, nt, |k, p, t| at(k, side - 1 - p, t)),
        &reference,
    );
    let (dp, dt) = (BLOCK_PIXELS, 2 * BLOCK_BINS);
    let shifted = correlations(
        &wall_maps(side, nt, |k, p, t| {
            if p < dp || t < dt {
                0.0
            } else {
                at(k, p - dp, t - dt)
            }
        }),
        &reference,
    );
    let ours_sum: f64 = cube.iter().map(|&v| f64::from(v)).sum();
    let reference_sum: f64 = reference.bin_total.iter().sum();
    eprintln!(
        "LetterN wall cube against the authors' chain (sum {ours_sum:.0} vs theirs {reference_sum:.0}):"
    );
    for (i, name) in NAMES.iter().enumerate() {
        eprintln!(
            "  {name:>13}: correlation {:.4} (mirrored {:.4}, shifted {:.4})",
            ours[i], mirrored[i], shifted[i]
        );
    }
    // Bounds: each about 0.01 below the measured figure (0.0007 for the per-bin total, whose
    // shifted copy already reaches 0.996), and above what the mirrored and shifted copies reach.
    let bounds = [0.98, 0.985, 0.999, 0.985];
    for (i, name) in NAMES.iter().enumerate() {
        assert!(ours[i] > bounds[i], "{name}: correlation {}", ours[i]);
    }
    // The per-bin total cannot see a mirror (it sums over the wall); every other figure must.
    for i in [0, 1, 3] {
        assert!(
            mirrored[i] < bounds[i],
            "{}: the mirrored cube reaches {}",
            NAMES[i],
            mirrored[i]
        );
    }
    for i in [0, 1, 2, 3] {
        assert!(
            shifted[i] < bounds[i],
            "{}: the shifted cube reaches {}",
            NAMES[i],
            shifted[i]
        );
    }
}

/// A `rows x cols` image's 3 x 3 median with zero padding (MATLAB's `medfilt2` default).
fn median3(img: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let mut out = vec![0.0; img.len()];
    for r in 0..rows {
        for c in 0..cols {
            let mut window = [0.0; 9];
            for (i, w) in window.iter_mut().enumerate() {
                let (rr, cc) = (
                    r as isize + i as isize / 3 - 1,
                    c as isize + i as isize % 3 - 1,
                );
                if (0..rows as isize).contains(&rr) && (0..cols as isize).contains(&cc) {
                    *w = img[rr as usize * cols + cc as usize];
                }
            }
            window.sort_by(f64::total_cmp);
            out[r * cols + c] = window[4];
        }
    }
    out
}

/// A volume's MIP in the authors' display convention (`phasor_info.json`): normalised, the
/// maximum over Z, row = their `ny` (clip's row), column = their `nx` (clip's column
/// mirrored: clip's `x` runs along `+x`, theirs along `-x`), 3 x 3 median; and the Z index of
/// each column's maximum.
fn authors_display(v: &NlosVolume) -> (Vec<f64>, Vec<usize>) {
    let [nz, ny, nx] = v.grid.dims;
    let peak = v.max_value();
    let mut mip = vec![0.0; ny * nx];
    let mut depth = vec![0; ny * nx];
    for iz in 0..nz {
        for iy in 0..ny {
            for ix in 0..nx {
                let value = v.values[(iz * ny + iy) * nx + ix] / peak;
                let at = iy * nx + (nx - 1 - ix);
                if value > mip[at] {
                    mip[at] = value;
                    depth[at] = iz;
                }
            }
        }
    }
    (median3(&mip, ny, nx), depth)
}

/// The phasor field on clip's LetterN cube (the authors' method and grid: 100^3 voxels of 6 mm,
/// their wave) against the MIP of the authors' kernel on their own cube. Measured: correlation
/// 0.9895, the depth of the 854 columns above 0.4 of the maximum the same voxel (median
/// difference 0); the mirrored map reaches 0.59, the transposed 0.69 (the axis convention got
/// wrong), both failing the bound.
#[test]
fn letter_n_phasor_field_matches_the_authors_kernel() {
    let Some((ref_shape, ref_mip)) = reference("lift/reference/LetterN/phasor_mip.npy") else {
        return;
    };
    let Some((_, ref_depth)) = reference("lift/reference/LetterN/phasor_depth_idx.npy") else {
        return;
    };
    let Some((path, run)) = letter_n_cube() else {
        return;
    };
    assert_eq!(ref_shape, vec![100, 100]);
    let data: Vec<f64> = run.cube.iter().map(|&v| f64::from(v)).collect();
    let m = MeasuredTransient::from_wall_cube(data, &run.sidecar, path).unwrap();
    let params = LiftPhasorParams::default();
    let v = lift_phasor_backprojection(
        &m.data,
        m.time.bins,
        &m.wall,
        m.laser(),
        m.time.bin_m(),
        m.receive_delay_bins,
        &params,
    )
    .unwrap();
    assert_eq!(v.grid.dims, [100, 100, 100]);
    let (mip, depth) = authors_display(&v);
    let n = 100;
    let mirrored: Vec<f64> = (0..n * n)
        .map(|i| mip[(i / n) * n + n - 1 - i % n])
        .collect();
    let transposed: Vec<f64> = (0..n * n).map(|i| mip[(i % n) * n + i / n]).collect();
    let c = correlation(&mip, &ref_mip);
    let c_mirrored = correlation(&mirrored, &ref_mip);
    let c_transposed = correlation(&transposed, &ref_mip);
    // Depth agreement where the authors' map is bright.
    let mut differences: Vec<f64> = (0..n * n)
        .filter(|&i| ref_mip[i] > 0.4)
        .map(|i| (depth[i] as f64 - ref_depth[i]).abs())
        .collect();
    differences.sort_by(f64::total_cmp);
    let median_depth_difference = differences[differences.len() / 2];
    eprintln!(
        "LetterN phasor MIP against the authors' kernel: correlation {c:.4} (mirrored \
         {c_mirrored:.4}, transposed {c_transposed:.4}); median depth difference over {} bright \
         columns {median_depth_difference} voxels",
        differences.len()
    );
    let bound = 0.98;
    assert!(c > bound, "correlation {c}");
    assert!(c_mirrored < bound && c_transposed < bound);
    assert!(
        median_depth_difference <= 1.0,
        "median depth difference {median_depth_difference}"
    );
}

/// The LCT release's display convention (`fk_params.json`): the maximum over the display
/// window's depth slices, row = y from `-width` at the top, column = x from `-width` at the
/// left: clip's front view as it is.
fn display_mip(v: &NlosVolume, window: std::ops::Range<usize>) -> Vec<f64> {
    v.depth_slices(window).max_projection(VolumeAxis::Z).2
}

/// The eight orientations of an `n x n` image (rotations by 0-3 quarter turns, then each
/// mirrored), the first the image itself.
fn orientations(img: &[f64], n: usize) -> Vec<Vec<f64>> {
    let rotate =
        |a: &[f64]| -> Vec<f64> { (0..n * n).map(|i| a[(n - 1 - i % n) * n + i / n]).collect() };
    let mirror =
        |a: &[f64]| -> Vec<f64> { (0..n * n).map(|i| a[(i / n) * n + n - 1 - i % n]).collect() };
    let mut out = vec![img.to_vec()];
    for k in 1..4 {
        let r = rotate(&out[k - 1]);
        out.push(r);
    }
    for k in 0..4 {
        let m = mirror(&out[k]);
        out.push(m);
    }
    out
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// clip's LCT and f-k on `s_u` and `exit_sign` against the authors' releases, the same
/// preprocessing and display window. Measured: the same maps to float32 rounding (largest
/// difference 4.8e-8 to 7.0e-8 of the maximum, correlation 1.000000) for both methods on both
/// scans; each of the seven other orientations of clip's map fails the bound
/// (they reach 0.10-0.90, the exit sign being nearly symmetric).
#[test]
fn lct_and_fk_match_the_authors_releases() {
    for (name, z_offset) in [("data_s_u", 800), ("data_exit_sign", 600)] {
        let Some(scan_path) = measured_data(&format!("lct/{name}.mat")) else {
            return;
        };
        let Some((_, ref_lct)) = reference(&format!("lct/reference/{name}/lct_mip.npy")) else {
            return;
        };
        let Some((_, ref_fk)) = reference(&format!("lct/reference/{name}/fk_mip.npy")) else {
            return;
        };
        let scan = ConfocalScan::read_lct_mat(&scan_path)
            .unwrap()
            .published_lct_preprocessing()
            .unwrap();
        let window = scan.published_display_window(z_offset);
        let n = scan.n;
        // The published f-k ends its record abruptly (no taper): the authors' code as it is.
        let published_fk = FkMigration::for_scan(&scan)
            .with_end_taper(0)
            .reconstruct(&scan)
            .unwrap();
        let bound = 0.999;
        for (method, v, reference) in [
            ("lct", lct(&scan, LctParams::default()).unwrap(), &ref_lct),
            ("fk", published_fk.clone(), &ref_fk),
        ] {
            let mip = display_mip(&v, window.clone());
            let c: Vec<f64> = orientations(&mip, n)
                .iter()
                .map(|o| correlation(o, reference))
                .collect();
            // Each map over its own maximum: the largest difference, as a fraction of it.
            let (peak, ref_peak) = (max_of(&mip), max_of(reference));
            let difference = mip
                .iter()
                .zip(reference.iter())
                .map(|(a, b)| (a / peak - b / ref_peak).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{name} {method}: correlation with the authors' MIP {:.6}, largest difference \
                 {difference:.2e} of the maximum; other orientations {:.3?}",
                c[0],
                &c[1..]
            );
            assert!(
                difference < 0.01,
                "{name} {method}: difference {difference}"
            );
            assert!(c[0] > bound, "{name} {method}: correlation {}", c[0]);
            assert!(
                c[1..].iter().all(|&o| o < bound),
                "{name} {method}: another orientation reaches the bound: {c:?}"
            );
        }
        // Every depth: the authors zero their last 11 bins ("clip artifacts at boundary").
        let Some((_, ref_full)) = reference(&format!("lct/reference/{name}/fk_mip_fulldepth.npy"))
        else {
            return;
        };
        let m = scan.nt;
        let full = display_mip(&published_fk, 0..m - AUTHORS_CLIPPED_BINS);
        let full_correlation = correlation(&full, &ref_full);
        // clip's default migration tapers the record's end instead (module docs of f-k).
        let tapered = display_mip(&fk_migration(&scan).unwrap(), window.clone());
        let tapered_correlation = correlation(&tapered, &ref_fk);
        eprintln!(
            "{name} fk: every depth but the authors' last {AUTHORS_CLIPPED_BINS}: correlation \
             {full_correlation:.6}; clip's tapered record end against the authors' display \
             window: {tapered_correlation:.6}"
        );
        assert!(full_correlation > 0.999999, "{name}: {full_correlation}");
        assert!(
            tapered_correlation > 0.9999,
            "{name}: {tapered_correlation}"
        );
    }
}

/// The depth bins the f-k release zeroes before display (`vol(end-10:end, :, :) = 0`).
const AUTHORS_CLIPPED_BINS: usize = 11;

/// A noisy `s_u` (Poisson noise at a tenth of its counts, a read noise of 5 photons per 4 ps
/// bin, seed 7). With the record's abrupt end (the published code before its display clip) the
/// brightest voxel of the whole f-k volume is in the last depth bin, above the object's own
/// maximum; with clip's record-end taper (the default) it is the S's, in the display window,
/// and the last bin is well below it. Measured: 1.07 and 0.26 of the object's maximum.
#[test]
fn fk_on_a_noisy_scan_shows_the_object_not_the_record_end() {
    let Some(scan_path) = measured_data("lct/data_s_u.mat") else {
        return;
    };
    let mut raw = ConfocalScan::read_lct_mat(&scan_path).unwrap();
    clip_imaging::noise::SensorNoise::new(0.1, 5.0)
        .unwrap()
        .apply(&mut raw.data, 7);
    let scan = raw.published_lct_preprocessing().unwrap();
    let window = scan.published_display_window(800);
    let depth_profile = |v: &NlosVolume| -> Vec<f64> {
        let [nz, ny, nx] = v.grid.dims;
        (0..nz)
            .map(|iz| max_of(&v.values[iz * ny * nx..(iz + 1) * ny * nx]))
            .collect()
    };
    let abrupt = depth_profile(
        &FkMigration::for_scan(&scan)
            .with_end_taper(0)
            .reconstruct(&scan)
            .unwrap(),
    );
    let tapered = depth_profile(&fk_migration(&scan).unwrap());
    let summary = |p: &[f64]| {
        let object = max_of(&p[window.clone()]);
        let brightest = (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
        (brightest, p[p.len() - 1] / object)
    };
    let (abrupt_bin, abrupt_last) = summary(&abrupt);
    let (tapered_bin, tapered_last) = summary(&tapered);
    eprintln!(
        "noisy s_u f-k: abrupt record end: brightest depth bin {abrupt_bin} of {}, last bin \
         {abrupt_last:.2} of the object's maximum; tapered: brightest {tapered_bin}, last bin \
         {tapered_last:.2}",
        scan.nt
    );
    assert_eq!(abrupt_bin, scan.nt - 1, "the cause no longer shows");
    assert!(abrupt_last > 1.0);
    assert!(window.contains(&tapered_bin), "brightest bin {tapered_bin}");
    assert!(tapered_last < 0.5, "last bin {tapered_last}");
}
