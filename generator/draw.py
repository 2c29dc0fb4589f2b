"""Raster ink of vector parts, with the one stroke geometry the renderers use.

Training needs each drawing as an ink image in the aligned frame (the S of the paper), the
drawing procedure needs overlays on photos to be looked at; both fill the same tapered
ribbons `protocol.geometry` gives OpenGL and SVG.
"""

from __future__ import annotations

from typing import Iterable, Mapping

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part
from pictoon.protocol.geometry import line_ribbons, polygons

SHIFT = 4  # cv2 fractional bits: 1/16 pixel vertices


def _lines(parts: Mapping[str, Part] | Iterable[Line]) -> Iterable[Line]:
    if isinstance(parts, Mapping):
        for part in parts.values():
            yield from part.lines
    else:
        yield from parts


def ink(parts: Mapping[str, Part] | Iterable[Line], shape: tuple[int, int],
        width_scale: float = 1.0) -> np.ndarray:
    """Float32 image of `shape` (h, w): 1 where a drawn stroke of `parts` (parts by name, or lines)
    covers the pixel, 0 elsewhere, anti-aliased; `width_scale` thickens or thins every stroke."""
    img = np.zeros(shape, np.uint8)
    for ln in _lines(parts):
        if not ln.on or len(ln.points) < 2:
            continue
        polys = [np.round(p * (1 << SHIFT)).astype(np.int32)
                 for rib in line_ribbons(ln.points, ln.width * width_scale, ln.taper,
                                         ln.closed, ln.splits, samples=8)
                 for p in polygons(rib, disc_sides=10) if len(p) >= 3]
        for p in polys:  # one by one: their union, not their even-odd parity
            cv2.fillPoly(img, [p], 255, cv2.LINE_AA, SHIFT)
    return img.astype(np.float32) / 255.0


def overlay(rgb: np.ndarray, parts: Mapping[str, Part] | Iterable[Line],
            colour: tuple[int, int, int] = (255, 40, 0), alpha: float = 0.9,
            width_scale: float = 1.0) -> np.ndarray:
    """The photo `rgb` (H, W, 3) with the drawing `parts` laid over it in `colour` at opacity
    `alpha`, strokes `width_scale` as wide (for looking at fits)."""
    a = ink(parts, rgb.shape[:2], width_scale)[..., None] * alpha
    out = rgb.astype(np.float32) * (1 - a) + np.array(colour, np.float32) * a
    return np.clip(out, 0, 255).astype(np.uint8)
