"""What the pointer is over, GUI-free: the canvas's view of the cartoon, the selected part's
control points, box and handles on screen, and the stroke nearest a click.

Screen coordinates are the canvas's pixels (x right, y down); `View` maps them to the cartoon's
pixels and back. Pick radii are in screen pixels, so a small cartoon shown large is as easy to
grab as a big one.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.geometry import catmull_rom

from . import ops

PICK = 9.0  # how near (screen pixels) a click must be to a point or stroke
BOX_PAD = 8.0  # the selection box's margin round the part's points (screen pixels)
TURN_HANDLE = 26.0  # how far above the box the turn handle sits (screen pixels)
HANDLE_PICK = PICK + 2  # handles are drawn a little larger than points


@dataclass(frozen=True)
class View:
    """The cartoon drawn at `scale` screen pixels a cartoon pixel, its origin at `offset`."""

    scale: float
    offset: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def fit(cls, cartoon: Cartoon, width: float, height: float) -> View:
        """The view that shows the whole cartoon centred in a `width` × `height` canvas."""
        k = min(width / cartoon.width, height / cartoon.height)
        return cls(k, ((width - cartoon.width * k) / 2, (height - cartoon.height * k) / 2))

    def to_screen(self, pts: np.ndarray) -> np.ndarray:
        """Cartoon points `pts` (..., 2) on screen."""
        return np.asarray(pts, float) * self.scale + self.offset

    def to_cartoon(self, xy: np.ndarray) -> np.ndarray:
        """Screen points `xy` (..., 2) in the cartoon's pixels."""
        return (np.asarray(xy, float) - self.offset) / self.scale


@dataclass
class Drag:
    """A pointer drag in progress: what it changes and where it started (cartoon pixels).

    `kind` is "point" (control point `index` of `line`), "move" (the part), "scale" or
    "rotate" (the part, about `centre`)."""

    kind: str
    start: np.ndarray
    line: str = ""
    index: int = 0
    centre: np.ndarray = field(default_factory=lambda: np.zeros(2))


def control_points(part: Part, view: View) -> list[tuple[str, int, np.ndarray]]:
    """The control points of `part` as (line, index, screen xy (2,)) through `view`, each lip point
    once (the mouth's lines share them)."""
    out, seen = [], set()
    for ln in part.lines:
        for i, p in enumerate(ln.points):
            if ln.lip_indices is not None:
                if ln.lip_indices[i] in seen:
                    continue
                seen.add(ln.lip_indices[i])
            out.append((ln.name, i, view.to_screen(p)))
    return out


def part_box(part: Part, view: View) -> tuple[np.ndarray, np.ndarray] | None:
    """The box of `part` on screen through `view` (top-left (2,), bottom-right (2,)), padded by
    BOX_PAD; None for a part with no points."""
    pts = ops.part_points(part)
    if not len(pts):
        return None
    s = view.to_screen(pts)
    return s.min(axis=0) - BOX_PAD, s.max(axis=0) + BOX_PAD


def handles(box: tuple[np.ndarray, np.ndarray] | None) -> dict[str, np.ndarray]:
    """The box's handles on screen: "scale0".."scale3" its corners (clockwise from top-left),
    "rotate" the turn handle above it; none without a box."""
    if box is None:
        return {}
    (x0, y0), (x1, y1) = box
    return {"scale0": np.array([x0, y0]), "scale1": np.array([x1, y0]),
            "scale2": np.array([x1, y1]), "scale3": np.array([x0, y1]),
            "rotate": np.array([(x0 + x1) / 2, y0 - TURN_HANDLE])}


def nearest_line(xy: np.ndarray, parts: Iterable[Part], view: View
                 ) -> tuple[float, str | None, str | None]:
    """(screen distance, part, line) of the stroke of `parts` nearest screen point `xy` (2,), drawn
    through `view`; (inf, None, None) when no line has two points."""
    best: tuple[float, str | None, str | None] = (math.inf, None, None)
    for part in parts:
        for ln in part.lines:
            if len(ln.points) < 2:
                continue
            path = view.to_screen(catmull_rom(ln.points, ln.closed and len(ln.points) > 2, 6))
            d = distance_to_path(xy, path)
            if d < best[0]:
                best = (d, part.name, ln.name)
    return best


def pick_part(xy: np.ndarray, cartoon: Cartoon, view: View) -> tuple[str | None, str | None]:
    """The (part, line) of `cartoon` a click at screen `xy` (2,) selects through `view`: the stroke
    within 1.5 PICK, else the smallest part whose box holds the point (line None), else (None,
    None)."""
    d, part, line = nearest_line(xy, cartoon.parts.values(), view)
    if d <= PICK * 1.5:
        return part, line
    inside = []
    for p in cartoon.parts.values():
        pts = ops.part_points(p)
        if len(pts):
            s = view.to_screen(pts)
            lo, hi = s.min(axis=0), s.max(axis=0)
            if (lo <= xy).all() and (xy <= hi).all():
                inside.append((float(np.prod(hi - lo)), p.name))
    return (min(inside)[1], None) if inside else (None, None)


def distance_to_path(p: np.ndarray, path: np.ndarray) -> float:
    """The distance from point `p` (2,) to the polyline `path` (n, 2), n >= 2."""
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                               1e-12), 0, 1)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)))
