"""Head-wear: a hat painted over a public-domain portrait's crown is told from the hair, drawn
as a part of its own (outline, fill in its own colour, its switch) and leaves the hair under it
hair; portraits without hats get none; a dark jacket under grey hair is not hair."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from pictoon.generator import hair, hair_mask, hair_model, headwear
from pictoon.generator.line_template import FaceFrame

from gen_b_fixtures import filled, iou, landmarks, photo, portrait_lists

FS2K = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "fs2k_train" / "photo"
RED, BROWN, WHITE, GREY = (200, 30, 40), (90, 70, 50), (240, 238, 232), (90, 92, 98)


def painted_hat(pid: str, colour: tuple[int, int, int], brim: float = 1.3
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The portrait `pid` (photo (h, w, 3), landmarks (68, 2)) with a hat painted over its crown:
    a dome from 0.8 iods above the eyes to 2 iods, and a brim 0.3 iods thick `brim` iods to each
    side, in
    `colour` shaded from the top down as cloth is; and the painted mask (h, w)."""
    rgb, lm = photo(pid).copy(), landmarks(pid)
    frame = FaceFrame.of(lm)
    t = np.linspace(0, np.pi, 40)
    dome = np.stack([1.25 * np.cos(t), -0.8 - 1.2 * np.sin(t)], axis=1)
    rim = np.array([[-brim, -0.95], [brim, -0.95], [brim, -0.65], [-brim, -0.65]])
    mask = np.zeros(rgb.shape[:2], np.uint8)
    for poly in (dome, rim):
        cv2.fillPoly(mask, [np.round(hair_model.to_photo(frame, poly)).astype(np.int32)], 1)
    y = hair_mask._face_y(frame, rgb.shape[:2])
    shade = np.clip(1.0 + 0.08 * (y + 1.4), 0.85, 1.1)[..., None]  # lit from above
    grain = np.random.default_rng(0).normal(0, 2.0, rgb.shape)
    hat = np.clip(np.array(colour, float) * shade + grain, 0, 255).astype(np.uint8)
    on = mask.astype(bool)
    rgb[on] = hat[on]
    return rgb, lm, on


FLOWERS = [(230, 60, 120), (250, 210, 40), (240, 240, 235), (220, 40, 50), (250, 140, 180)]


def painted_crown(pid: str, model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The portrait `pid` (photo (h, w, 3), landmarks (68, 2)) with a flower crown painted over
    its hair: nine discs 0.28 iods across in pink, yellow, white and red, along the head's own
    back contour (found without them) 0.03 iods inside it, from 25 to 155 degrees; and the
    painted mask (h, w)."""
    rgb, lm = photo(pid).copy(), landmarks(pid)
    frame = FaceFrame.of(lm)
    back = hair_model.points_to_radii(hair_mask.segment(rgb, lm, model).back)
    ang = np.deg2rad(np.linspace(25, 155, 9))
    r = np.interp(ang, hair_model.ANGLES, back) - 0.03
    at = hair_model.to_photo(frame, hair_model.CENTRE + r[:, None] * np.stack([np.cos(ang), -np.sin(ang)], 1))
    mask = np.zeros(rgb.shape[:2], np.uint8)
    for i, p in enumerate(at):
        disc = np.zeros_like(mask)
        cv2.circle(disc, (int(round(p[0])), int(round(p[1]))), int(0.28 * frame.iod), 1, -1)
        rgb[disc > 0] = FLOWERS[i % len(FLOWERS)]
        mask |= disc
    return rgb, lm, mask.astype(bool)


@pytest.fixture(scope="module")
def model():
    from pictoon.generator.style import resolve_style

    return resolve_style(None).hair_model


@pytest.mark.parametrize("colour, cue", [(RED, "colour"), (WHITE, "white"), (GREY, "cloth")])
def test_a_painted_hat_is_headwear_and_the_hair_under_it_stays_hair(model, colour, cue):
    """B001239 (short hair, held out) with a red cap, a white one and a grey felt one (a colour
    hair has, but smooth as no lit hair is): each is found by its own cue, the head-wear mask is the painted hat, the hair mask keeps the hair showing below it
    at both sides and holds no pixel of the hat."""
    rgb, lm, painted = painted_hat("B001239", colour)
    frame = FaceFrame.of(lm)
    seg = hair_mask.segment(rgb, lm, model)
    assert seg.headwear is not None
    f = hair_model.face_xy(frame, rgb.shape[:2])
    band = hair_mask._band(frame, seg.head, hair_model.points_to_radii(seg.back), 40, 140)
    assert headwear.cue(cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(float), band, seg.person,
                        frame, f) == cue
    assert iou(seg.headwear, painted & seg.person) > 0.85
    assert not (seg.hair & seg.headwear).any()
    assert (seg.hair & painted).sum() < 0.02 * painted.sum()
    beside = seg.hair & (f[..., 1] > -0.7) & (np.abs(f[..., 0]) > 0.8)
    for side in (-1, 1):  # the hair under the hat, above the ears at both sides, is still hair
        assert (beside & (np.sign(f[..., 0]) == side)).sum() > 0.02 * frame.iod ** 2, side


@pytest.mark.parametrize("pid, colour", [("C001035", WHITE), ("C001035", RED), ("B001239", RED),
                                         ("B001239", WHITE)])
def test_the_hair_below_a_painted_hat_is_drawn_on_both_sides(model, pid, colour):
    """Held-out portraits with a hat painted over the crown: the photo's own hair (segmented
    without the hat) that still shows below the hat beside the face, above the eyes, is filled as
    hair in the cartoon on each side, and the hair's lines reach it there. C001035's
    shoulder-length brown hair kept only the side the picture's right (the white hat's colour
    model spanned the crown band's white and brown and took the hair beside the hat; the
    narrow strip on the left was too short against the backdrop to outline); B001239's short
    hair below a cap kept neither side."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style

    rgb, lm, painted = painted_hat(pid, colour)
    frame = FaceFrame.of(lm)
    f = hair_model.face_xy(frame, rgb.shape[:2])
    own = hair_mask.segment(photo(pid), lm, model).hair & ~painted
    beside = own & (f[..., 1] > -0.65) & (f[..., 1] < 0.0) & (np.abs(f[..., 0]) > 0.9)
    cartoon = Cartoonizer(resolve_style(None))(rgb).cartoon
    fill = filled(cartoon, ("hair",))
    near = cv2.dilate(beside.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    pts = np.vstack([ln.points for ln in cartoon.parts["hair"].lines])
    p = np.clip(np.round(pts).astype(int), 0, np.array(rgb.shape[1::-1]) - 1)
    for side in (-1, 1):
        ref = beside & (np.sign(f[..., 0]) == side)
        assert ref.sum() > 0.1 * frame.iod ** 2, side
        assert (fill & ref).sum() > 0.6 * ref.sum(), side
        assert (near & (np.sign(f[..., 0]) == side))[p[:, 1], p[:, 0]].any(), side


def test_the_hat_is_drawn_as_its_own_part_in_its_colour_and_switches_off(model, tmp_path):
    """The red cap's cartoon: a `headwear` part (a closed outline, fill `headwear`), no strand
    inside the hat, no hair fill over it, the colour theme paints it the hat's own red, and
    `pictoon edit --off headwear` takes it away (lines and fill)."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.look import resolve
    from pictoon.render import render_image

    rgb, lm, painted = painted_hat("B001239", RED)
    result = Cartoonizer(resolve_style(None))(rgb)
    cartoon = result.cartoon
    assert "headwear" in cartoon.parts
    part = cartoon.parts["headwear"]
    assert part.fill == "headwear" and all(ln.closed for ln in part.lines)
    fills = resolve(cartoon).fills
    hat = [poly for _, kind, poly in fills if kind == "headwear"]
    assert len(hat) == 1
    drawn = np.zeros(painted.shape, np.uint8)
    cv2.fillPoly(drawn, [np.round(hat[0]).astype(np.int32)], 1)
    assert iou(drawn.astype(bool), painted) > 0.8
    hair_fill = filled(cartoon, ("hair",))
    assert (hair_fill & painted).sum() < 0.05 * painted.sum()
    inside = cv2.erode(painted.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    strands = cartoon.parts["hair_strands"].lines if "hair_strands" in cartoon.parts else []
    for ln in strands:
        p = np.round(ln.points).astype(int)
        assert not inside[p[:, 1], p[:, 0]].any(), ln.name
    own = cartoon.meta["colours"]["headwear"]
    got = np.array([int(own[i:i + 2], 16) for i in (1, 3, 5)])
    assert np.abs(got - RED).max() < 25  # its own photo colour, not the hair's
    image = render_image(cartoon, None, "ink", "colour")
    core = cv2.erode(painted.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
    assert (np.abs(image[core].astype(int) - got).max(axis=1) <= 3).mean() > 0.8
    src, out = tmp_path / "hat.toon.json", tmp_path / "off.toon.json"
    cartoon.save(src)
    from pictoon.main import main

    assert main(["edit", str(src), "--off", "headwear", "-o", str(out)]) == 0
    off = load(out)
    assert not any(ln.on for ln in off.parts["headwear"].lines)
    assert not any(kind == "headwear" for _, kind, _ in resolve(off).fills)


@pytest.mark.parametrize("pid, colour", [("C001035", WHITE), ("B001239", RED)])
def test_a_hat_switched_off_leaves_its_skin_and_the_crown_it_hid(model, pid, colour):
    """The figure's two cases with `headwear` off: the skin the hat's underside bounded stays,
    and what is added is the crown the hat hid, not a wedge closed over the pieces of hair
    beside it (the skin ran from the hair's top on one side to the strip on the other)."""
    from pictoon.editor import ops
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style

    rgb, lm, painted = painted_hat(pid, colour)
    cartoon = Cartoonizer(resolve_style(None))(rgb).cartoon
    on = filled(cartoon, ("skin",))
    off = filled(ops.set_part_on(cartoon, "headwear", False), ("skin",))
    hat = cv2.dilate(painted.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    assert not (on & ~off).any()
    assert (off & ~on & ~hat).sum() < 0.15 * painted.sum()


@pytest.mark.parametrize("pid", ["S001184", "R000587"])
def test_a_hat_on_a_bald_head_leaves_no_bald_patches(model, pid):
    """Held-out shaved and bald heads (bald without the hat) with the red cap: the crown is the
    hat's, not bald, and nothing is drawn under it as hair or as a bald head's outline: no hair
    fill or hair line over the hat, what hair is drawn is beside the face below the brim
    (R000587's own side hair); S001184's shaded temples, smoother than the skin, are no hair
    (they were drawn as two small patches)."""
    rgb, lm, painted = painted_hat(pid, RED)
    seg = hair_mask.segment(rgb, lm, model)
    assert not seg.bald and seg.headwear is not None
    assert iou(seg.headwear, painted & seg.person) > 0.9
    parts = hair.hair_parts(rgb, seg, lm)
    assert "headwear" in parts and set(parts) <= {"headwear", "hair"}
    assert ("hair" in parts) == (pid == "R000587")
    if "hair" in parts:
        frame = FaceFrame.of(lm)
        inside = cv2.erode(painted.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
        for ln in parts["hair"].lines:
            p = np.round(ln.points).astype(int)
            f = hair_model.to_face(frame, ln.points)
            assert not inside[np.clip(p[:, 1], 0, rgb.shape[0] - 1),
                              np.clip(p[:, 0], 0, rgb.shape[1] - 1)].any(), ln.name
            assert (np.abs(f[:, 0]) > 0.6).all() and (f[:, 1] > -1.2).all(), ln.name


def test_a_brim_is_where_the_silhouette_sticks_out_above_the_eyes():
    """The brim cue on a drawn silhouette: a head (an ellipse 1.2 iods wide each side) with a
    bar 2 iods to each side at the brows' height overhangs by 0.85 iods (the head is 1.15 wide at
    the nose's tip); the head alone, or with hair falling wider below than above, does not."""
    lm = landmarks("B001239")
    frame = FaceFrame.of(lm)
    shape = photo("B001239").shape[:2]
    f = hair_model.face_xy(frame, shape)
    x, y = f[..., 0], f[..., 1]
    head = (x / 1.2) ** 2 + ((y + 0.2) / 2.0) ** 2 < 1
    brim = (np.abs(x) < 2.0) & (np.abs(y + 0.8) < 0.15)
    falling = (np.abs(x) < 1.2 + 0.4 * np.clip(y + 0.5, 0, None)) & (y > -2.2) & (y < 1.0)
    assert headwear._overhang(head | brim, f) == pytest.approx(0.85, abs=0.05)
    assert headwear._overhang(head | brim, f) >= headwear.BRIM
    assert headwear._overhang(head, f) < 0.1
    assert headwear._overhang(head | falling, f) < headwear.BRIM


def test_white_hair_clipped_by_over_exposure_is_no_white_hat(model):
    """The held-out white-haired D000388 over-exposed (linear gain 2.3, `tests/photo_light.py`'s
    very bright light): 70% of its crown is clipped flat, as smooth as cloth, but its unclipped
    pixels show the strands, so no hat is found and the crown stays hair (it was taken for a
    white hat, and only the shaded sides stayed hair, filled dark brown)."""
    import photo_light

    rgb = photo_light.Light("very-bright", gain=2.3).apply(photo("D000388"))
    lm = landmarks("D000388")
    frame = FaceFrame.of(lm)
    seg = hair_mask.segment(rgb, lm, model)
    assert seg.headwear is None
    band = hair_mask._band(frame, seg.head, hair_model.points_to_radii(seg.back), 40, 140)
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(float)
    assert (lab[band][:, 0] >= headwear.CLIP).mean() > 0.5  # the case: mostly clipped
    assert (seg.hair & band).sum() > 0.8 * band.sum()


def _drawn_head():
    """A drawn head in B001239's face frame: each pixel's place `f` (h, w, 2) and its `x`, `y`
    (h, w), the head's `dome` (hair over the crown) and the `person` (the dome and shoulders)."""
    frame = FaceFrame.of(landmarks("B001239"))
    f = hair_model.face_xy(frame, photo("B001239").shape[:2])
    x, y = f[..., 0], f[..., 1]
    dome = (x / 1.3) ** 2 + ((y + 0.5) / 1.6) ** 2 < 1
    return f, x, y, dome, dome | ((np.abs(x) < 1.6) & (y < 1.5))


def test_a_rim_is_a_low_clean_straight_edge_with_no_hair_below():
    """The rim cue on drawn masks: hair over the crown ending in a straight line 0.55 iods above
    the eyes (a beanie's rim) is a rim; the same edge with wisps (a fringe's ends, 0.12 iods
    every 0.1), with long hair hanging beside the face, or high on the forehead (a hairline
    1.1 iods up) is not."""
    f, x, y, dome, person = _drawn_head()
    rim = dome & (y < -0.55)
    wisps = dome & (y < -0.55 + 0.12 * (np.round(x / 0.1) % 2))
    hanging = rim | ((np.abs(x) > 1.0) & (np.abs(x) < 1.5) & (y < 1.3) & person)
    assert headwear._rim(rim, person, f)
    assert not headwear._rim(wisps, person, f)
    assert not headwear._rim(hanging, person, f)
    assert not headwear._rim(dome & (y < -1.1), person, f)


@pytest.mark.parametrize("pid", ["H000067", "B000611"])
def test_a_flower_crown_leaves_the_hair_whole(model, pid):
    """Calibration portraits (grey and white hair) with a flower crown painted over the crown
    (kept out of choosing `headwear.SOLID`): the hair the flowers do not hide, above the eyes,
    is still filled as hair (was: taken for a hat's crown, the hair under it bald), and the
    crown is drawn over it as head-wear, its switch taking it away and leaving hair."""
    from pictoon.editor import ops
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol import look

    rgb, lm, flowers = painted_crown(pid, model)
    frame = FaceFrame.of(lm)
    bare = hair_mask.segment(photo(pid), lm, model).hair
    own = bare & ~flowers
    own &= hair_mask._face_y(frame, rgb.shape[:2]) < -0.3
    cartoon = Cartoonizer(resolve_style(None))(rgb).cartoon
    assert (filled(cartoon, ("hair",)) & own).sum() > 0.8 * own.sum()
    assert "headwear" in cartoon.parts
    pieces = tuple(look.piece_kind(ln.name) for ln in cartoon.parts["headwear"].lines)
    worn = filled(cartoon, pieces)
    assert (worn & flowers).sum() > 0.5 * flowers.sum() and (worn & own).sum() < 0.1 * own.sum()
    under = bare & flowers  # the hair the crown hides: hair under it too, no bald patch
    off = ops.set_part_on(cartoon, "headwear", False)
    assert (filled(off, ("hair",)) & under).sum() > 0.7 * under.sum()
    assert not filled(off, pieces).any()


def test_an_ornament_fills_little_of_its_hull_and_a_hat_much():
    """The solidity rule on drawn masks: nine discs along an arc over the crown (a flower
    crown) and a band along it (a headband) are ornaments; a dome over the crown (a cap) and the
    same dome with a badge cut out are not."""
    lm = landmarks("B001239")
    frame = FaceFrame.of(lm)
    f = hair_model.face_xy(frame, photo("B001239").shape[:2])
    x, y = f[..., 0], f[..., 1]
    ang = np.deg2rad(np.linspace(20, 160, 9))
    discs = np.zeros(x.shape, bool)
    for a in ang:
        discs |= np.hypot(x - 1.4 * np.cos(a), y + 0.4 + 1.4 * np.sin(a)) < 0.25
    r = np.hypot(x, y + 0.4)
    band = (np.abs(r - 1.2) < 0.1) & (y < -0.5)
    dome = (r < 1.4) & (y < -0.7)
    badge = dome & ~((np.abs(x) < 0.2) & (np.abs(y + 1.2) < 0.2))
    assert headwear.ornament(discs, f) and headwear.ornament(band, f)
    assert not headwear.ornament(dome, f) and not headwear.ornament(badge, f)


def test_portraits_without_hats_get_none(model):
    """The held-out portraits (short, long, white, blond and bald heads; none wears a hat): no
    head-wear, the hair as it was."""
    for pid in portrait_lists()["test"]:
        seg = hair_mask.segment(photo(pid), landmarks(pid), model)
        assert seg.headwear is None, pid


@pytest.mark.skipif(not FS2K.is_dir(), reason="FS2K (research use) is not here")
@pytest.mark.parametrize("name", ["image0188", "image0327", "image0162", "image1321", "image0332",
                                  "image0128"])
def test_real_caps_are_headwear(model, name):
    """Six FS2K photos (research use, read at run time, nothing kept): a red cap, a white one, a
    black felt hat and a dark police cap (by their smoothness, `cloth`), a knitted beanie and a
    tweed flat cap (by their rims, `rim`), each found above the brows and over the crown, with no hair strands drawn in it."""
    from pictoon.generator.landmarks import default_detector
    from pictoon.generator.photo import load_photo

    rgb = load_photo(FS2K / f"{name}.jpg")[0]
    lm = default_detector().find(rgb).points
    seg = hair_mask.segment(rgb, lm, model)
    assert seg.headwear is not None
    frame = FaceFrame.of(lm)
    y = hair_mask._face_y(frame, rgb.shape[:2])
    assert (seg.headwear & (y < -1.0)).sum() > 0.5 * frame.iod ** 2
    assert not (seg.headwear & (y > 0.0)).any()
    parts = hair.hair_parts(rgb, seg, lm)
    assert "headwear" in parts


@pytest.mark.skipif(not FS2K.is_dir(), reason="FS2K (research use) is not here")
def test_a_dark_jacket_under_grey_hair_is_not_hair(model):
    """FS2K's image0305 (research use, read at run time): grey hair, a black suit. The jacket on
    the image's left shoulder was hair (filled and stranded as hair down to the photo's
    bottom); now the hair ends where the hair does, and the hair above the chin is kept."""
    from pictoon.generator.landmarks import default_detector
    from pictoon.generator.photo import load_photo

    rgb = load_photo(FS2K / "image0305.jpg")[0]
    lm = default_detector().find(rgb).points
    seg = hair_mask.segment(rgb, lm, model)
    frame = FaceFrame.of(lm)
    f = hair_model.face_xy(frame, rgb.shape[:2])
    chin = hair_model.to_face(frame, lm[8])[1]
    assert (seg.hair & (f[..., 1] > chin + 0.3)).sum() < 0.05 * frame.iod ** 2
    assert (seg.hair & (f[..., 1] < -1.0)).sum() > frame.iod ** 2


def test_a_dark_jacket_beside_a_bearded_jaw_is_not_hair(model):
    """A000014 (calibration portrait): a beard puts his chin low, and the dark jacket on the
    image's left, beside the jaw above the chin's height, was hair (0.46 iod² of it), so the side
    hair ran down onto the shoulder and its fill was the jacket's near-black. Clothes are told
    from the jaw's middle down; his grey side hair above stays."""
    pid = "A000014"
    rgb, lm = photo(pid), landmarks(pid)
    seg = hair_mask.segment(rgb, lm, model)
    frame = FaceFrame.of(lm)
    f = hair_model.face_xy(frame, rgb.shape[:2])
    jacket = (f[..., 1] > hair_mask.jaw_cut(frame) + 0.4) & (f[..., 0] < -1.0)  # his side hair ends above
    assert (seg.hair & jacket).sum() < 0.1 * frame.iod ** 2
    assert (seg.hair & (f[..., 1] < 0.5) & (f[..., 0] < -1.0)).sum() > 0.5 * frame.iod ** 2


def test_a_cap_over_hair_of_another_colour_is_a_cap():
    """The cap cue on a drawn photo: a near-black crown over the forehead ending in a straight,
    clean line 0.7 iods above the eyes, with grey hair below it at the temples, down to the eyes
    (where a cap shows the wearer's hair: the hair mask's lower edge drops at +-0.9, so `rim`
    fails) is a cap; the same with the temples' hair as dark as the crown (hair cut in a fringe)
    or with a wavy edge is not."""
    f, x, y, dome, person = _drawn_head()
    crown = dome & (y < -0.7)
    temples = dome & (np.abs(x) > 0.75) & (y < 0.0)
    lab = np.full(x.shape + (3,), 128.0)
    lab[..., 0] = 170.0  # skin and backdrop, no matter here
    lab[crown, 0] = 15.0
    grey = lab.copy()
    grey[temples & ~crown, 0] = 150.0
    dark = lab.copy()
    dark[temples & ~crown, 0] = 20.0
    mask = crown | temples
    assert not headwear._rim(mask, person, f)  # the edge drops at the temples
    assert headwear._rim(mask, person, f, headwear.CAP_SPAN)
    assert headwear._hair_below(grey, mask, f)
    assert not headwear._hair_below(dark, mask, f)
    wavy = (dome & (y < -0.7 + 0.12 * (np.round(x / 0.1) % 2))) | temples
    assert not headwear._rim(wavy, person, f, headwear.CAP_SPAN)


def test_each_piece_of_an_ornament_is_filled_in_its_own_colour(model):
    """The tests' flower crown on H000067 (pink, yellow, white and red discs): the `colour`
    theme fills each piece of the ornament in the photo's colour under it (the nearest of the
    painted colours is the one the piece lies on, at least three of them told apart), where
    one colour (the crown's median, red) filled them all; a theme of its own (`sepia`) paints
    them all in its head-wear colour."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol import look

    rgb, lm, flowers = painted_crown("H000067", model)
    cartoon = Cartoonizer(resolve_style(None))(rgb).cartoon
    part = cartoon.parts["headwear"]
    assert part.fill == look.ORNAMENT and len(part.lines) >= 5
    drawing = look.resolve(cartoon)
    palette = np.array(FLOWERS, float)
    told = set()
    for _, kind, poly in drawing.fills:
        if look.base_kind(kind) != look.ORNAMENT:
            continue
        piece = np.zeros(rgb.shape[:2], np.uint8)
        cv2.fillPoly(piece, [np.round(poly).astype(np.int32)], 1)
        under = rgb[(piece > 0) & flowers].astype(float)
        if len(under) < 20:
            continue
        want = np.argmin(np.linalg.norm(palette[:, None] - np.median(under, 0), axis=-1)[:, 0])
        got = np.array(look.rgb(drawing.colour(look.theme("colour"), kind))) * 255
        assert np.argmin(np.linalg.norm(palette - got, axis=1)) == want, (kind, got)
        told.add(int(want))
        assert drawing.colour(look.theme("sepia"), kind) == look.theme("sepia").fills["headwear"]
    assert len(told) >= 3, told


def test_an_ornaments_pieces_are_fill_kinds_of_their_own():
    """`look.piece_kind` names each closed line's piece (`outline` -> `ornament`, `outline_3` ->
    `ornament_3`); the fills come in `FILL_ORDER` as `ornament`s, each piece in its own colour
    where the cartoon has one, else the head-wear's."""
    from pictoon.protocol import look
    from pictoon.protocol.cartoon import Cartoon, Line, Part

    assert look.piece_kind("outline") == "ornament" and look.piece_kind("outline_3") == "ornament_3"
    assert look.base_kind("ornament_3") == "ornament" and look.base_kind("hair") == "hair"
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    lines = [Line(name, square + dx, closed=True) for name, dx in (("outline", 0), ("outline_2", 20),
                                                                     ("outline_3", 40))]
    cartoon = Cartoon(80, 40, {"headwear": Part("headwear", lines, fill="ornament")},
                      meta={"colours": {"headwear": "#112233", "ornament": "#ff0000",
                                        "ornament_2": "#00ff00"}})
    drawing = look.resolve(cartoon)
    kinds = [kind for _, kind, _ in drawing.fills]
    assert kinds == ["ornament", "ornament_2", "ornament_3"]
    colour = look.theme("colour")
    assert [drawing.colour(colour, k) for k in kinds] == ["#ff0000", "#00ff00", "#112233"]
