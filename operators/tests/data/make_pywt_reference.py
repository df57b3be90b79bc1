#!/usr/bin/env python3
"""Regenerates pywt_reference.txt: PyWavelets periodization transforms of seeded inputs.

Run with the peers' venv (../shared/peers/setup.sh): `python make_pywt_reference.py > pywt_reference.txt`.
Each case is a header line `case <wavelet> <levels> <dims...>`, then the input and the
coefficients (pywt.coeffs_to_array layout for 2-D/3-D, wavedec concatenation for 1-D), one value
per line in repr precision.
"""
import numpy as np
import pywt

CASES = [
    ("haar", 3, (16,)),
    ("db2", 2, (12,)),
    ("db8", 2, (8,)),      # filter longer than the signal: multiple wrap-around
    ("db4", 2, (16, 24)),
    ("sym4", 3, (16, 16)),
    ("db8", 1, (20, 18)),
    ("db2", 2, (8, 4, 12)),
]

rng = np.random.default_rng(2026)
for name, levels, dims in CASES:
    x = rng.standard_normal(dims)
    if len(dims) == 1:
        coeffs = np.concatenate(pywt.wavedec(x, name, mode="periodization", level=levels))
    else:
        c = pywt.wavedecn(x, name, mode="periodization", level=levels)
        coeffs, _ = pywt.coeffs_to_array(c)
    print("case", name, levels, *dims)
    for v in x.ravel():
        print(repr(float(v)))
    for v in coeffs.ravel():
        print(repr(float(v)))
