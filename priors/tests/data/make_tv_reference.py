"""Regenerates tv_reference.txt: scikit-image denoise_tv_chambolle on small fixed inputs.

    $PY priors/tests/data/make_tv_reference.py > priors/tests/data/tv_reference.txt

($PY: the peers' venv, see ../shared/peers/README.md; scikit-image 0.26.0.)
Each case: a line `case NAME weight EPS MAX_ITER ndim d0 d1 [d2]`, a line with the input and a
line with the output, every value with 17 significant digits (row-major).
"""
import numpy as np
from skimage.restoration import denoise_tv_chambolle

rng = np.random.default_rng(3)
yy, xx = np.mgrid[0:24, 0:20]
img = ((yy > 8) & (xx < 13)).astype(float) + 0.3 * np.sin(xx / 3.0) + 0.15 * rng.standard_normal((24, 20))
zz, yy3, xx3 = np.mgrid[0:6, 0:9, 0:10]
cube = ((zz + yy3 > 6) * 1.0) + 0.2 * rng.standard_normal((6, 9, 10))

cases = [
    ("default_2d", img, 0.1, 2e-4, 200),
    ("fixed50_2d", img, 0.25, 0.0, 50),
    ("strong_2d", img, 1.0, 2e-4, 200),
    ("default_3d", cube, 0.2, 2e-4, 200),
]
fmt = lambda a: " ".join(f"{v:.17g}" for v in np.ravel(a))
for name, x, w, eps, it in cases:
    out = denoise_tv_chambolle(x, weight=w, eps=eps, max_num_iter=it)
    print("case", name, w, eps, it, x.ndim, *x.shape)
    print(fmt(x))
    print(fmt(out))
