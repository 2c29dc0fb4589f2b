"""Mask helpers the hair, beards, strands and the head-wear share: a polygon's mask, the face's
skin sample, a colour model of a pixel sample, a mask's holes and outline, and an outline
simplified so small spurs go and large corners stay.

Lengths are in units of the face's inter-ocular distance (`iod`) where a function takes one.
At the end, the face crop the age lines and the glasses share (`face_crop`).
"""

from __future__ import annotations

from dataclasses import dataclass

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
    return cheek_sample(frame, shape) | forehead_sample(frame, shape)


def cheek_sample(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """(h, w) = `shape` bool: the cheeks between the eyes, the nose and the mouth's corners (from
    the landmarks of `frame`): skin that a fringe never covers."""
    mask = np.zeros(shape, bool)
    for idx in ([1, 41, 31, 48, 4], [15, 46, 35, 54, 12]):
        mask |= poly_mask(shape, frame.lm[idx])
    return mask


def forehead_sample(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """(h, w) = `shape` bool: the middle of the forehead 0.12-0.3 iods above the brows: skin,
    unless a fringe hangs over it."""
    brow = frame.lm[[19, 24]]
    return poly_mask(shape, np.vstack([brow - 0.12 * frame.iod * frame.ey,
                                       (brow - 0.3 * frame.iod * frame.ey)[::-1]]))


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


def flag_runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs of True runs of a cyclic flag array (n,) bool, end exclusive (may
    exceed n for a run wrapping round); with a False put first, a plain array's runs, in order
    (each index one more)."""
    n = len(flags)
    if flags.all():
        return [(0, n)]
    start = int(np.argmin(flags))  # a False: runs do not wrap past it
    rolled = np.roll(flags, -start)
    out, i = [], 0
    while i < n:
        if rolled[i]:
            j = i
            while j < n and rolled[j]:
                j += 1
            out.append((start + i, start + j))
            i = j
        else:
            i += 1
    return out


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


@dataclass(frozen=True)
class FaceCrop:
    """A box of a photo about the face, resampled to a fixed inter-ocular distance so that a
    filter of a fixed pixel scale fits every face (the age lines', the glasses'): `grey` (h, w)
    float64 in [0, 1], `frame` the landmarks' face frame in its pixels, `box` (x0, y0, x1, y1)
    the photo pixels it covers."""

    grey: np.ndarray
    frame: FaceFrame
    box: tuple[int, int, int, int]

    @property
    def scale(self) -> np.ndarray:
        """Crop pixels per photo pixel (2,), across and down."""
        x0, y0, x1, y1 = self.box
        h, w = self.grey.shape
        return np.array([w / (x1 - x0), h / (y1 - y0)])

    def to_photo(self, pts: np.ndarray) -> np.ndarray:
        """Crop pixel points `pts` (..., 2) in the photo's pixels."""
        return (pts + 0.5) / self.scale - 0.5 + np.array(self.box[:2], float)

    def cut(self, mask: np.ndarray) -> np.ndarray:
        """A photo-sized mask (h, w) cut to the box and resampled to the crop (nearest),
        uint8 (h', w')."""
        x0, y0, x1, y1 = self.box
        h, w = self.grey.shape
        return cv2.resize(mask[y0:y1, x0:x1].astype(np.uint8), (w, h),
                          interpolation=cv2.INTER_NEAREST)


def face_crop(photo: np.ndarray, landmarks: np.ndarray, side: float, above: float,
              work_iod: float) -> FaceCrop:
    """The RGB `photo` (h, w, 3) about the face of `landmarks` (68, 2) at `work_iod` pixels
    between the eyes, grey: the landmarks' width and `side` IOD either side, from `above` IOD
    over the brows' top to a fifth of one under the nose's tip; the box kept in the photo."""
    frame = FaceFrame.of(landmarks)
    lm, iod = frame.lm, frame.iod
    lo = np.array([lm[:, 0].min() - side * iod, lm[17:27, 1].min() - above * iod])
    hi = np.array([lm[:, 0].max() + side * iod, lm[33, 1] + 0.2 * iod])
    x0, y0 = np.maximum(np.floor(lo), 0).astype(int)
    x1, y1 = np.minimum(np.ceil(hi), photo.shape[1::-1]).astype(int)
    k = work_iod / iod
    size = (max(2, round((x1 - x0) * k)), max(2, round((y1 - y0) * k)))
    grey = cv2.cvtColor(cv2.resize(np.ascontiguousarray(photo[y0:y1, x0:x1]), size,
                                   interpolation=cv2.INTER_AREA), cv2.COLOR_RGB2GRAY)
    scale = np.array([size[0] / (x1 - x0), size[1] / (y1 - y0)])
    local = FaceFrame.of((lm - [x0, y0] + 0.5) * scale - 0.5)
    return FaceCrop(grey.astype(np.float64) / 255, local, (int(x0), int(y0), int(x1), int(y1)))
