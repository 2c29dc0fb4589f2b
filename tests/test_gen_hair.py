"""Hair: outline simplification (spurs go, corners stay), the back-contour shape model, and
hair outlines on real portraits against the training drawings'."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from pictoon.generator import hair, hair_mask, hair_model, masks
from pictoon.generator.line_template import FaceFrame
from pictoon.protocol.geometry import arc_lengths

from gen_b_fixtures import (above_chin, backdrop_mask, drawings, filled, iou, landmarks,
                             photo, portrait_lists)


def jagged_square(rng, spur_at: int = 70, spur_len: float = 4.0) -> np.ndarray:
    """An open outline round three sides of a 60 px square, pixel noise and one thin spur."""
    side = np.linspace(0, 60, 61)
    pts = np.vstack([np.stack([np.zeros(61), 60 - side], 1), np.stack([side, np.zeros(61)], 1)[1:],
                     np.stack([np.full(61, 60.0), side], 1)[1:]])
    pts = pts + rng.uniform(-0.6, 0.6, pts.shape)
    spur = pts[spur_at] + [0.0, -spur_len]
    return np.vstack([pts[:spur_at], [pts[spur_at] + [0.0, -spur_len / 2], spur,
                                      pts[spur_at + 1] + [0.0, -spur_len / 2]],
                      pts[spur_at + 1:]])


def test_simplification_drops_spurs_and_keeps_large_corners():
    rng = np.random.default_rng(0)
    pts = jagged_square(rng)
    iod = 40.0  # spurs shorter than 0.15 iod = 6 px go
    out = masks.simplify(pts, iod)
    assert len(out) <= 8
    assert out[:, 1].min() > -1.5  # the spur's tip (y = -4) is gone
    for corner in ([0, 0], [60, 0]):  # both square corners are kept as control points
        assert np.min(np.hypot(*(out - corner).T)) < 2.0
    splits = masks.corner_splits(out, masks.SPUR * iod)
    assert len(splits) == 2  # the outline is cut into three strokes at the two corners
    # a long, sharp corner is not a spur
    wedge = np.array([[0.0, 0], [20, -30], [40, 0]])
    assert len(masks.remove_spurs(wedge, 6.0)) == 3
    assert len(masks.remove_spurs(np.array([[0.0, 0], [20, 0], [21, -5], [22, 0], [40, 0]]), 6.0)) == 4


def test_radii_round_trip_and_model_serialises():
    model = hair_model.HairModel.untrained()
    pts = model.contour()
    assert np.allclose(hair_model.points_to_radii(pts), model.mean, atol=1e-6)
    again = hair_model.HairModel.from_dict(json.loads(json.dumps(model.to_dict())))
    assert np.allclose(again.mean, model.mean)


@pytest.fixture(scope="module")
def trained():
    """The back-contour model from the training drawings, and the drawings themselves."""
    ds = drawings()
    model = hair_model.fit_hair_model([d.landmarks for d in ds], [d.parts.get("hair") for d in ds])
    return model, ds


def test_the_shape_model_learns_from_the_drawings(trained):
    model, ds = trained
    assert model.n_train >= 25
    assert len(model.modes) >= 2 and model.variances[0] >= model.variances[-1] > 0
    # the mean head is taller than it is wide, crown above the brows by more than one iod
    top = model.contour()[np.argmin(model.contour()[:, 1])]
    assert top[1] < -1.2
    # fitting noisy radii of one drawing stays near them
    d = next(d for d in ds if "hair" in d.parts)
    frame = FaceFrame.of(d.landmarks)
    r = hair_model.points_to_radii(hair_model.to_face(frame, np.vstack(
        [ln.points for ln in d.parts["hair"].lines if ln.name.startswith("back")])), np.nan)
    noisy = r + np.random.default_rng(1).normal(0, 0.05, r.shape)
    fit = hair_model.fit_back(model, noisy)
    ok = np.isfinite(r)
    assert np.abs(fit[ok] - r[ok]).mean() < 0.1


def _back_radii(part, lm) -> np.ndarray:
    pts = np.vstack([ln.points for ln in part.lines if ln.name.startswith("back")])
    return hair_model.points_to_radii(hair_model.to_face(FaceFrame.of(lm), pts), np.nan)


@pytest.mark.parametrize("pid", ["B001231", "D000622", "C001053"])
def test_hair_outline_on_real_portraits_matches_the_drawing(trained, pid):
    """Leave-one-out: the model without this face, the outline against its drawing's."""
    model, ds = trained
    others = [d for d in ds if d.meta.get("photo") != f"{pid}.jpg"]
    model = hair_model.fit_hair_model([d.landmarks for d in others],
                                [d.parts.get("hair") for d in others])
    drawing = next(d for d in ds if d.meta.get("photo") == f"{pid}.jpg")
    rgb, lm = photo(pid), landmarks(pid)
    part = hair.hair_part(rgb, lm, model)
    assert part is not None and part.name == "hair"
    names = [ln.name for ln in part.lines]
    assert "back" in names and any(n.startswith("fringe") for n in names)
    got, want = _back_radii(part, lm), _back_radii(drawing.parts["hair"], drawing.landmarks)
    both = np.isfinite(got) & np.isfinite(want)
    assert both.mean() > 0.6
    assert np.abs(got[both] - want[both]).mean() < 0.12  # inter-ocular distances
    h, w = rgb.shape[:2]
    m = 1.5 * masks.WIDTH * FaceFrame.of(lm).iod + 1  # hair cut by the border closes past it
    for ln in part.lines:
        assert (ln.points >= -m).all() and (ln.points[:, 0] <= w + m).all()
        assert len(ln.points) <= 60  # simplified: few control points even for long curls
        at = arc_lengths(ln.points)
        curl = masks.SPUR * FaceFrame.of(lm).iod  # no stub strokes between close corners
        assert all(at[b] - at[a] >= curl for a, b in zip(ln.splits, ln.splits[1:]))


def test_held_out_portraits_get_a_hair_outline_above_the_brows(trained):
    model, _ = trained
    for pid in portrait_lists()["test"][:4]:
        rgb, lm = photo(pid), landmarks(pid)
        part = hair.hair_part(rgb, lm, model)
        assert part is not None, pid
        back = part.line("back").points
        frame = FaceFrame.of(lm)
        assert hair_model.to_face(frame, back)[:, 1].min() < -1.0, pid  # over the crown


@pytest.mark.parametrize("pid, bald", [
    ("K000367", False), ("L000550", False),  # blond
    ("W000672", False), ("M000725", False),  # white
    ("H000324", True), ("S001184", True), ("R000587", True),  # bald, light and dark skin
])
def test_light_hair_is_kept_and_bald_heads_stay_bald(trained, pid, bald):
    """Held-out portraits (not used for training): light hair over the crown is hair though
    the skin's own spread is wide (a fringe on the forehead, deep wrinkles); a bald crown,
    its rim shaded darker than the cheeks, is not."""
    model, _ = trained
    rgb, lm = photo(pid), landmarks(pid)
    seg = hair_mask.segment(rgb, lm, model)
    assert seg.bald == bald, pid
    frame = FaceFrame.of(lm)
    if not bald:  # a hair mask over the crown, above the brows
        assert seg.hair.sum() > frame.iod ** 2
        ys = np.nonzero(seg.hair)[0]
        assert ys.min() < lm[17:27, 1].min() - frame.iod
    part = hair.outline_part(seg, lm)
    assert part is not None
    assert any(ln.name.startswith("fringe") for ln in part.lines) != bald, pid


def _greyscale(rgb: np.ndarray) -> np.ndarray:
    """`rgb` (h, w, 3) uint8 as a greyscale photo read as RGB (its luma in all three channels)."""
    g = np.round(rgb @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)
    return np.repeat(g[..., None], 3, axis=2)


@pytest.mark.parametrize("pid, bald", [
    ("B000711", False), ("B001258", False), ("G000445", False),  # brown and grey, held out
    ("H000324", True), ("S001184", True),  # bald, held out
])
def test_a_greyscale_copy_keeps_its_colour_versions_hair(trained, pid, bald):
    """In a greyscale photo the hue and chroma that tell hair from a shaded bald crown are gone;
    lightness alone (counted at 1/SHADE) read these crowns' brown and grey hair as bald and the
    cartoon was bald. The texture cue (`CROWN_GRAIN`) holds: the copy is judged as its colour
    version is and keeps at least 70 % of its hair, and a bald crown stays bald."""
    model, _ = trained
    rgb, lm = photo(pid), landmarks(pid)
    colour, grey = (hair_mask.segment(im, lm, model) for im in (rgb, _greyscale(rgb)))
    assert colour.bald == grey.bald == bald, pid
    if not bald:
        assert (grey.hair & colour.hair).sum() >= 0.7 * colour.hair.sum(), pid


def _hair_cartoon(pid: str, model):
    """A cartoon of one portrait's hair alone, with the photo's colours."""
    from pictoon.generator.colours import photo_colours
    from pictoon.protocol.cartoon import Cartoon

    rgb, lm = photo(pid), landmarks(pid)
    seg = hair_mask.segment(rgb, lm, model)
    part = hair.outline_part(seg, lm)
    assert part is not None
    h, w = rgb.shape[:2]
    return Cartoon(w, h, {"hair": part}, landmarks=lm,
                   meta={"colours": photo_colours(rgb, seg, lm)}), seg


def test_hair_round_a_bald_crown_is_drawn_and_filled_at_both_sides(trained):
    """A held-out balding head (C001088): the crown is bald, the hair above the ears and
    round the back is a patch at each side, outlined and filled apart, in GL and SVG; a
    full head of hair (K000367) keeps one region, a shaved head (S001184) none."""
    from pictoon.protocol.look import resolve
    from pictoon.protocol.svg import to_svg
    from pictoon.render import render_image

    model, _ = trained
    cartoon, seg = _hair_cartoon("C001088", model)
    assert seg.bald and seg.hair.any()
    names = [ln.name for ln in cartoon.parts["hair"].lines]
    assert any(n.startswith("side_left") for n in names), names
    assert any(n.startswith("side_right") for n in names), names
    assert not any(n.startswith("fringe") for n in names)
    fills = [f for f in resolve(cartoon, "ink").fills if f[1] == "hair"]
    assert len(fills) == 2
    lm, iod = cartoon.landmarks, FaceFrame.of(cartoon.landmarks).iod
    mid = lm[36:48, 0].mean()
    lefts = sorted(float(f[2][:, 0].mean()) for f in fills)
    assert lefts[0] < mid - 0.8 * iod and lefts[1] > mid + 0.8 * iod  # one each side
    hair_rgb = np.array([int(cartoon.meta["colours"]["hair"][i:i + 2], 16) for i in (1, 3, 5)])
    image = render_image(cartoon, None, "ink", "colour")
    is_hair = np.abs(image.astype(int) - hair_rgb).max(axis=2) <= 3
    ys, xs = np.nonzero(is_hair)
    assert ys.max() < lm[27, 1]  # above the nose's top: no fill below the ears
    assert (xs < mid - 0.8 * iod).sum() > 0.05 * iod ** 2
    assert (xs > mid + 0.8 * iod).sum() > 0.05 * iod ** 2
    assert not is_hair[:, int(mid - 0.3 * iod):int(mid + 0.3 * iod)].any()  # the crown is bald
    assert to_svg(cartoon, theme="colour").count('data-fill="hair"') == 2
    for pid, regions in (("K000367", 1), ("S001184", 0)):
        c, _ = _hair_cartoon(pid, model)
        assert sum(f[1] == "hair" for f in resolve(c, "ink").fills) == regions, pid


@pytest.mark.parametrize("pid", ["A000014", "L000576"])
def test_hair_down_one_side_of_a_bare_crown_is_side_hair(trained, pid):
    """Hair on one side of a bare crown (A000014's dark side, L000576's swept strands): the
    head's silhouette is drawn over the whole crown, right side included (its outline was
    the hair's alone, and the skin closed over the crown by a chord), the crown has no hair
    fill, the haired side keeps its patch. R000581's full head keeps its one region."""
    from pictoon.protocol.look import resolve

    model, _ = trained
    cartoon, seg = _hair_cartoon(pid, model)
    lm, iod = cartoon.landmarks, FaceFrame.of(cartoon.landmarks).iod
    mid, brows = lm[36:48, 0].mean(), lm[17:27, 1].min()
    backs = [ln.points for ln in cartoon.parts["hair"].lines if ln.name.startswith("back")]
    assert backs
    pts = np.vstack(backs)
    for side in (-1, 1):  # the silhouette reaches over both halves of the crown
        half = pts[(np.sign(pts[:, 0] - mid) == side) & (np.abs(pts[:, 0] - mid) > 0.3 * iod)]
        assert (half[:, 1] < brows - 0.5 * iod).any(), f"no outline over the crown's {side} side"
    fills = [f[2] for f in resolve(cartoon, "ink").fills if f[1] == "hair"]
    assert fills
    crown = np.array([mid, brows - 0.9 * iod])
    assert not any(cv2.pointPolygonTest(f.astype(np.float32), tuple(crown), False) > 0
                   for f in fills), "hair fill over the bare crown"
    full, _ = _hair_cartoon("R000581", model)
    assert sum(f[1] == "hair" for f in resolve(full, "ink").fills) == 1


def test_the_person_mask_agrees_with_the_studio_backdrop():
    """The segmentation model on held-out portraits against a mask made without any model
    (a flood fill of the plain backdrop), above the chin; nothing outside the crop."""
    from pictoon.generator.person import head_box, segment_person

    for pid in portrait_lists()["test"][:3]:
        rgb, lm = photo(pid), landmarks(pid)
        keep = above_chin(rgb.shape[:2], lm)
        person = segment_person(rgb, head_box(lm)) >= 0.5
        assert iou(person & keep, backdrop_mask(rgb) & keep) > 0.93, pid
    x0, y0, x1, y1 = 40, 30, 150, 120
    prob = segment_person(rgb, (x0, y0, x1, y1))
    assert prob[:y0].max() == 0 and prob[:, x1 + 1:].max() == 0 and prob[y0:y1, x0:x1].max() > 0.5


def test_a_tight_crop_on_a_busy_backdrop_keeps_the_backdrop_out_of_the_person():
    """The GRID frames (CC BY 4.0) laid over scikit-image's café photo (CC0) by their chroma-key
    masks and cropped tight round the face, so the model's head-and-shoulders box reaches past
    the photo on every side: the person mask keeps to the person above the chin (IoU 0.94-0.98).
    Shown black past the border alone, the photo's rectangle read as the person (0.61-0.77)."""
    import everyday
    from pictoon.generator.person import head_box, segment_person
    from pictoon.protocol.face import eye_centres, interocular

    got = []
    for name in ("grid-sbia1a", "grid-brbk7n", "grid-lbax4n", "grid-lrwp9a"):
        s = everyday.backdrop(everyday.sample(name), "skimage", "data/coffee.png")
        mid, d = np.mean(eye_centres(s.landmarks), axis=0), interocular(s.landmarks)
        x0, y0 = (int(v) for v in np.maximum(mid - [2.0 * d, 2.2 * d], 0))
        x1, y1 = (int(v) for v in mid + [2.0 * d, 2.2 * d])
        rgb, lm = np.ascontiguousarray(s.rgb[y0:y1, x0:x1]), s.landmarks - [x0, y0]
        box = head_box(lm)
        assert box[0] < 0 and box[1] < 0 and box[2] > rgb.shape[1] and box[3] > rgb.shape[0]
        keep = above_chin(rgb.shape[:2], lm)
        person = segment_person(rgb, box) >= 0.5
        got.append(iou(person & keep, s.person[y0:y1, x0:x1] & keep))
    assert min(got) >= 0.90, got


@pytest.mark.parametrize("pid", ["D000197", "B001228"])
def test_long_hair_is_kept_whole_and_filled(trained, pid):
    """Long hair (held-out portraits) hangs below the chin in the hair mask, its fill in the
    cartoon follows it there, and the filled head matches the model-free backdrop mask
    above the chin."""
    from pictoon.protocol.cartoon import Cartoon

    model, _ = trained
    rgb, lm = photo(pid), landmarks(pid)
    seg = hair_mask.segment(rgb, lm, model)
    frame = FaceFrame.of(lm)
    chin = hair_model.to_face(frame, lm[8])[1]
    hang = seg.hair & (hair_mask._face_y(frame, rgb.shape[:2]) > chin + 0.3)
    xs = hair_model.to_face(frame, np.stack(np.nonzero(hang)[::-1], axis=1))[:, 0]
    assert (xs < -0.5).sum() > 0.1 * frame.iod ** 2 and (xs > 0.5).sum() > 0.1 * frame.iod ** 2
    part = hair.outline_part(seg, lm)
    h, w = rgb.shape[:2]
    cartoon = Cartoon(w, h, {"hair": part}, landmarks=lm)
    assert iou(filled(cartoon, ("hair",)), seg.hair) > 0.9  # the fill is the hair, below the chin too
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    head = filled(Cartoonizer(resolve_style(None))(rgb).cartoon)
    keep = above_chin((h, w), lm)
    assert iou(head & keep, backdrop_mask(rgb) & keep) > 0.9


@pytest.mark.parametrize("light", [True, False])
def test_a_lock_beside_the_jaw_stays_with_the_hair(trained, light):
    """B001228's lock on the image's left hangs beside her jaw, joined to the hair above by a
    few pixels: BlazeFace's box moves the jaw landmarks two or three pixels, which cut it off
    (the hair was drawn down one side only). On either detector's landmarks it hangs on both
    sides, and the outline, drawn from one piece, takes both."""
    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.protocol.cartoon import Cartoon

    model, _ = trained
    rgb = photo("B001228")
    lm = LandmarkDetector(light=light).find(rgb).points
    seg = hair_mask.segment(rgb, lm, model)
    frame = FaceFrame.of(lm)
    hang = seg.hair & (hair_mask._face_y(frame, rgb.shape[:2]) > hair_model.to_face(frame, lm[8])[1] + 0.3)
    xs = hair_model.to_face(frame, np.stack(np.nonzero(hang)[::-1], axis=1))[:, 0]
    assert (xs < -0.5).sum() > 0.1 * frame.iod ** 2 and (xs > 0.5).sum() > 0.1 * frame.iod ** 2
    h, w = rgb.shape[:2]
    cartoon = Cartoon(w, h, {"hair": hair.outline_part(seg, lm)}, landmarks=lm)
    assert iou(filled(cartoon, ("hair",)), seg.hair) > 0.9


def test_bangs_are_drawn_as_bangs(trained):
    """Hair over the forehead is hair: with bangs (M001143) the hairline crosses the
    forehead's middle just above the brows; without (A000367, D000197) well above them."""
    from pictoon.protocol.geometry import catmull_rom

    model, _ = trained
    for pid, bangs in (("M001143", True), ("A000367", False), ("D000197", False)):
        rgb, lm = photo(pid), landmarks(pid)
        frame = FaceFrame.of(lm)
        fringe = hair.hair_part(rgb, lm, model).line("fringe")
        p = hair_model.to_face(frame, catmull_rom(fringe.points, closed=False, samples=8))
        middle = p[np.abs(p[:, 0]) < 0.3]
        gap = hair_model.to_face(frame, lm[17:27])[:, 1].min() - middle[:, 1].max()
        assert (gap < 0.3) if bangs else (gap > 0.5), (pid, gap)


def test_hair_cut_by_the_photo_edge_still_fills_up_to_it(trained):
    """A portrait cropped through the crown and the hanging hair: the outline runs past the
    edge (not drawn on it), so the fill still covers the hair up to the picture's edge."""
    from pictoon.protocol.cartoon import Cartoon

    model, _ = trained
    rgb, lm = photo("D000197"), landmarks("D000197")
    top = int(lm[19, 1] - 1.3 * FaceFrame.of(lm).iod)
    crop, lm = np.ascontiguousarray(rgb[top:top + 190]), lm - [0, top]
    seg = hair_mask.segment(crop, lm, model)
    assert seg.hair[0].sum() > 20  # the hair reaches the top edge
    part = hair.outline_part(seg, lm)
    h, w = crop.shape[:2]
    fill = filled(Cartoon(w, h, {"hair": part}, landmarks=lm), ("hair",))
    assert iou(fill, seg.hair) > 0.9
    assert fill[0].sum() > 0.8 * seg.hair[0].sum()


def test_loading_the_segmentation_model_prints_nothing(capfd):
    """LiteRT's native log line stays off the user's terminal."""
    from pictoon.generator import person

    person._model.cache_clear()
    assert person._model()(np.zeros((256, 256, 3), np.uint8)).shape == (256, 256)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize("pid", ["A000014", "C001088"])
def test_the_hair_round_a_bald_crown_is_filled_down_its_sides(pid):
    """Balding portraits drawn with side hair (A000014's on one side): the hair the segmentation
    finds above the side hairline's end is filled as hair on each side. The fill ran the head's
    outline over the hairline's angles only, so where a patch is wide at the temple it was cut
    by a chord from the hairline's end and the rest was skin (A000014: 57% of his hair filled, a
    wedge of skin in it)."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style

    style = resolve_style(None)
    rgb = photo(pid)
    result = Cartoonizer(style)(rgb)
    lm = result.face.points
    seg = hair_mask.segment(rgb, lm, style.hair_model)
    assert any(ln.name.startswith("side") for ln in result.cartoon.parts["hair"].lines)
    f = hair_model.face_xy(FaceFrame.of(lm), rgb.shape[:2])
    fill = filled(result.cartoon, ("hair",))
    for side in (-1, 1):
        ref = seg.hair & (np.sign(f[..., 0]) == side) & (f[..., 1] < hair.SIDE_HAIRLINE)
        assert (fill & ref).sum() >= 0.8 * ref.sum(), side


def test_a_bald_crowns_shaded_rim_is_no_side_hair(trained):
    """H000324 (held out): the bald crown's rim, shaded darker and redder at both sides, read as
    hair by its colour and was drawn as two reddish-brown patches up the crown; it is as smooth
    as the skin, so the head is bald without side hair. Real side hair (C001088, held out; the
    calibration portraits R000587, W000215) is rougher than the skin and stays."""
    model, _ = trained
    for pid, sides in (("H000324", False), ("C001088", True), ("R000587", True), ("W000215", True)):
        seg = hair_mask.segment(photo(pid), landmarks(pid), model)
        assert seg.bald and seg.hair.any() == sides, pid



def _hanging_beside(seg_hair: np.ndarray, lm: np.ndarray) -> tuple[float, float]:
    """Hair (iod²) of the mask `seg_hair` (h, w) hanging past the chin of the face with landmarks
    `lm` (68, 2), beside the neck (0.5 iods or more from the midline), on the image's left and
    right."""
    frame = FaceFrame.of(lm)
    f = hair_model.face_xy(frame, seg_hair.shape)
    hang = seg_hair & (f[..., 1] > hair_model.to_face(frame, lm[8])[1] + 0.3)
    left, right = ((hang & (s * f[..., 0] > 0.5)).sum() / frame.iod ** 2 for s in (-1, 1))
    return float(left), float(right)


@pytest.mark.parametrize("name", ["grid-brbk7n", "grid-lrwp9a"])
def test_long_hair_beside_the_neck_is_kept_on_both_sides(trained, name):
    """Everyday photos (test set) of long hair hanging beside the neck on both sides
    (`grid-lrwp9a`'s right and both sides of `grid-brbk7n` were lost, cut from the crown's hair
    over the cheeks): the hair mask hangs past the chin on both sides, as on the long-haired
    portraits."""
    import everyday
    from pictoon.generator.landmarks import default_detector

    model, _ = trained
    s = everyday.sample(name)
    lm = default_detector().find(s.rgb).points
    left, right = _hanging_beside(hair_mask.segment(s.rgb, lm, model).hair, lm)
    assert min(left, right) > 0.1, (left, right)


@pytest.mark.parametrize("name", ["grid-lbax4n", "grid-sbia1a"])
def test_short_hair_over_a_dark_collar_grows_no_hair_beside_the_neck(trained, name):
    """The GRID men (everyday test photos: short dark hair, a dark top below the jaw): nothing
    of the hair mask hangs past the chin beside the neck, though the clothes there are as dark as
    the hair."""
    import everyday
    from pictoon.generator.landmarks import default_detector

    model, _ = trained
    s = everyday.sample(name)
    lm = default_detector().find(s.rgb).points
    assert max(_hanging_beside(hair_mask.segment(s.rgb, lm, model).hair, lm)) < 0.02


@pytest.mark.parametrize("pid", ["A000364", "A000357"])
def test_dark_jackets_under_short_hair_are_not_hair(trained, pid):
    """Short-haired men in dark jackets (training portraits): the jacket below the jaw, as dark
    as the hair, is not joined to it beside the neck."""
    model, _ = trained
    rgb, lm = photo(pid), landmarks(pid)
    assert max(_hanging_beside(hair_mask.segment(rgb, lm, model).hair, lm)) < 0.02


def _neck_scene():
    """A synthetic face frame (landmarks of a real portrait) and its face-frame grid, with a
    crown of hair down to the ears' tops (the hair joined so far) and, below the jaw beside
    the neck, a block that is hair-coloured and textured (the `beside` candidates)."""
    lm = landmarks("A000364")
    frame = FaceFrame.of(lm)
    f = hair_model.face_xy(frame, photo("A000364").shape[:2])
    x, y = f[..., 0], f[..., 1]
    crown = (np.hypot(x / 1.5, (y + 0.2) / 1.8) < 1) & (y < hair_mask.EARS)
    chin = hair_model.to_face(frame, lm[8])[1]
    below = (np.abs(x) > 0.8) & (np.abs(x) < 1.4) & (y > chin) & (y < chin + 1.0)
    return frame, f, crown, below, chin


def test_hair_joins_beside_the_neck_only_through_the_band_beside_the_cheeks():
    """`_beside_neck`'s cue is continuity: clothes of the hair's colour below the jaw are not
    joined to a crown that ends at the ears; a lock hanging from the crown down beside the
    cheeks is, across a gap shorter than `BRIDGE` (an earring), not across a longer one."""
    frame, f, crown, below, chin = _neck_scene()
    x, y = f[..., 0], f[..., 1]
    out = hair_mask._beside_neck(crown, crown | below, frame, f)
    assert not (out & below).any()  # a dark jacket: no path up to the hair
    lock = (np.abs(x) > 0.8) & (np.abs(x) < 1.1) & (y > hair_mask.EARS - 0.2) & (y < chin + 1.0)
    for gap, joined in ((0.5 * hair_mask.BRIDGE, True), (2.0 * hair_mask.BRIDGE, False)):
        cut = (y > 0.3) & (y < 0.3 + gap)
        out = hair_mask._beside_neck(crown, crown | (lock & ~cut), frame, f)
        assert (out & lock & (y > chin)).any() == joined, gap
        # hanging from the lock, it spreads no wider over the shoulders than hair falls
        assert not (out & below & (np.abs(x) > 1.25) & (y < chin + 0.1)).any()
