"""SciPy's Gaussian filter and its derivatives, without importing SciPy.

`pictoon cartoonize` needs Gaussian derivatives of small face crops (the age lines' and the
glasses' ridge filters). Importing `scipy.ndimage` costs a command 0.35-0.45 s (it pulls in
SciPy's array-API layer, `scipy.special`, `numpy.testing` and `numpy.f2py`), longer than the
filtering itself. This is `scipy.ndimage.gaussian_filter(..., mode="reflect")` written out in
NumPy with SciPy's own arithmetic: the same kernel (`_gaussian_kernel1d`), and each output
sample summed as `NI_Correlate1D` sums it (centre tap first, then the taps in mirrored pairs
from the outermost in, in float64), cast to the input's dtype after each axis. The results
are bit-identical to SciPy's; `tests/test_gen_gauss.py` holds them so.
"""

from __future__ import annotations

import numpy as np

_EPS = float(np.finfo(np.float64).eps)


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


def correlate1d(image: np.ndarray, weights: np.ndarray, axis: int) -> np.ndarray:
    """`image` (any shape) correlated with the odd-length `weights` (2 r + 1,) along `axis`,
    edges reflected (d c b a | a b c d), in float64: `scipy.ndimage.correlate1d`'s sums."""
    n, r = image.shape[axis], len(weights) // 2
    x = np.moveaxis(np.asarray(image, np.float64), axis, -1)
    x = np.pad(x, [(0, 0)] * (x.ndim - 1) + [(r, r)], mode="symmetric")
    w = np.asarray(weights, np.float64)
    sign = 0
    if np.all(np.abs(w[r + 1:] - w[:r][::-1]) <= _EPS):
        sign = 1
    elif np.all(np.abs(w[r + 1:] + w[:r][::-1]) <= _EPS):
        sign = -1
    if sign:  # NI_Correlate1D's pairs: the centre, then jj = -r .. -1 with its mirror
        out = x[..., r:r + n] * w[r]
        for k in range(r, 0, -1):
            left, right = x[..., r - k:r - k + n], x[..., r + k:r + k + n]
            out += (left + right if sign > 0 else left - right) * w[r - k]
    else:  # the last tap, then the others in order
        out = x[..., 2 * r:2 * r + n] * w[2 * r]
        for j in range(2 * r):
            out += x[..., j:j + n] * w[j]
    return np.moveaxis(out, -1, axis)


def gaussian_filter(image: np.ndarray, sigma: float, order: int | tuple[int, ...] = 0,
                    truncate: float = 4.0) -> np.ndarray:
    """`scipy.ndimage.gaussian_filter(image, sigma, order, mode="reflect", truncate=...)` of
    the float `image` (h, w) or any shape: per axis in turn, the Gaussian of `sigma` pixels
    (or its derivative of that axis' `order`), `truncate` sigmas wide; same dtype, same bits."""
    image = np.asarray(image)
    if image.dtype.kind != "f":
        raise TypeError("gaussian_filter takes a float image")
    orders = (order,) * image.ndim if isinstance(order, int) else tuple(order)
    out = image
    if sigma <= 1e-15:
        return image.copy()
    radius = int(truncate * float(sigma) + 0.5)
    for axis, o in enumerate(orders):
        weights = kernel(sigma, o, radius)[::-1]  # correlation, as SciPy's convolution
        out = correlate1d(out, weights, axis).astype(image.dtype)
    return out
