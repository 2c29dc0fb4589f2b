"""A point-distribution model of frontal faces: the project's form of the paper's ASM.

dlib places the 68 landmarks; this model (PCA over Procrustes-aligned training shapes, as in
Cootes & Taylor's active shape models) says whether they form a plausible frontal face and
pulls an implausible one back into the space of faces. A shape's plausibility is its
Mahalanobis distance in the model's modes plus its residual off them; a face turned to the
side, or landmarks thrown by a bad detection, score far outside the training faces.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from pictoon.protocol.face import eye_centres

from . import align
from .errors import FaceError

SCHEMA = "pictoon.shape-model"
VERSION = 1
CLAMP_SIGMA = 3.0
"""Mode coefficients beyond this many standard deviations are clamped when regularising."""
LIMIT = 4.4
"""The largest shape distance of a plausible face. Calibrated on natural frontal faces, not
the straight portraits the model was fitted on: 5,368 frames of twelve weekly-address videos
(talking, heads tilted and turned up to |yaw| 0.72) reach 3.93 (99.9 % under 3.42) and 3,744
GRID frames 2.65, while broken shapes of the 40 held-out portraits score 4.9 and up (an eye
thrown half an eye distance: 5.0-6.9, a 0.3 shear: 4.9-5.9, jaw squashed: 5.8-6.8, 0.15 iod
of landmark noise: 7.3-9.6); `bench/bench_generator.py --head` measures it again."""


class ImplausibleFaceError(FaceError):
    """Landmarks that do not form a frontal face."""


@dataclass(frozen=True)
class ShapeFit:
    """A shape seen through the model: its regularised landmarks and how odd it is."""

    points: np.ndarray  # regularised landmarks, in the input's frame
    params: np.ndarray  # mode coefficients, in standard deviations
    distance: float  # RMS of `params` plus residual, in standard deviations
    yaw: float  # -1 (turned to the image's left) .. 0 (frontal) .. 1 (right)


@dataclass
class ShapeModel:
    """A PCA model of aligned 68-point face shapes: `mean` (68, 2), orthonormal `modes` (k, 136) and
    their `sigma` (k,); it says how plausible a found face is and pulls an implausible one back
    into the space of faces."""

    mean: np.ndarray  # (68, 2) aligned frame
    modes: np.ndarray  # (k, 136) orthonormal rows
    sigma: np.ndarray  # (k,) standard deviation of each mode, aligned pixels
    residual_sigma: float  # RMS per-coordinate residual off the modes in training
    max_distance: float  # largest training `distance`, the plausibility scale

    @classmethod
    def fit(cls, shapes: np.ndarray, variance: float = 0.90) -> "ShapeModel":
        """Fit on (N, 68, 2) shapes (any frame): keep the modes holding `variance` of it."""
        shapes = np.asarray(shapes, dtype=np.float64)
        mean = align.mean_shape(shapes)
        x = np.stack([align.apply(align.similarity(s, mean), s).ravel() for s in shapes])
        x = x - mean.ravel()
        _, sv, vt = np.linalg.svd(x, full_matrices=False)
        var = sv ** 2 / max(len(x) - 1, 1)
        k = int(np.searchsorted(np.cumsum(var) / var.sum(), variance) + 1)
        k = max(1, min(k, len(x) - 1))
        modes, sigma = vt[:k], np.sqrt(var[:k])
        resid = x - (x @ modes.T) @ modes
        residual_sigma = float(np.sqrt((resid ** 2).mean()) or 1.0)
        model = cls(mean, modes, sigma, residual_sigma, 1.0)
        model.max_distance = max(model.analyse(s).distance for s in shapes)
        return model

    def analyse(self, points: np.ndarray) -> ShapeFit:
        """Project the shape `points` (68, 2, photo frame) on the model."""
        pts = np.asarray(points, dtype=np.float64).reshape(68, 2)
        m = align.similarity(pts, self.mean)
        x = align.apply(m, pts).ravel() - self.mean.ravel()
        b = self.modes @ x
        resid = x - b @ self.modes
        z = b / self.sigma
        distance = float(np.sqrt((z ** 2).mean() + (resid ** 2).mean() / self.residual_sigma ** 2))
        clamped = np.clip(z, -CLAMP_SIGMA, CLAMP_SIGMA) * self.sigma
        shape = (self.mean.ravel() + clamped @ self.modes).reshape(68, 2)
        back = np.linalg.inv(np.vstack([m, [0, 0, 1]]))[:2]
        return ShapeFit(align.apply(back, shape), z, distance, yaw(pts))

    def check(self, points: np.ndarray, max_yaw: float = 0.6, limit: float = LIMIT) -> ShapeFit:
        """`analyse` of `points` (68, 2), raising `ImplausibleFaceError` for side views (|yaw|
        beyond `max_yaw`, about 30 degrees) and non-faces (distance beyond `limit`). Roll does
        not count: the shape is aligned by a similarity first."""
        fit = self.analyse(points)
        if abs(fit.yaw) > max_yaw:
            side = "left" if fit.yaw < 0 else "right"
            raise ImplausibleFaceError(
                f"the face is turned to the {side} (a side view); a frontal photo is needed")
        if fit.distance > limit:
            raise ImplausibleFaceError(
                f"the landmarks do not form a frontal face (shape distance {fit.distance:.1f},"
                f" a natural frontal face stays under {limit:.1f}); try a clearer frontal photo")
        return fit

    # -- file ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The model as JSON (the shipped shape model file)."""
        r = lambda a: np.round(np.asarray(a), 6).tolist()  # noqa: E731
        return {"schema": SCHEMA, "version": VERSION, "mean": r(self.mean), "modes": r(self.modes),
                "sigma": r(self.sigma), "residual_sigma": self.residual_sigma,
                "max_distance": self.max_distance}

    @classmethod
    def from_dict(cls, d: dict) -> "ShapeModel":
        """The model in the JSON document `d`; a `PictoonError` for anything else."""
        if not isinstance(d, dict) or d.get("schema") != SCHEMA or d.get("version") != VERSION:
            raise ValueError(f"not a {SCHEMA} version {VERSION} document")
        modes = np.array(d["modes"], dtype=np.float64)
        sigma = np.array(d["sigma"], dtype=np.float64)
        if modes.ndim != 2 or modes.shape[1] != 136 or sigma.shape != (len(modes),):
            raise ValueError("shape model: modes must be (k, 136) with k sigmas")
        return cls(np.array(d["mean"], dtype=np.float64).reshape(68, 2), modes, sigma,
                   float(d["residual_sigma"]), float(d["max_distance"]))


def yaw(points: np.ndarray) -> float:
    """How far the head of `points` (68, 2) is turned: the nose tip's place between the cheeks, -1
    .. 1.

    In a frontal face the nose tip (30) lies midway between the jaw's sides at its height (1-3 and
    13-15); turning the head slides it towards one of them."""
    p = np.asarray(points, dtype=np.float64)
    a, b = eye_centres(p)
    axis = (b - a) / max(np.hypot(*(b - a)), 1e-9)
    left = (p[1:4] - p[30]) @ axis
    right = (p[13:16] - p[30]) @ axis
    dl, dr = -left.mean(), right.mean()
    return float((dl - dr) / max(dl + dr, 1e-9))


@lru_cache(maxsize=1)
def default_shape_model() -> ShapeModel:
    """The shipped model (fitted on the training portraits, see `docs/generator.md`)."""
    text = resources.files("pictoon.generator").joinpath("data/shape_model.json").read_text()
    return ShapeModel.from_dict(json.loads(text))
