"""Line maps scored against an artist's: how near our lines come to where the artist's are.

The way edge benchmarks (BSDS) score line maps, shared by `bench/bench_artist.py` (cartoons
against FS2K's drawings) and `strand_fit.py` (`train-style` choosing a style's hair strands
against its drawings' ink): both maps thin (1 px), a pixel of one matched when the other has a
line pixel within a tolerance; precision, recall, F. Nearest-pixel matching through distance
transforms, not BSDS's one-to-one assignment, so a line lying along a dense mesh of hair
strokes is not penalised for the mesh's extra pixels. With `along`, a pixel matches only a line
running the same way (structure-tensor directions in `BINS` bins, one bin either side), so a
texture of lines that follow nothing does not count as lines where the artist's are.

The artist's map is a pencil drawing's ink (`drawing_ink`) hysteresis-thresholded (ink over
`INK_LOW` joined to ink over `INK_HIGH`: faint strokes that continue firm ones count, paper
grain does not), specks of `MIN_SPECK` px or fewer dropped, holes of `MAX_HOLE` px or fewer
filled (pencil texture inside a stroke), then thinned (Zhang-Suen, OpenCV's).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.look import resolve

TOLERANCE = 0.06
"""The match distance in inter-ocular distances."""
INK_LOW, INK_HIGH = 0.12, 0.3
MIN_SPECK, MAX_HOLE = 12, 16
BINS = 12
"""Line directions for matching along: 15 degree bins, one bin either side."""


@dataclass(frozen=True)
class Score:
    """Precision and recall of one line map against another (both in [0, 1])."""

    precision: float
    recall: float

    @property
    def f(self) -> float:
        """Their harmonic mean (0 when both are 0)."""
        p, r = self.precision, self.recall
        return 0.0 if p + r == 0 else 2 * p * r / (p + r)


def line_directions(lines: np.ndarray) -> np.ndarray:
    """Each pixel's line direction in [0, pi) (h, w) of the boolean map `lines` (h, w), from its
    structure tensor (sigma 1.5 px): across a line its gradient turns, along it it holds."""
    m = cv2.GaussianBlur(lines.astype(np.float32), (0, 0), 1.0)
    gx, gy = cv2.Sobel(m, cv2.CV_32F, 1, 0), cv2.Sobel(m, cv2.CV_32F, 0, 1)
    j = [cv2.GaussianBlur(a, (0, 0), 1.5) for a in (gx * gx, gx * gy, gy * gy)]
    across = 0.5 * np.arctan2(2 * j[1], j[0] - j[2])
    return np.mod(across + np.pi / 2, np.pi)


def near(lines: np.ndarray, tolerance: float) -> np.ndarray:
    """(h, w) bool: within `tolerance` pixels (Euclidean) of a pixel of `lines` (h, w bool)."""
    if not lines.any():
        return np.zeros(lines.shape, bool)
    return cv2.distanceTransform((~lines).astype(np.uint8), cv2.DIST_L2, 5) <= tolerance


def _near_along(lines: np.ndarray, tolerance: float) -> np.ndarray:
    """(BINS, h, w): near a line pixel of `lines` whose direction is within one bin of the
    bin's (bins of 180 / BINS degrees)."""
    k = (line_directions(lines) / np.pi * BINS).astype(int) % BINS
    close = np.stack([near(lines & (k == b), tolerance) for b in range(BINS)])
    return close | np.roll(close, 1, axis=0) | np.roll(close, -1, axis=0)


def _matched(a: np.ndarray, b: np.ndarray, tolerance: float, along: bool) -> int:
    """Pixels of `a` with a pixel of `b` within `tolerance` (and, `along`, of its direction)."""
    if not along:
        return int((near(b, tolerance) & a).sum())
    k = (line_directions(a) / np.pi * BINS).astype(int) % BINS
    close = _near_along(b, tolerance)
    ys, xs = np.nonzero(a)
    return int(close[k[ys, xs], ys, xs].sum())


def score(ours: np.ndarray, artist: np.ndarray, tolerance: float,
          region: np.ndarray | None = None, along: bool = False) -> Score:
    """P/R of two thin boolean line maps `ours` and `artist` (h, w): a pixel of one counts as
    matched when the other has a line pixel within `tolerance` pixels (Euclidean) -- with
    `along`, one running the same way (directions within 180 / BINS to 2 x 180 / BINS
    degrees); only pixels in `region` (h, w bool) count. An empty map has precision (or
    recall) 0."""
    if region is not None:
        ours, artist = ours & region, artist & region
    n_ours, n_art = int(ours.sum()), int(artist.sum())
    p = _matched(ours, artist, tolerance, along) / n_ours if n_ours else 0.0
    r = _matched(artist, ours, tolerance, along) / n_art if n_art else 0.0
    return Score(float(p), float(r))


def _bigger_than(mask: np.ndarray, size: int) -> np.ndarray:
    """The 4-connected components of `mask` (h, w bool) of more than `size` pixels."""
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=4)
    keep = stats[:, cv2.CC_STAT_AREA] > size
    keep[0] = False
    return keep[labels]


def artist_ink(ink: np.ndarray) -> np.ndarray:
    """The artist's strokes (h, w bool) in a drawing's ink `ink` (h, w, in [0, 1], as
    `drawing_ink` gives it): hysteresis-thresholded, specks dropped, holes filled (see the
    module docstring), before thinning."""
    n, labels = cv2.connectedComponents((ink > INK_LOW).astype(np.uint8), connectivity=4)
    firm = np.zeros(n, bool)
    firm[labels[ink > INK_HIGH]] = True
    firm[0] = False
    solid = _bigger_than(firm[labels], MIN_SPECK)
    return ~_bigger_than(~solid, MAX_HOLE)


def thin(solid: np.ndarray) -> np.ndarray:
    """The 1 px centre lines (h, w bool) of the strokes `solid` (h, w bool), Zhang-Suen."""
    return cv2.ximgproc.thinning(solid.astype(np.uint8) * 255,
                                 thinningType=cv2.ximgproc.THINNING_ZHANGSUEN) > 0


def artist_lines(ink: np.ndarray) -> np.ndarray:
    """The artist's thinned line map (h, w bool) of a drawing's ink `ink` (h, w, in [0, 1], as
    `drawing_ink` gives it; see the module docstring)."""
    return thin(artist_ink(ink))


def cartoon_lines(cartoon: Cartoon, shape: tuple[int, int]) -> np.ndarray:
    """Every drawn stroke's centre line of `cartoon` (the sampled paths the renderers draw,
    `protocol.look.resolve`), 1 px wide, as an (h, w) = `shape` bool map in its frame."""
    drawing = resolve(cartoon, "ink", spacing=0.5, fills=False)
    img = np.zeros(shape, np.uint8)
    for k in range(drawing.strokes.count):
        path = np.round(drawing.stroke_path(k) * 16).astype(np.int32)
        if len(path) >= 2:
            cv2.polylines(img, [path], bool(drawing.strokes.closed[k]), 255, 1, cv2.LINE_8, 4)
    return img > 0


def part_lines(parts: list[Part], shape: tuple[int, int]) -> np.ndarray:
    """`cartoon_lines` of a canvas (h, w) = `shape` holding only `parts` (their frame's)."""
    return cartoon_lines(Cartoon(shape[1], shape[0], {p.name: p for p in parts}), shape)
