//! The LCT real data (O'Toole, Lindell, Wetzstein 2018; `../shared/data/lct`): "S U" and the
//! exit sign reconstructed by LCT and f-k with the published parameters, checked for what a
//! reader sees in the maximum-intensity projection. Skips (printing why) when the data folder
//! is absent; `CLIP_DATA_DIR` overrides `../shared/data`.

use std::path::PathBuf;

use clip_imaging::metrics::correlation;
use clip_imaging::nlos::*;

fn data_dir() -> Option<PathBuf> {
    clip_imaging::measured_data::measured_data("lct")
}

/// The front view (MIP along depth) of the published display window, normalised to 1.
fn front_view(v: &NlosVolume) -> Vec<f64> {
    let (_, _, mip) = v.max_projection(VolumeAxis::Z);
    let peak = mip.iter().copied().fold(0.0, f64::max);
    mip.iter().map(|x| x / peak).collect()
}

/// A block letter rasterised in a `rows x cols` box (1 on the strokes, 0 off): `S` (three bars,
/// upper-left and lower-right uprights) or `U` (two uprights and the bottom bar), mirrored
/// left-right when `mirrored`.
fn letter_template(letter: char, rows: usize, cols: usize, mirrored: bool) -> Vec<f64> {
    let t = 0.25; // stroke thickness, fraction of the box
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            let v = (r as f64 + 0.5) / rows as f64;
            let mut u = (c as f64 + 0.5) / cols as f64;
            if mirrored {
                u = 1.0 - u;
            }
            let bar = |y: f64| (v - y).abs() < t / 2.0;
            let on = match letter {
                'S' => {
                    bar(t / 2.0)
                        || bar(0.5)
                        || bar(1.0 - t / 2.0)
                        || (u < t && v < 0.5)
                        || (u > 1.0 - t && v > 0.5)
                }
                _ => u < t || u > 1.0 - t || v > 1.0 - t,
            };
            out[r * cols + c] = f64::from(u8::from(on));
        }
    }
    out
}

/// The front view of the depth band `z` (metres), normalised.
fn band_view(v: &NlosVolume, z: std::ops::Range<f64>) -> Vec<f64> {
    let zs = v.grid.axis(0);
    let first = zs.iter().position(|&x| x >= z.start).unwrap();
    let last = zs.iter().rposition(|&x| x <= z.end).unwrap();
    front_view(&v.depth_slices(first..last + 1))
}

/// The best correlation of `img` (`n x n`) with the template of `letter` over every box of
/// 0.25 - 0.45 m (sides of `h` pixels and widths 0.6 - 1.0 of that), and that box
/// `[row0, row1, col0, col1]`.
fn best_match(
    img: &[f64],
    n: usize,
    pixel_m: f64,
    letter: char,
    mirrored: bool,
) -> (f64, [usize; 4]) {
    let mut best = (f64::NEG_INFINITY, [0; 4]);
    let (h0, h1) = ((0.25 / pixel_m) as usize, (0.45 / pixel_m) as usize);
    for h in (h0..=h1.min(n)).step_by(2) {
        for w in (h * 6 / 10..=h).step_by(2) {
            let t = letter_template(letter, h, w, mirrored);
            for r in 0..=n - h {
                for c in 0..=n - w {
                    let b = [r, r + h - 1, c, c + w - 1];
                    let corr = correlation(&crop(img, n, b), &t);
                    if corr > best.0 {
                        best = (corr, b);
                    }
                }
            }
        }
    }
    best
}

fn crop(img: &[f64], n: usize, b: [usize; 4]) -> Vec<f64> {
    let mut out = Vec::new();
    for r in b[0]..=b[1] {
        out.extend_from_slice(&img[r * n + b[2]..=r * n + b[3]]);
    }
    out
}

/// f-k returns `|phi|^2`, the squared amplitude of the migrated field; its square root is on
/// the scale of LCT's albedo, which the templates compare against.
fn amplitude(mut v: NlosVolume) -> NlosVolume {
    v.values.iter_mut().for_each(|x| *x = x.sqrt());
    v
}

fn published(name: &str, z_offset_native: usize) -> Option<(ConfocalScan, std::ops::Range<usize>)> {
    let dir = data_dir()?;
    let raw = ConfocalScan::read_lct_mat(&dir.join(format!("{name}.mat"))).unwrap();
    let scan = raw.published_lct_preprocessing().unwrap();
    let window = scan.published_display_window(z_offset_native);
    Some((scan, window))
}

/// "S U": the letter S about 0.65 m behind the wall, left of the centre, U about 1.05 m behind
/// it on the right (the published figure). In each depth band the brightest region is where the letter
/// is, and its shape matches the letter's template better than the mirrored letter or the other
/// letter.
#[test]
fn s_u_reads_as_s_and_u_in_lct_and_fk() {
    let Some((scan, _)) = published("data_s_u", 800) else {
        return;
    };
    let n = scan.n;
    for (method, v) in [
        ("lct", lct(&scan, LctParams::default()).unwrap()),
        ("fk", amplitude(fk_migration(&scan).unwrap())),
    ] {
        let xs = v.grid.axis(2);
        let pixel = v.grid.spacing[0];
        let mut centres = Vec::new();
        for (letter, band, other) in [('S', 0.45..0.85, 'U'), ('U', 0.9..1.2, 'S')] {
            let img = band_view(&v, band.clone());
            let (c_true, b) = best_match(&img, n, pixel, letter, false);
            let (c_other, _) = best_match(&img, n, pixel, other, false);
            let centre_x = 0.5 * (xs[b[2]] + xs[b[3]]);
            // The letter is at its depth: its template matches the other band worse.
            let other_band = if letter == 'S' { 0.9..1.2 } else { 0.45..0.85 };
            let (c_elsewhere, _) = best_match(&band_view(&v, other_band), n, pixel, letter, false);
            eprintln!(
                "{method} {letter}: box {b:?} at x {centre_x:+.3} m; correlation {c_true:.3} \
                 ({other}: {c_other:.3}; in the other band: {c_elsewhere:.3})"
            );
            centres.push(centre_x);
            assert!(
                c_true > c_elsewhere + 0.1,
                "{method} {letter}: {c_true} vs {c_elsewhere}"
            );
            // Measured: LCT 0.68 (S) and 0.74 (U), f-k 0.51 and 0.67; the other letter's
            // template 0.07-0.44 lower (least for the f-k S, whose middle bar is weak).
            assert!(c_true > 0.45, "{method} {letter}: correlation {c_true}");
            assert!(
                c_true > c_other + 0.05,
                "{method} {letter}: {c_true} vs {other} {c_other}"
            );
            if letter == 'S' {
                let (c_mirror, _) = best_match(&img, n, pixel, 'S', true);
                eprintln!("{method} S mirrored: {c_mirror:.3}");
                assert!(
                    c_true > c_mirror + 0.1,
                    "{method}: S {c_true} mirrored {c_mirror}"
                );
            }
        }
        // S left of the centre, U right of it, well apart.
        assert!(
            centres[0] < 0.0 && centres[1] > 0.05,
            "{method}: centres {centres:?}"
        );
        assert!(
            centres[1] - centres[0] > 0.12,
            "{method}: centres {centres:?}"
        );
    }
}

/// The bounding box of the pixels of `img` above `threshold`.
fn bright_box(img: &[f64], n: usize, threshold: f64) -> [usize; 4] {
    let bright: Vec<usize> = (0..n * n).filter(|&p| img[p] > threshold).collect();
    let rows = bright.iter().map(|p| p / n);
    let cols = bright.iter().map(|p| p % n);
    [
        rows.clone().min().unwrap(),
        rows.max().unwrap(),
        cols.clone().min().unwrap(),
        cols.max().unwrap(),
    ]
}

/// The mean over the middle three fifths of each row of the box; the darkest of the rows in the
/// lower part of the box (0.45 - 0.85 of its height), as `(its height fraction, its value over
/// the brightest row within 6 rows above and below)`: a dark horizontal band has a ratio well
/// below 1.
fn dark_band(img: &[f64], n: usize, b: [usize; 4]) -> (f64, f64) {
    let boxed = crop(img, n, b);
    let (rh, cw) = (b[1] - b[0] + 1, b[3] - b[2] + 1);
    let profile: Vec<f64> = (0..rh)
        .map(|r| {
            let row = &boxed[r * cw..(r + 1) * cw];
            row[cw / 5..cw * 4 / 5].iter().sum::<f64>() / (cw * 3 / 5) as f64
        })
        .collect();
    let (lo, hi) = (rh * 45 / 100, rh * 85 / 100);
    let darkest = (lo..hi)
        .min_by(|&i, &j| profile[i].total_cmp(&profile[j]))
        .unwrap();
    let around = (darkest.saturating_sub(6)..(darkest + 7).min(rh))
        .map(|i| profile[i])
        .fold(0.0, f64::max);
    (darkest as f64 / rh as f64, profile[darkest] / around)
}

/// The exit sign about 0.8 m behind the wall: a bright sign about half a metre across, with a
/// dark arrow across its lower half (published figure). LCT shows it clearly; f-k, in the same
/// box, shows the arrow as a shallower dip.
#[test]
fn exit_sign_shows_its_arrow_in_lct_and_fk() {
    let Some((scan, _)) = published("data_exit_sign", 600) else {
        return;
    };
    let n = scan.n;
    let band = 0.7..0.95;
    let lct_img = band_view(&lct(&scan, LctParams::default()).unwrap(), band.clone());
    let fk_img = band_view(&amplitude(fk_migration(&scan).unwrap()), band);
    let pixel = 2.0 * scan.half_width / (n - 1) as f64;
    let b = bright_box(&lct_img, n, 0.5);
    let (h, w) = (
        (b[1] - b[0] + 1) as f64 * pixel,
        (b[3] - b[2] + 1) as f64 * pixel,
    );
    let (lct_row, lct_dip) = dark_band(&lct_img, n, b);
    let (fk_row, fk_dip) = dark_band(&fk_img, n, b);
    let fb = bright_box(&fk_img, n, 0.5);
    let centre = |b: [usize; 4]| {
        [
            0.5 * (b[0] + b[1]) as f64 * pixel,
            0.5 * (b[2] + b[3]) as f64 * pixel,
        ]
    };
    let (lc, fc) = (centre(b), centre(fb));
    eprintln!(
        "sign {w:.2} x {h:.2} m, box {b:?} (f-k {fb:?}); dark band: lct at {lct_row:.2} of the \
         height, {lct_dip:.2} of its surround, f-k at {fk_row:.2}, {fk_dip:.2}"
    );
    assert!(
        (0.4..0.75).contains(&w) && (0.4..0.75).contains(&h),
        "{w} x {h}"
    );
    assert!(
        (lc[0] - fc[0]).abs() < 0.05 && (lc[1] - fc[1]).abs() < 0.05,
        "{lc:?} {fc:?}"
    );
    // Measured: the band at 0.69 of the height, 0.48 of its surround (LCT); at 0.67, 0.86 (f-k).
    assert!(
        (0.55..0.8).contains(&lct_row) && lct_dip < 0.7,
        "lct {lct_row} {lct_dip}"
    );
    assert!(
        (fk_row - lct_row).abs() < 0.08 && fk_dip < 0.95,
        "fk {fk_row} {fk_dip}"
    );
}

/// What the published codes' rounded speed of light (3e8 m/s) changes on the `s_u` scan against
/// the exact one: the bin width and the far end of the time window in path length, in millimetres
/// and in bins. LCT and f-k work on bins, so the volumes are the same arrays; only their depth axis
/// (path length / 2) is labelled 0.069 % longer (`clip_operators::physics` quotes these figures).
#[test]
fn the_rounded_speed_of_light_stretches_the_s_u_depth_axis_by_under_two_bins() {
    use clip_operators::physics::{ROUNDED_SPEED_OF_LIGHT, SPEED_OF_LIGHT};
    let Some(dir) = data_dir() else { return };
    let scan = ConfocalScan::read_lct_mat(&dir.join("data_s_u.mat")).unwrap();
    assert_eq!(scan.bin_m(), ROUNDED_SPEED_OF_LIGHT * scan.bin_s);
    let exact_bin_m = SPEED_OF_LIGHT * scan.bin_s;
    let window_rounded = scan.nt as f64 * scan.bin_m();
    let window_exact = scan.nt as f64 * exact_bin_m;
    let stretch_mm = (window_rounded - window_exact) * 1e3;
    let stretch_bins = (window_rounded - window_exact) / scan.bin_m();
    eprintln!(
        "s_u: {} bins of {:.3} ps; path per bin {:.4} mm (3e8) vs {:.4} mm (exact); window {:.2} mm vs \
         {:.2} mm: {stretch_mm:.3} mm ({stretch_bins:.3} bins) longer, depth half that",
        scan.nt,
        scan.bin_s * 1e12,
        scan.bin_m() * 1e3,
        exact_bin_m * 1e3,
        window_rounded * 1e3,
        window_exact * 1e3,
    );
    // The relative stretch is 3e8 / c - 1 = 6.92e-4 whatever the scan.
    let relative = window_rounded / window_exact - 1.0;
    assert!(
        (relative - (3e8 / 299_792_458.0 - 1.0)).abs() < 1e-12,
        "{relative}"
    );
    // On this scan, 2048 bins of it reach 1.42 bins at the far end of the window (2.46 m of path):
    // more than one bin beyond 1.45 m of path, under two everywhere.
    assert!(
        stretch_bins > 1.0 && stretch_bins < 2.0,
        "{stretch_bins} bins"
    );
}
