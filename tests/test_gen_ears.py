"""Ears read from the photo and drawn as ears, and a face's fills without paper between them.

Before `generator/ears.py` the ears were the expected sketch's: a flat stroke along the jaw from
its top landmark, and each ear's skin closed by its chord, the face's at the jaw's top: the
GRID speaker's ears (clearly visible) read as seams, thin strips of paper beside the ears
between the face's fill and the hair's."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import ndimage

from pictoon.generator import ears
from pictoon.generator.hair_model import to_face
from pictoon.generator.line_template import FaceFrame
from pictoon.protocol.face import interocular
from pictoon.protocol.look import rgb as hex_rgb
from pictoon.protocol.look import theme as named_theme

PHOTOS = ("grid-sbia1a", "grid-lrwp9a")  # everyday frames, ears in view
PORTRAITS = ("B001276", "C000127")  # training portraits: long hair beside the cheeks


@pytest.fixture(scope="module")
def cartoons():
    """The cartoons of `PHOTOS` and `PORTRAITS` (the default style), by name."""
    from everyday import DATA
    from gen_fixtures import portrait
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style

    make = Cartoonizer(resolve_style(None))
    paths = {**{n: DATA / f"{n}.jpg" for n in PHOTOS}, **{n: portrait(n) for n in PORTRAITS}}
    return {n: make(*load_photo(p)).cartoon for n, p in paths.items()}


def seams(image: np.ndarray, paper: str) -> np.ndarray:
    """The paper-coloured pixels of `image` (h, w, 3) uint8 that fills enclose in holes nowhere 7
    pixels wide, (h, w) bool: seams between fills (a wider hole is backdrop the hair frames,
    between a neck and the hair hanging beside it)."""
    is_paper = np.abs(image.astype(float) - 255 * np.array(hex_rgb(paper))).max(axis=2) < 12
    holes = ndimage.binary_fill_holes(~is_paper) & is_paper
    label, _ = ndimage.label(holes)
    wide = np.unique(label[ndimage.binary_opening(holes, structure=np.ones((7, 7), bool))])
    return holes & ~np.isin(label, wide[wide > 0])


@pytest.mark.parametrize("theme", ["colour", "sepia"])
def test_no_paper_seams_inside_the_head(cartoons, theme):
    """At 600 px, no strip of paper between the fills (the mouth left out: its teeth are
    paper-white on purpose; the night theme's hair strands are shaded within a few levels of its
    paper, so they would read as paper here)."""
    from pictoon.render import render_image

    for name, cartoon in cartoons.items():
        shut = replace(cartoon, parts={k: p for k, p in cartoon.parts.items() if k != "mouth"})
        thin = seams(render_image(shut, 600, "ink", theme), named_theme(theme).paper)
        assert thin.sum() == 0, f"{name}: {thin.sum()} pixels of paper seams inside the head"


def test_a_visible_ear_is_drawn_as_an_ear(cartoons):
    """The GRID speaker's ears: on, a C standing out from the jaw (its middle 0.08-0.35
    inter-ocular distances out, its top above the lobe and near the jaw's top), on the
    photo's ear (the reference person mask), and an inner curl from the lobe inside the rim."""
    from everyday import sample

    c = cartoons["grid-sbia1a"]
    truth = sample("grid-sbia1a")
    frame = FaceFrame.of(c.landmarks)
    person = ndimage.binary_dilation(truth.person, iterations=2)
    for ln in c.parts["face"].lines:
        if ln.name not in ears.SIDES:
            continue
        side = ears.SIDES[ln.name]
        assert ln.on, ln.name
        assert ln.splits == (len(ears.RIM) - 1,)
        rim, curl = ln.points[:len(ears.RIM)], ln.points[len(ears.RIM) - 1:]
        f_rim, f_curl = to_face(frame, rim), to_face(frame, curl)
        jaw = to_face(frame, c.landmarks[list(ears.JAW[side])])
        out = side * (f_rim[:, 0] - ears.jaw_x(jaw, f_rim[:, 1]))
        assert 0.08 <= out[1:-1].max() <= 0.35, (ln.name, out)
        assert out[2] > out[0] and out[2] > out[-1]  # bulges: a C, not a stroke along the jaw
        assert f_rim[0, 1] < f_rim[-1, 1] and f_rim[0, 1] <= jaw[0, 1] + 0.15
        xy = np.round(rim).astype(int)
        assert person[xy[:, 1], xy[:, 0]].all(), f"{ln.name} off the photo's ear"
        inner = side * (f_curl[1:, 0] - ears.jaw_x(jaw, f_curl[1:, 1]))
        assert (inner < np.interp(f_curl[1:, 1], f_rim[:, 1], out)).all()  # inside the rim
        assert (inner > 0).all()


def test_ears_follow_the_mask():
    """Synthetic masks: skin beside the jaw at ear height gives an ear on each side, the same
    place under hair none; a strip too short (a gap in a lock of hair) none either."""
    from gen_fixtures import rgb
    from pictoon.generator.landmarks import LandmarkDetector

    lm = LandmarkDetector().find(rgb("A000357")).points
    h, w = 400, 400
    frame = FaceFrame.of(lm)
    ys, xs = np.mgrid[:h, :w]
    f = to_face(frame, np.stack([xs, ys], axis=-1))
    iod = interocular(lm)
    beside = np.zeros((h, w), bool)
    for side in (-1, 1):  # up to 0.18 iods beyond each side's jaw, from the brows to the lobe
        jaw = to_face(frame, lm[list(ears.JAW[side])])
        out = side * (f[..., 0] - ears.jaw_x(jaw, f[..., 1].ravel()).reshape(h, w))
        beside |= (out > -0.3) & (out < 0.18) & (f[..., 1] > -0.25) & (f[..., 1] < 0.7)
    found = {n: ears.fit(beside, lm, s) for n, s in ears.SIDES.items()}
    assert all(found.values())
    for fit in found.values():
        assert fit.lobe - fit.top > 0.5
        assert np.ptp(fit.points[:, 1]) > 0.5 * iod
    assert not any(ears.fit(np.zeros((h, w), bool), lm, s) for s in ears.SIDES.values())
    short = beside & (f[..., 1] > 0.45)
    assert not any(ears.fit(short, lm, s) for s in ears.SIDES.values())


def test_ear_region_closes_along_the_jaw():
    """An ear's fill runs back along the jaw between its ends, not across its chord, and the
    face's outline takes the ear in place of the jaw's stretch beside it."""
    from pictoon.protocol.regions import ear_region, with_ears

    t = np.linspace(0, np.pi, 60)
    jaw = np.stack([100 - 80 * np.cos(t), 100 + 100 * np.sin(t)], axis=1)  # a U, left end first
    rim = np.array([[20.0, 90.0], [8.0, 100.0], [6.0, 120.0], [12.0, 140.0], [23.0, 150.0]])
    region = ear_region(jaw, rim)
    assert len(region) > len(rim) + 2  # closed along the jaw's points, not its chord
    import cv2

    img = np.zeros((260, 260), np.uint8)
    cv2.fillPoly(img, [np.round(region).astype(np.int32)], 1)
    assert img[120, 18] == 1  # between the rim and the jaw
    outline = with_ears(jaw, [rim])
    assert np.allclose(outline[0], rim[0]) and len(outline) < len(jaw) + len(rim)


def crossings(polygon: np.ndarray) -> int:
    """How many pairs of non-neighbouring edges of the closed `polygon` (n, 2) cross."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    d = b - a
    w = a[None] - a[:, None]  # w[i, j] = a[j] - a[i]
    den = d[:, None, 0] * d[None, :, 1] - d[:, None, 1] * d[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * d[None, :, 1] - w[..., 1] * d[None, :, 0]) / den
        u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / den
    n = len(polygon)
    i, j = np.triu_indices(n, 2)
    keep = (j - i) % n != n - 1  # (the last edge and the first share a point)
    hit = (den != 0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    return int(hit[i[keep], j[keep]].sum())


def test_the_skin_closed_over_long_hair_does_not_cross_itself(cartoons):
    """The face's skin closed over the head's outline is a simple polygon: grid-lrwp9a's left lock
    hangs beside the neck below the jaw, and the chord from its end back up to the ear's top cut
    through the lock's outer edge; the triangulator then filled a sliver of skin outside the hair
    (against paper, past the lock's outline)."""
    from pictoon.protocol.look import resolve

    for name, cartoon in cartoons.items():
        skin = [poly for part, kind, poly in resolve(cartoon).fills if part == "face" and kind == "skin"]
        assert crossings(skin[0]) == 0, name
