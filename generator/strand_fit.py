"""Hair strands learnt from an artist's drawings (`train-style`, issue #12 item 4).

How densely an artist strokes hair, how long and how straight the strokes run, differs from
artist to artist; `strands.StrandParams` holds those choices. `train-style` fits them to its
raster drawings (an artist's pencil lines) by a small coordinate search: each candidate's
strands, with the hair's outline, are scored against the drawing's thinned ink inside the
hair the way `bench/bench_artist.py` scores whole cartoons (`line_score`: F within
`line_score.TOLERANCE` inter-ocular distances); the mean F over the pairs picks. The flow
(`strands.hair_field`) is computed once a pair, so a candidate costs its tracing alone.

The stroke width is measured, not searched (a centre-line score cannot see it): the artist's
line weight, the median thickness of all its strokes at their centre lines. And the search
keeps to strands that leave paper between them (`MIN_PAPER`): the nearest-pixel score keeps
rising as strands crowd (the artist's hair masses thin to a dense mesh of centre lines, see
`bench/bench_artist.py`'s stripes control), and left free it filled FS2K's hair solid black
(spacing 0.05 IOD, 128 strands of 0.057 IOD: a blonde's hair drawn as a black cap).
Vector drawings (`NAME.toon.json`) are the generator's own cartoons corrected in the editor,
so their strands are the generator's: they are not fitted, and a style trained on them alone
keeps the hand-set strands. Training photos are read at their own size (cartoonize finds
strands at most `cartoonize.HAIR_IOD` px between the eyes; the parameters are in inter-ocular
distances either way).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable, Iterable, TypeVar

import cv2
import numpy as np

from pictoon.protocol.cartoon import Part
from pictoon.protocol.face import interocular

from . import hair, hair_mask, hair_model, strands
from .line_score import TOLERANCE, artist_ink, part_lines, score, thin
from .line_template import FaceFrame

SEARCH: dict[str, tuple[float, ...]] = {
    "spacing": (0.05, 0.06, 0.08, 0.10, 0.12, 0.14, 0.17, 0.20),
    "count": (16, 24, 32, 48, 64, 96, 128),
    "min_length": (0.1, 0.2, 0.3, 0.45, 0.6),
    "max_length": (1.5, 2.0, 2.5, 3.0, 4.0, 5.0),
    "coherence": (0.1, 0.15, 0.2, 0.25, 0.3, 0.35),
}
"""The candidates per parameter (IOD, or a number of strands), round values around the
hand-set ones."""
ROUNDS = 2
MAX_PAIRS = 60
"""At most this many pairs (evenly spread, `spread`) are searched on: enough to pick from tens
of candidates, a minute or two on one core."""
WIDTH_RANGE = (0.012, 0.06)
"""A measured stroke width (IOD) is kept within this."""
MIN_PAPER = 0.5
"""The paper left between two neighbouring strands at their nearest (half the spacing less a
stroke width), in stroke widths: a candidate with less is not tried."""

T = TypeVar("T")
Progress = Callable[[Iterable, str, int], Iterable]


@dataclass
class Sample:
    """One training pair readied for the search: its hair's `field` (the flow, computed
    once), the artist's thinned lines `artist` (h, w bool), our hair outline's centre lines
    `outline` (h, w bool), the `region` (h, w bool: the hair widened by the tolerance, off the
    face) that is scored, the `tolerance` in pixels and the artist's line weight `width`
    (IOD, its strokes' median thickness; NaN without strokes)."""

    field: strands.HairField
    artist: np.ndarray
    outline: np.ndarray
    region: np.ndarray
    tolerance: float
    width: float

    def f(self, params: strands.StrandParams) -> float:
        """F of the outline and the strands `params` trace against the artist's lines."""
        lines = strands.strand_lines(self.field, params)
        ours = self.outline | part_lines([Part(strands.PART, lines)], self.artist.shape)
        return score(ours, self.artist, self.tolerance, self.region).f


def sample(photo: np.ndarray, landmarks: np.ndarray, ink: np.ndarray,
           model: hair_model.HairModel | None, params: strands.StrandParams = strands.DEFAULT
           ) -> Sample | None:
    """The pair of the RGB `photo` (H, W, 3) with face `landmarks` (68, 2) and its drawing's
    `ink` (H, W, in [0, 1]) readied for the search, its hair segmented with `model` as
    cartoonize does; None where cartoonize would draw no strands (no hair outline, a bald
    crown, hair too small)."""
    seg = hair_mask.segment(photo, landmarks, model)
    outline = hair.outline_part(seg, landmarks)
    field = None if seg.bald or outline is None else strands.photo_field(photo, seg.hair,
                                                                          landmarks, params)
    if field is None or outline is None:
        return None
    iod = interocular(landmarks)
    tol = TOLERANCE * iod
    shape = seg.hair.shape
    region = cv2.dilate(seg.hair.astype(np.uint8), strands.disc(tol)) > 0
    region &= ~strands.face_mask(FaceFrame.of(landmarks), shape, params.margin)
    solid = artist_ink(ink)
    artist = thin(solid)
    return Sample(field, artist, part_lines([outline], shape), region, tol,
                  stroke_width(solid, artist, iod))


def stroke_width(solid: np.ndarray, centre: np.ndarray, iod: float) -> float:
    """The median thickness (IOD) of the strokes `solid` (h, w bool) at their centre-line
    pixels `centre` (h, w bool): twice the distance to the paper, less the centre pixel;
    NaN without centre pixels."""
    if not centre.any():
        return float("nan")
    dist = cv2.distanceTransform(solid.astype(np.uint8), cv2.DIST_L2, 5)
    return float(np.median(2 * dist[centre] - 1)) / iod


def mean_f(samples: list[Sample], params: strands.StrandParams) -> float:
    """The mean over `samples` of each pair's F with strands by `params`."""
    return float(np.mean([s.f(params) for s in samples]))


@dataclass
class StrandFit:
    """The search's outcome: the fitted `params`, the mean F of the hand-set start
    (`f_start`) and of the fit (`f_fit`) on the `pairs` searched, and how many parameter
    sets were `evaluated`."""

    params: strands.StrandParams
    f_start: float
    f_fit: float
    pairs: int
    evaluated: int

    def summary(self) -> dict:
        """The fit for the style's `info` (JSON)."""
        return {"fitted_on_pairs": self.pairs, "evaluated": self.evaluated,
                "mean_f_hand_set": round(self.f_start, 4), "mean_f_fitted": round(self.f_fit, 4)}


def fit_strands(samples: list[Sample], start: strands.StrandParams = strands.DEFAULT,
                progress: Progress | None = None) -> StrandFit:
    """`start` with its width the median of the samples' measured ones, then `SEARCH`'s
    parameters chosen one at a time, `ROUNDS` times over, each the candidate of highest
    `mean_f` over `samples` (ties keep the current value) among those that leave
    `MIN_PAPER` between strands; `progress(items, what, total)` wraps the loop over
    candidates."""
    bar = progress or (lambda it, desc, total: it)
    widths = [s.width for s in samples if np.isfinite(s.width)]
    if widths:
        start = replace(start, width=round(float(np.clip(np.median(widths), *WIDTH_RANGE)), 4))
    tried: dict[str, float] = {}

    def f_of(p: strands.StrandParams) -> float:
        key = repr(p)
        if key not in tried:
            tried[key] = mean_f(samples, p)
        return tried[key]

    best = start
    f_start = f_of(best)
    steps = [(k, v) for _ in range(ROUNDS) for k, vs in SEARCH.items() for v in vs]
    for key, value in bar(steps, "fitting strands", len(steps)):
        change: dict[str, Any] = {key: int(value) if key == "count" else float(value)}
        candidate = replace(best, **change)
        if paper(candidate) >= MIN_PAPER and f_of(candidate) > f_of(best):
            best = candidate
    return StrandFit(best, f_start, f_of(best), len(samples), len(tried))


def paper(params: strands.StrandParams) -> float:
    """The paper between two neighbouring strands of `params` at their nearest, in stroke
    widths (strands keep `spacing` / 2 apart, centre line to centre line)."""
    return (params.spacing / 2 - params.width) / params.width


def spread(items: list[T], n: int = MAX_PAIRS) -> list[T]:
    """At most `n` of `items`, evenly spread over the list."""
    if len(items) <= n:
        return items
    return [items[round(i * len(items) / n)] for i in range(n)]
