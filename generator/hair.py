"""Hair: a shape model of its back contour, colour segmentation, and a simplified outline.

Hair varies too much for the example-based sketch, so it has its own algorithm (paper,
section 1): a trained shape model places the rough back contour of the hair from the face;
a band just inside it gives a hair colour sample and the face (from the landmarks) a skin
sample; pixels are classified between the two distributions (refined with GrabCut, since the
studio backdrop is a third colour); the jagged outline is simplified so small spurs go and
large corners stay, and is cut into strokes at its strong corners.

Contours live in the *face frame*: origin at the eye midpoint, x along the eyes, y down, unit
one inter-ocular distance; the back contour is a radius per fixed angle around `CENTRE`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from .template import FaceFrame

ANGLES = np.deg2rad(np.linspace(-25, 205, 47))
"""Directions of the back contour's radii, image right (0) over the crown (90) to the left."""
CENTRE = np.array([0.0, 0.35])
"""The radii's origin in the face frame: a little below the eyes, near the head's middle."""
DEFAULT_RADII = (1.28, 1.62)  # untrained model: an ellipse, half-width and height
WIDTH = 0.045  # hair stroke width, inter-ocular distances
SPUR = 0.12  # outline spikes with an edge shorter than this (iods) are spurs
TOLERANCE = 0.025  # Douglas-Peucker tolerance (iods)
CORNER = np.deg2rad(55)  # turns sharper than this split the outline into strokes


# -- frames ----------------------------------------------------------------------------------
def to_face(frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    centre = frame.lm[36:48].mean(axis=0)
    d = np.asarray(pts, np.float64) - centre
    return np.stack([d @ frame.ex, d @ frame.ey], axis=-1) / frame.iod


def to_photo(frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    centre = frame.lm[36:48].mean(axis=0)
    p = np.asarray(pts, np.float64)
    return centre + frame.iod * (p[..., :1] * frame.ex + p[..., 1:] * frame.ey)


def radii_to_points(radii: np.ndarray) -> np.ndarray:
    """Face-frame points of a back contour given as radii along `ANGLES`."""
    return CENTRE + radii[:, None] * np.stack([np.cos(ANGLES), -np.sin(ANGLES)], axis=1)


def points_to_radii(pts: np.ndarray, missing: float | None = None) -> np.ndarray:
    """Radii along `ANGLES` of a face-frame outline, `missing` (NaN) where a ray passes
    beyond its ends (None: the end radius is kept)."""
    d = np.asarray(pts, np.float64) - CENTRE
    ang = np.arctan2(-d[:, 1], d[:, 0])
    ang = np.where(ang < np.deg2rad(-90), ang + 2 * np.pi, ang)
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
        a, b = DEFAULT_RADII
        r = a * b / np.hypot(b * np.cos(ANGLES), a * np.sin(ANGLES))
        return cls(r, np.zeros((0, len(ANGLES))), np.zeros(0))

    def contour(self, coeffs: np.ndarray | None = None) -> np.ndarray:
        r = self.mean if coeffs is None or not len(coeffs) else self.mean + coeffs @ self.modes
        return radii_to_points(np.maximum(r, 0.3))

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean.tolist(), "modes": self.modes.tolist(),
                "variances": self.variances.tolist(), "n_train": self.n_train}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "HairModel":
        return cls(np.array(d["mean"], float), np.array(d["modes"], float).reshape(-1, len(ANGLES)),
                   np.array(d["variances"], float), int(d.get("n_train", 0)))


def fit_hair_model(photos_rgb: Sequence[np.ndarray] | None, landmarks_list: Sequence[np.ndarray],
                   hair_parts: Sequence[Part | None], modes: int = 4) -> HairModel:
    """PCA over the training drawings' hair outlines (their outer `back` strokes), each in its
    face frame. Drawings without hair do not count; too few leave the untrained ellipse."""
    del photos_rgb  # the outline alone is the model; colours are sampled per photo
    rows = []
    for lm, part in zip(landmarks_list, hair_parts):
        if part is None:
            continue
        pts = [ln.points for ln in part.lines if ln.name.startswith("back") and ln.on]
        if not pts:
            continue
        r = points_to_radii(to_face(FaceFrame.of(lm), np.vstack(pts)), np.nan)
        if np.isfinite(r).mean() > 0.6:
            ok = np.isfinite(r)
            rows.append(np.interp(np.arange(len(r)), np.flatnonzero(ok), r[ok]))
    if len(rows) < 3:
        return HairModel.untrained()
    x = np.array(rows)
    mean = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    k = min(modes, len(s))
    return HairModel(mean, vt[:k], s[:k] ** 2 / max(len(x) - 1, 1), len(x))


# -- segmentation ----------------------------------------------------------------------------
def _poly_mask(shape: tuple[int, int], pts: np.ndarray) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(pts).astype(np.int32)], 1)
    return mask.astype(bool)


def _skin_region(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """The face below the brows (from the landmarks): surely not hair."""
    lm = frame.lm
    brows = lm[17:27] + 0.05 * frame.iod * frame.ey
    return _poly_mask(shape, np.vstack([lm[0:17], brows[::-1]]))


def _sample_bands(frame: FaceFrame, shape: tuple[int, int], back: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Where to sample hair (a band just inside the upper back contour) and skin (the
    cheeks and the middle of the forehead just above the brows)."""
    inner = radii_to_points(points_to_radii(back) - 0.28)
    up = (ANGLES > np.deg2rad(20)) & (ANGLES < np.deg2rad(160))
    band = np.vstack([back[up], inner[up][::-1]])
    hair = _poly_mask(shape, to_photo(frame, band))
    lm = frame.lm
    cheeks = np.zeros(shape, bool)
    for idx in ([1, 41, 31, 48, 4], [15, 46, 35, 54, 12]):
        cheeks |= _poly_mask(shape, lm[idx])
    return hair, cheeks


def _gauss_loglik(pix: np.ndarray, sample: np.ndarray) -> np.ndarray:
    mu = sample.mean(axis=0)
    cov = np.cov(sample, rowvar=False) + np.eye(3) * 4.0
    d = pix - mu
    inv = np.linalg.inv(cov)
    return -0.5 * np.einsum("...i,ij,...j->...", d, inv, d) - 0.5 * np.log(np.linalg.det(cov))


def segment_hair(rgb: np.ndarray, landmarks: np.ndarray, back: np.ndarray | None = None
                 ) -> np.ndarray:
    """Boolean hair mask of the photo; `back` is the rough back contour (face frame; default
    the untrained model's)."""
    frame = FaceFrame.of(landmarks)
    back = HairModel.untrained().contour() if back is None else back
    h, w = rgb.shape[:2]
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.float64)
    hair_s, skin_s = _sample_bands(frame, (h, w), back)
    grown = to_photo(frame, radii_to_points(points_to_radii(back) + 0.3))
    region = _poly_mask((h, w), np.vstack([grown, to_photo(frame, np.array([[-1.6, 1.6],
                                                                             [1.6, 1.6]]))]))
    skin = _skin_region(frame, (h, w))
    outside = ~region
    backdrop = outside.copy()
    backdrop[int(h * 0.75):] = False  # clothes are not the backdrop
    gc = np.full((h, w), cv2.GC_PR_BGD, np.uint8)
    if hair_s.sum() >= 20 and skin_s.sum() >= 20:
        ll_hair = _gauss_loglik(lab, lab[hair_s])
        ll_other = np.maximum(_gauss_loglik(lab, lab[skin_s]),
                              _gauss_loglik(lab, lab[backdrop]) if backdrop.sum() > 50
                              else -np.inf)
        gc[ll_hair > ll_other] = cv2.GC_PR_FGD
    gc[skin] = cv2.GC_BGD
    gc[outside] = cv2.GC_BGD
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    if (gc == cv2.GC_PR_FGD).sum() > 30:
        try:
            cv2.grabCut(rgb[..., ::-1].copy(), gc, None, bgd, fgd, 4, cv2.GC_INIT_WITH_MASK)
        except cv2.error:
            pass
    mask = (gc == cv2.GC_FGD) | (gc == cv2.GC_PR_FGD)
    # the outline: hair above the jaw's middle, spurs and specks opened away, holes filled
    cut = frame.lm[[3, 13], 1].max() if frame.ey[1] > 0 else h
    mask[int(cut):] = False
    r = max(1, int(round(0.04 * frame.iod)))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, k).astype(bool)
    mask = _keep_top_component(mask, frame)
    return _fill_holes(mask)


def _keep_top_component(mask: np.ndarray, frame: FaceFrame) -> np.ndarray:
    """The largest connected piece that reaches above the brows."""
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return mask
    brow_y = frame.lm[17:27, 1].min()
    best, size = 0, 0
    for i in range(1, n):
        top = stats[i, cv2.CC_STAT_TOP]
        if top < brow_y and stats[i, cv2.CC_STAT_AREA] > size:
            best, size = i, stats[i, cv2.CC_STAT_AREA]
    return lab == best if best else np.zeros_like(mask)


def _fill_holes(mask: np.ndarray) -> np.ndarray:
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    out = np.zeros(mask.shape, np.uint8)
    cv2.drawContours(out, contours, -1, 1, thickness=cv2.FILLED)
    return out.astype(bool)


# -- outline simplification ------------------------------------------------------------------
def douglas_peucker(pts: np.ndarray, tol: float) -> np.ndarray:
    """Open-polyline Douglas-Peucker (keeps both ends)."""
    pts = np.asarray(pts, np.float64)
    if len(pts) < 3:
        return pts.copy()
    keep = np.zeros(len(pts), bool)
    keep[[0, -1]] = True
    stack = [(0, len(pts) - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        seg = pts[b] - pts[a]
        rel = pts[a + 1:b] - pts[a]
        norm = np.hypot(*seg)
        d = (np.abs(seg[0] * rel[:, 1] - seg[1] * rel[:, 0]) / norm if norm > 1e-9
             else np.hypot(rel[:, 0], rel[:, 1]))
        i = int(np.argmax(d))
        if d[i] > tol:
            keep[a + 1 + i] = True
            stack += [(a, a + 1 + i), (a + 1 + i, b)]
    return pts[keep]


def turn_angles(pts: np.ndarray) -> np.ndarray:
    """Turn at each interior vertex (0 straight, pi a full reversal); ends get 0."""
    if len(pts) < 3:
        return np.zeros(len(pts))
    a, b = pts[1:-1] - pts[:-2], pts[2:] - pts[1:-1]
    cos = np.einsum("ij,ij->i", a, b) / np.maximum(np.hypot(*a.T) * np.hypot(*b.T), 1e-12)
    return np.concatenate([[0.0], np.arccos(np.clip(cos, -1, 1)), [0.0]])


def remove_spurs(pts: np.ndarray, spur: float, sharp: float = np.deg2rad(100)) -> np.ndarray:
    """Drop spike vertices: a turn sharper than `sharp` with an adjacent edge shorter than
    `spur`. A large corner (long edges both sides) stays, however sharp."""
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
    """The outline with small spurs gone and large corners kept: Douglas-Peucker, then the
    spur rule, then Douglas-Peucker again on what the spurs left."""
    out = douglas_peucker(pts, TOLERANCE * iod)
    out = remove_spurs(out, SPUR * iod)
    return douglas_peucker(out, TOLERANCE * iod)


def corner_splits(pts: np.ndarray) -> tuple[int, ...]:
    """Control-point indices where the outline turns more than `CORNER`: stroke ends."""
    return tuple(int(i) for i in np.flatnonzero(turn_angles(pts) > CORNER))


# -- the hair part ---------------------------------------------------------------------------
def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs of True runs of a cyclic flag array, end exclusive (may
    exceed len for a run wrapping round)."""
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


def outline_part(mask: np.ndarray, landmarks: np.ndarray) -> Part | None:
    """The hair part from a hair mask: the outer silhouette (`back`, one line split into
    strokes at strong corners) and the hairline against the face (`fringe`)."""
    frame = FaceFrame.of(landmarks)
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    c = max(contours, key=cv2.contourArea)[:, 0, :].astype(np.float64)
    if cv2.contourArea(c.astype(np.float32)) < (0.3 * frame.iod) ** 2:
        return None
    h, w = mask.shape
    # label each outline pixel by what lies just outside it: skin (face), cut (the mask's
    # bottom cut or the photo border: not drawn) or backdrop (the back contour)
    normal_out = _outward_normals(c, mask)
    probe = c + normal_out * max(2.0, 0.06 * frame.iod)
    skin = _skin_region(frame, (h, w)) | _forehead(frame, (h, w))
    px = np.clip(np.round(probe).astype(int), 0, [w - 1, h - 1])
    is_skin = skin[px[:, 1], px[:, 0]]
    cut_y = frame.lm[[3, 13], 1].max()
    is_cut = ((c[:, 1] >= cut_y - 1.5) | (c[:, 0] <= 0.5) | (c[:, 0] >= w - 1.5)
              | (c[:, 1] <= 0.5))
    label = np.where(is_cut, 0, np.where(is_skin, 2, 1))
    label = _smooth_labels(label, max(3, int(0.15 * frame.iod)))
    lines = []
    for kind, name in ((1, "back"), (2, "fringe")):
        runs = sorted(_runs(label == kind), key=lambda r: r[0] - r[1])
        for k, (a, b) in enumerate(runs):
            if b - a < 0.4 * frame.iod:
                continue
            seg = c[np.arange(a, b) % len(c)]
            pts = simplify(seg, frame.iod)
            if len(pts) < 2:
                continue
            lines.append(Line(name if k == 0 else f"{name}_{k + 1}", pts,
                              width=WIDTH * frame.iod * (1.0 if kind == 1 else 0.8),
                              taper=(0.2, 0.2), splits=corner_splits(pts)))
    return Part("hair", lines, fill="hair") if lines else None


def _forehead(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    lm = frame.lm
    brows = lm[17:27]
    top = brows - 0.9 * frame.iod * frame.ey
    return _poly_mask(shape, np.vstack([brows, top[::-1]]))


def _outward_normals(c: np.ndarray, mask: np.ndarray) -> np.ndarray:
    t = np.roll(c, -2, axis=0) - np.roll(c, 2, axis=0)
    n = np.stack([t[:, 1], -t[:, 0]], axis=1)
    n /= np.maximum(np.hypot(*n.T), 1e-9)[:, None]
    h, w = mask.shape
    test = np.clip(np.round(c + 2 * n).astype(int), 0, [w - 1, h - 1])
    inside = mask[test[:, 1], test[:, 0]]
    return np.where(inside[:, None], -n, n)


def _smooth_labels(label: np.ndarray, k: int) -> np.ndarray:
    """Cyclic majority filter: a few pixels touching skin do not cut the back contour."""
    n = len(label)
    idx = (np.arange(n)[:, None] + np.arange(-k, k + 1)[None, :]) % n
    win = label[idx]
    counts = np.stack([(win == v).sum(axis=1) for v in (0, 1, 2)], axis=1)
    return np.argmax(counts, axis=1)


def segment_hair_part(rgb: np.ndarray, landmarks: np.ndarray, back: np.ndarray | None = None
                      ) -> Part | None:
    """Hair part of a photo (photo frame) from segmentation around a rough back contour."""
    return outline_part(segment_hair(rgb, landmarks, back), landmarks)


def hair_part(photo_rgb: np.ndarray, landmarks: np.ndarray, hair_model: HairModel | None
              ) -> Part | None:
    """The cartoon's hair (photo frame): the model's back contour placed from the face, then
    segmentation and outline; None for a bald head or no hair found."""
    model = hair_model or HairModel.untrained()
    return segment_hair_part(photo_rgb, landmarks, model.contour())
