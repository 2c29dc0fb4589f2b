"""The batched stroke geometry and the look (styles, fills) the renderer and SVG share."""

from __future__ import annotations

import numpy as np

import pytest

from pictoon.protocol.geometry import (Strokes, catmull_rom, line_ribbons, polygons,
                                       signed_area, split_strokes, strokes)
from pictoon.protocol.look import resolve


def test_a_batch_equals_its_strokes_one_by_one(sample):
    lines = [ln for _, ln in sample.lines()]
    ctrl, width, taper, closed = [], [], [], []
    for ln in lines:
        for s in split_strokes(ln.points, ln.closed, ln.splits):
            ctrl.append(s)
            width.append(ln.width)
            taper.append(ln.taper)
            closed.append(ln.closed)
    batch = strokes(ctrl, width, taper, closed, samples=10)
    k = 0
    for ln in lines:
        for rib in line_ribbons(ln.points, ln.width, ln.taper, ln.closed, ln.splits, samples=10):
            mine = batch.ribbon(k)
            assert len(mine.pieces) == len(rib.pieces)
            for (l1, r1), (l2, r2) in zip(mine.pieces, rib.pieces):
                np.testing.assert_allclose(l1, l2)
                np.testing.assert_allclose(r1, r2)
            np.testing.assert_allclose(mine.discs, rib.discs)
            k += 1
    assert k == batch.count


def test_outlines_of_a_batch_are_its_ribbons_polygons():
    """`outline_polygons` outlines every open stroke that does not fold in one step; it must
    give what each stroke's ribbon gives, one by one (closed strokes and folds included)."""
    rng = np.random.default_rng(3)
    ctrl = [rng.normal(0, 30, (n, 2)) for n in (2, 3, 5, 8, 4, 6, 3)]
    ctrl.append(np.array([[20, 20], [60, 60], [100, 20]], float))  # a hairpin: it folds
    closed = [False, False, True, False, True, False, False, False]
    width = [9, 2, 12, 5, 30, 4, 6, 40]
    for samples in (12, None):
        st = strokes(ctrl, width, [(0.3, 0.2)] * 8, closed, samples=samples, spacing=2.0)
        assert st.fold.any() and (~st.closed & ~np.logical_or.reduceat(
            st.fold, st.start[:-1])).sum() >= 4  # both paths are taken
        got = st.outline_polygons()
        for k in range(st.count):
            want = polygons(st.ribbon(k))
            assert len(got[k]) == len(want)
            for a, b in zip(got[k], want):
                np.testing.assert_array_equal(a, b)


def test_outlines_where_nothing_folds_are_the_ribbons_polygons():
    """A batch where nothing folds (a talking mouth's usual frame) takes its discs and simple
    strokes from the row plan, and its edges as `strokes` stacked them: the polygons must be
    each stroke's ribbon's, bit for bit, and those of the same arrays given without them."""
    def arc(n, radius, span, x):
        a = np.linspace(0.0, span, n)
        return np.stack([x + radius * np.cos(a), radius * np.sin(a)], axis=1)

    ring = 2 * np.pi
    ctrl = [arc(2, 40, 1.0, 0), arc(4, 40, ring * 3 / 4, 100), arc(7, 60, 2.0, 200),
            arc(3, 30, ring * 2 / 3, 300), arc(5, 50, 1.5, 400)]
    closed = [False, True, False, True, False]
    for samples in (12, None):
        st = strokes(ctrl, [0.5, 1.0, 0.8, 0.3, 1.2], [(0.3, 0.2)] * 5, closed, samples=samples)
        assert not st.fold.any() and st.closed.any() and not st.closed.all()
        bare = Strokes(st.path, st.half, st.left.copy(), st.right.copy(), st.arc, st.fold,
                       st.start, st.closed, st.length)  # no plan or stacked edges kept
        got, again = st.outline_polygons(), bare.outline_polygons(12)
        for k in range(st.count):
            want, want12 = polygons(st.ribbon(k)), polygons(st.ribbon(k), 12)
            assert [len(p) for p in got[k]] == [len(p) for p in want]
            assert len(want) == (2 if st.closed[k] else 3)  # closed: two halves; open: one, two discs
            for a, b in zip(got[k] + again[k], want + want12):
                np.testing.assert_array_equal(a, b)


def test_open_ends_are_the_centripetal_curve_through_reflected_points():
    """An open curve's end segments run as if one more point lay beyond each end, the end
    point's neighbour reflected through it (Barry and Goldman's pyramid, computed here)."""
    def pyramid(p0, p1, p2, p3, u, alpha=0.5):
        t1 = np.hypot(*(p1 - p0)) ** alpha
        t2 = t1 + np.hypot(*(p2 - p1)) ** alpha
        t3 = t2 + np.hypot(*(p3 - p2)) ** alpha
        t = t1 + u * (t2 - t1)

        def lerp(a, b, ta, tb):
            return (tb - t) / (tb - ta) * a + (t - ta) / (tb - ta) * b

        a1, a2, a3 = lerp(p0, p1, 0.0, t1), lerp(p1, p2, t1, t2), lerp(p2, p3, t2, t3)
        return lerp(lerp(a1, a2, 0.0, t2), lerp(a2, a3, t1, t3), t1, t2)

    pts = np.array([[0.0, 0.0], [30.0, 12.0], [45.0, 50.0], [90.0, 40.0]])
    curve = catmull_rom(pts, samples=6)
    u = np.arange(6) / 6
    first = np.array([pyramid(2 * pts[0] - pts[1], pts[0], pts[1], pts[2], x) for x in u])
    last = np.array([pyramid(pts[1], pts[2], pts[3], 2 * pts[3] - pts[2], x) for x in u])
    np.testing.assert_allclose(curve[:6], first, atol=1e-9)
    np.testing.assert_allclose(curve[12:18], last, atol=1e-9)
    np.testing.assert_allclose(curve[-1], pts[-1], atol=1e-12)


def test_spacing_samples_by_chord_length():
    pts = np.array([[0.0, 0], [100, 0], [110, 0]])
    st = strokes([pts], [2.0], [(0, 0)], [False], samples=None, spacing=5.0)
    assert len(st.path) == 20 + 2 + 1  # 100/5 samples, the minimum 2 for the short one, the end
    np.testing.assert_allclose(st.path[[0, 20, -1]], pts)
    assert st.length[0] == np.float64(110.0)


def test_wobble_is_smooth_small_and_the_same_every_time():
    pts = np.array([[0.0, 0], [100, 10], [200, 0], [300, 10]])
    kw = dict(samples=None, spacing=1.0, seed=[7], period=90.0)
    a = strokes([pts], [4.0], [(0.3, 0.3)], [False], wobble=1.0, **kw)
    b = strokes([pts], [4.0], [(0.3, 0.3)], [False], wobble=1.0, **kw)
    plain = strokes([pts], [4.0], [(0.3, 0.3)], [False], **kw)
    np.testing.assert_array_equal(a.path, b.path)
    off = np.linalg.norm(a.path - plain.path, axis=1)
    assert 0.3 < off.max() <= 1.0 + 1e-9
    off = (a.path - plain.path)[:, 1]  # sideways (the line runs along x), signed
    assert np.abs(np.diff(off, 2)).max() < 0.05  # smooth: no jitter from sample to sample


def test_fill_regions_follow_the_parts(sample):
    drawing = resolve(sample, "ink")
    kinds = [kind for _, kind, _ in drawing.fills]
    assert [k for i, k in enumerate(kinds) if not i or k != kinds[i - 1]] == ["skin", "hair", "lips", "mouth"]
    assert kinds.count("skin") <= 3  # the face's, and a strip beside a cheek the hair hugs
    regions = {kind: poly for _, kind, poly in drawing.fills[::-1]}  # the first of each kind
    jaw = sample.parts["face"].line("contour").points
    top = regions["skin"][:, 1].min()
    assert top < sample.landmarks[19, 1] - 40  # the cranium dome rises above the brows
    assert regions["skin"][:, 1].max() >= jaw[:, 1].max() - 1
    lip = sample.mouth.lip
    outer = catmull_rom(lip[:12], closed=True)
    np.testing.assert_allclose(regions["lips"].min(0), outer.min(0), atol=1.5)
    np.testing.assert_allclose(regions["lips"].max(0), outer.max(0), atol=1.5)
    assert resolve(sample, "ink", fills=False).fills == []


def test_pen_is_thinner_and_pencil_leaves_lip_lines_steady(sample):
    ink, pen, pencil = (resolve(sample, s) for s in ("ink", "pen", "pencil"))
    assert pen.strokes.half.max() < 0.5 * ink.strokes.half.max()
    for k in range(pencil.strokes.count):
        part, line = pencil.lines[pencil.stroke_line[k]]
        plain = resolve(sample, "ink", spacing=1.5)
        if line.lip_indices is not None:
            np.testing.assert_allclose(pencil.stroke_path(k), plain.stroke_path(k))


def test_fills_ignore_detail_lines_and_half_drawn_lips(sample):
    from pictoon.protocol.cartoon import Line
    before = {kind: poly for _, kind, poly in resolve(sample, "ink").fills[::-1]}
    jaw = sample.parts["face"].line("contour").points
    sample.parts["face"].lines.append(Line("ear", jaw[[14, 15, 16]] + [12, 0], width=2.0))
    sample.parts["mouth"].line("upper_lip").on = False
    fills = resolve(sample, "ink").fills
    after = {kind: poly for _, kind, poly in fills[::-1]}  # the first of each kind
    ear = catmull_rom(jaw[[14, 15, 16]] + [12, 0])  # a detail, not the outline, but the face's
    gap = lambda poly: np.linalg.norm(ear[:, None] - poly[None], axis=-1).min(axis=1).max()  # noqa: E731
    assert gap(after["skin"]) < 2.5 and len(after["skin"]) > len(before["skin"]) - 40  # skin
    own = [poly for _, kind, poly in fills[1:] if kind == "skin" and gap(poly) < 2.5]
    assert len(own) == 1 and len(own[0]) > len(ear)  # takes it in; its own skin along the jaw
    assert "lips" not in after  # no colour where the lip outline is not drawn
    assert "mouth" in after and "hair" in after


def _crossings(poly: np.ndarray) -> int:
    """How many pairs of non-adjacent edges of a closed polygon cross."""
    p, q = poly, np.roll(poly, -1, axis=0)

    def turn(a, b, c):  # [i, j]: the turn from edge i's start to its end, then to point c[j]
        d, e = b - a, c[None, :, :] - a[:, None, :]
        return np.sign(d[:, None, 0] * e[..., 1] - d[:, None, 1] * e[..., 0])

    straddles = turn(p, q, p) * turn(p, q, q) < 0  # edge j's ends lie either side of edge i
    cross = straddles & straddles.T
    n = len(poly)
    i, j = np.triu_indices(n, 2)
    apart = ~((i == 0) & (j == n - 1))
    return int(cross[i[apart], j[apart]].sum())


def test_hair_fill_is_one_simple_region_whatever_the_stroke_order(sample):
    from pictoon.protocol.cartoon import Line
    hair = sample.parts["hair"]
    back, fringe = hair.line("back"), hair.line("fringe")
    clean = {kind: poly for _, kind, poly in resolve(sample, "ink").fills}["hair"]
    assert _crossings(clean) == 0
    # strokes reversed and out of order, plus a notch in the hairline (a short piece whose
    # span the fringe already covers) and the back split in two
    mid = len(back.points) // 2
    notch = fringe.points[1:3] + [0.0, -6.0]
    hair.lines[:] = [Line("fringe", fringe.points[::-1], width=fringe.width),
                     Line("back_2", back.points[mid:][::-1], width=back.width),
                     Line("fringe_2", notch, width=fringe.width),
                     Line("back", back.points[:mid + 1], width=back.width)]
    region = {kind: poly for _, kind, poly in resolve(sample, "ink").fills}["hair"]
    assert _crossings(region) == 0
    assert abs(signed_area(region)) == pytest.approx(abs(signed_area(clean)), rel=0.05)
    # a bald head (no hairline): its outline is drawn and closes the skin, but no hair colour
    hair.lines[:] = [back]
    kinds = [kind for _, kind, _ in resolve(sample, "ink").fills]
    assert "hair" not in kinds and "skin" in kinds
