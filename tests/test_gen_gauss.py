"""generator/gauss.py is SciPy's Gaussian filter (OpenCV doing the filtering), so the age
lines and the glasses find what they found without the command importing SciPy (0.35-0.45 s)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from pictoon.generator import gauss
from pictoon.generator.photo import load_photo

DEMO = Path(__file__).resolve().parent.parent / "editor" / "data" / "demo" / "portrait.jpg"


def _cases():
    rng = np.random.default_rng(7)
    for i in range(60):
        h, w = (int(v) for v in rng.integers(1, 48, 2))
        yield rng.random((h, w)), float(rng.uniform(0.4, 3.5)), \
            tuple(int(o) for o in rng.integers(0, 3, 2)), (4.0, 8.0, 100.0)[i % 3]


@pytest.mark.parametrize("image,sigma,order,truncate", list(_cases()))
def test_gaussian_filter_is_scipys(image, sigma, order, truncate):
    """Random images (1 x 1 up: kernels far wider than the image reflect many times),
    derivative orders 0-2 per axis, the truncations the callers use: SciPy's values to the
    last few bits (the sums run in another order)."""
    ours = gauss.gaussian_filter(image, sigma, order=order, truncate=truncate)
    theirs = ndimage.gaussian_filter(image, sigma, order=order, mode="reflect", truncate=truncate)
    assert ours.shape == theirs.shape and ours.dtype == np.float64
    assert np.allclose(ours, theirs, rtol=1e-12, atol=1e-13 * np.abs(image).max())


def test_on_a_photo_the_ridge_filters_see_the_same():
    """The demo photo's grey image, as the ridge filters see it (float64 in 0..1): every
    derivative the age lines and the glasses take, within 1e-13 of SciPy's; the
    kernel is SciPy's to the bit."""
    photo, _ = load_photo(DEMO)
    grey = photo.mean(axis=2) / 255
    for sigma, order in ((1.0, (2, 0)), (1.0, (1, 1)), (1.0, (0, 2)), (0.7, (1, 0)), (2.1, (0, 1))):
        ours = gauss.gaussian_filter(grey, sigma, order=order, truncate=100 if sigma <= 1 else 8)
        theirs = ndimage.gaussian_filter(grey, sigma, order=order, mode="reflect",
                                         truncate=100 if sigma <= 1 else 8)
        assert np.abs(ours - theirs).max() < 1e-13
    from scipy.ndimage._filters import _gaussian_kernel1d
    for order in (0, 1, 2):
        assert np.array_equal(gauss.kernel(1.3, order, 6), _gaussian_kernel1d(1.3, order, 6))
