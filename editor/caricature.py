"""Automatic caricature: the face moved away from its style's mean face (Brennan, 1985).

Brennan's caricature generator compares a face's feature points with those of the average
face and multiplies the difference. Here the feature points are the cartoon's 68 source
landmarks and the average face is the style's mean shape (`meta.mean_face`, recorded by
`cartoonize`; older documents fall back to the default style's, which the template carries):

1. the mean shape is brought onto the landmarks by the least-squares similarity, so position,
   size and tilt are not "distinctive";
2. the landmarks' deviations from it define a smooth displacement field over the whole picture:
   a thin-plate spline through the deviations at landmarks 0–59 (the inner lips are left out:
   the cartoon's lip rests closed whatever the photo's mouth did);
3. every control point — lines, the lip, lines the style drew that no landmark names, the hair
   — and the landmarks themselves move by saliency × the field.

So at saliency s each landmark lies (1 + s) times as far from the mean face as before (s = 1
doubles the deviation), every point moves linearly in s, and neighbouring lines move alike, so
they keep their order. Refitting the similarity to the caricature gives the same mean face
(the deviations it adds are orthogonal to every similarity), so caricatures compose:
caricature(caricature(c, a), b) = caricature(c, (1 + a)(1 + b) − 1).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Part

from .ops import EditError

FEATURES = slice(0, 60)
"""The landmarks that define the field: all but the inner lips (60–67)."""


def aligned_mean(landmarks: np.ndarray, mean: np.ndarray) -> np.ndarray:
    """The mean face (68, 2) moved onto `landmarks` by the least-squares similarity (rotation,
    uniform scale, shift) of the feature landmarks."""
    src, dst = np.asarray(mean, np.float64), np.asarray(landmarks, np.float64)
    a, b = src[FEATURES], dst[FEATURES]
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    za = (a - ca) @ [1.0, 1j]
    zb = (b - cb) @ [1.0, 1j]
    k = np.vdot(za, zb) / np.vdot(za, za).real  # scale × rotation as one complex number
    z = k * ((src - ca) @ [1.0, 1j])
    return np.column_stack((z.real, z.imag)) + cb


def _kernel(d2: np.ndarray) -> np.ndarray:
    """The thin-plate spline's r² log r, from squared distances."""
    return 0.5 * d2 * np.log(np.where(d2 > 0, d2, 1.0))


@dataclass(frozen=True)
class Deviation:
    """The face's deviation from the mean face as a field: a thin-plate spline through the
    feature landmarks' deviations (exact there), affine far from them."""

    anchors: np.ndarray  # (n, 2) feature landmarks, normalised
    weights: np.ndarray  # (n, 2) spline weights
    affine: np.ndarray  # (3, 2) the field's affine part
    centre: np.ndarray
    unit: float

    @classmethod
    def of(cls, landmarks: np.ndarray, mean: np.ndarray) -> "Deviation":
        lm = np.asarray(landmarks, np.float64)
        dev = (lm - aligned_mean(lm, mean))[FEATURES]
        pts = lm[FEATURES]
        centre = pts.mean(axis=0)
        unit = float(np.linalg.norm(lm[42:48].mean(axis=0) - lm[36:42].mean(axis=0))) or 1.0
        x = (pts - centre) / unit
        n = len(x)
        system = np.zeros((n + 3, n + 3))
        system[:n, :n] = _kernel(((x[:, None] - x[None]) ** 2).sum(axis=-1))
        system[:n, n] = system[n, :n] = 1.0
        system[:n, n + 1:] = x
        system[n + 1:, :n] = x.T
        rhs = np.zeros((n + 3, 2))
        rhs[:n] = dev / unit
        sol = np.linalg.lstsq(system, rhs, rcond=None)[0]
        return cls(x, sol[:n], sol[n:], centre, unit)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The displacement (N, 2), pixels, at `points` (N, 2) that doubles the deviation."""
        p = (np.asarray(points, np.float64).reshape(-1, 2) - self.centre) / self.unit
        k = _kernel(((p[:, None] - self.anchors[None]) ** 2).sum(axis=-1))
        return (k @ self.weights + self.affine[0] + p @ self.affine[1:]) * self.unit


def caricature(cartoon: Cartoon, mean: np.ndarray, saliency: float) -> Cartoon:
    """`cartoon` with every point moved `saliency` times its deviation from `mean` further
    (a new cartoon; 0 leaves it as it is)."""
    if cartoon.landmarks is None:
        raise EditError("caricature needs the cartoon's 68 landmarks (a cartoon from a photo "
                        "has them)")
    if saliency == 0:
        return cartoon
    field = Deviation.of(cartoon.landmarks, mean)

    def move(pts: np.ndarray) -> np.ndarray:
        return pts + saliency * field(pts) if len(pts) else pts

    parts = {}
    for name, part in cartoon.parts.items():
        lines = [ln if ln.lip_indices is not None else replace(ln, points=move(ln.points))
                 for ln in part.lines]  # lip lines take their points from the moved lip
        lines = [ln.copy() for ln in lines]
        parts[name] = Part(name, lines, None if part.lip is None else move(part.lip), part.fill)
    return replace(cartoon, parts=parts, landmarks=move(cartoon.landmarks))
