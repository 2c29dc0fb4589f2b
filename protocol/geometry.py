"""Stroke geometry shared by every drawing path (OpenGL, SVG, raster ink): curve, taper, ribbon.

A line's control points become a centripetal Catmull-Rom curve (no cusps or self-loops between
control points), which is cut into strokes at the line's split points; each stroke is a ribbon
whose width tapers towards both ends. The ribbon is returned as fold-free pieces plus round
discs (caps and the joins at sharp turns), all wound the same way, so that filling their union
(SVG's nonzero rule, or plain overdraw in OpenGL) covers exactly the swept stroke.

Everything is computed for many strokes at once (`strokes`): a whole cartoon is one batch of
flat numpy arrays, which is what keeps tessellating a cartoon for every video frame cheap.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Sequence

import numpy as np

MIN_TIP = 0.12  # relative width kept at a tapered tip so the tip stays visible
MAX_SAMPLES = 64  # per curve segment, when sampling by spacing


@dataclass(frozen=True)
class Strokes:
    """Many strokes, flattened: one row per centre-line sample; stroke k is rows
    `start[k]:start[k + 1]`. A closed stroke does not repeat its first sample."""

    path: np.ndarray    # (N, 2) centre line
    half: np.ndarray    # (N,) half width
    left: np.ndarray    # (N, 2) the two offset edges
    right: np.ndarray
    arc: np.ndarray     # (N,) arc length from the stroke's start
    fold: np.ndarray    # (N,) bool: the inner edge folds here; the ribbon is cut, a disc covers it
    start: np.ndarray   # (S + 1,)
    closed: np.ndarray  # (S,) bool
    length: np.ndarray  # (S,) arc length of each stroke (a closed one includes its closing arc)

    @property
    def count(self) -> int:
        """How many strokes there are."""
        return len(self.closed)

    def stroke_index(self) -> np.ndarray:
        """(N,) the stroke each sample belongs to."""
        return np.repeat(np.arange(self.count), np.diff(self.start))

    def next_index(self) -> np.ndarray:
        """(N,) the following sample of the same stroke (a closed stroke wraps; an open one
        points its last sample at itself)."""
        return _neighbours(self.start, self.closed)[1]

    def disc_index(self) -> np.ndarray:
        """Samples that get a round disc: both ends of an open stroke and every fold."""
        ends = np.zeros(len(self.path), bool)
        open_ = ~self.closed
        ends[self.start[:-1][open_]] = True
        ends[self.start[1:][open_] - 1] = True
        return np.flatnonzero(ends | self.fold)

    def ribbon(self, k: int) -> "Ribbon":
        """Stroke k as fold-free pieces and discs (the outline form SVG needs)."""
        a, b = self.start[k], self.start[k + 1]
        pieces, discs = self._layout(k)
        left, right = self.left[a:b], self.right[a:b]
        idx = np.asarray(discs, dtype=int) + a
        return Ribbon([(left[sel], right[sel]) for sel in pieces],
                      np.column_stack([self.path[idx], self.half[idx]]).reshape(-1, 3))

    def outline_polygons(self, disc_sides: int = 16) -> list[list[np.ndarray]]:
        """`polygons(self.ribbon(k), disc_sides)` for every stroke k, the discs of all strokes
        in one step (what a page sent every frame's outlines needs, and SVG)."""
        layouts = [self._layout(k) for k in range(self.count)]
        starts = [int(a) for a in self.start[:-1]]
        idx = np.array([a + d for a, (_, discs) in zip(starts, layouts) for d in discs], dtype=int)
        discs = self.path[idx][:, None, :] + np.abs(self.half[idx])[:, None, None] \
            * disc_ring(disc_sides)
        out, used = [], 0
        for a, b, (pieces, at) in zip(starts, self.start[1:], layouts):
            left, right = self.left[a:b], self.right[a:b]
            polys = [_positive(np.concatenate([left[sel], right[sel][::-1]])) for sel in pieces]
            polys.extend(discs[used:used + len(at)])
            used += len(at)
            out.append(polys)
        return out

    def _layout(self, k: int) -> tuple[list[slice | np.ndarray], list[int]]:
        """Where stroke k is cut into fold-free pieces (selections of its samples) and where
        its discs go (sample numbers within it)."""
        a, b = self.start[k], self.start[k + 1]
        n = int(b - a)
        cuts = [int(c) for c in np.flatnonzero(self.fold[a:b])]
        if self.closed[k]:
            discs = cuts
            if not cuts:  # a closed ribbon is an annulus: it needs two pieces to have no hole
                cuts = [0, n // 2]
            elif len(cuts) == 1:
                cuts.append((cuts[0] + n // 2) % n)
            pieces: list[slice | np.ndarray] = [
                np.arange(s, e + 1) % n for s, e in zip(cuts, cuts[1:] + [cuts[0] + n])]
        else:
            bounds = [0, *cuts, n - 1]
            pieces = [slice(s, e + 1) for s, e in zip(bounds, bounds[1:]) if e > s]
            discs = [0, *cuts, n - 1]
        return pieces, discs


@dataclass(frozen=True)
class Ribbon:
    """A stroke's fill: fold-free pieces (left and right edges) and discs (x, y, radius)."""

    pieces: list[tuple[np.ndarray, np.ndarray]]
    discs: np.ndarray


def catmull_rom(points: np.ndarray, closed: bool = False, samples: int = 12,
                alpha: float = 0.5) -> np.ndarray:
    """Sample a Catmull-Rom curve through `points`; alpha 0.5 is the centripetal kind.

    Returns `samples` points per segment plus the final point (for a closed curve the
    first point is repeated at the end).
    """
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 2:
        return p.copy()
    path, _, _ = _sample([p], np.array([closed and len(p) > 2]), samples=samples, alpha=alpha)
    return np.vstack([path, path[:1]]) if closed and len(p) > 2 else path


def arc_lengths(points: np.ndarray) -> np.ndarray:
    """Length along the polyline through (n, 2) points up to each of them: (n,), from 0."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def arc_params(points: np.ndarray, closed: bool = False) -> np.ndarray:
    """Where each of (n, 2) points lies along its polyline by arc length, 0 to 1 (closed: of
    the loop back to the first point); evenly spaced when the polyline has no length."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2:
        return np.zeros(len(pts))
    s = arc_lengths(np.vstack([pts, pts[:1]]) if closed else pts)
    if s[-1] <= 1e-12:
        return np.linspace(0.0, 1.0, len(pts), endpoint=not closed)
    return s[:len(pts)] / s[-1]


def along(points: np.ndarray, t: np.ndarray, closed: bool = False) -> np.ndarray:
    """The polyline through (n, 2) `points` at arc parameters `t` (0 to 1, see `arc_params`),
    linearly; a closed one wraps round. The project's one arc-length resampler."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    src = arc_params(pts, closed)
    period = 1.0 if closed else None
    return np.stack([np.interp(t, src, pts[:, k], period=period) for k in range(2)], axis=1)


def split_strokes(points: np.ndarray, closed: bool, splits: Sequence[int]) -> list[np.ndarray]:
    """Control points of each stroke of a line cut at its `splits` (a closed line is never cut)."""
    pts = np.asarray(points, dtype=np.float64)
    if closed or not splits:
        return [pts]
    cut = [0, *sorted(i for i in set(splits) if 0 < i < len(pts) - 1), len(pts) - 1]
    return [pts[a:b + 1] for a, b in zip(cut, cut[1:])]


def strokes(controls: Sequence[np.ndarray], width: Sequence[float] | np.ndarray,
            taper: Sequence[tuple[float, float]] | np.ndarray, closed: Sequence[bool] | np.ndarray,
            samples: int | None = 12, spacing: float = 2.0,
            wobble: np.ndarray | float = 0.0, seed: Sequence[int] | np.ndarray | None = None,
            period: float = 90.0, alpha: float = 0.5) -> Strokes:
    """Tessellate many strokes at once.

    Stroke k has `controls[k]` (n_k, 2) control points (at least two), a full `width[k]`, `taper[k]`
    fractions (start, end) and a `closed[k]` flag. Segments get `samples` points each, or, with
    `samples=None`, one per `spacing` units of chord (so a picture drawn bigger gets proportionally
    more). `wobble` (an amplitude per stroke, in the same units) moves the centre line sideways
    along a smooth wave of about `period` units seeded by `seed[k]`: the slight unsteadiness of a
    hand-drawn pencil line, identical on every frame. `alpha` is the Catmull-Rom parameterisation
    (0.5: centripetal, no cusps)."""
    ctrl = [np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in controls]
    cls = np.array([bool(c) and len(p) > 2 for c, p in zip(closed, ctrl)], dtype=bool)
    path, start, counts = _sample(ctrl, cls, samples, spacing, alpha)
    width = _per_stroke(width, cls.shape)
    taper = _per_stroke(np.asarray(taper, dtype=np.float64).reshape(-1, 2), (len(cls), 2))
    taper = np.where(cls[:, None], 0.0, taper)
    prv, nxt = _neighbours(start, cls)
    d_in, d_out = _directions(path, prv, nxt)
    arc, length = _arc(path, start, prv, cls)
    amp = _per_stroke(wobble, cls.shape)
    if np.any(amp > 0):
        path = path + _normals(d_in, d_out) * _wave(arc, start, amp, seed, period)[:, None]
        d_in, d_out = _directions(path, prv, nxt)
        arc, length = _arc(path, start, prv, cls)
    sid = np.repeat(np.arange(len(cls)), np.diff(start))
    half = 0.5 * width[sid] * _profile(arc, length[sid], taper[sid])
    left, right, fold = _offset(path, half, d_in, d_out, nxt)
    fold[start[:-1][~cls]] = False
    fold[start[1:][~cls] - 1] = False
    return Strokes(path, half, left, right, arc, fold, start, cls, length)


def taper_widths(path: np.ndarray, width: float, taper: tuple[float, float]) -> np.ndarray:
    """Widths (n,) at each sample of `path` (n, 2): `width` in the middle, easing towards each
    tapered end.

    `taper` gives, for the start and the end, the fraction of the stroke's length over which it
    thins; 0 leaves that end blunt (it still gets a round cap)."""
    s = arc_lengths(path)
    length = np.full_like(s, max(s[-1], 1e-9))
    return width * _profile(s, length, np.broadcast_to(np.asarray(taper, float), (len(s), 2)))


def ribbon(path: np.ndarray, widths: np.ndarray, closed: bool = False) -> Ribbon:
    """Offset `path` (n, 2) by half of `widths` (n,) on both sides (a `closed` path wraps round),
    cutting it where the inner edge folds."""
    path = np.asarray(path, dtype=np.float64)
    half = np.asarray(widths, dtype=np.float64) / 2
    if closed and len(path) > 2 and np.allclose(path[0], path[-1]):
        path, half = path[:-1], half[:-1]
    n = len(path)
    if n < 2:
        return Ribbon([], np.array([[*path[0], half[0]]]) if n else np.zeros((0, 3)))
    closed = bool(closed and n > 2)
    start, cls = np.array([0, n]), np.array([closed])
    prv, nxt = _neighbours(start, cls)
    d_in, d_out = _directions(path, prv, nxt)
    left, right, fold = _offset(path, half, d_in, d_out, nxt)
    if not closed:
        fold[0] = fold[-1] = False
    arc, length = _arc(path, start, prv, cls)
    return Strokes(path, half, left, right, arc, fold, start, cls, length).ribbon(0)


def line_ribbons(points: np.ndarray, width: float, taper: tuple[float, float],
                 closed: bool = False, splits: tuple[int, ...] = (),
                 samples: int = 12) -> list[Ribbon]:
    """Every stroke of a line as a ribbon: its control `points` (n, 2) cut at `splits`, curved
    (`samples` per segment, wrapping round when `closed`), tapered by `taper` from `width`,
    offset."""
    parts = [s for s in split_strokes(points, closed, splits) if len(s) >= 2]
    if not parts:
        return []
    st = strokes(parts, [width] * len(parts), [taper] * len(parts), [closed] * len(parts),
                 samples=samples)
    return [st.ribbon(k) for k in range(st.count)]


def polygons(rib: Ribbon, disc_sides: int = 16) -> list[np.ndarray]:
    """The ribbon `rib` as closed (m, 2) polygons, all wound the same way (positive shoelace area);
    caps and joins are discs of `disc_sides` sides."""
    out = [_positive(np.concatenate([left, right[::-1]])) for left, right in rib.pieces]
    if len(rib.discs):  # every disc at once; the ring already winds positively
        ring = disc_ring(disc_sides)
        discs = rib.discs[:, None, :2] + np.abs(rib.discs[:, 2])[:, None, None] * ring
        out.extend(discs)
    return out


@functools.lru_cache(maxsize=8)
def disc_ring(sides: int) -> np.ndarray:
    """Unit circle as `sides` points, counter-clockwise in a y-down frame's mirror (read-only:
    it is shared)."""
    ang = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    ring.flags.writeable = False
    return ring


def smoothstep(x: float) -> float:
    """3x² - 2x³ of `x` clamped to [0, 1]: a ramp that starts and ends at rest (expression
    ramps, the mouth easing shut, a blink's lids)."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def signed_area(poly: np.ndarray) -> float:
    """The signed area of polygon `poly` (n, 2) (shoelace; 0 below three points): its sign is
    the winding."""
    x, y = poly[:, 0], poly[:, 1]
    if len(x) < 3:
        return 0.0
    return 0.5 * float(np.dot(x[:-1], y[1:]) - np.dot(y[:-1], x[1:]) + x[-1] * y[0] - y[-1] * x[0])


# -- the batched steps ---------------------------------------------------------------------
def _sample(ctrl: list[np.ndarray], closed: np.ndarray, samples: int | None = 12,
            spacing: float = 2.0, alpha: float = 0.5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample every stroke's curve; returns the flat path, stroke starts and per-segment counts.

    Each segment p1→p2 is the cubic Hermite form of the centripetal Catmull-Rom curve (the
    same curve as Barry and Goldman's pyramid, with tangents from the knot spacing), so all
    segments of all strokes are evaluated in one vectorised step.
    """
    plan = _sample_plan(tuple(len(p) for p in ctrl), np.asarray(closed, bool).tobytes())
    pts = np.concatenate(ctrl)
    e = pts[plan.source]
    e[plan.reflect] = 2 * e[plan.reflect] - pts[plan.mirror]
    p0, p1, p2, p3 = e[plan.quad]
    last_open, seg_sid = plan.last_open, plan.seg_sid
    k01 = np.maximum(np.hypot(*(p1 - p0).T), 1e-9) ** alpha
    k12 = np.maximum(np.hypot(*(p2 - p1).T), 1e-9) ** alpha
    k23 = np.maximum(np.hypot(*(p3 - p2).T), 1e-9) ** alpha
    m1 = ((p1 - p0) / k01[:, None] - (p2 - p0) / (k01 + k12)[:, None]
          + (p2 - p1) / k12[:, None]) * k12[:, None]
    m2 = ((p2 - p1) / k12[:, None] - (p3 - p1) / (k12 + k23)[:, None]
          + (p3 - p2) / k23[:, None]) * k12[:, None]
    if samples is None:
        chord = np.hypot(*(p2 - p1).T)
        counts = _clip(np.ceil(chord / max(spacing, 1e-6)), 2, MAX_SAMPLES).astype(int)
    else:
        counts = np.full(len(seg_sid), int(samples))
    rows = counts + last_open  # an open stroke's last segment also takes its end point
    seg = np.repeat(np.arange(len(seg_sid)), rows)
    first = np.cumsum(rows) - rows
    u = ((np.arange(len(seg)) - first[seg]) / counts[seg])[:, None]
    u2, u3 = u * u, u * u * u
    path = ((2 * u3 - 3 * u2 + 1) * p1[seg] + (u3 - 2 * u2 + u) * m1[seg]
            + (3 * u2 - 2 * u3) * p2[seg] + (u3 - u2) * m2[seg])
    start = np.concatenate([[0], np.cumsum(np.bincount(seg_sid, rows, plan.count).astype(int))])
    return path, start, counts


@dataclass(frozen=True)
class _SamplePlan:
    """The index work of `_sample` for one batch shape (points per stroke, closed flags)."""

    count: int            # strokes
    source: np.ndarray    # (E,) the control point each extended point copies ...
    reflect: np.ndarray   # ... except these rows, an open stroke's ends: 2 * copied - mirror
    mirror: np.ndarray
    quad: np.ndarray      # (4, G) the extended points p0..p3 of each segment
    seg_sid: np.ndarray   # (G,) the stroke of each segment
    last_open: np.ndarray  # (G,) an open stroke's last segment (it also takes its end point)


@functools.lru_cache(maxsize=256)
def _sample_plan(n_points: tuple[int, ...], closed_bytes: bytes) -> _SamplePlan:
    """Everything of `_sample` that depends on the batch's shape alone, computed once per
    shape: a face animated frame by frame keeps its shape, so each frame only does arithmetic.

    Each stroke's control points get one more at each end: the neighbours across the join
    for a closed stroke, reflections of the end segments for an open one."""
    n = np.array(n_points)
    closed = np.frombuffer(closed_bytes, dtype=bool)
    first = np.cumsum(n) - n
    size = n + 2 + closed  # a closed stroke also repeats its second point (one more segment)
    sid = np.repeat(np.arange(len(n)), size)
    j = np.arange(size.sum()) - np.repeat(np.cumsum(size) - size, size) - 1
    nk, cl = n[sid], closed[sid]
    source = first[sid] + np.where(cl, j % nk, np.clip(j, 0, nk - 1))
    head, tail = ~cl & (j < 0), ~cl & (j >= nk)  # open ends: reflected about their neighbour
    reflect = np.concatenate([np.flatnonzero(head), np.flatnonzero(tail)])
    mirror = np.concatenate([first[sid[head]] + 1, first[sid[tail]] + nk[tail] - 2])
    n_seg = size - 3
    seg_sid = np.repeat(np.arange(len(n)), n_seg)
    i = (np.repeat(np.cumsum(size) - size, n_seg)
         + np.arange(n_seg.sum()) - np.repeat(np.cumsum(n_seg) - n_seg, n_seg))
    last_open = ~closed[seg_sid] & (i == np.repeat(np.cumsum(size) - 4, n_seg))
    quad = i[None, :] + np.arange(4)[:, None]
    for a in (source, reflect, mirror, quad, seg_sid, last_open):
        a.flags.writeable = False  # shared by every call of this shape
    return _SamplePlan(len(n), source, reflect, mirror, quad, seg_sid, last_open)


def _neighbours(start: np.ndarray, closed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Previous and next sample of each sample within its stroke (ends: wrap, or itself)."""
    n = start[-1]
    idx = np.arange(n)
    prv, nxt = idx - 1, idx + 1
    first, last = start[:-1], start[1:] - 1
    prv[first] = np.where(closed, last, first)
    nxt[last] = np.where(closed, first, last)
    return prv, nxt


def _directions(path: np.ndarray, prv: np.ndarray, nxt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions into and out of each sample; an open end borrows its one neighbour's."""
    raw_in = path - path[prv]
    raw_out = path[nxt] - path
    own_in = prv == np.arange(len(path))
    own_out = nxt == np.arange(len(path))
    raw_in[own_in] = raw_out[own_in]
    raw_out[own_out] = raw_in[own_out]
    return _unit(raw_in), _unit(raw_out)


def _normals(d_in: np.ndarray, d_out: np.ndarray) -> np.ndarray:
    t = _unit(d_in + d_out)
    return np.stack([-t[:, 1], t[:, 0]], axis=1)


def _arc(path: np.ndarray, start: np.ndarray, prv: np.ndarray,
         closed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    step = np.hypot(*(path - path[prv]).T)
    first = start[:-1]
    closing = step[first].copy()  # a closed stroke's first step is its closing arc
    step[first] = 0.0
    cum = np.cumsum(step)
    arc = cum - np.repeat(cum[first], np.diff(start))
    length = arc[start[1:] - 1] + np.where(closed, closing, 0.0)
    return arc, length


def _profile(arc: np.ndarray, length: np.ndarray, taper: np.ndarray) -> np.ndarray:
    """Relative width along each stroke: 1, easing down to MIN_TIP over each tapered end."""
    length = np.maximum(length, 1e-9)
    profile = np.ones_like(arc)
    for frac, dist in ((taper[:, 0], arc), (taper[:, 1], length - arc)):
        u = np.where(frac > 0, _clip(dist / np.maximum(frac * length, 1e-12), 0.0, 1.0), 1.0)
        profile = np.minimum(profile, MIN_TIP + (1 - MIN_TIP) * np.sin(u * np.pi / 2) ** 0.7)
    return profile


def _offset(path, half, d_in, d_out, nxt):
    tangent = _unit(d_in + d_out)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    cos_half = _clip(np.einsum("ij,ij->i", tangent, d_out), 0.5, 1.0)  # miter limit 2
    offset = normal * (half / cos_half)[:, None]
    # A sample is a fold where the turn is so sharp against the width that an edge would run
    # backwards; the ribbon is cut there and the joint covered by a disc.
    turn = np.einsum("ij,ij->i", d_in, d_out)
    seg_len = np.hypot(*(path[nxt] - path).T)
    fold = (turn < 0.5) | (half > 0.9 * seg_len) & (turn < 0.95)
    return path + offset, path - offset, fold


def _wave(arc: np.ndarray, start: np.ndarray, amp: np.ndarray, seed, period: float) -> np.ndarray:
    """A smooth sideways wander per stroke: two incommensurate sines with seeded phases."""
    n = len(amp)
    seeds = np.arange(n) if seed is None else np.asarray(seed, dtype=np.int64)
    phase = (np.outer(seeds, [0.618034, 0.414214]) % 1.0) * 2 * np.pi
    sid = np.repeat(np.arange(n), np.diff(start))
    ph = phase[sid]
    k = 2 * np.pi / period
    w = 0.75 * np.sin(arc * k + ph[:, 0]) + 0.25 * np.sin(arc * (2.3 * k) + ph[:, 1])
    return amp[sid] * w


def _clip(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """`np.clip` without its dispatch (a few microseconds a call, on arrays this small)."""
    return np.minimum(np.maximum(x, lo), hi)


def _per_stroke(values, shape: tuple[int, ...]) -> np.ndarray:
    """`values` as floats of `shape` (one per stroke), broadcast only when they are not."""
    out = np.asarray(values, dtype=np.float64)
    return out if out.shape == shape else np.broadcast_to(out, shape)


def _positive(poly: np.ndarray) -> np.ndarray:
    return poly if signed_area(poly) >= 0 else poly[::-1]


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.hypot(v[:, 0], v[:, 1])[:, None]
    return v / np.maximum(norm, 1e-12)
