"""The hair's shape model: the head's back contour as radii round the face, and its PCA.

It exists apart from the segmentation (`hair_mask.py`) and the outline (`hair.py`) because a
style trains and stores it (`train.py`, `style.py`) without a photo, and the face frame it
defines is shared by every step that measures in iods (ears, neck, glasses, age lines).

Contours live in the *face frame*: origin at the eye midpoint, x along the eyes, y down, unit
one inter-ocular distance; the back contour is a radius per fixed angle around `CENTRE`, fitted
to a measured one by the model (`fit_back`, the ASM step) where the person reaches past a head.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from pictoon.protocol.cartoon import Part

from .line_template import FaceFrame

ANGLES = np.deg2rad(np.linspace(-25, 205, 47))
"""Directions of the back contour's radii, image right (0) over the crown (90) to the left."""
CENTRE = np.array([0.0, 0.35])
"""The radii's origin in the face frame: a little below the eyes, near the head's middle."""
DEFAULT_RADII = (1.4, 2.3)  # untrained model: an ellipse, half-width and height


# -- frames ----------------------------------------------------------------------------------
def to_face(frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    """Photo points `pts` (..., 2) in the face `frame`: centred between the eyes, along and across
    the eye line, in inter-ocular distances."""
    d = np.asarray(pts, np.float64) - frame.mid
    return np.stack([d @ frame.ex, d @ frame.ey], axis=-1) / frame.iod


def to_photo(frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    """Face-frame points `pts` (..., 2) back in the photo's pixels (the inverse of `to_face`)."""
    p = np.asarray(pts, np.float64)
    return frame.mid + frame.iod * (p[..., :1] * frame.ex + p[..., 1:] * frame.ey)


def face_xy(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """Each pixel's place in the face frame (h, w, 2): cuts along the face's own axes, so a
    rolled head is cut as an upright one."""
    ys, xs = np.mgrid[:shape[0], :shape[1]]
    return to_face(frame, np.stack([xs, ys], axis=-1))


def radii_to_points(radii: np.ndarray) -> np.ndarray:
    """Face-frame points of a back contour given as radii along `ANGLES`."""
    return CENTRE + radii[:, None] * np.stack([np.cos(ANGLES), -np.sin(ANGLES)], axis=1)


def angles_of(pts: np.ndarray) -> np.ndarray:
    """Angles (radians) of face-frame points `pts` (n, 2) round `CENTRE`, as `ANGLES` counts them:
    from straight down on the image's right (-90°) over the crown (90°) to straight down again."""
    d = np.asarray(pts, np.float64) - CENTRE
    ang = np.arctan2(-d[..., 1], d[..., 0])
    return np.where(ang < np.deg2rad(-90), ang + 2 * np.pi, ang)


def points_to_radii(pts: np.ndarray, missing: float | None = None) -> np.ndarray:
    """Radii along `ANGLES` of the face-frame outline `pts` (n, 2), `missing` (e.g. NaN) where a ray
    passes beyond its ends (None: the end radius is kept)."""
    d = np.asarray(pts, np.float64) - CENTRE
    ang = angles_of(pts)
    r = np.hypot(d[:, 0], d[:, 1])
    order = np.argsort(ang)
    ang, r = ang[order], r[order]
    return np.interp(ANGLES, ang, r, left=missing, right=missing)


# -- the shape model -------------------------------------------------------------------------
@dataclass
class HairModel:
    """PCA of back-contour radii (face frame): mean, modes (k, n), their variances."""

    mean: np.ndarray
    modes: np.ndarray
    variances: np.ndarray
    n_train: int = 0

    @classmethod
    def untrained(cls) -> "HairModel":
        """The model before training: an ellipse of DEFAULT_RADII and no modes."""
        a, b = DEFAULT_RADII
        r = a * b / np.hypot(b * np.cos(ANGLES), a * np.sin(ANGLES))
        return cls(r, np.zeros((0, len(ANGLES))), np.zeros(0))

    def contour(self, coeffs: np.ndarray | None = None) -> np.ndarray:
        """The hair outline (face frame) for mode coefficients `coeffs` (k,); the mean outline
        without them."""
        r = self.mean if coeffs is None or not len(coeffs) else self.mean + coeffs @ self.modes
        return radii_to_points(np.maximum(r, 0.3))

    def to_dict(self) -> dict[str, Any]:
        """The model as JSON (stored in a style's header)."""
        return {"mean": self.mean.tolist(), "modes": self.modes.tolist(),
                "variances": self.variances.tolist(), "n_train": self.n_train}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "HairModel":
        """The model stored in a style's header `d`."""
        return cls(np.array(d["mean"], float), np.array(d["modes"], float).reshape(-1, len(ANGLES)),
                   np.array(d["variances"], float), int(d.get("n_train", 0)))


def fit_hair_model(landmarks_list: Sequence[np.ndarray], hair_parts: Sequence[Part | None],
                   modes: int = 4) -> HairModel:
    """PCA (`modes` modes) over the training drawings' hair outlines `hair_parts` (their outer
    `back` strokes), each in the face frame of its `landmarks_list` entry (68, 2). Drawings
    without hair do not count; too few leave the untrained ellipse. The outline alone is the
    model: colours are sampled from each photo when it is cartoonized."""
    rows = []
    for lm, part in zip(landmarks_list, hair_parts):
        if part is None:
            continue
        pts = [ln.points for ln in part.lines if ln.name.startswith("back") and ln.on]
        if not pts:
            continue
        r = points_to_radii(to_face(FaceFrame.of(lm), np.vstack(pts)), np.nan)
        if np.isfinite(r).mean() > 0.5:
            ok = np.isfinite(r)
            rows.append(np.interp(np.arange(len(r)), np.flatnonzero(ok), r[ok]))
    if len(rows) < 3:
        return HairModel.untrained()
    x = np.array(rows)
    mean = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    k = min(modes, len(s))
    return HairModel(mean, vt[:k], s[:k] ** 2 / max(len(x) - 1, 1), len(x))


def fit_back(model: "HairModel", radii: np.ndarray, iod_tol: float = 0.25) -> np.ndarray:
    """The model's back contour nearest the measured radii (the ASM step): ridge-regularised
    mode coefficients, refitted twice without the rays that disagree by more than
    `iod_tol`."""
    ok = np.isfinite(radii)
    if ok.sum() < 5:
        return model.mean.copy()
    if not len(model.modes):  # untrained: the measurement itself, gaps and outliers bridged
        r = np.where(ok, radii, model.mean)
        from scipy.ndimage import median_filter
        return median_filter(r, size=5, mode="nearest")
    b = np.zeros(len(model.modes))
    for _ in range(3):
        a = model.modes[:, ok].T
        rhs = radii[ok] - model.mean[ok]
        reg = np.diag(0.05 ** 2 / np.maximum(model.variances, 1e-6))
        b = np.linalg.solve(a.T @ a + reg, a.T @ rhs)
        lim = 2.5 * np.sqrt(model.variances)
        b = np.clip(b, -lim, lim)
        fit = model.mean + b @ model.modes
        ok = np.isfinite(radii) & (np.abs(np.nan_to_num(radii) - fit) < iod_tol)
        if ok.sum() < 5:
            break
    return model.mean + b @ model.modes
