#!/usr/bin/env python3
"""Peer timings that ../shared/peers/peers.py has no workload for, measured the same way
(one warm-up, then the median of --runs calls timed with time.perf_counter):

  fft2d-c64 / fft2d-c128   numpy.fft.fft2 + ifft2 (norm='ortho') of a 512x512 complex array
  gradient-f64             pylops.Gradient((512, 512), edge=False) forward + adjoint (kind='forward')

Usage: $PY benches/peers_extra.py [--runs N]   (PY from ../shared/peers/setup.sh). One JSON line each.
"""
import argparse
import json
import statistics
import time

import numpy as np


def median_time(fn, runs):
    fn()
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=30)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    for dt, name in [(np.complex64, "fft2d-c64"), (np.complex128, "fft2d-c128")]:
        x = (rng.standard_normal((512, 512)) + 1j * rng.standard_normal((512, 512))).astype(dt)
        med, _ = median_time(lambda: np.fft.ifft2(np.fft.fft2(x, norm="ortho"), norm="ortho"), args.runs)
        print(json.dumps(dict(workload=name, library=f"numpy {np.__version__}", size="512x512",
                              median_s=med, runs=args.runs)))
    import pylops
    g = pylops.Gradient((512, 512), sampling=1.0, edge=False, kind="forward", dtype="float64")
    x = rng.standard_normal(512 * 512)
    med, _ = median_time(lambda: g.H @ (g @ x), args.runs)
    print(json.dumps(dict(workload="gradient-f64", library=f"pylops {pylops.__version__}", size="512x512",
                          median_s=med, runs=args.runs)))


if __name__ == "__main__":
    main()
