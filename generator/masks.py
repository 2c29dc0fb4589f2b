"""Mask helpers the hair, beards, strands and the head-wear share: a polygon's mask, the face's
skin sample, a colour model of a pixel sample, a mask's holes and outline, and an outline
simplified so small spurs go and large corners stay.

Lengths are in units of the face's inter-ocular distance (`iod`) where a function takes one.
"""

from __future__ import annotations

import cv2
import numpy as np

from pictoon.protocol.geometry import arc_lengths

from .line_template import FaceFrame

WIDTH = 0.045  # an outline's stroke width (the hair's, a hat's), inter-ocular distances
SPUR = 0.15  # outline spikes with an edge shorter than this (iods) are spurs
TOLERANCE = 0.045  # Douglas-Peucker tolerance (iods)
CORNER = np.deg2rad(55)  # turns sharper than this split the outline into strokes



def poly_mask(shape: tuple[int, int], pts: np.ndarray) -> np.ndarray:
    """(h, w) = `shape` bool: inside the polygon `pts` (n, 2), pixel coordinates x, y."""
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(pts).astype(np.int32)], 1)
    return mask.astype(bool)


def skin_sample(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """(h, w) = `shape` bool: the face's surest skin from its landmarks (`frame`), the cheeks
    and the middle of the forehead just above the brows, where no hair, beard or shadow of the
    nose lies; the hair is told from it, and the skin's colour is its median."""
    lm = frame.lm
    mask = np.zeros(shape, bool)
    for idx in ([1, 41, 31, 48, 4], [15, 46, 35, 54, 12]):
        mask |= poly_mask(shape, lm[idx])
    brow = lm[[19, 24]]
    forehead = np.vstack([brow - 0.12 * frame.iod * frame.ey, (brow - 0.3 * frame.iod * frame.ey)[::-1]])
    return mask | poly_mask(shape, forehead)


def fine_texture(grey: np.ndarray, region: np.ndarray, iod: float, grain: float) -> float:
    """RMS fine texture (grey levels) of the photo `grey` (h, w; e.g. Lab's L) inside `region`
    (h, w bool): the photo less its blur at `grain` iods (`iod` pixels each), the median of its
    square's root. Hair shows its strands at about `grain`; cloth, skin and shading are
    smoother."""
    hp = grey - cv2.GaussianBlur(grey, (0, 0), max(0.7, grain * iod))
    return float(np.sqrt(np.median(hp[region] ** 2)))


class Gauss:
    """A Gaussian colour model (CIE Lab) of a pixel `sample` (n, 3), its covariance widened by
    `floor` on each axis (a flat sample is not a point)."""

    def __init__(self, sample: np.ndarray, floor: float = 9.0):
        self.mu = sample.mean(axis=0)
        cov = np.cov(sample, rowvar=False) if len(sample) > 3 else np.eye(3)
        self.cov = cov + np.eye(3) * floor
        self.inv = np.linalg.inv(self.cov)
        self.logdet = float(np.log(np.linalg.det(self.cov)))

    def maha2(self, pix: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distances (...) of the colours `pix` (..., 3) from the model."""
        d = pix - self.mu
        return np.einsum("...i,ij,...j->...", d, self.inv, d)

    def loglik(self, pix: np.ndarray) -> np.ndarray:
        """Log-likelihoods (...) of the colours `pix` (..., 3), up to a constant shared by all
        models."""
        return -0.5 * (self.maha2(pix) + self.logdet)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """`mask` (h, w) with every hole inside its pieces filled (bool)."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    out = np.zeros(mask.shape, np.uint8)
    cv2.drawContours(out, contours, -1, 1, thickness=cv2.FILLED)
    return out.astype(bool)


def outline(mask: np.ndarray) -> np.ndarray | None:
    """The outline (n, 2, pixels) of the largest piece of `mask` (h, w); None for an empty mask."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    return max(contours, key=cv2.contourArea)[:, 0, :].astype(np.float64)


def past_border(c: np.ndarray, shape: tuple[int, int], iod: float) -> np.ndarray:
    """The outline `c` (n, 2) with its points on the border of a photo of `shape` (h, w) moved a
    stroke's width (`WIDTH` of `iod`) beyond it: hair or a hat cut by the picture's edge is not
    outlined there, yet its line still closes its fill region."""
    h, w = shape
    m = 1.5 * WIDTH * iod
    x = np.where(c[:, 0] <= 0.5, -m, np.where(c[:, 0] >= w - 1.5, w - 1 + m, c[:, 0]))
    y = np.where(c[:, 1] <= 0.5, -m, np.where(c[:, 1] >= h - 1.5, h - 1 + m, c[:, 1]))
    return np.stack([x, y], axis=1)


def douglas_peucker(pts: np.ndarray, tol: float) -> np.ndarray:
    """The open polyline `pts` (n, 2) simplified within `tol` pixels, keeping both ends (OpenCV's
    `approxPolyDP`, which also drops a kept vertex that lies within `tol` of its neighbours'
    chord)."""
    pts = np.asarray(pts, np.float64)
    if len(pts) < 3:
        return pts.copy()
    out = cv2.approxPolyDP(pts.reshape(-1, 1, 2).astype(np.float32), float(tol), False)
    return out.reshape(-1, 2).astype(np.float64)


def turn_angles(pts: np.ndarray) -> np.ndarray:
    """The turn (n,) at each interior vertex of `pts` (n, 2) (0 straight, pi a full reversal); ends
    get 0."""
    if len(pts) < 3:
        return np.zeros(len(pts))
    a, b = pts[1:-1] - pts[:-2], pts[2:] - pts[1:-1]
    cos = np.einsum("ij,ij->i", a, b) / np.maximum(np.hypot(*a.T) * np.hypot(*b.T), 1e-12)
    return np.concatenate([[0.0], np.arccos(np.clip(cos, -1, 1)), [0.0]])


def remove_spurs(pts: np.ndarray, spur: float, sharp: float = np.deg2rad(100)) -> np.ndarray:
    """`pts` (n, 2) without spike vertices: a turn sharper than `sharp` radians with an adjacent
    edge shorter than `spur`. A large corner (long edges both sides) stays, however sharp."""
    pts = np.asarray(pts, np.float64)
    while len(pts) > 3:
        turn = turn_angles(pts)
        edge = np.hypot(*np.diff(pts, axis=0).T)
        short = np.zeros(len(pts))
        short[1:-1] = np.minimum(edge[:-1], edge[1:])
        bad = np.flatnonzero((turn > sharp) & (short < spur))
        if not len(bad):
            break
        pts = np.delete(pts, bad[np.argmax(turn[bad])], axis=0)
    return pts


def simplify(pts: np.ndarray, iod: float) -> np.ndarray:
    """The outline `pts` (n, 2) with small spurs gone and large corners kept, tolerances in units of
    `iod`: Douglas-Peucker, then the spur rule, then Douglas-Peucker again on what the spurs
    left."""
    out = douglas_peucker(pts, TOLERANCE * iod)
    out = remove_spurs(out, SPUR * iod)
    return douglas_peucker(out, TOLERANCE * iod)


def corner_splits(pts: np.ndarray, curl: float) -> tuple[int, ...]:
    """Control-point indices of the outline `pts` (n, 2) where it turns more than `CORNER`: stroke
    ends. Of corners closer than `curl` pixels along the outline (a curl), the sharpest is kept:
    no stub strokes. (By length, not by points: the simplified outline keeps no vertex on a
    straight side, so two corners of a square are neighbours.)"""
    turn = turn_angles(pts)
    at = arc_lengths(pts)
    kept: list[int] = []
    for i in np.argsort(-turn):
        if turn[i] <= CORNER:
            break
        if all(abs(at[i] - at[k]) >= curl for k in kept):
            kept.append(int(i))
    return tuple(sorted(kept))
