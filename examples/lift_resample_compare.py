"""clip's band resampler against scipy.signal.resample_poly on LetterN's real bands.

Run `cargo run --release --example lift_bands_export -- ../shared/data /tmp/lift_bands` first,
then this script with the peers' Python (numpy, scipy): it cuts the same bands from the same
normalised image, resamples them with resample_poly (default Kaiser beta 5, half-length
10 max(up, down)), and prints the largest and the relative L2 difference from clip's MATLAB and
Octave designs.
"""
import json
import sys

import numpy as np
from scipy.signal import resample_poly

d = sys.argv[1] if len(sys.argv) > 1 else "/tmp/lift_bands"
img = np.load(f"{d}/normalised.npy")
ours = {k: np.load(f"{d}/bands_{k}.npy") for k in ("matlab", "octave")}
bands = json.load(open(f"{d}/bands.json"))
n_img = ours["matlab"].shape[1]
rows = []
for k, (first, width) in enumerate(bands):
    cut = np.zeros((img.shape[0], width))
    lo, hi = max(first, 0), min(first + width, img.shape[1])
    cut[:, lo - first:hi - first] = img[:, lo:hi]
    ref = resample_poly(cut, n_img, width, axis=1).T  # [n_img, nt]
    scale = np.abs(ref).max()
    line = [k + 1, width]
    for name in ("matlab", "octave"):
        diff = ours[name][k] - ref
        line += [np.abs(diff).max() / scale, np.linalg.norm(diff) / np.linalg.norm(ref)]
    rows.append(line)
print("| band | width | MATLAB design: max/peak | rel. L2 | Octave design: max/peak | rel. L2 |")
print("|---:|---:|---:|---:|---:|---:|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]:.2e} | {r[3]:.2e} | {r[4]:.2e} | {r[5]:.2e} |")
