"""Pairing a cartoon's lines with a template's: by name, then by nearest shape.

So a template made on one drawing style works on a cartoon whose lines are named differently.
Plain geometry on (n, 2) point arrays in part-normalised units; knows nothing of templates.
"""

from __future__ import annotations

import numpy as np

from pictoon.protocol.geometry import along, signed_area

MATCH_DISTANCE = 0.25  # part units: how far apart two lines may be and still match by shape
SAMPLES = 16  # points a line is resampled to for comparing shapes

Target = tuple[str, np.ndarray, bool]  # a cartoon line: name, (n, 2) normalised points, closed


def even(pts: np.ndarray, closed: bool) -> np.ndarray:
    """(SAMPLES, 2) points evenly spaced along the (n, 2) line `pts` (round the loop when `closed`),
    for comparing shapes."""
    return along(pts, np.linspace(0.0, 1.0, SAMPLES, endpoint=not closed), closed)


def compare(a: np.ndarray, b: np.ndarray, closed: bool) -> tuple[float, bool]:
    """Mean distance between two lines `a` and `b` sampled alike (`even`), and whether `b` runs the
    other way (for a `closed` loop: winds the other way)."""
    fwd = float(np.linalg.norm(a - b, axis=1).mean())
    if closed:  # a loop's way round is the sign of its area
        return fwd, bool(np.sign(signed_area(a)) != np.sign(signed_area(b)))
    back = float(np.linalg.norm(a - b[::-1], axis=1).mean())
    return min(fwd, back), back < fwd


def match(targets: list[Target], shapes: dict[str, tuple[np.ndarray, bool]]
          ) -> dict[int, tuple[str, bool]]:
    """Pair `targets` (the cartoon's lines: name, (n, 2) normalised points, closed) with template
    lines `shapes` (`PartSpec.shapes`): by name, then by nearest shape within MATCH_DISTANCE, the
    closest pairs first.

    Returns target index -> (template line name, reversed): `reversed` when the two run opposite
    ways (a style may draw a lid from the nose out)."""
    seen = {i: even(pts, closed) for i, (_, pts, closed) in enumerate(targets) if len(pts) >= 2}
    out: dict[int, tuple[str, bool]] = {}
    for i, (name, _, closed) in enumerate(targets):
        if name in shapes and i in seen:
            out[i] = (name, compare(seen[i], shapes[name][0], closed)[1])
    free = {k: v for k, v in shapes.items() if k not in {n for n, _ in out.values()}}
    pairs = []
    for i, a in seen.items():
        if i in out:
            continue
        for name, (b, cclosed) in free.items():
            if cclosed == targets[i][2]:
                pairs.append((*compare(a, b, cclosed), i, name))
    for dist, rev, i, name in sorted(pairs):
        if dist <= MATCH_DISTANCE and i not in out and name in free:
            out[i] = (name, rev)
            del free[name]
    return out
