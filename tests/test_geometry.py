"""Stroke geometry: the curve passes its control points, tapers, and covers sharp turns."""

from __future__ import annotations

import numpy as np
from skimage.draw import polygon as fill_polygon

from pictoon.protocol.geometry import catmull_rom, line_ribbons, polygons, signed_area, taper_widths


def test_catmull_rom_interpolates_control_points():
    pts = np.array([[0, 0], [10, 5], [20, -5], [40, 0]], float)
    curve = catmull_rom(pts, samples=8)
    assert len(curve) == 3 * 8 + 1
    np.testing.assert_allclose(curve[::8], pts, atol=1e-9)


def test_centripetal_has_no_loop_on_uneven_spacing():
    # uniform Catmull-Rom makes a loop here; the centripetal one must not
    pts = np.array([[0, 0], [1, 1], [1.2, 1], [10, 0]], float)
    curve = catmull_rom(pts, samples=32)
    seg = np.diff(curve, axis=0)
    cross = seg[:-1, 0] * seg[1:, 1] - seg[:-1, 1] * seg[1:, 0]
    dots = np.einsum("ij,ij->i", seg[:-1], seg[1:])
    assert (dots > -1e-12).all(), "the curve reverses direction (a cusp or loop)"
    assert np.isfinite(cross).all()


def test_closed_curve_returns_to_start():
    ang = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    pts = np.stack([np.cos(ang), np.sin(ang)], 1) * 10
    curve = catmull_rom(pts, closed=True, samples=10)
    np.testing.assert_allclose(curve[0], curve[-1])
    np.testing.assert_allclose(curve[::10][:6], pts, atol=1e-9)


def test_taper_thins_both_ends_only():
    path = np.stack([np.linspace(0, 100, 101), np.zeros(101)], 1)
    w = taper_widths(path, 10.0, (0.3, 0.2))
    assert w[0] < 2 and w[-1] < 2
    assert np.allclose(w[35:75], 10.0)
    assert (np.diff(w[:31]) >= 0).all() and (np.diff(w[80:]) <= 0).all()
    assert np.allclose(taper_widths(path, 4.0, (0, 0)), 4.0)


def _raster(polys, size=120):
    img = np.zeros((size, size), bool)
    for p in polys:
        rr, cc = fill_polygon(p[:, 1], p[:, 0], (size, size))
        img[rr, cc] = True
    return img


def test_sharp_turn_is_fully_covered():
    # a hairpin: every point within width/2 of the centre line must be covered
    pts = np.array([[20, 20], [60, 60], [100, 20]], float)
    width = 12.0
    ribs = line_ribbons(pts, width, (0, 0), samples=40)
    polys = [p for r in ribs for p in polygons(r)]
    assert all(signed_area(p) >= 0 for p in polys)
    img = _raster(polys)
    centre = catmull_rom(pts, samples=40)
    yy, xx = np.mgrid[0:120, 0:120]
    grid = np.stack([xx.ravel(), yy.ravel()], 1).astype(float)
    d = np.min(np.linalg.norm(grid[:, None, :] - centre[None, ::2, :], axis=2), axis=1)
    inside = (d < width / 2 - 1.5).reshape(120, 120)
    assert img[inside].mean() > 0.99
    outside = (d > width / 2 + 2).reshape(120, 120)
    assert img[outside].mean() < 0.01


def test_face_geometry_measures_the_eyes_of_68_landmarks():
    from pictoon.protocol.face import eye_centres, interocular

    lm = np.zeros((68, 2))
    lm[36:42] = [[10, 20], [12, 20], [14, 20], [10, 22], [12, 22], [14, 22]]  # centre (12, 21)
    lm[42:48] = lm[36:42] + [30, 40]                                          # centre (42, 61)
    left, right = eye_centres(lm)
    np.testing.assert_allclose(left, [12, 21])
    np.testing.assert_allclose(right, [42, 61])
    assert interocular(lm) == 50.0


def test_along_reads_a_polyline_by_arc_length():
    from pictoon.protocol.geometry import along, arc_params

    pts = np.array([[0.0, 0], [10, 0], [10, 30]])
    np.testing.assert_allclose(arc_params(pts), [0, 0.25, 1])
    np.testing.assert_allclose(along(pts, arc_params(pts)), pts)
    np.testing.assert_allclose(along(pts, [0.5]), [[10, 10]])
    square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    np.testing.assert_allclose(arc_params(square, closed=True), [0, 0.25, 0.5, 0.75])
    np.testing.assert_allclose(along(square, [0.875, 0.999999], closed=True), [[0, 0.5], [0, 0]],
                               atol=1e-5)


def test_polylines_cross_finds_crossings_and_touches_only():
    from pictoon.protocol.geometry import polylines_cross

    a = np.array([[0.0, 0.0], [2.0, 2.0]])
    assert polylines_cross(a, np.array([[0.0, 2.0], [2.0, 0.0]]))  # an X
    assert polylines_cross(a, np.array([[1.0, 1.0], [3.0, 0.0]]))  # touching at an end
    assert not polylines_cross(a, np.array([[0.0, 1.0], [1.0, 2.0]]))  # parallel beside it
    assert not polylines_cross(a, np.array([[3.0, 0.0], [4.0, 5.0]]))  # boxes apart
