"""SciPy's Gaussian filter and its derivatives, by OpenCV, without importing SciPy.

`pictoon cartoonize` needs Gaussian derivatives of small face crops (the age lines' and the
glasses' ridge filters). Importing `scipy.ndimage` costs a command 0.35-0.45 s (it pulls in
SciPy's array-API layer, `scipy.special`, `numpy.testing` and `numpy.f2py`), longer than the
filtering itself. The kernel is SciPy's (`_gaussian_kernel1d`, operation for operation); the
filtering is OpenCV's separable correlation (`sepFilter2D`, edges reflected as SciPy's
"reflect" mode), which the command has imported anyway. In float64 the results agree with
`scipy.ndimage.gaussian_filter(..., mode="reflect")` to about 1e-15 (the sums' order differs);
`tests/test_gen_gauss.py` holds them to it.
"""

from __future__ import annotations

import cv2
import numpy as np


def kernel(sigma: float, order: int, radius: int) -> np.ndarray:
    """The 1-D Gaussian (or its `order`-th derivative) of `sigma`, taps -radius..radius,
    (2 radius + 1,) float64: SciPy's `_gaussian_kernel1d`, operation for operation."""
    if order < 0:
        raise ValueError("order must be non-negative")
    powers = np.arange(order + 1)
    sigma2 = sigma * sigma
    x = np.arange(-radius, radius + 1)
    phi = np.exp(-0.5 / sigma2 * x ** 2)
    phi = phi / phi.sum()
    if order == 0:
        return phi
    q = np.zeros(order + 1)
    q[0] = 1
    step = np.diag(powers[1:], 1) + np.diag(np.ones(order) / -sigma2, -1)  # q' + q p'
    for _ in range(order):
        q = step.dot(q)
    return (x[:, None] ** powers).dot(q) * phi


def gaussian_filter(image: np.ndarray, sigma: float, order: int | tuple[int, int] = 0,
                    truncate: float = 4.0) -> np.ndarray:
    """`scipy.ndimage.gaussian_filter(image, sigma, order, mode="reflect", truncate=...)` of
    the grey `image` (h, w), float64 (h, w): the Gaussian of `sigma` pixels along both axes, or
    its derivative of `order` (rows, columns), cut `truncate` sigmas from the centre."""
    rows, cols = (order, order) if isinstance(order, int) else order
    radius = int(truncate * float(sigma) + 0.5)
    # SciPy convolves with the kernel (correlates with it reversed); sepFilter2D correlates
    kx, ky = (kernel(sigma, o, radius)[::-1].copy() for o in (cols, rows))
    return cv2.sepFilter2D(np.asarray(image, np.float64), cv2.CV_64F, kx, ky,
                           borderType=cv2.BORDER_REFLECT)
