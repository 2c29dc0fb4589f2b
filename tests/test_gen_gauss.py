"""generator/gauss.py is SciPy's Gaussian filter to the bit, so the age lines and the glasses
give the same verdicts without the command importing SciPy (0.35-0.45 s)."""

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
        dtype = (np.float32, np.float64)[i % 2]
        yield (rng.random((h, w)) * 255).astype(dtype), float(rng.uniform(0.4, 3.5)), \
            tuple(int(o) for o in rng.integers(0, 3, 2)), (4.0, 8.0, 100.0)[i % 3]


@pytest.mark.parametrize("image,sigma,order,truncate", list(_cases()))
def test_gaussian_filter_is_scipys_to_the_bit(image, sigma, order, truncate):
    """Random images (1 x 1 up: kernels far wider than the image reflect many times), both
    float types, derivative orders 0-2 per axis, the truncations the callers use."""
    ours = gauss.gaussian_filter(image, sigma, order=order, truncate=truncate)
    theirs = ndimage.gaussian_filter(image, sigma, order=order, mode="reflect", truncate=truncate)
    assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs)


def test_on_a_photo_and_an_uneven_kernel():
    """A real face photo's grey image, as the ridge filters see it; and a kernel that is
    neither symmetric nor antisymmetric (SciPy sums those tap by tap)."""
    photo, _ = load_photo(DEMO)
    grey = photo.mean(axis=2).astype(np.float32) / 255
    for order in ((2, 0), (1, 1), (0, 2), (1, 0)):
        assert np.array_equal(gauss.gaussian_filter(grey, 1.5, order=order),
                              ndimage.gaussian_filter(grey, 1.5, order=order, mode="reflect"))
    weights = np.array([0.1, 0.5, 0.2, -0.3, 0.05])
    assert np.array_equal(gauss.correlate1d(grey, weights, 1),
                          ndimage.correlate1d(grey.astype(np.float64), weights, 1, mode="reflect"))


def test_integer_images_are_refused():
    """SciPy would filter in the integer type; the callers never ask for that."""
    with pytest.raises(TypeError):
        gauss.gaussian_filter(np.zeros((4, 4), np.uint8), 1.0)
