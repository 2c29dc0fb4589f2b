"""The SVG export, checked in a real browser: Chromium must show our strokes where we put them."""

from __future__ import annotations

import numpy as np
from skimage.draw import polygon as fill_polygon
from skimage.io import imsave

from browser import screenshot_svg
from pictoon.protocol.geometry import line_ribbons, polygons
from pictoon.protocol.svg import save_svg, to_svg


def ink_mask(cartoon) -> np.ndarray:
    """Where our own geometry puts ink: the stroke polygons filled with scikit-image."""
    mask = np.zeros((cartoon.height, cartoon.width), bool)
    for _, line in cartoon.lines():
        if not line.on:
            continue
        for rib in line_ribbons(line.points, line.width, line.taper, line.closed, line.splits):
            for poly in polygons(rib):
                rr, cc = fill_polygon(poly[:, 1] - 0.5, poly[:, 0] - 0.5, mask.shape)
                mask[rr, cc] = True
    return mask


def test_chromium_draws_the_sample_svg_like_our_geometry(tmp_path, sample):
    svg = tmp_path / "sample.svg"
    save_svg(sample, svg)
    shot = screenshot_svg(svg, sample.width, sample.height)
    imsave(tmp_path / "chromium.png", shot)
    assert shot.shape[:2] == (sample.height, sample.width)
    dark = shot.mean(axis=2) < 128
    expected = ink_mask(sample)
    # the browser shows ink where we drew it, and nowhere else
    agree = (dark == expected).mean()
    assert agree > 0.995, f"only {agree:.4f} of pixels agree"
    assert dark.sum() > 0.5 * expected.sum()
    # and every part is visible
    for name, part in sample.parts.items():
        pts = part.control_points()
        x0, y0 = np.floor(pts.min(0)).astype(int) - 3
        x1, y1 = np.ceil(pts.max(0)).astype(int) + 3
        assert dark[max(y0, 0):y1, max(x0, 0):x1].any(), f"part {name} is missing"


def test_svg_leaves_out_lines_that_are_off(sample):
    line = sample.parts["nose"].line("tip")
    assert 'data-line="tip"' in to_svg(sample)
    line.on = False
    assert 'data-line="tip"' not in to_svg(sample)
