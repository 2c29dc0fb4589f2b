"""The renderer and the SVG export draw one picture: our PNG against Chromium's rendering of our SVG."""

from __future__ import annotations

import numpy as np
import pytest
from skimage.io import imsave

from browser import screenshot_svg
from pictoon.protocol.svg import save_svg, to_svg
from pictoon.render import render_image


@pytest.mark.parametrize("style,theme,bound", [
    ("ink", "paper", 1.0),    # solid styles: the same outlines, so only edge rounding differs
    ("pen", "colour", 1.0),
    ("pencil", "night", 3.0),  # textured styles: SVG shows them as flat ink of the mean tone
])
def test_png_matches_chromium_showing_the_svg(sample, tmp_path, style, theme, bound):
    svg = tmp_path / f"{style}-{theme}.svg"
    save_svg(sample, svg, theme=theme, strokes=style)
    shot = screenshot_svg(svg, sample.width, sample.height)
    ours = render_image(sample, None, style, theme)
    imsave(tmp_path / "chromium.png", shot)
    imsave(tmp_path / "ours.png", ours)
    d = np.abs(shot.astype(float) - ours.astype(float)).mean(axis=2)
    assert d.mean() < bound, f"mean pixel difference {d.mean():.2f} (bound {bound})"
    assert (d > 100).mean() < 0.002, "whole regions differ"


def test_svg_names_its_fills_and_theme(sample):
    text = to_svg(sample, theme="colour")
    assert 'data-fill="skin"' in text and 'data-fill="hair"' in text and 'data-fill="lips"' in text
    assert 'fill="#fbf6ee"' in text  # the theme's paper
    assert "data-fill" not in to_svg(sample, theme="paper")
    assert "data-fill" not in to_svg(sample, theme="colour", fills=False)
    assert 'fill-opacity' in to_svg(sample, strokes="pencil")
