#!/usr/bin/env python3
"""A numpy port of the LIFT authors' phasor back-projection with coherence factor
(`NLOS_Recon_CUDA.m` + `PhasorField.cu`; the math is in clip's `imaging::nlos::lift_phasor`
docs), the peer that clip's `phasor` and `hybrid` methods are timed against on the LIFT wall
cube. Wall points outer, voxels vectorised (the CUDA kernel's thread per voxel), float32 as there.

Usage: $PY benches/lift_phasor_peer.py WALL_CUBE_DIR [--voxels N] [--voxel-m D]
(WALL_CUBE_DIR holds `clip lift`'s wall_cube.npy and wall_cube.json; PY from
../shared/peers/setup.sh). Prints one JSON line: seconds (the back-projection, and the phasor
data before it) and the brightest voxel in the authors' coordinates.
"""
import argparse
import json
import os
import time

import numpy as np
from scipy.signal import fftconvolve


def lift_kernels(wavelength, cycles, bin_m):
    """Generate_phasor_data.m's (cos, sin) kernels, single precision."""
    cycle = round(wavelength / bin_m)
    taps = round(cycles * wavelength / bin_m)
    sigma = cycles * wavelength / 6.0
    k = np.arange(1, taps + 1, dtype=np.float64)
    t = bin_m * (k - taps / 2.0)
    g = np.exp(-(t * t) / (2 * sigma * sigma))
    phase = 2 * np.pi * (k / cycle)
    return (np.cos(phase) * g).astype(np.float32), (np.sin(phase) * g).astype(np.float32)


def conv_same(data, kernel):
    """MATLAB's conv(u, k, 'same') along the last axis."""
    full = fftconvolve(data, kernel[None, :].astype(np.float64), axes=1)
    start = len(kernel) // 2
    return full[:, start:start + data.shape[1]].astype(np.float32)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("wall_cube_dir")
    ap.add_argument("--voxels", type=int, default=50)
    ap.add_argument("--voxel-m", type=float, default=0.012)
    ap.add_argument("--wavelength", type=float, default=0.048)
    ap.add_argument("--cycles", type=float, default=3.0)
    args = ap.parse_args()
    side = json.load(open(os.path.join(args.wall_cube_dir, "wall_cube.json")))
    cube = np.load(os.path.join(args.wall_cube_dir, side["cube_file"]))
    nt = cube.shape[-1]
    data = cube.reshape(-1, nt).astype(np.float64)
    wall = np.asarray(side["grid_pos"], dtype=np.float32)
    laser = np.asarray(side["laser_pos"], dtype=np.float32)
    delay = np.float32(side["receive_delay_bins"])
    bin_m = side["c_dt_m"]

    t0 = time.perf_counter()
    cos, sin = lift_kernels(args.wavelength, args.cycles, bin_m)
    re = conv_same(data, cos)
    im = conv_same(data, sin)
    t_phasor = time.perf_counter() - t0

    # The authors' grid: voxel (nx, ny, nz) at x = -(nx - N/2) d, y = (ny - N/2) d,
    # z = (nz - 10) d (origin (0, 0, -10 d) for their 6 mm; here -0.06 m as clip's test).
    n, d = args.voxels, args.voxel_m
    ix, iy, iz = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    vx = (-(ix - n // 2) * d).astype(np.float32).ravel()
    vy = ((iy - n // 2) * d).astype(np.float32).ravel()
    vz = (-0.06 + iz * d).astype(np.float32).ravel()
    rl = np.sqrt((laser[0] - vx) ** 2 + (laser[1] - vy) ** 2 + (laser[2] - vz) ** 2)
    inv = np.float32(1.0 / bin_m)
    s_re = np.zeros_like(vx)
    s_im = np.zeros_like(vx)
    q_re = np.zeros_like(vx)
    q_im = np.zeros_like(vx)
    count = np.ones_like(vx)
    t0 = time.perf_counter()
    for p in range(wall.shape[0]):
        q = wall[p]
        rp = np.sqrt((q[0] - vx) ** 2 + (q[1] - vy) ** 2 + (q[2] - vz) ** 2)
        w = vz / (rp + np.float32(1e-6))
        k = np.floor((rl + rp) * inv - delay).astype(np.int64)
        ok = (k > 0) & (k < nt)
        k = np.where(ok, k, 0)
        w = np.where(ok, w, np.float32(0.0))
        a = w * re[p, k]
        b = w * im[p, k]
        s_re += a
        s_im += b
        q_re += a * a
        q_im += b * b
        count += ok
    good = (q_re > 1e-6) & (q_im > 1e-6)
    cf = np.where(
        good,
        np.sqrt((s_re ** 2 / np.maximum(q_re, 1e-30) / count) ** 2
                + (s_im ** 2 / np.maximum(q_im, 1e-30) / count) ** 2),
        0.0,
    )
    vol = np.sqrt(s_re ** 2 + s_im ** 2) * cf
    t_bp = time.perf_counter() - t0
    best = int(np.argmax(vol))
    print(json.dumps({
        "workload": f"lift-phasor-bp {n}^3 voxels of {d} m",
        "peer": "numpy " + np.__version__,
        "wall_points": int(wall.shape[0]),
        "bins": int(nt),
        "phasor_data_s": t_phasor,
        "backprojection_s": t_bp,
        "brightest_xyz_m": [float(vx[best]), float(vy[best]), float(vz[best])],
    }))


if __name__ == "__main__":
    main()
