"""The canonical mouth frame: how lip shapes travel between the lip model and any cartoon.

Twenty lip control points in iBUG order 48-67 (12 outer, 8 inner), centred on the midpoint of
the mouth corners, rotated so the corners are level, in units of the *neutral* mouth width.
A cartoon's mouth follows a lip frame as its own neutral lip plus the frame's deformation from
`NEUTRAL_LIP`, scaled and turned to the cartoon's mouth.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources

import numpy as np

from .cartoon import TEETH  # noqa: F401  (the teeth line's name, `teeth_shape`'s)
from .geometry import catmull_roms

LEFT_CORNER, RIGHT_CORNER = 0, 6  # landmarks 48 and 54
INNER_UPPER = (13, 14, 15)  # landmarks 61-63
INNER_LOWER = (19, 18, 17)  # landmarks 67-65, facing INNER_UPPER pairwise
OUTER_UPPER = (0, 1, 2, 3, 4, 5, 6)  # 48-54
OUTER_LOWER = (6, 7, 8, 9, 10, 11, 0)  # 54-59, 48
INNER_UPPER_LINE = (12, 13, 14, 15, 16)  # 60-64
INNER_LOWER_LINE = (16, 17, 18, 19, 12)  # 64-67, 60


def _load_mean_face() -> np.ndarray:
    text = resources.files("pictoon.protocol").joinpath("data/mean_face_68.json").read_text()
    return np.array(json.loads(text)["points"], dtype=np.float64)


MEAN_FACE = _load_mean_face()
"""Mean iBUG-68 face: centred, eyes level, unit inter-ocular distance (see its JSON's note)."""


@dataclass(frozen=True)
class MouthFrame:
    """Where a mouth sits: corner midpoint, corner distance and the corners' angle."""

    centre: np.ndarray
    width: float
    angle: float

    @classmethod
    def of(cls, lip: np.ndarray) -> "MouthFrame":
        """The frame of a mouth's 20 lip points `lip` (20, 2): the corners' midpoint, their distance
        and angle."""
        lip = np.asarray(lip, dtype=np.float64)
        a, b = lip[LEFT_CORNER], lip[RIGHT_CORNER]
        v = b - a
        return cls((a + b) / 2, max(float(np.hypot(*v)), 1e-9), float(np.arctan2(v[1], v[0])))

    def rotation(self) -> np.ndarray:
        """The (2, 2) rotation by the frame's angle."""
        c, s = np.cos(self.angle), np.sin(self.angle)
        return np.array([[c, -s], [s, c]])

    def to_canonical(self, lip: np.ndarray) -> np.ndarray:
        """The points `lip` (n, 2) in this frame's canonical units (centred, level, in mouth
        widths)."""
        return (np.asarray(lip, dtype=np.float64) - self.centre) @ self.rotation() / self.width

    def from_canonical(self, canon: np.ndarray) -> np.ndarray:
        """Canonical points `canon` (n, 2) back in the cartoon's pixels (the inverse of
        `to_canonical`)."""
        return np.asarray(canon, dtype=np.float64) * self.width @ self.rotation().T + self.centre


def to_canonical(lip: np.ndarray, neutral: np.ndarray | None = None) -> np.ndarray:
    """Lip points (any frame) → canonical; `neutral` (same speaker, mouth at rest) sets the
    centre, angle and unit width, else the lip's own corners do."""
    return MouthFrame.of(lip if neutral is None else neutral).to_canonical(lip)


def _closed(canon: np.ndarray) -> np.ndarray:
    """The same mouth with its inner lips met halfway (portraits often show teeth)."""
    out = canon.copy()
    up, lo = list(INNER_UPPER), list(INNER_LOWER)
    mid = (canon[up] + canon[lo]) / 2
    out[up], out[lo] = mid, mid
    return out


NEUTRAL_LIP = _closed(to_canonical(MEAN_FACE[48:68]))
"""The canonical closed, relaxed mouth every lip frame's deformation is measured from."""


def onto_mouth(canon: np.ndarray, mouth_lip: np.ndarray, gain: float = 1.0) -> np.ndarray:
    """Map a canonical lip frame `canon` (20, 2) onto a cartoon whose neutral mouth is
    `mouth_lip` (20, 2); `gain` scales the deformation (above 1 a cartoon mouth speaks more
    boldly than the speaker)."""
    return MouthMap.of(mouth_lip, gain).onto(canon)


@dataclass(frozen=True)
class MouthMap:
    """What `onto_mouth` needs of a cartoon's neutral mouth, worked out once: its points
    `rest` (20, 2), the deformation's `scale` (the mouth's width times the gain) and its
    transposed rotation `turn` (2, 2). A renderer keeps one for a whole talk (every lip frame
    maps onto the same rest mouth)."""

    rest: np.ndarray
    scale: float
    turn: np.ndarray

    @classmethod
    def of(cls, mouth_lip: np.ndarray, gain: float = 1.0) -> "MouthMap":
        """The map onto the neutral mouth `mouth_lip` (20, 2) with deformation gain `gain`."""
        rest = np.asarray(mouth_lip, dtype=np.float64)
        frame = MouthFrame.of(rest)
        return cls(rest, frame.width * gain, frame.rotation().T)

    def onto(self, canon: np.ndarray) -> np.ndarray:
        """The canonical lip frame `canon` (20, 2) on this mouth: (20, 2) points."""
        deformation = (np.asarray(canon, dtype=np.float64) - NEUTRAL_LIP) * self.scale
        return self.rest + deformation @ self.turn


def lip_scalars(canon: np.ndarray) -> dict[str, float]:
    """The named scalars every client wants, from a canonical lip.

    open: mean gap between the inner lips (neutral mouth widths); width: corner distance
    (1 = neutral); round: how far the corners have drawn in, 0 (spread or neutral) to 1.
    """
    canon = np.asarray(canon, dtype=np.float64)
    gap = canon[list(INNER_LOWER), 1] - canon[list(INNER_UPPER), 1]
    width = float(np.hypot(*(canon[RIGHT_CORNER] - canon[LEFT_CORNER])))
    return {
        "open": float(max(gap.mean(), 0.0)),
        "width": width,
        "round": float(np.clip((1.0 - width) / 0.3, 0.0, 1.0)),
    }


# -- the mouth at rest and the teeth ----------------------------------------------------------
UPPER_LIP = (1, 2, 3, 4, 5, 13, 14, 15)
"""The upper lip's points between the corners (landmarks 49-53 and 61-63)."""
LOWER_LIP = (7, 8, 9, 10, 11, 17, 18, 19)
"""The lower lip's points between the corners (landmarks 55-59 and 65-67)."""
PHOTO_MOUTH = "photo_mouth"
"""`meta.photo_mouth`: how far the photo's own mouth was open, `{"gaps": [g, g, g], "teeth":
bool}`, the gaps between facing inner lip points (61/67, 62/66, 63/65) in mouth widths. The
cartoon draws the photo's mouth as it is; `rest_lip` takes that opening out again, so lip
sync speaks from a closed mouth (and an expression's own opening stays)."""


def mouth_width(lip: np.ndarray) -> float:
    """The distance (> 0) between the mouth corners of the 20 lip points `lip` (20, 2)."""
    return max(float(np.hypot(*(lip[RIGHT_CORNER] - lip[LEFT_CORNER]))), 1e-9)


def _down(lip: np.ndarray) -> np.ndarray:
    """The unit vector across the mouth from its upper lip to its lower, for lip points (20, 2)."""
    across = lip[RIGHT_CORNER] - lip[LEFT_CORNER]
    return np.array([-across[1], across[0]]) / mouth_width(lip)


def inner_gaps(lip: np.ndarray) -> np.ndarray:
    """The gaps (3,) between the facing inner lip points of the 20 lip points `lip` (20, 2), along
    the mouth's down axis, in mouth widths (negative where the lips cross)."""
    lip = np.asarray(lip, dtype=np.float64).reshape(20, 2)
    width = mouth_width(lip)
    return (lip[list(INNER_LOWER)] - lip[list(INNER_UPPER)]) @ _down(lip) / width


def closed_lip(lip: np.ndarray, gaps: np.ndarray | None = None) -> np.ndarray:
    """The 20 lip points `lip` (20, 2) with the opening `gaps` (3, mouth widths; default: all of
    its own) taken out: each lip moved towards the other by half the mean gap, the corners kept,
    so each lip keeps its own thickness and the mouth stays where it is; then each facing pair
    of inner points closes by its own gap. An opening beyond `gaps` (an expression's) stays."""
    lip = np.asarray(lip, dtype=np.float64).reshape(20, 2).copy()
    now = inner_gaps(lip)
    take = np.clip(now if gaps is None else np.asarray(gaps, dtype=np.float64), 0.0, None)
    width = mouth_width(lip)
    down = _down(lip)
    shift = 0.5 * width * min(float(take.mean()), max(float(now.mean()), 0.0))
    lip[list(UPPER_LIP)] += shift * down
    lip[list(LOWER_LIP)] -= shift * down
    up, lo = list(INNER_UPPER), list(INNER_LOWER)
    middle = (lip[up] + lip[lo]) / 2  # each facing pair round its midpoint, `target` apart
    half = 0.5 * np.maximum(now - take, 0.0)[:, None] * width * down
    lip[up], lip[lo] = middle - half, middle + half
    return lip


def rest_lip(lip: np.ndarray, meta: dict) -> np.ndarray:
    """The mouth lip sync rests on, for a cartoon mouth drawn with lip points `lip` (20, 2) and
    the cartoon's `meta`: the photo's opening (`meta.photo_mouth`) closed, else `lip` itself."""
    entry = meta.get(PHOTO_MOUTH)
    gaps = entry.get("gaps") if isinstance(entry, dict) else None
    try:
        g = np.asarray(gaps, dtype=np.float64).reshape(3)
    except (TypeError, ValueError):
        return np.asarray(lip, dtype=np.float64)
    return closed_lip(lip, g) if np.isfinite(g).all() else np.asarray(lip, dtype=np.float64)


INNER_UPPER_CHAIN = (LEFT_CORNER, *INNER_UPPER_LINE, RIGHT_CORNER)
INNER_LOWER_CHAIN = (RIGHT_CORNER, *INNER_LOWER_LINE, LEFT_CORNER)


def _across(frame: MouthFrame, curves: list[np.ndarray], xs: np.ndarray) -> list[np.ndarray]:
    """The canonical heights, at canonical positions `xs` (k,), of each curve through points
    (n, 2, canvas) of `curves` read across the mouth (left to right), as the mouth's strokes
    draw them: all sampled at once, one (k,) array a curve."""
    out = []
    for path in catmull_roms(curves, samples=8):
        c = frame.to_canonical(path)
        order = np.argsort(c[:, 0], kind="stable")
        out.append(np.interp(xs, c[order, 0], c[order, 1]))
    return out


def teeth_shape(lip: np.ndarray, edge: np.ndarray, margin: float = 0.01, samples: int = 32
                ) -> tuple[np.ndarray, list[np.ndarray]]:
    """Where teeth whose lower edge runs through `edge` (n, 2) show in the mouth `lip` (20, 2):
    the fill polygon (m, 2), the opening from the upper inner lip down to the edge or the lower
    lip, whichever is higher (empty when the mouth is shut), and the edge's pieces (k, 2 each)
    that lie inside the opening by `margin` (mouth widths). All canvas points."""
    lip = np.asarray(lip, dtype=np.float64).reshape(20, 2)
    frame = MouthFrame.of(lip)
    ce = frame.to_canonical(np.asarray(edge, dtype=np.float64).reshape(-1, 2))
    lo, hi = max(float(ce[:, 0].min()), -0.5), min(float(ce[:, 0].max()), 0.5)
    if hi - lo < 1e-6:
        return np.zeros((0, 2)), []
    xs = np.linspace(lo, hi, samples)
    top, low, bottom = _across(frame, [lip[list(INNER_UPPER_CHAIN)], lip[list(INNER_LOWER_CHAIN)],
                                       np.asarray(edge, dtype=np.float64).reshape(-1, 2)], xs)
    low = np.maximum(low, top)
    bottom = np.clip(bottom, top, low)
    if float((bottom - top).max()) < 1e-4:
        return np.zeros((0, 2)), []
    poly = frame.from_canonical(np.vstack([np.stack([xs, top], 1),
                                           np.stack([xs, bottom], 1)[::-1]]))
    inside = (bottom - top > margin) & (low - bottom > margin)
    pieces, run = [], []
    for i in range(samples + 1):
        if i < samples and inside[i]:
            run.append(i)
        elif len(run) >= 2:
            pieces.append(frame.from_canonical(np.stack([xs[run], bottom[run]], 1)))
            run = []
        else:
            run = []
    return poly, pieces
