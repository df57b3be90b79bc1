#!/usr/bin/env python3
"""Makes the OpenCV calibration fixtures that imaging/tests/calibration_opencv.rs compares clip with.

For each case: a camera and checkerboard views drawn with numpy (seeded; independent of clip's
SyntheticRig), the corners projected by cv2.projectPoints (OpenCV's own camera model) plus Gaussian
noise, written as a clip corner file (CASE.corners.json, schema clip-corners/1), and
cv2.calibrateCameraExtended's result on exactly those corners (CASE.opencv.json): the RMS error,
K, the distortion (k1, k2; p1 = p2 = k3 = 0 by CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3), each view's
rvec and tvec, the intrinsics' standard deviations, and the truth.

Usage:  PY=$(bash setup_opencv.sh | tail -n 1); $PY make_opencv_fixture.py   (writes beside itself)
"""
import json
import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

CASES = [
    # name, image size, K (fx, fy, cx, cy), (k1, k2), views, noise px, board (cols, rows, square m), seed
    dict(name="standard", size=(640, 480), k=(800.0, 790.0, 322.0, 238.0), dist=(-0.25, 0.08),
         views=14, noise=0.5, board=(9, 6, 0.03), seed=2024),
    dict(name="wide", size=(1280, 960), k=(900.0, 905.0, 650.0, 470.0), dist=(-0.32, 0.11),
         views=20, noise=1.0, board=(11, 8, 0.04), seed=7),
]


def board_points(cols, rows, square):
    return np.array([[j * square, i * square, 0.0] for i in range(rows) for j in range(cols)])


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    rvec = axis * angle
    return cv2.Rodrigues(rvec)[0]


def draw_views(case, rng):
    cols, rows, square = case["board"]
    w, h = case["size"]
    fx, fy, cx, cy = case["k"]
    kmat = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    dist = np.array([case["dist"][0], case["dist"][1], 0.0, 0.0, 0.0])
    obj = board_points(cols, rows, square)
    centre = np.array([(cols - 1) * square / 2, (rows - 1) * square / 2, 0.0])
    width_m = (cols - 1) * square
    poses, images = [], []
    m = case["views"]
    for v in range(m):
        for _ in range(10000):
            phi = 2 * np.pi * (v + 0.5 * rng.random()) / m
            tilt = np.radians(15 + 30 * rng.random())
            roll = 0.3 * (rng.random() - 0.5)
            r = rotation([np.cos(phi), np.sin(phi), 0.0], tilt) @ rotation([0, 0, 1.0], roll)
            # Distance such that the board spans 45-70 % of the image width.
            span = 0.45 + 0.25 * rng.random()
            d = fx * width_m / (span * w)
            offset = np.array([0.15 * d * (rng.random() - 0.5), 0.15 * d * (rng.random() - 0.5), d])
            t = offset - r @ centre
            rvec = cv2.Rodrigues(r)[0]
            pts, _ = cv2.projectPoints(obj, rvec, t, kmat, dist)
            pts = pts.reshape(-1, 2)
            if (pts.min() >= 5) and (pts[:, 0].max() <= w - 6) and (pts[:, 1].max() <= h - 6):
                break
        else:
            raise RuntimeError("no pose found")
        poses.append((rvec.ravel(), t))
        images.append(pts + case["noise"] * rng.standard_normal(pts.shape))
    return obj, kmat, dist, poses, images


def main():
    for case in CASES:
        rng = np.random.default_rng(case["seed"])
        obj, kmat, dist, poses, images = draw_views(case, rng)
        cols, rows, square = case["board"]
        corners = dict(
            schema="clip-corners/1",
            image_size=list(case["size"]),
            board=dict(cols=cols, rows=rows, square=square),
            views=[dict(name=f"view_{v:02d}", corners=[[float(u), float(w)] for u, w in img])
                   for v, img in enumerate(images)],
        )
        objs = [obj.astype(np.float32) for _ in images]
        imgs = [img.astype(np.float32).reshape(-1, 1, 2) for img in images]
        # float32 is what calibrateCamera accepts; round the corners written above the same way
        # so that clip reads exactly what OpenCV used.
        for view, img in zip(corners["views"], imgs):
            view["corners"] = [[float(u), float(w)] for u, w in img.reshape(-1, 2)]
        with open(os.path.join(HERE, f"{case['name']}.corners.json"), "w") as f:
            json.dump(corners, f, indent=1)
        flags = cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3
        criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-15)
        rms, k_est, d_est, rvecs, tvecs, sd_intr, _sd_extr, per_view = cv2.calibrateCameraExtended(
            objs, imgs, tuple(case["size"]), None, None, flags=flags, criteria=criteria)
        sd = sd_intr.ravel()
        result = dict(
            opencv=cv2.__version__,
            flags="CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3",
            rms_px=rms,
            fx=k_est[0, 0], fy=k_est[1, 1], cx=k_est[0, 2], cy=k_est[1, 2],
            k1=float(d_est.ravel()[0]), k2=float(d_est.ravel()[1]),
            sd=dict(fx=sd[0], fy=sd[1], cx=sd[2], cy=sd[3], k1=sd[4], k2=sd[5]),
            per_view_rms_px=[float(e) for e in per_view.ravel()],
            rvecs=[r.ravel().tolist() for r in rvecs],
            tvecs=[t.ravel().tolist() for t in tvecs],
            truth=dict(fx=case["k"][0], fy=case["k"][1], cx=case["k"][2], cy=case["k"][3],
                       k1=case["dist"][0], k2=case["dist"][1], noise_px=case["noise"],
                       rvecs=[p[0].tolist() for p in poses], tvecs=[p[1].tolist() for p in poses]),
        )
        result = json.loads(json.dumps(result, default=float))
        with open(os.path.join(HERE, f"{case['name']}.opencv.json"), "w") as f:
            json.dump(result, f, indent=1)
        print(case["name"], "rms", rms, "K", k_est[0, 0], k_est[1, 1], k_est[0, 2], k_est[1, 2],
              "dist", d_est.ravel()[:2])


if __name__ == "__main__":
    main()
