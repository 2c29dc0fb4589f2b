"""Non-parametric sampling: the expected sketch T' of an aligned photo (paper, eqs. 1-3).

For each aligned position q, every training pair offers samples (S^i(q+o), N^i(q+o)) for the
offsets o of an l x l search window; the K nearest neighbourhoods to the input's N(q)
(K = 25% of the samples, 7 x 7 neighbourhoods, Euclidean distance d) vote for the drawing with
weights exp(-d), and T'(q) is their weighted mean: the probability that q lies on a line. As
in fast texture synthesis, 3 x 3 patches are the unit: q runs over patch centres and the
winners' whole 3 x 3 drawing patches are averaged.

Vectorised: for each window offset, the 7 x 7 sums of squared differences against all
training photos are one box filter over a stack; the K nearest are an `argpartition`. A
`Sampler` keeps the training stack laid out for this, once per style.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Mapping

import numpy as np

NEIGHBOURHOOD = 7
WINDOW = 3
PATCH = 3
K_FRACTION = 0.25
HIGHPASS_SIGMA = 4.0
"""Photos lose their slow shading (sigma in aligned pixels) before comparison: lighting
differs between photos, where lines fall does not depend on it."""
CONTRAST = 0.5
"""Spread of a normalised photo's values; it sets the scale of d in exp(-d). Chosen by
leave-one-out on the default style (correlation of T' with the left-out drawing where the
drawings differ: 0.637 at 0.12, 0.648 at 0.5, 0.605 at 2; the mean drawing scores 0.538)."""


@dataclass(frozen=True)
class SamplingParams:
    """The paper's parameters: 7 x 7 neighbourhoods, 3 x 3 search window and patches, K = 25%."""

    neighbourhood: int = NEIGHBOURHOOD
    window: int = WINDOW
    patch: int = PATCH
    k_fraction: float = K_FRACTION


def to_gray(rgb: np.ndarray) -> np.ndarray:
    """The sampler's gray: luma of an aligned RGB photo `rgb` (H, W, 3) as uint8 (H, W) (how styles
    store photos)."""
    a = np.asarray(rgb, dtype=np.float32)
    if a.ndim == 3:
        a = a[..., :3] @ np.array([0.299, 0.587, 0.114], np.float32)
    return np.clip(np.round(a), 0, 255).astype(np.uint8)


def normalise(gray: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """An aligned gray photo (uint8, or float in [0, 1]) → float32, high-passed and
    contrast-normalised around 0.5, so neighbourhood distances compare structure, not
    exposure; `mask` (the face) sets the contrast."""
    import cv2

    g = np.asarray(gray, dtype=np.float32)
    g = g / 255.0 if np.asarray(gray).dtype == np.uint8 else g
    hp = g - cv2.GaussianBlur(g, (0, 0), HIGHPASS_SIGMA)
    sel = hp[mask] if mask is not None else hp
    sd = float(sel.std()) or 1.0
    return (0.5 + CONTRAST * hp / sd).astype(np.float32)


class Sampler:
    """The training pairs laid out for sampling, once per style (see the module docstring).

    `photos` (N, H, W) are normalised aligned photos (`normalise`); `drawings` (N, H, W) are
    their line images, uint8 (255 = line) or float in [0, 1]. T' is computed inside `roi`
    (y0, y1, x0, x1; default the whole canvas) and is 0 outside it.

    Layout, for speed: the photos, padded by the window and neighbourhood radii, are stacked
    into one 2-D image, so each window offset is one strided view and its squared differences
    and 7 x 7 sums are three OpenCV calls over all pairs at once; every sample's 3 x 3 drawing
    patch is a row of a table, so the K winners of each position are gathered row by row.
    """

    LAYOUT = ("_stack", "_table")
    """What `layout` keeps: the photos' stack and the drawing patches' table."""

    def __init__(self, photos: np.ndarray, drawings: np.ndarray,
                 params: SamplingParams = SamplingParams(),
                 roi: tuple[int, int, int, int] | None = None,
                 layout: Mapping[str, np.ndarray] | None = None):
        photos = np.asarray(photos, dtype=np.float32)
        draw = np.asarray(drawings)
        draw = draw if draw.dtype == np.uint8 else np.round(np.clip(draw, 0, 1) * 255).astype(np.uint8)
        if photos.ndim != 3 or photos.shape != draw.shape:
            raise ValueError(f"photos {photos.shape} and drawings {draw.shape} must be N x H x W")
        self.params = params
        self.n, self.h, self.w = n, h, w = photos.shape
        p, r, m = params.patch, params.window // 2, params.neighbourhood // 2
        y0, y1, x0, x1 = roi or (0, h, 0, w)
        y0, x0 = max(0, int(y0)), max(0, int(x0))
        y1 = y0 + -(-(min(int(y1), h) - y0) // p) * p  # whole patches (may pass the canvas)
        x1 = x0 + -(-(min(int(x1), w) - x0) // p) * p
        self.roi = (y0, y1, x0, x1)
        rh, rw = y1 - y0, x1 - x0
        self.cy, self.cx = np.arange(p // 2, rh, p), np.arange(p // 2, rw, p)  # ROI coords
        self.offsets = np.array([(dy, dx) for dy in range(-r, r + 1) for dx in range(-r, r + 1)])
        self.k = max(1, int(round(params.k_fraction * n * len(self.offsets))))
        self._photos_full = photos
        self._draw_full = draw

        e = r + m
        self._block = (rh + 2 * e, rw + 2 * e)  # one training photo's block in the stack
        hb, wb = self._block
        self._view = (n * hb - 2 * r, wb - 2 * r)  # rows/cols of one offset's view
        starts = np.arange(n)[:, None] * hb + self.cy[None] + m  # centre rows in a view
        self._rows = starts.ravel()
        self._cols = self.cx + m
        if layout is not None:  # kept from before (`setup_cache`): the same arrays
            self._stack, self._table = layout["_stack"], layout["_table"]
            if self._stack.shape != (n * hb, wb) or self._table.shape != (
                    len(self.offsets) * n * len(self.cy) * len(self.cx), p * p):
                raise ValueError("the kept layout is not this training set's")
            return
        stack = self._crop(photos, e, "reflect")
        self._stack = np.ascontiguousarray(stack.reshape(-1, stack.shape[2]))

        q = r + p // 2
        dp = self._crop(draw, q, "constant")  # (n, rh + 2q, rw + 2q)
        nc = len(self.cy) * len(self.cx)
        table = np.empty((len(self.offsets), n, nc, p * p), np.uint8)
        for j, (dy, dx) in enumerate(self.offsets):
            blocks = dp[:, q + dy:q + dy + rh, q + dx:q + dx + rw]
            blocks = blocks.reshape(n, len(self.cy), p, len(self.cx), p)
            table[j] = blocks.transpose(0, 1, 3, 2, 4).reshape(n, nc, p * p)
        self._table = table.reshape(-1, p * p)

    def layout(self) -> dict[str, np.ndarray]:
        """The laid-out arrays (`LAYOUT`) to keep, so the same training set is not laid out
        again: the photos' stack (rows, cols) float32 and the patch table (samples, 9) uint8."""
        return {k: getattr(self, k) for k in self.LAYOUT}

    def _crop(self, images: np.ndarray, pad: int, mode: Literal["reflect", "constant"]
              ) -> np.ndarray:
        """The ROI of each image with `pad` pixels of context (mirrored past the canvas)."""
        y0, y1, x0, x1 = self.roi
        extra_y, extra_x = max(0, y1 - self.h), max(0, x1 - self.w)
        padded = np.pad(images, ((0, 0), (pad, pad + extra_y), (pad, pad + extra_x)), mode=mode)
        return padded[:, y0:y1 + 2 * pad, x0:x1 + 2 * pad]

    def without(self, i: int) -> "Sampler":
        """The same training set less pair `i` (leave-one-out calibration)."""
        keep = np.arange(self.n) != i
        return Sampler(self._photos_full[keep], self._draw_full[keep], self.params, self.roi)

    def expected_sketch(self, photo: np.ndarray) -> np.ndarray:
        """T' of one normalised aligned photo (H, W): float32 in [0, 1]."""
        import cv2

        photo = np.asarray(photo, dtype=np.float32)
        if photo.shape != (self.h, self.w):
            raise ValueError(f"photo is {photo.shape}, the training set {(self.h, self.w)}")
        n, p = self.n, self.params.patch
        r, m = self.params.window // 2, self.params.neighbourhood // 2
        hb, _ = self._block
        vh, vw = self._view
        # the query repeated at the stack's period, to subtract from a whole view at once
        query = self._crop(photo[None], m, "reflect")[0]
        tiled = np.zeros((n * hb, vw), np.float32)
        tiled.reshape(n, hb, vw)[:, :hb - 2 * r] = query
        tiled = tiled[:vh]
        diff = np.empty((vh, vw), np.float32)
        sums = np.empty((vh, vw), np.float32)
        box = (self.params.neighbourhood,) * 2
        dist2 = np.empty((len(self.offsets), n * len(self.cy), len(self.cx)), np.float32)
        for j, (dy, dx) in enumerate(self.offsets):
            view = self._stack[r + dy:r + dy + vh, r + dx:r + dx + vw]
            cv2.subtract(view, tiled, dst=diff)
            cv2.multiply(diff, diff, dst=diff)
            # rows near a block's edge mix with the next block, but only in the margins cut away
            cv2.boxFilter(diff, -1, box, dst=sums, normalize=False, borderType=cv2.BORDER_REPLICATE)
            dist2[j] = sums[self._rows][:, self._cols]
        # (centres, samples); sample s = offset * n + pair
        dist2 = dist2.reshape(len(self.offsets) * n, -1).T.copy()
        nearest = np.argpartition(dist2, self.k - 1, axis=1)[:, :self.k]  # Omega(q)
        d = np.sqrt(np.maximum(np.take_along_axis(dist2, nearest, axis=1), 0.0))
        wts = np.exp(-(d - d.min(axis=1, keepdims=True)))  # exp(-d) / Z_q; the shift cancels
        wts /= wts.sum(axis=1, keepdims=True)
        nc = dist2.shape[0]
        rows = nearest * nc + np.arange(nc, dtype=nearest.dtype)[:, None]
        patches = self._table[rows]  # (centres, k, p*p) uint8
        t = np.einsum("ck,ckp->cp", wts, patches, dtype=np.float32) / 255.0
        y0, y1, x0, x1 = self.roi
        t = t.reshape(len(self.cy), len(self.cx), p, p).transpose(0, 2, 1, 3)
        t = t.reshape(y1 - y0, x1 - x0)
        out = np.zeros((self.h, self.w), np.float32)
        out[y0:y1, x0:x1] = t[:self.h - y0, :self.w - x0]
        return np.clip(out, 0.0, 1.0)


def expected_sketch(photo: np.ndarray, photos: np.ndarray, drawings: np.ndarray,
                    params: SamplingParams = SamplingParams(),
                    roi: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """T' (H, W) for one normalised aligned `photo` from N training pairs (`photos`, `drawings`: (N,
    H, W)), sampled with `params` within `roi` (a one-off `Sampler`)."""
    return Sampler(photos, drawings, params, roi).expected_sketch(photo)
