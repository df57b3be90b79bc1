"""Regenerates skimage_wavelet_reference.txt: scikit-image's denoise_wavelet on small fixed inputs.

    $PY priors/tests/data/make_skimage_wavelet_reference.py > priors/tests/data/skimage_wavelet_reference.txt

($PY: the peers' venv, scikit-image 0.26.0 over PyWavelets.) Each case: `case NAME WAVELET LEVELS
METHOD MODE SIGMA SIGMA_USED ndim dims..` (SIGMA `none`: estimated by scikit-image, SIGMA_USED
its value), then the input and scikit-image's output (17 significant digits, row-major).
scikit-image does not clip the output of float input. Then `levels
WAVELET dims.. VALUE` lines: scikit-image's default levels, max(pywt.dwtn_max_level - 3, 1).
"""
import numpy as np
import pywt
from skimage.restoration import denoise_wavelet
from skimage.restoration._denoise import _sigma_est_dwt

rng = np.random.default_rng(11)


def blobs(shape):
    g = np.mgrid[tuple(slice(0, s) for s in shape)]
    r2 = sum((gi - s * 0.45) ** 2 for gi, s in zip(g, shape))
    return 0.2 + 0.6 * (r2 < (min(shape) * 0.3) ** 2)


img_odd = blobs((37, 50)) + 0.1 * rng.standard_normal((37, 50))
img_pos = np.clip(blobs((48, 40)) + 0.05 * rng.standard_normal((48, 40)), 0, 1)
cube = blobs((9, 8, 7)) + 0.2 * rng.standard_normal((9, 8, 7))

fmt = lambda a: " ".join(f"{v:.17g}" for v in np.ravel(a))
cases = [
    ("bayes_db4_odd", img_odd, "db4", 2, "BayesShrink", "soft", 0.1),
    ("visu_db4_odd", img_odd, "db4", 2, "VisuShrink", "soft", 0.1),
    ("bayes_sym4_estimated", img_pos, "sym4", 2, "BayesShrink", "soft", None),
    ("visu_db2_estimated_hard", img_pos, "db2", 3, "VisuShrink", "hard", None),
    ("bayes_haar_cube", cube, "haar", 1, "BayesShrink", "soft", 0.2),
]
for name, x, w, lev, method, mode, sigma in cases:
    used = sigma
    if sigma is None:
        c = pywt.wavedecn(x, w, level=lev)
        used = _sigma_est_dwt(c[-1]["d" * x.ndim], distribution="Gaussian")
    out = denoise_wavelet(x, sigma=sigma, wavelet=w, mode=mode, wavelet_levels=lev, method=method)
    print("case", name, w, lev, method, mode, "none" if sigma is None else repr(float(sigma)),
          repr(float(used)), x.ndim, *x.shape)
    print(fmt(x))
    print(fmt(out))
for w, shape in [("db4", (512, 512)), ("db4", (37, 50)), ("haar", (64, 30)), ("sym4", (1000, 200)),
                 ("db8", (16, 16))]:
    lev = pywt.dwtn_max_level(shape, w)
    print("levels", w, *shape, max(lev - 3, 1))
