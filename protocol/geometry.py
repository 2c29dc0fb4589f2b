"""Stroke geometry shared by every drawing path (OpenGL, SVG): curve, taper, ribbon.

A line's control points become a centripetal Catmull-Rom curve (no cusps or self-loops between
control points), which is cut into strokes at the line's split points; each stroke is a ribbon
whose width tapers towards both ends. The ribbon is returned as fold-free pieces plus round
discs (caps and the joins at sharp turns), all wound the same way, so that filling their union
(SVG's nonzero rule, or plain overdraw in OpenGL) covers exactly the swept stroke.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_TIP = 0.12  # relative width kept at a tapered tip so the tip stays visible


def catmull_rom(points: np.ndarray, closed: bool = False, samples: int = 12,
                alpha: float = 0.5) -> np.ndarray:
    """Sample a Catmull-Rom curve through `points`; alpha 0.5 is the centripetal kind.

    Returns `samples` points per segment plus the final point (for a closed curve the
    first point is repeated at the end).
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 2:
        return p.copy()
    if closed:
        ext = np.vstack([p[-1], p, p[0], p[1]])
    else:
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    p0, p1, p2, p3 = ext[:-3], ext[1:-2], ext[2:-1], ext[3:]

    def knot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.maximum(np.linalg.norm(b - a, axis=1), 1e-9) ** alpha

    t0 = np.zeros(len(p1))
    t1 = t0 + knot(p0, p1)
    t2 = t1 + knot(p1, p2)
    t3 = t2 + knot(p2, p3)
    u = np.linspace(0.0, 1.0, samples, endpoint=False)
    t = (t1[:, None] + (t2 - t1)[:, None] * u[None, :])[..., None]  # (segments, samples, 1)

    def lerp(a, b, ta, tb):
        w = (t - ta[:, None, None]) / (tb - ta)[:, None, None]
        a = a[:, None, :] if a.ndim == 2 else a
        b = b[:, None, :] if b.ndim == 2 else b
        return a * (1 - w) + b * w

    a1 = lerp(p0, p1, t0, t1)
    a2 = lerp(p1, p2, t1, t2)
    a3 = lerp(p2, p3, t2, t3)
    b1 = lerp(a1, a2, t0, t2)
    b2 = lerp(a2, a3, t1, t3)
    c = lerp(b1, b2, t1, t2)
    curve = c.reshape(-1, 2)
    last = p[0] if closed else p[-1]
    return np.vstack([curve, last])


def taper_widths(path: np.ndarray, width: float, taper: tuple[float, float]) -> np.ndarray:
    """Width at each sample of `path`: full in the middle, easing towards each tapered end.

    `taper` gives, for the start and the end, the fraction of the stroke's length over which
    it thins; 0 leaves that end blunt (it still gets a round cap).
    """
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    length = max(s[-1], 1e-9)
    profile = np.ones_like(s)
    for frac, dist in ((taper[0], s), (taper[1], length - s)):
        if frac > 0:
            u = np.clip(dist / (frac * length), 0.0, 1.0)
            profile = np.minimum(profile, MIN_TIP + (1 - MIN_TIP) * np.sin(u * np.pi / 2) ** 0.7)
    return width * profile


@dataclass(frozen=True)
class Ribbon:
    """A stroke's fill: fold-free pieces (left and right edges) and discs (x, y, radius)."""

    pieces: list[tuple[np.ndarray, np.ndarray]]
    discs: np.ndarray


def ribbon(path: np.ndarray, widths: np.ndarray, closed: bool = False) -> Ribbon:
    """Offset `path` by half of `widths` on both sides, cutting it where the inner edge folds."""
    path = np.asarray(path, dtype=np.float64)
    if closed and len(path) > 2 and np.allclose(path[0], path[-1]):
        path, widths = path[:-1], widths[:-1]
    n = len(path)
    half = np.asarray(widths, dtype=np.float64) / 2
    if n < 2:
        return Ribbon([], np.array([[*path[0], half[0]]]) if n else np.zeros((0, 3)))
    nxt = np.roll(path, -1, axis=0) if closed else np.vstack([path[1:], 2 * path[-1] - path[-2]])
    prv = np.roll(path, 1, axis=0) if closed else np.vstack([2 * path[0] - path[1], path[:-1]])
    d_in = _unit(path - prv)
    d_out = _unit(nxt - path)
    tangent = _unit(d_in + d_out)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    cos_half = np.clip(np.einsum("ij,ij->i", tangent, d_out), 0.5, 1.0)  # miter limit 2
    offset = normal * (half / cos_half)[:, None]
    left, right = path + offset, path - offset

    # A sample is a fold where the turn is so sharp against the width that an edge would run
    # backwards; the ribbon is cut there and the joint covered by a disc.
    turn = np.einsum("ij,ij->i", d_in, d_out)
    seg_len = np.linalg.norm(nxt - path, axis=1)
    fold = (turn < 0.5) | (half > 0.9 * seg_len) & (turn < 0.95)
    if not closed:
        fold[0] = fold[-1] = False
    idx = np.arange(n)
    cuts = list(idx[fold])
    if closed:
        if not cuts:
            cuts = [0, n // 2]
        elif len(cuts) == 1:
            cuts.append((cuts[0] + n // 2) % n)
        pieces = []
        for a, b in zip(cuts, cuts[1:] + [cuts[0] + n]):
            sel = np.arange(a, b + 1) % n
            pieces.append((left[sel], right[sel]))
    else:
        bounds = [0] + cuts + [n - 1]
        pieces = [(left[a:b + 1], right[a:b + 1]) for a, b in zip(bounds, bounds[1:]) if b > a]
    disc_idx = cuts if closed else [0, *cuts, n - 1]
    discs = np.array([[*path[i], half[i]] for i in disc_idx]).reshape(-1, 3)
    return Ribbon(pieces, discs)


def polygons(rib: Ribbon, disc_sides: int = 16) -> list[np.ndarray]:
    """The ribbon as closed polygons, all wound the same way (positive shoelace area)."""
    out = []
    for left, right in rib.pieces:
        out.append(_positive(np.vstack([left, right[::-1]])))
    ang = np.linspace(0, 2 * np.pi, disc_sides, endpoint=False)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    for x, y, r in rib.discs:
        out.append(_positive(np.array([x, y]) + r * ring))
    return out


def signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _positive(poly: np.ndarray) -> np.ndarray:
    return poly if signed_area(poly) >= 0 else poly[::-1]


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    return v / np.maximum(norm, 1e-12)


def line_ribbons(points: np.ndarray, width: float, taper: tuple[float, float],
                 closed: bool = False, splits: tuple[int, ...] = (),
                 samples: int = 12) -> list[Ribbon]:
    """Every stroke of a line as a ribbon: cut at `splits`, curved, tapered, offset."""
    pts = np.asarray(points, dtype=np.float64)
    if closed or not splits:
        strokes = [pts]
    else:
        cut = [0, *sorted(i for i in set(splits) if 0 < i < len(pts) - 1), len(pts) - 1]
        strokes = [pts[a:b + 1] for a, b in zip(cut, cut[1:])]
    out = []
    for stroke in strokes:
        if len(stroke) < 2:
            continue
        path = catmull_rom(stroke, closed=closed and len(stroke) > 2, samples=samples)
        widths = taper_widths(path, width, (0.0, 0.0) if closed else taper)
        out.append(ribbon(path, widths, closed=closed and len(stroke) > 2))
    return out
