"""A resolved drawing (`protocol.look.Drawing`) as one indexed triangle mesh for one draw call.

Each vertex: x, y (canvas units), depth, u (0..1 along its stroke), v (-1..1 across), kind
(0 fill, 1 stroke), r, g, b, a. Fills come first and deepest; each line gets its own depth,
nearer than everything painted before it, so depth test LESS paints each sample once per line.
A ribbon is a strip of quads between consecutive centre samples (their union is the stroke,
folds included, so it needs no cutting); each disc is a fan; a fill is its earcut triangles.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import mapbox_earcut
import numpy as np

from pictoon.protocol.geometry import disc_ring, signed_area
from pictoon.protocol.look import Drawing, Theme, rgb

FLOATS = 10
FORMAT = "2f 1f 2f 1f 4f"
ATTRIBUTES = ("in_pos", "in_depth", "in_uv", "in_kind", "in_color")
DISC_SIDES = 16
CLOSED_START, CLOSED_SPAN = 0.1, 0.6  # the part of the brush picture a closed stroke takes
_RING = disc_ring(DISC_SIDES)
_FAN = np.stack([np.zeros(DISC_SIDES, int), 1 + np.arange(DISC_SIDES),
                 1 + (np.arange(DISC_SIDES) + 1) % DISC_SIDES], 1).ravel()
_QUAD = np.array([0, 1, 2, 1, 3, 2])


@dataclass(frozen=True)
class Mesh:
    """Vertices (V, FLOATS) float32 and triangle indices (uint32); the first `fill_indices`
    indices are the fills (opaque), the rest the strokes."""

    vertices: np.ndarray
    indices: np.ndarray
    fill_indices: int


def mesh(drawing: Drawing, theme: Theme, tolerance: float = 0.4) -> Mesh:
    """The drawing as a mesh in painting order, coloured by `theme`.

    Fill outlines are simplified to within `tolerance` canvas units (they lie under strokes, and
    long thin fill triangles are what a software rasteriser finds costly)."""
    fills = [(colour, poly) for _, kind, poly in drawing.fills
             if (colour := drawing.colour(theme, kind))]
    layers = len(fills) + len(drawing.lines)
    verts, idx, base = [], [], 0
    for i, (colour, poly) in enumerate(fills):
        v, t = _fill(poly, _depth(i, layers), rgb(colour), tolerance)
        verts.append(v)
        idx.append(t + base)
        base += len(v)
    n_fill = sum(len(t) for t in idx)
    if drawing.lines:
        v, t = _strokes(drawing, len(fills), layers, rgb(theme.ink))
        verts.append(v)
        idx.append(t + base)
    if not verts:
        return Mesh(np.zeros((0, FLOATS), np.float32), np.zeros(0, np.uint32), 0)
    return Mesh(np.concatenate(verts), np.concatenate(idx).astype(np.uint32), n_fill)


def _depth(layer, layers: int):
    """Clip-space depth of a layer (or an array of them): the first is farthest."""
    return 0.98 - 1.96 * (np.asarray(layer) + 1) / (layers + 1)


def _fill(poly: np.ndarray, depth: float, colour: tuple[float, float, float],
          tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    simple = cv2.approxPolyDP(np.asarray(poly, np.float32), tolerance, True).reshape(-1, 2)
    poly = np.asarray(simple, np.float32)  # float32 already; OpenCV's stubs lose the dtype
    if len(poly) < 3 or abs(signed_area(poly)) < tolerance ** 2:  # e.g. a closed mouth's inside
        return np.zeros((0, FLOATS), np.float32), np.zeros(0, np.int64)
    tri = mapbox_earcut.triangulate_float32(poly, np.array([len(poly)], dtype=np.uint32))
    out = np.zeros((len(poly), FLOATS), np.float32)
    out[:, 0:2] = poly
    out[:, 2] = depth
    out[:, 6:9] = colour
    out[:, 9] = 1.0
    return out, tri.astype(np.int64)


def _strokes(drawing: Drawing, first_layer: int, layers: int,
             colour: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    st = drawing.strokes
    n = len(st.path)
    closed = st.closed
    # a closed stroke repeats its first sample at its end, where u reaches 1 (no seam)
    ext = np.insert(np.arange(n), st.start[1:][closed], st.start[:-1][closed])
    counts = np.diff(st.start) + closed
    ext_start = np.concatenate([[0], np.cumsum(counts)])
    sid = np.repeat(np.arange(st.count), counts)
    arc = st.arc[ext]
    arc[ext_start[1:][closed] - 1] = st.length[closed]
    span = np.where(closed, CLOSED_SPAN, 1.0)
    u = np.where(closed, CLOSED_START, 0.0)[sid] + arc / np.maximum(st.length[sid], 1e-9) * span[sid]
    depth = _depth(first_layer + drawing.stroke_line, layers)[sid]

    d = st.disc_index()
    d_sid = st.stroke_index()[d]
    m = len(ext)
    out = np.zeros((2 * m + len(d) * (DISC_SIDES + 1), FLOATS), np.float32)
    rib = out[:2 * m].reshape(m, 2, FLOATS)
    rib[:, 0, 0:2] = st.left[ext]
    rib[:, 1, 0:2] = st.right[ext]
    rib[:, :, 2] = depth[:, None]
    rib[:, :, 3] = u[:, None]
    rib[:, 0, 4], rib[:, 1, 4] = 1.0, -1.0
    # quads between each entry and the next one of the same stroke
    q = np.setdiff1d(np.arange(m - 1), ext_start[1:-1] - 1, assume_unique=True)
    quads = (2 * q[:, None] + _QUAD[None, :]).ravel()

    # discs: caps and the joints at folds, as fans around a centre vertex
    fan = out[2 * m:].reshape(len(d), DISC_SIDES + 1, FLOATS)
    nrm = st.left[d] - st.right[d]
    nrm /= np.maximum(np.hypot(*nrm.T), 1e-12)[:, None]
    fan[:, 0, 0:2] = st.path[d]
    fan[:, 1:, 0:2] = st.path[d][:, None, :] + st.half[d][:, None, None] * _RING[None]
    fan[:, 1:, 4] = nrm @ _RING.T  # how far across the stroke each rim point lies
    fan[:, :, 2] = _depth(first_layer + drawing.stroke_line[d_sid], layers)[:, None]
    d_u = (np.where(closed, CLOSED_START, 0.0)[d_sid]
           + st.arc[d] / np.maximum(st.length[d_sid], 1e-9) * span[d_sid])
    fan[:, :, 3] = d_u[:, None]
    fans = (2 * m + (DISC_SIDES + 1) * np.arange(len(d))[:, None] + _FAN[None, :]).ravel()

    out[:, 5] = 1.0
    out[:, 6:9] = colour
    out[:, 9] = 1.0
    return out, np.concatenate([quads, fans])
