"""The cartoon's own hair and skin colours, sampled from real photos, and how themes use them."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from gen_fixtures import rgb
from photo_light import CASTS, Light
from pictoon.generator import hair_mask, light
from pictoon.generator.colours import photo_colours
from pictoon.generator.landmarks import default_detector
from pictoon.generator.style import resolve_style
from pictoon.protocol.look import THEMES, resolve


def _lab(colour: str) -> np.ndarray:
    c = np.array([[[int(colour[i:i + 2], 16) for i in (1, 3, 5)]]], np.float32) / 255
    return cv2.cvtColor(c, cv2.COLOR_RGB2LAB)[0, 0]


@pytest.fixture(scope="module")
def colours():
    model, detector = resolve_style(None).hair_model, default_detector()

    def of(photo: np.ndarray) -> dict[str, str]:
        lm = detector.find(photo).points
        return photo_colours(photo, hair_mask.segment(photo, lm, model), lm)
    return of


def test_grey_hair_comes_out_grey_and_dark_hair_dark(colours):
    grey, dark = colours(rgb("A000361")), colours(rgb("A000367"))  # silver hair; near-black
    g, d = _lab(grey["hair"]), _lab(dark["hair"])
    assert g[0] > 65 and np.hypot(g[1], g[2]) < 12, grey
    assert d[0] < 45, dark
    for c in (grey, dark):  # skin: a light, warm flat colour, lighter than the hair here
        s = _lab(c["skin"])
        assert s[0] > 75 and s[2] > 5 and s[0] > _lab(c["hair"])[0]


def test_dark_skin_stays_brown_and_light_skin_light(colours):
    dark, light = _lab(colours(rgb("C001067"))["skin"]), _lab(colours(rgb("D000388"))["skin"])
    assert dark[0] < 68 and light[0] > 85 and light[0] - dark[0] > 20, (dark, light)
    # not orange: no more yellow than the photo's own skin has relative to its red
    assert dark[2] < 1.5 * dark[1] + 8, dark


def _delta_e(a: str, b: str) -> float:
    from skimage.color import deltaE_ciede2000

    return float(deltaE_ciede2000(_lab(a).astype(float), _lab(b).astype(float)))


DIM = Light("dim room", gain=0.2, noise=3.0, seed=5)
"""A fifth of the light and sensor noise: today's fill of such a copy was 24 Delta E off."""
TUNGSTEN = Light("tungsten", cast=CASTS["tungsten"])


@pytest.mark.parametrize("name", ["A000367", "B000461"])  # held-out portraits
def test_a_darkened_copy_gives_nearly_the_originals_fills(colours, name):
    """Under a fifth of the light (and noise) the skin comes within 12 Delta E 2000 of the
    original's fill (it was 24 off without the correction, the shade of a dim room)."""
    photo = rgb(name)
    original, dim = colours(photo), colours(DIM.apply(photo))
    assert _delta_e(original["skin"], dim["skin"]) < 12, (original, dim)
    assert _lab(dim["skin"])[0] <= _lab(original["skin"])[0] + 2  # lifted, never past it


def test_a_dark_skinned_portrait_is_not_lightened(colours):
    """Dark skin on a dark backdrop (held-out C001067: its brightest pixels are dim) is not a dim
    room: its fill stays within 2 L of today's uncorrected fill, and its dimmed and tinted copies
    come out no more than 3 L lighter than that."""
    photo = rgb("C001067")
    seg_lm = default_detector().find(photo).points
    seg = hair_mask.segment(photo, seg_lm, resolve_style(None).hair_model)
    as_is = _lab(photo_colours(photo, seg, seg_lm, light.Correction())["skin"])[0]
    assert abs(_lab(colours(photo)["skin"])[0] - as_is) < 2
    for lt in (DIM, TUNGSTEN):
        assert _lab(colours(lt.apply(photo))["skin"])[0] < as_is + 3, lt.name


@pytest.mark.parametrize("name", ["A000367", "B000461"])
def test_a_tinted_copys_skin_is_not_tinted(colours, name):
    """Under tungsten light (a daylight white balance) the skin keeps less than half the yellow
    the light adds to it uncorrected (b* +13 to +16 here), and its colour stays within 10 Delta E
    of the original's."""
    photo, warm = rgb(name), TUNGSTEN.apply(rgb(name))
    lm = default_detector().find(warm).points
    seg = hair_mask.segment(warm, lm, resolve_style(None).hair_model)
    tinted = _lab(photo_colours(warm, seg, lm, light.Correction())["skin"])[2]
    original, corrected = _lab(colours(photo)["skin"]), _lab(colours(warm)["skin"])
    assert tinted - original[2] > 10  # the light does tint it
    assert corrected[2] - original[2] < 0.5 * (tinted - original[2]), (original, corrected, tinted)
    assert _delta_e(colours(photo)["skin"], colours(warm)["skin"]) < 10


def test_the_everyday_dark_frames_colours_are_the_frames(colours):
    """The everyday set's `grid-brbk7n-dark` (exposure x 0.12 and noise: a dark grey-brown skin
    before, 31 Delta E off) gives skin and hair within 10 Delta E of the real frame's."""
    import everyday

    real, dark = colours(everyday.sample("grid-brbk7n").rgb), colours(everyday.sample("brbk7n-dark").rgb)
    for part in ("skin", "hair"):
        assert _delta_e(real[part], dark[part]) < 10, (part, real, dark)


def test_an_over_exposed_copys_silver_hair_stays_grey(colours):
    """Held-out A000361 made 2.2 times brighter: darkened back, its silver hair keeps a grey fill
    (chroma under 12; keeping every pixel's over-exposed a, b gave a brownish 15.9) within
    12 Delta E of the original's (16.3 before)."""
    photo = rgb("A000361")
    original, bright = colours(photo), colours(Light("very bright", gain=2.2).apply(photo))
    lab = _lab(bright["hair"])
    assert np.hypot(lab[1], lab[2]) < 12, bright
    assert _delta_e(original["hair"], bright["hair"]) < 12, (original, bright)


def test_a_good_photo_is_left_as_it_is():
    """A well-exposed photo under daylight white balance gets no correction at all."""
    photo = rgb("B000461")
    lm = default_detector().find(photo).points
    assert light.measure(photo, lm) == light.Correction()


def _hair_pixels(photo: np.ndarray) -> np.ndarray:
    """The Lab pixels `photo_colours` samples the hair from."""
    from pictoon.generator.colours import inner
    from pictoon.generator.line_template import FaceFrame

    lm = default_detector().find(photo).points
    seg = hair_mask.segment(photo, lm, resolve_style(None).hair_model)
    return light.measure(photo, lm).lab(photo)[inner(seg.hair, FaceFrame.of(lm))]


def test_a_blond_heads_fill_is_as_light_as_its_lit_strands(colours):
    """Held-out B000711's blond hair: its median is mostly the shaded strands, and the fill made
    from it alone was 5 L darker than the hair looks (by eye its 80th lightness percentile); the
    fill is now lighter than that by more than 3 L and no darker than the lit strands (within
    1.5 L: the person mask's second, cut framing of a tight crop moved its hair mask, and the fill
    came out 1.01 L under the strands, where the median alone is 5 L under)."""
    from pictoon.generator.colours import hair_tone, lit_strands

    pix = _hair_pixels(rgb("B000711"))
    fill = _lab(colours(rgb("B000711"))["hair"])[0]
    assert fill > hair_tone(np.median(pix, axis=0))[0] + 3
    assert fill >= lit_strands(pix)[0] - 1.5
    assert fill > np.percentile(pix[:, 0], 80) - 2


def test_a_dark_heads_fill_keeps_its_median():
    """Dark hair (held-out A000367: some bright backdrop in its mask makes its lit strands L 46)
    is filled from its median as before, not from the backdrop."""
    from pictoon.generator.colours import hair_tone, lit_strands

    pix = _hair_pixels(rgb("A000367"))
    median = np.median(pix, axis=0)
    assert lit_strands(pix)[0] > hair_tone(median)[0] + 5  # what would have lightened it
    np.testing.assert_allclose(hair_tone(median, lit_strands(pix)), hair_tone(median))


def test_a_light_heads_backdrop_lifts_its_fill_at_most_lit_most():
    """Held-out B000711's blond hair with a white backdrop taking in two fifths of its mask (as on
    FS2K web photos, lifted up to 18.9 L): its lit strands are the backdrop's, and the fill rises
    no more than `LIT_MOST` past its median's; the blond head alone keeps its lit strands."""
    from pictoon.generator.colours import LIT_MOST, hair_tone, lit_strands

    pix = _hair_pixels(rgb("B000711"))
    white = np.tile([95.0, 0.0, 1.0], (int(0.4 * len(pix)), 1)).astype(pix.dtype)
    mixed = np.vstack([pix, white])
    median = np.median(mixed, axis=0)
    assert lit_strands(mixed)[0] > hair_tone(median)[0] + LIT_MOST + 5  # what it would have been
    assert hair_tone(median, lit_strands(mixed))[0] <= hair_tone(median)[0] + LIT_MOST + 1e-3
    alone = np.median(pix, axis=0)  # lifted by its lit strands, under the cap
    assert 3 < hair_tone(alone, lit_strands(pix))[0] - hair_tone(alone)[0] < LIT_MOST


def test_the_hair_round_a_bald_crown_takes_no_lit_strands():
    """Round a bald crown the hair mask's lightest pixels are the scalp's (an FS2K bald head's
    fill came out as light as its skin): its fill is its median's, lifted. B000711's blond hair,
    its segmentation marked bald, shows it (not bald, its lit strands lighten it)."""
    from dataclasses import replace

    from pictoon.generator.colours import hair_tone, inner, lab_hex
    from pictoon.generator.line_template import FaceFrame

    photo = rgb("B000711")
    lm = default_detector().find(photo).points
    seg = hair_mask.segment(photo, lm, resolve_style(None).hair_model)
    assert not seg.bald
    pix = light.measure(photo, lm).lab(photo)[inner(seg.hair, FaceFrame.of(lm))]
    plain = lab_hex(hair_tone(np.median(pix, axis=0)))
    assert photo_colours(photo, seg, lm)["hair"] != plain
    assert photo_colours(photo, replace(seg, bald=True), lm)["hair"] == plain


def test_a_greyscale_photo_gives_no_colours(colours):
    grey = np.repeat(cv2.cvtColor(rgb("A000367"), cv2.COLOR_RGB2GRAY)[..., None], 3, axis=2)
    assert colours(grey) == {}


def test_the_colour_theme_paints_the_cartoons_own_colours(sample):
    sample.meta["colours"] = {"hair": "#c0c0c0", "skin": "not a colour", "ink": "#000000"}
    drawing = resolve(sample, "ink")
    assert drawing.colours == {"hair": "#c0c0c0"}  # only well-formed fill colours count
    colour, sepia = THEMES["colour"], THEMES["sepia"]
    assert drawing.colour(colour, "hair") == "#c0c0c0"
    assert drawing.colour(colour, "skin") == colour.fills["skin"]
    assert drawing.colour(sepia, "hair") == sepia.fills["hair"]  # a fixed palette
    assert drawing.colour(THEMES["paper"], "hair") is None
    # both drawing paths show it: OpenGL at the crown, SVG in the hair's path
    from pictoon.protocol.svg import to_svg
    from pictoon.render import render_image
    image = render_image(sample, None, "ink", "colour")
    np.testing.assert_allclose(image[70, 256], [192, 192, 192], atol=3)
    assert 'data-fill="hair" fill="#c0c0c0"' in to_svg(sample, theme="colour")


def test_the_skin_sample_is_one_public_helper():
    """The hair and the colours take the face's skin from one helper (`masks.skin_sample`) (the
    hair's own `_skin_sample`, a fringe left out for its colour model, is another sample)."""
    from pictoon.generator import colours, hair_mask, masks

    assert colours.skin_sample is masks.skin_sample is hair_mask.skin_sample
