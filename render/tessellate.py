"""A resolved drawing (`protocol.look.Drawing`) as one triangle list for one draw call.

Each vertex: x, y (canvas units), depth, u (0..1 along its stroke), v (-1..1 across), kind
(0 fill, 1 stroke), r, g, b, a. Fills come first and deepest; each line gets its own depth,
nearer than everything painted before it, so depth test LESS paints each sample once per line.
A ribbon becomes two triangles between consecutive centre samples (its union is the stroke,
folds included, so it needs no cutting), and each disc a triangle fan.
"""

from __future__ import annotations

import cv2
import mapbox_earcut
import numpy as np

from pictoon.protocol.geometry import disc_ring, signed_area
from pictoon.protocol.look import Drawing, Theme, rgb

FLOATS = 10
FORMAT = "2f 1f 2f 1f 4f"
ATTRIBUTES = ("in_pos", "in_depth", "in_uv", "in_kind", "in_color")
DISC_SIDES = 16
CLOSED_START, CLOSED_SPAN = 0.1, 0.6


def vertices(drawing: Drawing, theme: Theme, tolerance: float = 0.4) -> tuple[np.ndarray, int]:
    """(V, FLOATS) float32 triangle-list vertices of the drawing in painting order, and how
    many of them (the first) are fills.

    Fill outlines are simplified to within `tolerance` canvas units (they lie under strokes,
    and long thin fill triangles are what a software rasteriser finds costly).
    """
    fills = [(kind, poly) for _, kind, poly in drawing.fills if kind in theme.fills]
    layers = len(fills) + len(drawing.lines)
    out = [_fill(poly, _depth(i, layers), rgb(theme.fills[kind]), tolerance)
           for i, (kind, poly) in enumerate(fills)]
    n_fill = sum(len(o) for o in out)
    if drawing.lines:
        out.append(_strokes(drawing, len(fills), layers, rgb(theme.ink)))
    out = [o for o in out if len(o)]
    return (np.concatenate(out) if out else np.zeros((0, FLOATS), np.float32)), n_fill


def _depth(layer: int, layers: int) -> float:
    """Clip-space depth of a layer: the first is farthest."""
    return 0.98 - 1.96 * (layer + 1) / (layers + 1)


def _fill(poly: np.ndarray, depth: float, colour: tuple[float, float, float],
          tolerance: float) -> np.ndarray:
    poly = cv2.approxPolyDP(np.asarray(poly, np.float32), tolerance, True).reshape(-1, 2)
    if len(poly) < 3 or abs(signed_area(poly)) < tolerance ** 2:  # e.g. a closed mouth's inside
        return np.zeros((0, FLOATS), np.float32)
    poly = poly.astype(np.float64)
    tri = mapbox_earcut.triangulate_float64(poly, np.array([len(poly)], dtype=np.uint32))
    out = np.zeros((len(tri), FLOATS), np.float32)
    out[:, 0:2] = poly[tri]
    out[:, 2] = depth
    out[:, 6:9] = colour
    out[:, 9] = 1.0
    return out


def _strokes(drawing: Drawing, first_layer: int, layers: int,
             colour: tuple[float, float, float]) -> np.ndarray:
    st = drawing.strokes
    sid = st.stroke_index()
    # u runs 0..1 along a stroke; a closed one has no start or end, so it takes the part
    # of the brush picture between them (length 1/CLOSED_SPAN, offset CLOSED_START)
    length = np.maximum(st.length[sid], 1e-9) / np.where(st.closed[sid], CLOSED_SPAN, 1.0)
    start_u = np.where(st.closed[sid], CLOSED_START, 0.0)
    depth = np.array([_depth(first_layer + i, layers) for i in range(len(drawing.lines))])
    depth = depth[drawing.stroke_line][sid]

    # ribbon quads between each sample and the next one of its stroke
    nxt = st.next_index()
    i = np.flatnonzero(nxt != np.arange(len(nxt)))
    j = nxt[i]
    u_i = start_u[i] + st.arc[i] / length[i]
    u_j = start_u[i] + (st.arc[i] + np.hypot(*(st.path[j] - st.path[i]).T)) / length[i]
    pos = np.stack([st.left[i], st.right[i], st.left[j], st.right[i], st.right[j], st.left[j]], 1)
    u = np.stack([u_i, u_i, u_j, u_i, u_j, u_j], 1)
    v = np.broadcast_to(np.array([1.0, -1.0, 1.0, -1.0, -1.0, 1.0]), u.shape)
    quads = _pack(pos, u, v, np.repeat(depth[i], 6).reshape(-1, 6))

    # discs: caps and the joints at folds, as fans
    d = st.disc_index()
    ring = disc_ring(DISC_SIDES)
    nrm = st.left[d] - st.right[d]
    nrm /= np.maximum(np.hypot(*nrm.T), 1e-12)[:, None]
    centre = st.path[d][:, None, :]
    rim = centre + st.half[d][:, None, None] * ring[None]
    rim_v = ring @ nrm.T  # (sides, discs): how far across the stroke each rim point lies
    k = np.arange(DISC_SIDES)
    k1 = (k + 1) % DISC_SIDES
    pos = np.stack([np.broadcast_to(centre, rim.shape), rim[:, k], rim[:, k1]], 2)  # (D, sides, 3, 2)
    v = np.stack([np.zeros_like(rim_v.T), rim_v.T[:, k], rim_v.T[:, k1]], 2)
    u = np.broadcast_to((start_u[d] + st.arc[d] / length[d])[:, None, None], v.shape)
    fans = _pack(pos.reshape(len(d), -1, 2), u.reshape(len(d), -1), v.reshape(len(d), -1),
                 np.broadcast_to(depth[d][:, None], (len(d), DISC_SIDES * 3)))
    out = np.concatenate([quads, fans])
    out[:, 5] = 1.0
    out[:, 6:9] = colour
    out[:, 9] = 1.0
    return out


def _pack(pos: np.ndarray, u: np.ndarray, v: np.ndarray, depth: np.ndarray) -> np.ndarray:
    out = np.zeros((pos.shape[0] * pos.shape[1], FLOATS), np.float32)
    out[:, 0:2] = pos.reshape(-1, 2)
    out[:, 2] = depth.reshape(-1)
    out[:, 3] = u.reshape(-1)
    out[:, 4] = v.reshape(-1)
    return out
