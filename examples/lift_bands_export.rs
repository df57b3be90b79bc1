//! Writes LetterN's rectified, normalised streak image and clip's resampled bands as `.npy`, for
//! the side-by-side comparison with `scipy.signal.resample_poly` in `lift_resample_compare.py`:
//!
//! ```text
//! cargo run --release --example lift_bands_export -- ../shared/data /tmp/lift_bands
//! $PY examples/lift_resample_compare.py /tmp/lift_bands
//! ```
//!
//! Files: `normalised.npy` (`[1016, 1344]`: the rectified image after LIFT's min/max
//! normalisation), `bands_matlab.npy` and `bands_octave.npy` (`[7, 174, 1016]`: clip's bands with
//! either filter design), `bands.json` (each band's first column, 0-based, and width).

use std::path::PathBuf;

use clip::imaging::io::{write_npy, ArrayData, ElementType};
use clip::imaging::lift::{measure, normalise_like_lift, LiftSnapshot, StreakSidecar};
use clip::imaging::polyphase_resample::FilterDesign;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let data = PathBuf::from(args.next().unwrap_or_else(|| "../shared/data".into()));
    let out = PathBuf::from(args.next().unwrap_or_else(|| "/tmp/lift_bands".into()));
    std::fs::create_dir_all(&out)?;
    let nlos = data.join("lift/nlos");
    let snap = LiftSnapshot::read(&nlos.join("raw_data_LetterN.mat"), None)?;
    let sidecar = StreakSidecar::read(&nlos.join("raw_data_LetterN.streak_tform.json"))?;
    let t = sidecar.transform("streak_tform")?;
    let (m, rectified) = measure(&snap, t, None, None, FilterDesign::Matlab)?;
    let (mo, _) = measure(&snap, t, None, None, FilterDesign::Octave)?;
    let mut normalised = rectified;
    normalise_like_lift(&mut normalised)?;
    let f64_array = |shape: Vec<usize>, data: Vec<f64>| {
        ArrayData::new(shape, data, ElementType::F64).expect("shape")
    };
    write_npy(
        &out.join("normalised.npy"),
        &f64_array(vec![snap.rows, snap.cols], normalised),
    )?;
    let shape = vec![7, m.n_img, m.nt];
    write_npy(
        &out.join("bands_matlab.npy"),
        &f64_array(shape.clone(), m.b),
    )?;
    write_npy(&out.join("bands_octave.npy"), &f64_array(shape, mo.b))?;
    let bands: Vec<(i64, usize)> = m
        .layout
        .bands
        .iter()
        .map(|b| (b.first_column() - 1, 2 * b.half))
        .collect();
    std::fs::write(out.join("bands.json"), serde_json::to_string(&bands)?)?;
    println!("wrote {}", out.display());
    Ok(())
}
