"""The OpenGL renderer, headless on EGL (Mesa llvmpipe here): pictures, styles, fills, sizes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree
from skimage.io import imread, imsave
from skimage.transform import resize

from pictoon.protocol.cartoon import Cartoon, Line, Part
from pictoon.protocol.geometry import catmull_rom
from pictoon.protocol.look import STROKES, THEMES, rgb
from pictoon.protocol.mouth import INNER_LOWER, NEUTRAL_LIP, onto_mouth
from pictoon.render import Renderer, render_image

DATA = Path(__file__).parent / "render_data"


def _diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a.astype(np.float64) - b.astype(np.float64)).mean(axis=2)


@pytest.mark.parametrize("style,theme", [("ink", "paper"), ("pencil", "colour")])
def test_sample_matches_the_stored_reference(sample, style, theme, tmp_path):
    image = render_image(sample, None, style, theme)
    imsave(tmp_path / "now.png", image)
    reference = imread(DATA / f"sample-{style}-{theme}.png")[..., :3]
    assert image.shape == reference.shape == (512, 512, 3)
    d = _diff(image, reference)
    # the same picture, up to rasteriser rounding at stroke edges
    assert d.mean() < 1.5, f"mean difference {d.mean():.2f}"
    assert (d > 60).mean() < 0.003


def test_ink_lies_where_the_geometry_puts_it(sample):
    from test_svg_browser import ink_mask
    dark = render_image(sample, None, "ink", "paper").mean(axis=2) < 128
    expected = ink_mask(sample)
    assert (dark == expected).mean() > 0.995
    assert dark.sum() > 0.6 * expected.sum()


def test_styles_differ_visibly(sample):
    images = {name: render_image(sample, None, name, "paper") for name in STROKES}
    names = list(images)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = _diff(images[a], images[b])
            assert (d > 40).sum() > 1500, f"{a} and {b} look alike"
    ink = {n: (255 - img.mean(axis=2)).sum() for n, img in images.items()}
    assert ink["pen"] < 0.7 * ink["ink"] < ink["brush"]  # thin pen, heavy brush
    # pencil grain: its strokes are broken into many grey levels, not solid ink
    pencil = images["pencil"].mean(axis=2)
    strokes = pencil[pencil < 240]
    assert np.std(strokes) > 25 and np.median(strokes) > 60


def test_fills_and_themes_colour_the_right_parts(sample):
    image = render_image(sample, None, "ink", "colour")
    theme = THEMES["colour"]

    def colour_at(x, y):
        return image[int(y), int(x)].astype(float) / 255

    lm = sample.landmarks
    cheek = (lm[2] + lm[30]) / 2
    lips = sample.mouth.lip
    lower_lip = (lips[9] + lips[18]) / 2  # between the outer and inner lower lip
    crown = np.array([256, 70])
    for where, kind in ((cheek, "skin"), (lower_lip, "lips"), (crown, "hair")):
        np.testing.assert_allclose(colour_at(*where), rgb(theme.fills[kind]), atol=0.03,
                                   err_msg=f"{kind} fill")
    np.testing.assert_allclose(colour_at(5, 5), rgb(theme.paper), atol=0.01)
    no_fill = render_image(sample, None, "ink", "colour", fills=False)
    np.testing.assert_allclose(no_fill[int(cheek[1]), int(cheek[0])] / 255, rgb(theme.paper), atol=0.01)


def test_open_mouth_shows_its_inside(sample):
    canon = NEUTRAL_LIP.copy()
    canon[list(INNER_LOWER), 1] += 0.25
    canon[[8, 9, 10], 1] += 0.25
    open_mouth = sample.with_lip(onto_mouth(canon, sample.mouth.lip))
    image = render_image(open_mouth, None, "ink", "colour")
    gap = open_mouth.mouth.lip[[14, 18]].mean(axis=0)
    np.testing.assert_allclose(image[int(gap[1]), int(gap[0])] / 255,
                               rgb(THEMES["colour"].fills["mouth"]), atol=0.03)


def test_resolution_independent(sample):
    small = render_image(sample, 256, "ink", "paper").astype(float) / 255
    big = render_image(sample, 1024, "ink", "paper").astype(float) / 255
    assert small.shape == (256, 256, 3) and big.shape == (1024, 1024, 3)
    down = resize(big, (256, 256), anti_aliasing=True)
    assert np.abs(down - small).mean() < 0.01


def test_size_fits_the_canvas_centred(sample):
    wide = render_image(sample, (640, 360), "ink", "paper")
    assert wide.shape == (360, 640, 3)
    dark = wide.mean(axis=2) < 128
    cols = np.flatnonzero(dark.any(axis=0))
    assert abs((cols[0] + cols[-1]) / 2 - 320) < 6  # centred horizontally
    assert not dark[:, :140].any() and not dark[:, -140:].any()  # letterboxed


def _hairpin(width: float) -> Cartoon:
    line = Line("pin", np.array([[20.0, 20], [60, 60], [100, 20]]), width=width, taper=(0, 0))
    return Cartoon(120, 120, {"face": Part("face", [line])})


def test_sharp_turn_is_covered_without_gaps():
    width = 12.0
    cartoon = _hairpin(width)
    dark = render_image(cartoon, 480, "ink", "paper").mean(axis=2) < 128  # 4x the canvas
    centre = catmull_rom(cartoon.parts["face"].lines[0].points, samples=400)
    yy, xx = (np.mgrid[0:480, 0:480] + 0.5) / 4
    d = cKDTree(centre).query(np.stack([xx.ravel(), yy.ravel()], 1))[0].reshape(480, 480)
    assert dark[d < width / 2 - 0.5].mean() > 0.999
    assert dark[d > width / 2 + 1.0].mean() < 0.001


def test_edges_are_antialiased(sample):
    grey = render_image(sample, None, "ink", "paper").mean(axis=2)
    edge = (grey > 20) & (grey < 235)
    assert edge.sum() > 0.3 * (grey < 128).sum()  # soft edges, not a hard black-and-white cut


def test_one_renderer_draws_many_frames(sample):
    with Renderer((256, 256)) as r:
        still = r.render(sample).copy()
        canon = NEUTRAL_LIP.copy()
        canon[list(INNER_LOWER), 1] += 0.3
        talking = r.render(sample.with_lip(onto_mouth(canon, sample.mouth.lip))).copy()
        again = r.render(sample)
    assert np.array_equal(still, again)
    mouth = slice(140, 180), slice(80, 176)
    assert _diff(still[mouth], talking[mouth]).mean() > 2
    assert np.array_equal(still, render_image(sample, 256, supersample=1))


def test_an_empty_cartoon_is_blank_paper():
    image = render_image(Cartoon(64, 48, {}), None, "ink", "night")
    assert image.shape == (48, 64, 3)
    np.testing.assert_allclose(image / 255, np.broadcast_to(rgb(THEMES["night"].paper), image.shape),
                               atol=0.01)
