#!/usr/bin/env python3
"""Peer timings that ../shared/peers/peers.py has no workload for, measured the same way
(one warm-up, then the median of --runs calls timed with time.perf_counter):

  fft2d-c64 / fft2d-c128   numpy.fft.fft2 + ifft2 (norm='ortho') of a 512x512 complex array
  gradient-f64             pylops.Gradient((512, 512), edge=False) forward + adjoint (kind='forward')
  fft3d-*                  forward 3-D FFT of 128x128x512 and 256x256x512 complex64 / complex128:
                           numpy.fft.fftn, scipy.fft.fftn(workers=1) and scipy.fft.fftn(workers=2)
                           (the configuration a user would pick on this 2-core machine)

Usage: $PY benches/peers_extra.py [--runs N] [--only 2d|3d]   (PY from ../shared/peers/setup.sh).
One JSON line each.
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
    ap.add_argument("--only", choices=("2d", "3d"))
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    if args.only != "3d":
        two_d(rng, args.runs)
    if args.only != "2d":
        three_d(rng, max(3, args.runs // 6))


def three_d(rng, runs):
    import scipy
    import scipy.fft
    for shape in [(128, 128, 512), (256, 256, 512)]:
        for dt in (np.complex64, np.complex128):
            x = np.empty(shape, dtype=dt)
            x.real = rng.standard_normal(shape)
            x.imag = rng.standard_normal(shape)
            size = "x".join(map(str, shape))
            runs_of = [("numpy.fft.fftn", f"numpy {np.__version__}", lambda: np.fft.fftn(x))]
            for w in (1, 2):
                runs_of.append((f"scipy.fft.fftn(workers={w})", f"scipy {scipy.__version__}",
                                lambda w=w: scipy.fft.fftn(x, workers=w)))
            for call, lib, fn in runs_of:
                med, _ = median_time(fn, runs)
                print(json.dumps(dict(workload=f"fft3d-{np.dtype(dt).name}", call=call, library=lib,
                                      size=size, median_s=med, runs=runs)), flush=True)
            del x


def two_d(rng, runs):
    for dt, name in [(np.complex64, "fft2d-c64"), (np.complex128, "fft2d-c128")]:
        x = (rng.standard_normal((512, 512)) + 1j * rng.standard_normal((512, 512))).astype(dt)
        med, _ = median_time(lambda: np.fft.ifft2(np.fft.fft2(x, norm="ortho"), norm="ortho"), runs)
        print(json.dumps(dict(workload=name, library=f"numpy {np.__version__}", size="512x512",
                              median_s=med, runs=runs)))
    import pylops
    g = pylops.Gradient((512, 512), sampling=1.0, edge=False, kind="forward", dtype="float64")
    x = rng.standard_normal(512 * 512)
    med, _ = median_time(lambda: g.H @ (g @ x), runs)
    print(json.dumps(dict(workload="gradient-f64", library=f"pylops {pylops.__version__}", size="512x512",
                          median_s=med, runs=runs)))


if __name__ == "__main__":
    main()
