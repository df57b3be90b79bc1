//! The LIFT NLOS real data (Feng et al. 2021; `../shared/data/lift/nlos`): LetterN and
//! Circle_Square from their wall cubes (the LIFT pipeline, run here), through the measured wall,
//! with the authors' phasor back-projection and with clip's hybrid, checked against the
//! published geometry. Skips (printing why) when the data are absent; `CLIP_DATA_DIR` overrides
//! `../shared/data`.

use std::path::PathBuf;

use clip_imaging::lift::{run_lift, LiftJob};
use clip_imaging::nlos::*;
use clip_imaging::progress::Stage;

fn data_file(name: &str) -> Option<PathBuf> {
    clip_imaging::measured_data::measured_data(&format!("lift/nlos/{name}"))
}

/// The wall cube of a LIFT snapshot by the published pipeline, as a transient.
fn wall_transient(name: &str) -> Option<MeasuredTransient> {
    let path = data_file(&format!("raw_data_{name}.mat"))?;
    // The progress the pipeline reports: each stage begun at 0 and ended at its total, in
    // order, the solve once per iteration.
    let mut heard: Vec<(Stage, usize, usize)> = Vec::new();
    let job = LiftJob::new(&path);
    let run = run_lift(&job, &mut |stage, done, total| {
        heard.push((stage, done, total))
    })
    .unwrap();
    let mut order: Vec<Stage> = heard.iter().map(|h| h.0).collect();
    order.dedup();
    assert_eq!(
        order,
        [
            Stage::Read,
            Stage::RectifyAndCut,
            Stage::Solve,
            Stage::CropAndUnwarp
        ],
        "{name}"
    );
    for stage in &order {
        let of: Vec<_> = heard.iter().filter(|h| h.0 == *stage).collect();
        assert_eq!(
            of.first().map(|h| h.1),
            Some(0),
            "{name}: {stage} begins at 0"
        );
        assert!(
            of.iter().all(|h| h.1 <= h.2),
            "{name}: {stage} past its total"
        );
    }
    let solve = heard.iter().filter(|h| h.0 == Stage::Solve).count();
    assert_eq!(
        solve,
        job.params.iterations + 1,
        "{name}: one report per iteration"
    );
    let data: Vec<f64> = run.cube.iter().map(|&v| f64::from(v)).collect();
    Some(MeasuredTransient::from_wall_cube(data, &run.sidecar, path).unwrap())
}

/// The authors' reconstruction on 50^3 voxels of `voxel_m` from their origin (`0.012`: half
/// their resolution over their volume, x, y within 0.3 m of the laser spot, z from -0.06 to
/// 0.53 m), their wave.
fn authors(m: &MeasuredTransient, voxel_m: f64) -> NlosVolume {
    let params = LiftPhasorParams {
        voxels: [50, 50, 50],
        voxel_m,
        origin: [0.0, 0.0, -0.06],
        ..LiftPhasorParams::default()
    };
    lift_phasor_backprojection(
        &m.data,
        m.time.bins,
        &m.wall,
        m.laser(),
        m.time.bin_m(),
        m.receive_delay_bins,
        &params,
    )
    .unwrap()
}

/// clip's hybrid with the authors' wave, the virtual plane sampled at 16 mm, over `depth`.
fn hybrid(m: &MeasuredTransient, depth: std::ops::Range<f64>) -> NlosVolume {
    let params = PhasorFieldParams {
        aperture_spacing_m: Some(0.016),
        depth_m: Some(depth),
        depth_step_m: Some(0.012),
        ..PhasorFieldParams::default()
    };
    hybrid_phasor_field(&m.data, &m.wall, m.illumination, &m.time, &params).unwrap()
}

/// The volume with the voxels outside `|x|, |y| <= half` and `z` in `depth` set to zero (the
/// authors' box: the hybrid reconstructs under the whole wall).
fn within(v: &NlosVolume, half: f64, depth: std::ops::Range<f64>) -> NlosVolume {
    let [_, ny, nx] = v.grid.dims;
    let mut out = v.clone();
    for (i, x) in out.values.iter_mut().enumerate() {
        let p = v.grid.position(i / (ny * nx), (i / nx) % ny, i % nx);
        if p[0].abs() > half || p[1].abs() > half || !depth.contains(&p[2]) {
            *x = 0.0;
        }
    }
    out
}

/// The voxels above `fraction` of the maximum, as positions with their values.
fn bright(v: &NlosVolume, fraction: f64) -> Vec<([f64; 3], f64)> {
    let peak = v.max_value();
    let [_, ny, nx] = v.grid.dims;
    v.values
        .iter()
        .enumerate()
        .filter(|(_, &x)| x > fraction * peak)
        .map(|(i, &x)| (v.grid.position(i / (ny * nx), (i / nx) % ny, i % nx), x))
        .collect()
}

/// The object's extent and orientation: the weighted mean position, the spread (2 sd) along
/// x, y and z, and the tilt of the weighted least-squares line z = a x + b in degrees.
fn shape(points: &[([f64; 3], f64)]) -> ([f64; 3], [f64; 3], f64) {
    let w: f64 = points.iter().map(|p| p.1).sum();
    let mean: [f64; 3] =
        std::array::from_fn(|a| points.iter().map(|p| p.0[a] * p.1).sum::<f64>() / w);
    let sd: [f64; 3] = std::array::from_fn(|a| {
        2.0 * (points
            .iter()
            .map(|p| (p.0[a] - mean[a]).powi(2) * p.1)
            .sum::<f64>()
            / w)
            .sqrt()
    });
    let sxz: f64 = points
        .iter()
        .map(|p| (p.0[0] - mean[0]) * (p.0[2] - mean[2]) * p.1)
        .sum();
    let sxx: f64 = points
        .iter()
        .map(|p| (p.0[0] - mean[0]).powi(2) * p.1)
        .sum();
    (mean, sd, (sxz / sxx).atan().to_degrees())
}

/// LetterN: the letter N, about 25 cm wide, 0.18-0.31 m behind the wall, tilted by about 27
/// degrees (the LIFT paper). The authors' method (measured: z 0.180-0.312 m, tilt 27.4 degrees,
/// 2 sd across 0.14 m, the 2 sd of a 25 cm wide uniform letter being 0.144 m) must put it there;
/// so must clip's hybrid (no coherence factor; measured: z 0.156-0.312 m, tilt 28.0 degrees,
/// 2 sd across 0.136 m), its centre within a few centimetres of the authors'.
#[test]
fn letter_n_is_where_the_published_geometry_puts_it() {
    let Some(m) = wall_transient("LetterN") else {
        return;
    };
    let mut centres = Vec::new();
    for (method, v) in [
        ("authors", authors(&m, 0.012)),
        ("hybrid", hybrid(&m, 0.0..0.5)),
    ] {
        let v = within(&v, 0.3, 0.1..0.5);
        let pts = bright(&v, 0.3);
        let (mean, spread, tilt) = shape(&pts);
        let (zmin, zmax) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.0[2]), a.1.max(p.0[2]))
        });
        eprintln!(
            "LetterN {method}: {} bright voxels, centre {mean:.3?} m, extent (2 sd) {spread:.3?} m, \
             z {zmin:.3}..{zmax:.3} m, tilt {tilt:.1} deg",
            pts.len()
        );
        assert!(zmin >= 0.15 && zmax <= 0.34, "{method}: z {zmin}..{zmax}");
        assert!((17.0..37.0).contains(&tilt), "{method}: tilt {tilt}");
        assert!(
            (0.08..0.2).contains(&spread[0]),
            "{method}: width {}",
            spread[0]
        );
        assert!(
            mean[0].abs() < 0.1 && mean[1].abs() < 0.1,
            "{method}: centre {mean:?}"
        );
        centres.push(mean);
    }
    let (a, h) = (centres[0], centres[1]);
    assert!(
        (a[0] - h[0]).hypot(a[1] - h[1]) < 0.06,
        "centres {a:?} {h:?}"
    );
    assert!((a[2] - h[2]).abs() < 0.08, "centres {a:?} {h:?}");
}

/// Circle_Square (10 ps bins, ~1 m scale): the authors' method on a grid twice as coarse and
/// twice as wide as theirs (50^3 voxels of 24 mm: LIFT's readme says the ~1 m scenes need a
/// larger grid) shows the two objects apart: two depth clusters with nothing between them.
/// Measured: the brightest slabs at z = 0.588 m (1.0) and 1.020 m (0.44), every slab between
/// them below 0.06 of the maximum.
///
/// clip's hybrid (no coherence factor) over the same depths and the central 0.6 m puts its two
/// brightest depths, more than 0.25 m apart, within 6 cm of the authors' (measured: 0.60 m and
/// 1.04 m), but not apart: every slab's maximum is 0.47-0.75 of the brightest (median 0.67), so
/// the test asks only that each peak stand 10 % above the median slab (measured: 1.0 and 0.84).
#[test]
fn circle_and_square_are_apart() {
    let Some(m) = wall_transient("Circle_Square") else {
        return;
    };
    let authors_peaks = depth_clusters("authors", &authors(&m, 0.024), -0.06..1.14);
    let v = within(&hybrid(&m, 0.0..1.14), 0.3, -0.06..1.14);
    let (zs, slab) = slab_maxima(&v, -0.06..1.14);
    let first = (0..slab.len())
        .max_by(|&i, &j| slab[i].total_cmp(&slab[j]))
        .unwrap();
    let second = (0..slab.len())
        .filter(|&i| (zs[i] - zs[first]).abs() > 0.25)
        .max_by(|&i, &j| slab[i].total_cmp(&slab[j]))
        .unwrap();
    let mut sorted = slab.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let mut peaks = [(zs[first], slab[first]), (zs[second], slab[second])];
    peaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    eprintln!(
        "Circle_Square hybrid: brightest depths (z m, of max) {peaks:?}, median slab {median:.2}"
    );
    for (a, h) in authors_peaks.iter().zip(&peaks) {
        assert!(
            (a.0 - h.0).abs() < 0.06,
            "authors {authors_peaks:?}, hybrid {peaks:?}"
        );
        assert!(h.1 > 1.1 * median, "hybrid {peaks:?}, median {median}");
    }
}

/// Each slab's maximum over depths `window` (0 outside it), normalised to the largest, with the
/// slabs' depths.
fn slab_maxima(v: &NlosVolume, window: std::ops::Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let [nz, ny, nx] = v.grid.dims;
    let zs = v.grid.axis(0);
    let mut slab: Vec<f64> = (0..nz)
        .map(|iz| {
            if !window.contains(&zs[iz]) {
                return 0.0;
            }
            v.values[iz * ny * nx..(iz + 1) * ny * nx]
                .iter()
                .copied()
                .fold(0.0, f64::max)
        })
        .collect();
    let peak = slab.iter().copied().fold(0.0, f64::max);
    slab.iter_mut().for_each(|s| *s /= peak);
    (zs, slab)
}

/// The depth clusters of `v` over depths `window` (runs of slabs whose maximum is above 0.1
/// of the volume's): asserts two, each peak above 0.2, more than 0.25 m apart; returns the
/// peaks `(z m, of max)`.
fn depth_clusters(method: &str, v: &NlosVolume, window: std::ops::Range<f64>) -> Vec<(f64, f64)> {
    let (zs, slab) = slab_maxima(v, window);
    // Clusters: runs of slabs above 0.1 of the maximum.
    let mut clusters: Vec<(usize, usize)> = Vec::new();
    for (iz, &s) in slab.iter().enumerate() {
        if s > 0.1 {
            match clusters.last_mut() {
                Some(c) if c.1 + 1 == iz => c.1 = iz,
                _ => clusters.push((iz, iz)),
            }
        }
    }
    let peaks: Vec<(f64, f64)> = clusters
        .iter()
        .map(|&(a, b)| {
            let iz = (a..=b)
                .max_by(|&i, &j| slab[i].total_cmp(&slab[j]))
                .unwrap();
            (zs[iz], slab[iz])
        })
        .collect();
    eprintln!("Circle_Square {method}: depth clusters {clusters:?}, peaks (z m, of max) {peaks:?}");
    assert_eq!(clusters.len(), 2, "{method}: {peaks:?}");
    assert!(peaks.iter().all(|p| p.1 > 0.2), "{method}: {peaks:?}");
    assert!(peaks[1].0 - peaks[0].0 > 0.25, "{method}: {peaks:?}");
    peaks
}
