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
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

MIN_TIP = 0.12  # relative width kept at a tapered tip so the tip stays visible
MAX_SAMPLES = 64  # per curve segment, when sampling by spacing
PLANS = 128  # row layouts, and sample patterns, whose index work is kept (see _row_plan)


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
    # what `strokes` already knows, so `outline_polygons` needs no lookup or stacking: the
    # rows' plan, and left then right stacked as (2N, 2) (`left` and `right` are its halves)
    _plan: "_RowPlan | None" = field(default=None, repr=False, compare=False)
    _sides: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def count(self) -> int:
        """How many strokes there are."""
        return len(self.closed)

    def stroke_index(self) -> np.ndarray:
        """(N,) the stroke each sample belongs to (read-only: shared by batches of a shape)."""
        return self._rows.sid

    def next_index(self) -> np.ndarray:
        """(N,) the following sample of the same stroke (a closed stroke wraps; an open one
        points its last sample at itself; read-only)."""
        return self._rows.nxt

    @property
    def _rows(self) -> "_RowPlan":
        if self._plan is not None:
            return self._plan
        return _row_plan(np.asarray(self.start, dtype=np.int64).tobytes(),
                         np.asarray(self.closed, dtype=bool).tobytes())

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
        """`polygons(self.ribbon(k), disc_sides)` for every stroke k (what a page sent every
        frame's outlines needs, and SVG), all at once: the discs of all strokes in one step,
        and every open stroke that does not fold (most of them; the whole ribbon is its one
        piece) outlined and wound in one step too. Where nothing folds (a talking mouth's
        usual frame) the discs' rows and which strokes are simple come from the row plan."""
        rows = self._rows
        starts, ends = rows.bounds[:-1], rows.bounds[1:]
        if self.fold.any():
            simple = (~self.closed & ~np.logical_or.reduceat(self.fold, self.start[:-1])).tolist()
            layouts = [((slice(None),), [0, b - a - 1]) if plain else self._layout(k)
                       for k, (plain, a, b) in enumerate(zip(simple, starts, ends))]
            idx = np.array([a + d for a, (_, at) in zip(starts, layouts) for d in at], dtype=int)
        else:  # an open stroke: its ends' discs; a closed one: its two halves, no disc
            simple, layouts, idx = rows.open_list, None, rows.open_ends
        discs = self.path[idx][:, None, :] + np.abs(self.half[idx])[:, None, None] \
            * disc_ring(disc_sides)
        sides = np.concatenate([self.left, self.right]) if self._sides is None else self._sides
        edges = sides[rows.outline]  # (2N, 2): every stroke's ribbon outline
        # the shoelace terms x y' - y x' with (y', x') of each row's next outline row
        prod = edges * sides.reshape(-1)[rows.outline_after]
        area = np.add.reduceat(prod[:, 0] - prod[:, 1], rows.outline_start).tolist()
        out, used = [], 0
        for k, (a, b) in enumerate(zip(starts, ends)):
            if simple[k]:
                ring = edges[2 * a:2 * b]
                polys = [ring if area[k] >= 0 else ring[::-1]]
                n_discs = 2
            else:
                pieces, at = self._layout(k) if layouts is None else layouts[k]
                left, right = self.left[a:b], self.right[a:b]
                polys = [_positive(np.concatenate([left[sel], right[sel][::-1]]))
                         for sel in pieces]
                n_discs = len(at)
            polys.extend(discs[used:used + n_discs])
            used += n_discs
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
    path, _ = _sample([p], (bool(closed and len(p) > 2),), samples=samples, alpha=alpha)
    return np.vstack([path, path[:1]]) if closed and len(p) > 2 else path


def catmull_roms(curves: Sequence[np.ndarray], samples: int = 12, alpha: float = 0.5
                 ) -> list[np.ndarray]:
    """`catmull_rom` of each open curve of `curves` ((n_i, 2) each, n_i >= 2), `samples` points
    a segment, `alpha` as there: all sampled in one batch (a mouth's few curves cost one
    call's overhead, not one each). One (m_i, 2) path a curve."""
    ctrl = [np.asarray(p, dtype=np.float64) for p in curves]
    path, basis = _sample(ctrl, (False,) * len(ctrl), samples=samples, alpha=alpha)
    bounds = basis.rows.bounds
    return [path[a:b] for a, b in zip(bounds[:-1], bounds[1:])]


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
    pts = _points(points)
    if closed or not splits:
        return [pts]
    cut = [0, *sorted(i for i in set(splits) if 0 < i < len(pts) - 1), len(pts) - 1]
    return [pts[a:b + 1] for a, b in zip(cut, cut[1:])]


def strokes(controls: Sequence[np.ndarray], width: Sequence[float] | np.ndarray,
            taper: Sequence[tuple[float, float]] | np.ndarray, closed: Sequence[bool] | np.ndarray,
            samples: int | None = 12, spacing: float = 2.0,
            wobble: Sequence[float] | np.ndarray | float = 0.0,
            seed: Sequence[int] | np.ndarray | None = None,
            period: float = 90.0, alpha: float = 0.5) -> Strokes:
    """Tessellate many strokes at once.

    Stroke k has `controls[k]` (n_k, 2) control points (at least two), a full `width[k]`, `taper[k]`
    fractions (start, end) and a `closed[k]` flag. Segments get `samples` points each, or, with
    `samples=None`, one per `spacing` units of chord (so a picture drawn bigger gets proportionally
    more). `wobble` (an amplitude per stroke, in the same units) moves the centre line sideways
    along a smooth wave of about `period` units seeded by `seed[k]`: the slight unsteadiness of a
    hand-drawn pencil line, identical on every frame. `alpha` is the Catmull-Rom parameterisation
    (0.5: centripetal, no cusps)."""
    ctrl = [_points(c) for c in controls]
    shut = tuple([bool(c) and len(p) > 2 for c, p in zip(closed, ctrl)])
    path, basis = _sample(ctrl, shut, samples, spacing, alpha)
    rows, start = basis.rows, basis.start
    n = len(ctrl)
    d_in, d_out, step = _directions(path, rows)
    arc, length = _arc(step, rows)
    amp = _per_stroke(wobble, n)
    if max(amp, default=0.0) > 0:
        wave = _wave(arc, rows.sid, np.asarray(amp, dtype=np.float64), seed, period)
        path = path + _normals(d_in, d_out) * wave[:, None]
        d_in, d_out, step = _directions(path, rows)
        arc, length = _arc(step, rows)
    half = _half_widths(arc, length, _per_stroke(width, n), _pairs(taper, n), shut, rows.sid)
    sides, fold = _offset(path, half, d_in, d_out, step, rows)
    return Strokes(path, half, sides[0], sides[1], arc, fold, start, rows.closed, length, rows,
                   sides.reshape(-1, 2))


def taper_widths(path: np.ndarray, width: float, taper: tuple[float, float]) -> np.ndarray:
    """Widths (n,) at each sample of `path` (n, 2): `width` in the middle, easing towards each
    tapered end.

    `taper` gives, for the start and the end, the fraction of the stroke's length over which it
    thins; 0 leaves that end blunt (it still gets a round cap)."""
    s = arc_lengths(path)
    return 2 * _half_widths(s, np.array([max(s[-1], 1e-9)]), [float(width)], [tuple(taper)],
                            (False,), np.zeros(len(s), int))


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
    rows = _row_plan(start.tobytes(), cls.tobytes())
    d_in, d_out, step = _directions(path, rows)
    sides, fold = _offset(path, half, d_in, d_out, step, rows)
    arc, length = _arc(step, rows)
    return Strokes(path, half, sides[0], sides[1], arc, fold, start, cls, length, rows).ribbon(0)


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
# A frame of an animated face keeps its shape: the same strokes, with the same control points,
# and (sampled by spacing) mostly the same samples per segment as some frame before. So all
# the index work lives in plans cached by shape (`_sample_plan`, `_segment_basis`,
# `_row_plan`), and a call does only arithmetic on whole arrays: the same few dozen numpy
# calls whatever the number of strokes. The caches are small (a plan of a whole face drawn
# large holds some hundreds of KB): a mouth's few dozen sample patterns fit.

def _sample(ctrl: list[np.ndarray], closed: tuple[bool, ...], samples: int | None = 12,
            spacing: float = 2.0, alpha: float = 0.5) -> tuple[np.ndarray, "_SegmentBasis"]:
    """Sample every stroke's curve; returns the flat path and the rows' basis (stroke starts,
    row plan). `closed` is a tuple (a cache key as it is: no array made and turned to bytes).

    Each segment p1→p2 is the cubic Hermite form of the centripetal Catmull-Rom curve (the
    same curve as Barry and Goldman's pyramid, with tangents from the knot spacing), so all
    segments of all strokes are evaluated in one vectorised step.
    """
    shape = tuple([len(p) for p in ctrl]), closed  # (a comprehension: one call, not one each)
    plan = _sample_plan(*shape)
    pts = np.concatenate(ctrl)
    if plan.reflected:  # an open stroke's ends: its end point reflected about its neighbour
        ends = pts[plan.ends]
        pts = np.concatenate([pts, 2 * ends[:plan.reflected] - ends[plan.reflected:]])
    q = pts[plan.quad]  # (4, G, 2): p0..p3 of every segment
    d = q[1:] - q[:-1]  # p1 - p0, p2 - p1, p3 - p2
    chord = np.hypot(d[..., 0], d[..., 1])
    k = np.maximum(chord, 1e-9) ** alpha  # the knot steps k01, k12, k23
    dk = d / k[..., None]
    # the tangents m1 (at p1) and m2 (at p2), both at once
    m = (dk[:2] - (q[2:] - q[:2]) / (k[:2] + k[1:])[..., None] + dk[1:]) * k[1][:, None]
    if samples is None:
        counts = _clip(np.ceil(chord[1] / max(spacing, 1e-6)), 2, MAX_SAMPLES).astype(np.int64)
    else:
        counts = np.full(len(plan.seg_sid), int(samples), dtype=np.int64)
    basis = _segment_basis(*shape, counts.tobytes())
    hermite = np.concatenate([q, m]).reshape(-1, 2)[basis.terms]  # (4, R, 2): p1, m1, p2, m2
    w = basis.weights * hermite
    return w[0] + w[1] + w[2] + w[3], basis  # (a reduction costs more to call)


@dataclass(frozen=True)
class _SamplePlan:
    """The index work of `_sample` for one batch shape (points per stroke, closed flags)."""

    count: int            # strokes
    quad: np.ndarray      # (4, G) the point copied as p0..p3 of each segment: a control point,
                          # or past them, an open end's reflection (2 * end - its neighbour)
    reflected: int        # how many such reflections (E) ...
    ends: np.ndarray      # (2E,) ... of these control points: the ends, then their neighbours
    seg_sid: np.ndarray   # (G,) the stroke of each segment
    last_open: np.ndarray  # (G,) an open stroke's last segment (it also takes its end point)


@functools.lru_cache(maxsize=256)
def _sample_plan(n_points: tuple[int, ...], closed_flags: tuple[bool, ...]) -> _SamplePlan:
    """Everything of `_sample` that depends on the batch's shape alone, computed once per
    shape.

    Each stroke's control points get one more at each end: the neighbours across the join
    for a closed stroke, reflections of the end segments for an open one."""
    n = np.array(n_points)
    closed = np.array(closed_flags, dtype=bool).reshape(-1)
    first = np.cumsum(n) - n
    size = n + 2 + closed  # a closed stroke also repeats its second point (one more segment)
    sid = np.repeat(np.arange(len(n)), size)
    j = np.arange(size.sum()) - np.repeat(np.cumsum(size) - size, size) - 1
    nk, cl = n[sid], closed[sid]
    source = first[sid] + np.where(cl, j % nk, np.clip(j, 0, nk - 1))
    head, tail = ~cl & (j < 0), ~cl & (j >= nk)  # open ends: reflected about their neighbour
    mirror = np.zeros(len(j), dtype=int)
    mirror[head] = first[sid[head]] + 1
    mirror[tail] = first[sid[tail]] + nk[tail] - 2
    n_seg = size - 3
    seg_sid = np.repeat(np.arange(len(n)), n_seg)
    i = (np.repeat(np.cumsum(size) - size, n_seg)
         + np.arange(n_seg.sum()) - np.repeat(np.cumsum(n_seg) - n_seg, n_seg))
    last_open = ~closed[seg_sid] & (i == np.repeat(np.cumsum(size) - 4, n_seg))
    extended = (i[None, :] + np.arange(4)[:, None]).ravel()  # rows of the extended points
    outer = head | tail
    copied = source.copy()  # the reflections follow the control points
    copied[outer] = int(n.sum()) + np.arange(int(outer.sum()))
    plan = _SamplePlan(len(n), copied[extended].reshape(4, -1), int(outer.sum()),
                       np.concatenate([source[outer], mirror[outer]]), seg_sid, last_open)
    for a in (plan.quad, plan.ends, plan.seg_sid, plan.last_open):
        a.flags.writeable = False  # shared by every call of this shape
    return plan


_HERMITE_ROWS = np.array([1, 4, 2, 5])  # p1, m1, p2, m2 of `_sample`'s q and m stacked


@dataclass(frozen=True)
class _SegmentBasis:
    """Where `_sample`'s rows come from for one shape and samples per segment."""

    terms: np.ndarray    # (4, R) the rows of p1, m1, p2, m2 (stacked) that each row weighs
    weights: np.ndarray  # (4, R, 1) their Hermite weights at each row's u
    start: np.ndarray    # (S + 1,) each stroke's first row
    rows: "_RowPlan"     # the plan of these rows (`_row_plan`)


@functools.lru_cache(maxsize=PLANS)
def _segment_basis(n_points: tuple[int, ...], closed_flags: tuple[bool, ...],
                   counts_bytes: bytes) -> _SegmentBasis:
    """The rows of a batch of one shape sampled `counts` (int64) times per segment, computed
    once per such pair: a face's mouth, sampled by spacing, comes back to a few dozen count
    patterns as it talks."""
    plan = _sample_plan(n_points, closed_flags)
    counts = np.frombuffer(counts_bytes, dtype=np.int64)
    rows = counts + plan.last_open  # an open stroke's last segment also takes its end point
    seg = np.repeat(np.arange(len(plan.seg_sid)), rows)
    first = np.cumsum(rows) - rows
    u = ((np.arange(len(seg)) - first[seg]) / counts[seg])[:, None]
    u2, u3 = u * u, u * u * u
    weights = np.stack([2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, 3 * u2 - 2 * u3, u3 - u2])
    start = np.concatenate([[0], np.cumsum(np.bincount(plan.seg_sid, rows, plan.count))])
    terms = _HERMITE_ROWS[:, None] * len(plan.seg_sid) + seg  # of [p0, p1, p2, p3, m1, m2]
    start = start.astype(np.int64)
    rows_plan = _row_plan(start.tobytes(), np.array(closed_flags, dtype=bool).reshape(-1).tobytes())
    basis = _SegmentBasis(terms, weights, start, rows_plan)
    for a in (basis.terms, basis.weights, basis.start):
        a.flags.writeable = False
    return basis


@dataclass(frozen=True)
class _RowPlan:
    """Each sample's neighbours within its stroke, for one layout of rows (stroke starts and
    closed flags)."""

    sid: np.ndarray       # (N,) the stroke of each sample
    prv: np.ndarray       # (N,) the previous sample (a closed stroke wraps; an open start: itself)
    nxt: np.ndarray       # (N,) the next one (an open end: itself)
    into: np.ndarray      # (N,) the sample whose step (from its previous one) enters this one:
    out_of: np.ndarray    # itself, or its next at an open start; and the one leaving it
    into_out: np.ndarray  # (2, N) the two stacked
    first: np.ndarray     # (S,) each stroke's first sample, and its last
    last: np.ndarray
    begun: np.ndarray     # (N,) 0.0 at a stroke's first sample, else 1.0
    own_first: np.ndarray  # (N,) the first sample of each sample's stroke
    inner: np.ndarray     # (N,) bool: not an open stroke's end (only there can a ribbon fold)
    outline: np.ndarray   # (2N,) each stroke's left edge, then its right edge backwards, as
                          # rows of the edges stacked (left, then right): its ribbon's outline
    outline_after: np.ndarray  # (2N, 2) of the stacked edges' flat (x, y) numbers: the next
                               # outline row's y and x (a shoelace term's other factors)
    outline_start: np.ndarray  # (S,) each stroke's first outline row
    closed: np.ndarray    # (S,) bool, as the batch gave it
    bounds: list[int]     # `start` as Python numbers, and (every stroke that does not fold)
    open_list: list[bool]  # which strokes are open: a fold-free open ribbon is one piece
    open_ends: np.ndarray  # the samples of both ends of each open stroke, in stroke order


@functools.lru_cache(maxsize=PLANS)
def _row_plan(start_bytes: bytes, closed_bytes: bytes) -> _RowPlan:
    """The neighbour indices of a batch whose strokes start at `start` (int64) and are
    `closed`, computed once per such layout."""
    start = np.frombuffer(start_bytes, dtype=np.int64)
    closed = np.frombuffer(closed_bytes, dtype=bool)
    n = int(start[-1])
    idx = np.arange(n)
    first, last = start[:-1], start[1:] - 1
    prv, nxt = idx - 1, idx + 1
    prv[first] = np.where(closed, last, first)
    nxt[last] = np.where(closed, first, last)
    into, out_of = idx.copy(), nxt.copy()
    into[prv == idx] = nxt[prv == idx]  # an open end borrows its one neighbour's direction
    out_of[nxt == idx] = idx[nxt == idx]
    begun = np.ones(n)
    begun[first] = 0.0
    sid = np.repeat(np.arange(len(closed)), np.diff(start))
    inner = np.ones(n, dtype=bool)
    inner[first[~closed]] = inner[last[~closed]] = False
    rank = idx - first[sid]  # each sample's place in its stroke
    count = np.diff(start)[sid]
    outline = np.empty(2 * n, dtype=int)
    at = first[sid] + idx  # stroke k's outline takes rows 2 a .. 2 b of the (2N,) outline
    outline[at] = idx
    outline[at + count] = n + first[sid] + count - 1 - rank
    following = np.arange(2 * n) + 1
    following[2 * start[1:] - 1] = 2 * first
    after = 2 * outline[following][:, None] + _SWAPPED  # its y, then its x
    ends = np.stack([first, last], axis=1)[~closed].reshape(-1)
    plan = _RowPlan(sid, prv, nxt, into, out_of, np.stack([into, out_of]), first.copy(), last,
                    begun, first[sid], inner, outline, after, 2 * first, closed.copy(), start.tolist(),
                    (~closed).tolist(), ends)
    for a in (plan.sid, plan.prv, plan.nxt, plan.into, plan.out_of, plan.into_out, plan.first,
              plan.last, plan.begun, plan.own_first, plan.inner, plan.outline, plan.outline_after,
              plan.outline_start, plan.closed, plan.open_ends):
        a.flags.writeable = False
    return plan


_SWAPPED = np.array([1, 0])  # (x, y) rows of a flat (2N, 2): y first, then x


def _directions(path: np.ndarray, rows: _RowPlan) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit directions into and out of each sample (an open end borrows its one neighbour's)
    and the length of the step from the previous sample (0 at an open start)."""
    raw = path - path[rows.prv]
    step = np.hypot(raw[:, 0], raw[:, 1])
    unit = raw / np.maximum(step, 1e-12)[:, None]
    both = unit[rows.into_out]  # (one gather for the two)
    return both[0], both[1], step


def _normals(d_in: np.ndarray, d_out: np.ndarray) -> np.ndarray:
    t = _unit(d_in + d_out)
    return t[:, ::-1] * _LEFT


_LEFT = np.array([-1.0, 1.0])  # (y, x) * _LEFT: a direction turned a quarter


def _arc(step: np.ndarray, rows: _RowPlan) -> tuple[np.ndarray, np.ndarray]:
    """Arc length from each stroke's start, and each stroke's length (a closed one's includes
    its closing step, the step into its first sample)."""
    cum = (step * rows.begun).cumsum()  # (the method: `np.cumsum` is a Python wrapper of it)
    arc = cum - cum[rows.own_first]
    return arc, arc[rows.last] + step[rows.first]


def _half_widths(arc: np.ndarray, length: np.ndarray, width: Sequence[float],
                 taper: Sequence[Sequence[float]], closed: Sequence[bool], sid: np.ndarray
                 ) -> np.ndarray:
    """Half the width along each stroke: `width` / 2, easing down to MIN_TIP of it over each
    tapered end (`taper` (start, end) fractions of the length; a closed stroke has no ends)."""
    # per stroke: where each end's distance starts (an untapered end infinitely far, so its
    # ease is 1), how far the taper reaches, half the width; then gathered for every sample.
    # The few strokes' numbers are Python floats (the same IEEE arithmetic as NumPy's, without
    # a call per step on arrays of a handful)
    table = []
    for ln, w, (start, end), shut in zip(length.tolist(), width, taper, closed):
        ln = max(ln, 1e-9)
        if shut:
            start = end = 0.0
        table.append((0.0 if start > 0 else math.inf, (0.0 if end > 0 else math.inf) + ln,
                      max(start * ln, 1e-12), max(end * ln, 1e-12), 0.5 * w))
    row = np.array(table).reshape(-1, 5)[sid]  # (S, 5), even for no strokes
    reach = (arc[:, None] * _FROM_EACH_END + row[:, :2]) / row[:, 2:4]
    # the ease rises with u, so the nearer end's is the smaller: one ease a sample, not two
    u = _clip(np.minimum(reach[:, 0], reach[:, 1]), 0.0, 1.0)
    ease = MIN_TIP + (1 - MIN_TIP) * np.sin(u * (np.pi / 2)) ** 0.7
    return row[:, 4] * np.minimum(1.0, ease)


_FROM_EACH_END = np.array([1.0, -1.0])  # the arc from the start, and (added to the length) to the end


def _offset(path: np.ndarray, half: np.ndarray, d_in: np.ndarray, d_out: np.ndarray,
            step: np.ndarray, rows: _RowPlan) -> tuple[np.ndarray, np.ndarray]:
    """The two edges `half` away on either side, mitred (limit 2), stacked (2, N, 2): left
    (path + offset), right (path - offset); and where the ribbon folds."""
    tangent = _unit(d_in + d_out)
    normal = tangent[:, ::-1] * _LEFT
    # both row dots with d_out at once (the tangent's, and the turn's: d_in's)
    prod = np.concatenate([tangent, d_in]).reshape(2, -1, 2) * d_out
    dots = prod[..., 0] + prod[..., 1]
    cos_half = _clip(dots[0], 0.5, 1.0)  # miter limit 2
    offset = normal * (half / cos_half)[:, None]
    # A sample is a fold where the turn is so sharp against the width that an edge would run
    # backwards; the ribbon is cut there and the joint covered by a disc.
    turn = dots[1]
    seg_len = step[rows.nxt]
    fold = ((turn < 0.5) | (half > 0.9 * seg_len) & (turn < 0.95)) & rows.inner
    return path + offset * _SIDES, fold


_SIDES = np.array([1.0, -1.0])[:, None, None]  # x - y is x + (-y) exactly: the same bits


def _wave(arc: np.ndarray, sid: np.ndarray, amp: np.ndarray, seed, period: float) -> np.ndarray:
    """A smooth sideways wander per stroke: two incommensurate sines with seeded phases."""
    n = len(amp)
    seeds = np.arange(n) if seed is None else np.asarray(seed, dtype=np.int64)
    phase = (np.outer(seeds, [0.618034, 0.414214]) % 1.0) * 2 * np.pi
    ph = phase[sid]
    k = 2 * np.pi / period
    w = 0.75 * np.sin(arc * k + ph[:, 0]) + 0.25 * np.sin(arc * (2.3 * k) + ph[:, 1])
    return amp[sid] * w


def _clip(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """`np.clip` without its dispatch (a few microseconds a call, on arrays this small)."""
    return np.minimum(np.maximum(x, lo), hi)


def _points(points) -> np.ndarray:
    """`points` as an (n, 2) float array: a cartoon's lines already are, and are passed on
    without a call (a frame of the mouth tessellates a few lines; each call costs more than
    its work)."""
    if type(points) is np.ndarray and points.dtype == np.float64 and points.ndim == 2 \
            and points.shape[1] == 2:
        return points
    return np.asarray(points, dtype=np.float64).reshape(-1, 2)


def _per_stroke(values, n: int) -> list[float]:
    """`values` (one number per stroke, or one for all) as `n` Python numbers: the few strokes'
    numbers are worked in Python (`_half_widths`), so a list given stays a list."""
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if not isinstance(values, (list, tuple)):
        return [float(values)] * n
    if len(values) == 1 and n != 1:
        return list(values) * n
    if len(values) != n:
        raise ValueError(f"{len(values)} values for {n} strokes")
    return list(values)


def _pairs(values, n: int) -> list[tuple[float, float]]:
    """`values` (a (start, end) pair per stroke, or one pair for all) as `n` pairs."""
    if isinstance(values, np.ndarray):
        values = values.tolist()
    values = list(values)
    if len(values) == 2 and not isinstance(values[0], (list, tuple)):
        values = [values]
    pairs = [(float(a), float(b)) for a, b in values]
    if len(pairs) == 1 and n != 1:
        return pairs * n
    if len(pairs) != n:
        raise ValueError(f"{len(pairs)} tapers for {n} strokes")
    return pairs


def _positive(poly: np.ndarray) -> np.ndarray:
    return poly if signed_area(poly) >= 0 else poly[::-1]


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.hypot(v[:, 0], v[:, 1])[:, None]
    return v / np.maximum(norm, 1e-12)


def polylines_cross(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether polylines `a` (N, 2) and `b` (M, 2) cross or touch (a segment of each meets)."""
    lo, hi = np.maximum(a.min(0), b.min(0)), np.minimum(a.max(0), b.max(0))
    if (lo > hi).any():
        return False
    a0, a1, b0, b1 = a[:-1], a[1:], b[:-1], b[1:]
    # only the segments that reach into the boxes' overlap can meet
    ka = ((np.maximum(a0, a1) >= lo) & (np.minimum(a0, a1) <= hi)).all(1)
    kb = ((np.maximum(b0, b1) >= lo) & (np.minimum(b0, b1) <= hi)).all(1)
    if not ka.any() or not kb.any():
        return False
    p, r = a0[ka][:, None], (a1 - a0)[ka][:, None]
    q, t = b0[kb][None], (b1 - b0)[kb][None]

    def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    den = cross(r, t)
    with np.errstate(divide="ignore", invalid="ignore"):
        u, v = cross(q - p, t) / den, cross(q - p, r) / den
    return bool(np.any((den != 0) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)))
