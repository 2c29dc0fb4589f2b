"""Face-relative coordinates: the mean shape, and the piecewise-affine warp to it and back.

The paper's sampling assumes a pixel's drawing depends on *where on the face* it is, so every
photo is warped until its landmarks sit on the style's mean shape (the aligned frame, a
`SIZE x SIZE` canvas), and the lines found there are warped back. The warp is affine on each
triangle of a fixed triangulation of the mean shape's landmarks plus anchors (forehead arc,
canvas border) that follow the face's best similarity transform. The triangle and barycentric
coordinates of every aligned pixel are computed once per mean shape, so warping a photo is a
weighted sum and one `cv2.remap`.
"""

from __future__ import annotations

from dataclasses import InitVar, dataclass, field
from typing import Mapping

import numpy as np

from pictoon.protocol.face import eye_centres, interocular

SIZE = 256
"""Side of the aligned canvas, as the paper's 256 x 256 faces."""
IOD = 72.0
"""Inter-ocular distance (eye centres) in the aligned frame, pixels."""
EYE_MID = np.array([SIZE / 2, 84.0])
"""Where the midpoint of the eye centres lies in the aligned frame."""
WARP_LANDMARKS = np.arange(60)
"""Landmarks that pin the warp: all but the inner lips, whose gap (open or closed mouth) must
stay in the image for the sampler and the lip lines to see rather than be warped shut."""


def similarity(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Least-squares similarity (Umeyama, no reflection) taking `src` to `dst`, as a 2 x 3 matrix."""
    src = np.asarray(src, dtype=np.float64)
    dst = np.asarray(dst, dtype=np.float64)
    ms, md = src.mean(axis=0), dst.mean(axis=0)
    s, d = src - ms, dst - md
    cov = d.T @ s / len(src)
    u, sig, vt = np.linalg.svd(cov)
    fix = np.diag([1.0, np.sign(np.linalg.det(u @ vt)) or 1.0])
    rot = u @ fix @ vt
    scale = np.trace(np.diag(sig) @ fix) / max((s ** 2).sum() / len(src), 1e-12)
    m = np.empty((2, 3))
    m[:, :2] = scale * rot
    m[:, 2] = md - m[:, :2] @ ms
    return m


def apply(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """The 2x3 affine `m` applied to points `pts` (n, 2)."""
    return np.asarray(pts, dtype=np.float64) @ m[:, :2].T + m[:, 2]


def normalise(points: np.ndarray) -> np.ndarray:
    """The shape `points` (68, 2) moved into the aligned frame by a similarity: eyes level, `IOD`
    apart, midpoint at `EYE_MID`."""
    p = np.asarray(points, dtype=np.float64)
    a, b = eye_centres(p)
    v = b - a
    ang = np.arctan2(v[1], v[0])
    c, s = np.cos(-ang), np.sin(-ang)
    k = IOD / max(np.hypot(*v), 1e-9)
    rot = k * np.array([[c, -s], [s, c]])
    return (p - (a + b) / 2) @ rot.T + EYE_MID


def mean_shape(shapes: np.ndarray, iterations: int = 10) -> np.ndarray:
    """Generalised Procrustes mean of `shapes` (N, 68, 2), in the aligned frame, after `iterations`
    rounds of aligning every shape to the mean."""
    shapes = np.asarray(shapes, dtype=np.float64)
    mean = normalise(shapes[0])
    for _ in range(iterations):
        fitted = np.stack([apply(similarity(s, mean), s) for s in shapes])
        new = normalise(fitted.mean(axis=0))
        if np.abs(new - mean).max() < 1e-4:
            break
        mean = new
    return new


def face_box(mean: np.ndarray) -> tuple[int, int, int, int]:
    """(y0, y1, x0, x1) of the aligned canvas where a face's lines can be, round the `mean` shape
    (68, 2): brows to chin, ear to ear, with room for the template's spread."""
    m = np.asarray(mean, dtype=np.float64)
    y0 = m[17:27, 1].min() - 0.4 * IOD
    y1 = m[0:17, 1].max() + 0.25 * IOD
    x0 = m[0:17, 0].min() - 0.35 * IOD
    x1 = m[0:17, 0].max() + 0.35 * IOD
    return (max(0, int(y0)), min(SIZE, int(np.ceil(y1))), max(0, int(x0)),
            min(SIZE, int(np.ceil(x1))))


def _anchors(mean: np.ndarray) -> np.ndarray:
    """Aligned-frame anchors: a forehead arc above the brows and points round the border."""
    brows = mean[17:27]
    top = brows[:, 1].min()
    xs = np.linspace(brows[0, 0], brows[-1, 0], 5)
    centre = brows[:, 0].mean()
    half = (brows[-1, 0] - brows[0, 0]) / 2
    forehead = np.stack([xs, top - 0.45 * IOD + 0.25 * IOD * ((xs - centre) / half) ** 2], axis=1)
    e = SIZE - 1.0
    ticks = np.linspace(0.0, e, 5)
    border = np.unique(np.concatenate([
        np.stack([ticks, np.zeros(5)], 1), np.stack([ticks, np.full(5, e)], 1),
        np.stack([np.zeros(5), ticks], 1), np.stack([np.full(5, e), ticks], 1)]), axis=0)
    return np.vstack([forehead, border])


@dataclass
class Aligner:
    """The warp between photos and one mean shape (68 x 2, aligned frame)."""

    mean: np.ndarray
    vertices: np.ndarray = field(init=False, repr=False)
    triangles: np.ndarray = field(init=False, repr=False)
    tables: InitVar[Mapping[str, np.ndarray] | None] = None
    """The warp tables of this mean shape kept from before (`grid_tables`), or None: built."""

    def __post_init__(self, tables: Mapping[str, np.ndarray] | None) -> None:
        self.mean = np.asarray(self.mean, dtype=np.float64).reshape(68, 2)
        anchors = _anchors(self.mean)
        self._anchors = anchors
        self.vertices = np.vstack([self.mean[WARP_LANDMARKS], anchors])
        if tables is None:
            self.triangles = delaunay(self.vertices)
            self._grid_simplex, self._grid_bary = _grid_barycentric(self.vertices[self.triangles])
        else:
            self.triangles = np.asarray(tables["triangles"])
            self._grid_simplex, self._grid_bary = tables["grid_simplex"], tables["grid_bary"]

    def grid_tables(self) -> dict[str, np.ndarray]:
        """The warp's tables, to keep (`setup_cache`): the triangles (T, 3), and per aligned
        pixel its triangle (SIZE², ) and barycentric weights (SIZE², 3)."""
        return {"triangles": self.triangles, "grid_simplex": self._grid_simplex,
                "grid_bary": self._grid_bary}

    # -- vertices of a face ----------------------------------------------------------------
    def photo_vertices(self, landmarks: np.ndarray) -> np.ndarray:
        """The warp's vertices in a photo: its landmarks, and anchors by similarity."""
        lm = np.asarray(landmarks, dtype=np.float64).reshape(68, 2)
        m = similarity(self.mean[WARP_LANDMARKS], lm[WARP_LANDMARKS])
        return np.vstack([lm[WARP_LANDMARKS], apply(m, self._anchors)])


    # -- images ----------------------------------------------------------------------------
    def to_aligned(self, photo: np.ndarray, landmarks: np.ndarray) -> np.ndarray:
        """The photo warped so its landmarks land on the mean shape (SIZE x SIZE, same dtype)."""
        import cv2

        verts = self.photo_vertices(landmarks)
        scale = IOD / max(interocular(landmarks), 1e-9)
        if scale < 0.66:  # shrink big faces first, so the remap does not alias
            h, w = photo.shape[:2]
            photo = cv2.resize(photo, (max(1, round(w * scale)), max(1, round(h * scale))),
                               interpolation=cv2.INTER_AREA)
            verts = verts * np.array([photo.shape[1] / w, photo.shape[0] / h])
        src = np.einsum("nk,nkd->nd", self._grid_bary, verts[self.triangles[self._grid_simplex]])
        maps = src.reshape(SIZE, SIZE, 2).astype(np.float32)
        return cv2.remap(photo, maps[..., 0], maps[..., 1], cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)

    def to_photo(self, aligned: np.ndarray, landmarks: np.ndarray,
                 shape: tuple[int, int]) -> np.ndarray:
        """The image `aligned` in the aligned frame warped back onto a photo of `shape` (H, W) whose
        face has `landmarks` (68, 2); 0 outside."""
        import cv2

        verts = self.photo_vertices(landmarks).astype(np.float32)
        src_verts = self.vertices.astype(np.float32)
        out = np.zeros((*shape, *aligned.shape[2:]), dtype=aligned.dtype)
        h, w = shape
        for tri in self.triangles:
            dst = verts[tri]
            x0, y0 = np.floor(dst.min(axis=0)).astype(int)
            x1, y1 = np.ceil(dst.max(axis=0)).astype(int) + 1
            x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
            if x1 <= x0 or y1 <= y0:
                continue
            m = cv2.getAffineTransform(src_verts[tri], dst - np.array([x0, y0], np.float32))
            patch = cv2.warpAffine(aligned, m, (x1 - x0, y1 - y0), flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_REPLICATE)
            mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
            cv2.fillConvexPoly(mask, np.round(dst - [x0, y0]).astype(np.int32), 1)
            region = out[y0:y1, x0:x1]
            region[mask.astype(bool)] = patch[mask.astype(bool)]
        return out

    # -- points ----------------------------------------------------------------------------
    def points_to_photo(self, pts: np.ndarray, landmarks: np.ndarray) -> np.ndarray:
        """Aligned-frame points `pts` (n, 2) → the frame of the photo with `landmarks` (68, 2)
        (outside the canvas: the similarity alone)."""
        pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        verts = self.photo_vertices(landmarks)
        simplex, bary = locate(pts, self.vertices[self.triangles])
        out = np.einsum("nk,nkd->nd", bary, verts[self.triangles[np.maximum(simplex, 0)]])
        outside = simplex < 0
        if outside.any():
            m = similarity(self.mean[WARP_LANDMARKS], verts[:len(WARP_LANDMARKS)])
            out[outside] = apply(m, pts[outside])
        return out

    def points_to_aligned(self, pts: np.ndarray, landmarks: np.ndarray) -> np.ndarray:
        """Points `pts` (n, 2) of the photo with `landmarks` (68, 2) → aligned frame: through the
        photo triangle that holds each point (the most-inside one where folds overlap), else the
        inverse similarity."""
        pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        verts = self.photo_vertices(landmarks)
        best, bary = locate(pts, verts[self.triangles])
        ok = best >= 0
        src = self.vertices[self.triangles[np.maximum(best, 0)]]
        out = np.einsum("nk,nkd->nd", bary, src)
        if not ok.all():
            m = similarity(verts[:len(WARP_LANDMARKS)], self.mean[WARP_LANDMARKS])
            out[~ok] = apply(m, pts[~ok])
        return out


def delaunay(points: np.ndarray) -> np.ndarray:
    """Delaunay triangles (T, 3) of vertex indices of `points` (n, 2), by OpenCV's `Subdiv2D`: the
    same triangles as SciPy's Qhull on these meshes (tests/test_gen_align.py), without SciPy's
    import, which was a third of a second of every `cartoonize`."""
    import cv2

    p = np.asarray(points, dtype=np.float64)
    lo, hi = np.floor(p.min(axis=0)) - 8, np.ceil(p.max(axis=0)) + 8
    sub = cv2.Subdiv2D((int(lo[0]), int(lo[1]), int(hi[0] - lo[0]), int(hi[1] - lo[1])))
    sub.insert([(float(x), float(y)) for x, y in p])
    corners = np.asarray(sub.getTriangleList()).reshape(-1, 3, 2)  # only real vertices' triangles
    dist = np.abs(corners[:, :, None, :] - p[None, None].astype(np.float32)).sum(axis=-1)
    return dist.argmin(axis=-1).astype(np.int32)


def barycentric(pts: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (..., 3) of points (..., 2) in triangles (..., 3, 2), broadcast
    together: `pts[:, None]` against `tris[None]` gives every point in every triangle."""
    a, b, c = tris[..., 0, :], tris[..., 1, :], tris[..., 2, :]
    v0, v1, d = b - a, c - a, np.asarray(pts, dtype=np.float64) - a
    det = v0[..., 0] * v1[..., 1] - v0[..., 1] * v1[..., 0]
    det = np.where(np.abs(det) < 1e-12, 1e-12, det)
    l1 = (d[..., 0] * v1[..., 1] - d[..., 1] * v1[..., 0]) / det
    l2 = (v0[..., 0] * d[..., 1] - v0[..., 1] * d[..., 0]) / det
    return np.stack([1 - l1 - l2, l1, l2], axis=-1)


def locate(pts: np.ndarray, tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each of `pts` (N, 2), the triangle of `tris` (T, 3, 2) that holds it (the most-inside one
    where folds overlap; −1 outside all) and its barycentric coordinates there (N, 3)."""
    bary = barycentric(np.asarray(pts, dtype=np.float64)[:, None], tris[None])
    inside = bary.min(axis=-1)
    best = inside.argmax(axis=1)
    rows = np.arange(len(best))
    return np.where(inside[rows, best] > -1e-6, best, -1), bary[rows, best]


def _grid_barycentric(tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`locate` for every pixel of the aligned canvas, quickly: the triangles are rasterised
    into a map of triangle numbers, and only the pixels left in doubt along their edges are
    located against every triangle."""
    import cv2

    owner = np.full((SIZE, SIZE), -1, np.int32)
    for k, tri in enumerate(tris):
        cv2.fillConvexPoly(owner, np.round(tri * 16).astype(np.int32), k, shift=4)
    ys, xs = np.mgrid[0:SIZE, 0:SIZE]
    grid = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(np.float64)
    simplex = owner.ravel().copy()
    bary = barycentric(grid, tris[np.maximum(simplex, 0)])
    doubt = (simplex < 0) | (bary.min(axis=1) < -1e-9)
    if doubt.any():
        simplex[doubt], bary[doubt] = locate(grid[doubt], tris)
    return simplex, bary
