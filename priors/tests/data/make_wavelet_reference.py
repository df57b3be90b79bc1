"""Regenerates wavelet_reference.txt: PyWavelets shrinkage (periodization) on small fixed inputs.

    $PY priors/tests/data/make_wavelet_reference.py > priors/tests/data/wavelet_reference.txt

($PY: the peers' venv, PyWavelets 1.9.0.) Each case: `case NAME WAVELET LEVELS MODE THRESHOLD ndim
dims..`, then the input and the output (17 significant digits, row-major). The rule is the peers'
`wavelet-visushrink`: wavedecn, pywt.threshold on every detail band, approximation kept, waverecn.
"""
import numpy as np
import pywt

rng = np.random.default_rng(5)
yy, xx = np.mgrid[0:32, 0:32]
img = ((yy - 16) ** 2 + (xx - 12) ** 2 < 90).astype(float) + 0.1 * rng.standard_normal((32, 32))
cube = rng.standard_normal((16, 8, 8)) * 0.3 + np.linspace(0, 1, 16)[:, None, None]


def shrink(x, wavelet, level, mode, t):
    c = pywt.wavedecn(x, wavelet, mode="periodization", level=level)
    c = [c[0]] + [{k: pywt.threshold(v, t, mode=mode) for k, v in d.items()} for d in c[1:]]
    return pywt.waverecn(c, wavelet, mode="periodization")


fmt = lambda a: " ".join(f"{v:.17g}" for v in np.ravel(a))
visu = 0.1 * np.sqrt(2.0 * np.log(img.size))
cases = [
    ("visushrink_db4", img, "db4", 2, "soft", visu),
    ("hard_sym4", img, "sym4", 2, "hard", 0.2),
    ("soft_haar_3d", cube, "haar", 1, "soft", 0.25),
]
for name, x, w, lev, mode, t in cases:
    print("case", name, w, lev, mode, repr(float(t)), x.ndim, *x.shape)
    print(fmt(x))
    print(fmt(shrink(x, w, lev, mode, t)))
