//! BM3D against the `bm3d` package on the same noisy camera images.
//!
//! ```text
//! $PY benches/bm3d_reference.py camera --out /tmp/bm3d_camera     # peer outputs and timings
//! cargo run --release --example bm3d_compare -- /tmp/bm3d_camera [runs]
//! ```
//!
//! For every `noisy_{size}_{sigma}.npy` it runs clip's BM3D (both stages, 'np' defaults) and
//! prints the median time, both PSNRs (data range 1, no clipping) and the PSNR of clip's output
//! against the peer's. For experiments, `BM3D_LAMBDA`, `BM3D_MU2`, `BM3D_ALLOW1`, `BM3D_ALLOW2`,
//! `BM3D_PREFILTER` (threshold; 0 = off) and `BM3D_PREFILTER_ABOVE` override the parameters,
//! `BM3D_SIZE` picks one size, and `BM3D_SAVE=DIR` writes clip's outputs as `clip_{size}_{sigma}.npy`.

use std::path::Path;
use std::time::Instant;

use clip::imaging::io::{read_npy, write_npy, ArrayData, ElementType};
use clip::priors::{Bm3d, Denoiser};

fn psnr(a: &[f64], b: &[f64]) -> f64 {
    let mse = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64;
    10.0 * (1.0 / mse).log10()
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let dir = Path::new(
        args.get(1)
            .map(String::as_str)
            .unwrap_or("/tmp/bm3d_camera"),
    );
    let runs: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(3);
    println!("| size | sigma (8-bit) | clip s | clip PSNR dB | bm3d PSNR dB | clip vs bm3d dB |");
    println!("|---|---:|---:|---:|---:|---:|");
    for size in [96, 256, 512] {
        for sigma8 in [10, 25, 50] {
            let tag = format!("{size}_{sigma8}");
            let noisy_path = dir.join(format!("noisy_{tag}.npy"));
            if !noisy_path.exists() {
                eprintln!("skipping {tag}: {} not found", noisy_path.display());
                continue;
            }
            let noisy = read_npy(&noisy_path)?;
            let clean = read_npy(&dir.join(format!("clean_{tag}.npy")))?;
            let peer = read_npy(&dir.join(format!("output_{tag}.npy")))?;
            let sigma = sigma8 as f64 / 255.0;
            let mut bm3d = Bm3d::new(noisy.shape.clone())?;
            let mut params = bm3d.params().clone();
            if let Ok(v) = std::env::var("BM3D_LAMBDA") {
                params.lambda_3d = v.parse()?;
            }
            if let Ok(v) = std::env::var("BM3D_MU2") {
                params.wiener_mu2 = v.parse()?;
            }
            if let Ok(v) = std::env::var("BM3D_PREFILTER") {
                let v: f64 = v.parse()?;
                params.hard.prefilter = (v > 0.0).then_some(clip::priors::MatchingPrefilter {
                    prefilter_above: std::env::var("BM3D_PREFILTER_ABOVE")
                        .map_or(Ok(40.0), |s| s.parse())?,
                    prefilter_lambda: v,
                });
            }
            if let Ok(v) = std::env::var("BM3D_ALLOW1") {
                params.hard.noise_allowance = v.parse()?;
            }
            if let Ok(v) = std::env::var("BM3D_ALLOW2") {
                params.wiener.noise_allowance = v.parse()?;
            }
            if std::env::var("BM3D_SIZE").is_ok_and(|v| v != size.to_string()) {
                continue;
            }
            bm3d = bm3d.with_params(params)?;
            let mut out = vec![0.0; noisy.data.len()];
            let mut times = Vec::new();
            for _ in 0..runs.max(1) {
                let t = Instant::now();
                bm3d.denoise(&mut out, &noisy.data, sigma)?;
                times.push(t.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            if let Ok(save) = std::env::var("BM3D_SAVE") {
                let a = ArrayData::new(noisy.shape.clone(), out.clone(), ElementType::F64)
                    .expect("same shape");
                write_npy(&Path::new(&save).join(format!("clip_{tag}.npy")), &a)?;
            }
            println!(
                "| {size} | {sigma8} | {:.3} | {:.3} | {:.3} | {:.2} |",
                times[times.len() / 2],
                psnr(&clean.data, &out),
                psnr(&clean.data, &peer.data),
                psnr(&peer.data, &out),
            );
        }
    }
    Ok(())
}
