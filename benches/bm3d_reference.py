"""BM3D peer references for clip's priors (issue 4).

Two jobs, both with the `bm3d` package (profile 'np', both stages), run in the peers' venv:

  python benches/bm3d_reference.py synthetic > priors/tests/data/bm3d_reference.txt
      The small test problems of priors/tests/bm3d.rs: two 96x96 synthetic scenes (natural
      1/f statistics, and a hard-edged cartoon) and noise from a counter-based hash, all defined
      in closed form here and in the test, so the noisy inputs are reproduced exactly in Rust and
      only the peer's PSNR figures are stored.

  python benches/bm3d_reference.py camera --out /tmp/bm3d_camera [--runs 3]
      skimage camera/255: 256x256 centre crop and full 512x512, sigma 10, 25, 50 (8-bit scale),
      noise numpy default_rng(0) N(0,1) * sigma, not clipped (the peers.py convention). Saves
      {noisy,clean,output}_{size}_{sigma}.npy and prints one JSON line per case with the median
      time and the PSNR (data_range 1, no clipping). examples/bm3d_compare.rs reads these files.
"""
import json
import sys
import time

import numpy as np

MASK = (1 << 64) - 1


def splitmix64(z):
    z = (z + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def hash_normal(seed, index):
    """Irwin-Hall normal: the sum of 12 uniforms on [0, 1) minus 6 (mean 0, variance 1)."""
    total = 0.0
    for k in range(12):
        u = splitmix64((seed * 0x100000001B3 + index * 12 + k) & MASK)
        total += (u >> 11) * (1.0 / (1 << 53))
    return total - 6.0


def synthetic_scene(n):
    """Smooth shading, two discs, a bar and a stripe texture, values in [0, 1]."""
    img = np.zeros((n, n))
    for r in range(n):
        for c in range(n):
            y, x = r / n, c / n
            v = 0.25 + 0.3 * x * y
            if (x - 0.3) ** 2 + (y - 0.35) ** 2 < 0.04:
                v = 0.85
            if (x - 0.7) ** 2 + (y - 0.7) ** 2 < 0.02:
                v = 0.1
            if 0.55 < x < 0.9 and 0.15 < y < 0.3:
                v = 0.6 + 0.3 * (1.0 if (c // 3) % 2 == 0 else -1.0)
            img[r, c] = v
    return img


def natural_scene(n):
    """A natural-statistics scene: 24 random-phase plane waves with a 1/f amplitude spectrum
    (the power law of natural images) plus a soft-edged disc; frequencies and phases from the
    hash, so the Rust test builds the same image."""
    import math
    waves = []
    for k in range(24):
        h = splitmix64((0xC0FFEE + k) & MASK)
        u = (h & 31) - 15
        v = ((h >> 5) & 31) - 15
        phase = (h >> 11) * (1.0 / (1 << 53)) * 2.0 * math.pi
        amp = 0.12 / max(math.sqrt(u * u + v * v), 1.0)
        waves.append((u, v, phase, amp))
    img = np.zeros((n, n))
    for r in range(n):
        for c in range(n):
            y, x = r / n, c / n
            val = 0.45
            for (u, v, phase, amp) in waves:
                val += amp * math.cos(2.0 * math.pi * (u * x + v * y) + phase)
            d = math.hypot(c - 0.6 * n, r - 0.4 * n)
            val += 0.25 / (1.0 + math.exp(d - 0.22 * n))
            img[r, c] = val
    return img


def psnr(clean, est):
    return float(10 * np.log10(1.0 / np.mean((clean - est) ** 2)))


def synthetic():
    import bm3d
    n = 96
    print("# bm3d 4.0.3 profile 'np' ALL_STAGES on the 96x96 scenes of benches/bm3d_reference.py")
    print("# scene sigma_8bit seed psnr_noisy_db psnr_bm3d_db")
    for name, clean in [("natural", natural_scene(n)), ("cartoon", synthetic_scene(n))]:
        for sigma8, seed in [(10, 1), (25, 2), (50, 3)]:
            sigma = sigma8 / 255.0
            noise = np.array([hash_normal(seed, i) for i in range(n * n)]).reshape(n, n)
            noisy = clean + sigma * noise
            out = bm3d.bm3d(noisy, sigma, profile="np", stage_arg=bm3d.BM3DStages.ALL_STAGES)
            print(f"{name} {sigma8} {seed} {psnr(clean, noisy):.6f} {psnr(clean, out):.6f}")


def camera(out_dir, runs):
    import os
    import bm3d
    from skimage import data
    os.makedirs(out_dir, exist_ok=True)
    full = data.camera().astype(np.float64) / 255.0
    for size in (256, 512):
        if size == 512:
            clean = full
        else:
            o = (full.shape[0] - size) // 2
            clean = full[o:o + size, o:o + size].copy()
        for sigma8 in (10, 25, 50):
            sigma = sigma8 / 255.0
            rng = np.random.default_rng(0)
            noisy = clean + sigma * rng.standard_normal(clean.shape)
            bm3d.bm3d(noisy, sigma, profile="np")  # warm-up
            times = []
            for _ in range(runs):
                t0 = time.perf_counter()
                out = bm3d.bm3d(noisy, sigma, profile="np", stage_arg=bm3d.BM3DStages.ALL_STAGES)
                times.append(time.perf_counter() - t0)
            tag = f"{size}_{sigma8}"
            np.save(f"{out_dir}/noisy_{tag}.npy", noisy)
            np.save(f"{out_dir}/clean_{tag}.npy", clean)
            np.save(f"{out_dir}/output_{tag}.npy", out)
            print(json.dumps(dict(size=size, sigma_8bit=sigma8, median_s=float(np.median(times)),
                                  times_s=times, psnr_in_db=psnr(clean, noisy), psnr_db=psnr(clean, out))),
                  flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["synthetic"]:
        synthetic()
    elif sys.argv[1:2] == ["camera"]:
        args = sys.argv[2:]
        out = args[args.index("--out") + 1] if "--out" in args else "/tmp/bm3d_camera"
        runs = int(args[args.index("--runs") + 1]) if "--runs" in args else 3
        camera(out, runs)
    else:
        sys.exit(__doc__)
