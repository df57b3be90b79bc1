#!/usr/bin/env python3
"""OpenCV's calibrateCamera on the corner files that benches/calibration.rs times clip on
(imaging/tests/data/opencv_calibration/*.corners.json), with the model clip fits
(CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3) and OpenCV's default termination (30 iterations or
eps): one warm-up, then the median of --runs calls timed with time.perf_counter, one JSON line
per case. cv2.setNumThreads(--threads) (default 1; clip's calibrate is single-threaded).

Usage: PY=$(bash imaging/tests/data/opencv_calibration/setup_opencv.sh | tail -n 1)
       $PY benches/calibration_peer.py [--runs N] [--threads T]
"""
import argparse
import json
import os
import statistics
import time

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, "..", "imaging", "tests", "data", "opencv_calibration")


def load(case):
    with open(os.path.join(FIXTURES, f"{case}.corners.json")) as f:
        c = json.load(f)
    b = c["board"]
    obj = np.array([[j * b["square"], i * b["square"], 0.0]
                    for i in range(b["rows"]) for j in range(b["cols"])], np.float32)
    imgs = [np.array(v["corners"], np.float32).reshape(-1, 1, 2) for v in c["views"]]
    return [obj] * len(imgs), imgs, tuple(c["image_size"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    cv2.setNumThreads(args.threads)
    flags = cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3
    for case in ["standard", "wide"]:
        objs, imgs, size = load(case)
        run = lambda: cv2.calibrateCamera(objs, imgs, size, None, None, flags=flags)
        rms = run()[0]
        times = []
        for _ in range(args.runs):
            t = time.perf_counter()
            run()
            times.append(time.perf_counter() - t)
        print(json.dumps(dict(workload=f"calibration/{case}", library=f"opencv {cv2.__version__}",
                              threads=args.threads, views=len(imgs), rms_px=rms,
                              median_s=statistics.median(times), runs=args.runs)))


if __name__ == "__main__":
    main()
