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
    """Map a canonical lip frame onto a cartoon whose neutral mouth is `mouth_lip`; `gain`
    scales the deformation (above 1 a cartoon mouth speaks more boldly than the speaker)."""
    frame = MouthFrame.of(mouth_lip)
    deformation = (np.asarray(canon, dtype=np.float64) - NEUTRAL_LIP) * (frame.width * gain)
    return np.asarray(mouth_lip, dtype=np.float64) + deformation @ frame.rotation().T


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
