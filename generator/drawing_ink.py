"""Ink of a raster line drawing: how much pencil or pen lies on each pixel, paper removed.

An artist's drawing is often pencil on textured paper, scanned or photographed: the paper is
not white (and not even), and its grain is faint grey everywhere. Taking `1 - grey` as ink
would let the sampler copy that grain into every expected sketch. The paper's level is read
from the drawing itself (most of a line drawing is paper), its grain's spread from the
lightest pixels, and only darkness beyond the grain counts, scaled so the drawing's darkest
strokes are ink 1. Clean drawings (black on white) come out as they were.
"""

from __future__ import annotations

import numpy as np

PAPER_TAIL = (80.0, 95.0)
"""A line drawing is mostly paper, so its lightest fifth is paper alone: the grain's spread is
read from these two percentiles as from a normal distribution's, and the paper's level is
their normal's centre."""
GRAIN_SIGMAS = 4.0
"""Darkness within this many robust spreads of the paper's grain is paper, not ink."""
DARK_PERCENTILE = 5.0
"""The darkest strokes (this percentile of the grey of the pixels darker than the paper's
grain) are full ink."""


def gray(image: np.ndarray) -> np.ndarray:
    """Float32 grey 0..255 of an RGB(A) or grey image."""
    a = np.asarray(image, np.float32)
    if a.ndim == 3:
        a = a[..., :3] @ np.array([0.299, 0.587, 0.114], np.float32)
    return a


def drawing_ink(image: np.ndarray) -> np.ndarray:
    """Float32 ink in [0, 1] of a drawing (dark lines on light paper), the image's size."""
    g = gray(image)
    lo, hi = (float(v) for v in np.percentile(g, PAPER_TAIL))
    grain = (hi - lo) / (1.645 - 0.842)  # normal quantiles of the two percentiles
    paper = hi - 1.645 * grain
    floor = max(GRAIN_SIGMAS * grain, 2.0)
    inked = g[g < paper - floor]
    dark = float(np.percentile(inked, DARK_PERCENTILE)) if inked.size else 0.0
    span = max(paper - floor - dark, 1.0)
    return np.clip((paper - floor - g) / span, 0.0, 1.0).astype(np.float32)
