"""The neck (generator/neck.py): a part of its own, read from the person under the jaw, filled
with the skin behind the face, switchable, and absent from older documents."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import cv2
import numpy as np
import pytest

from pictoon.editor.ops import set_part_on
from pictoon.generator import neck
from pictoon.generator.hair_model import to_face, to_photo
from pictoon.generator.line_template import FaceFrame
from pictoon.protocol.cartoon import NECK, Cartoon, Line, Part, load
from pictoon.protocol.geometry import catmull_rom
from pictoon.protocol.look import resolve
from pictoon.protocol.look import theme as theme_of
from pictoon.protocol.regions import neck_fill

from gen_b_fixtures import above_chin, backdrop_mask, cartoon_of, filled, iou, photo, portrait_lists

SHORT, LONG = "A000361", "B001228"
"""A held-out portrait with short hair and one whose hair hangs beside the neck."""


@lru_cache(maxsize=4)
def _cartoon(pid: str) -> Cartoon:
    return cartoon_of(pid)


def _without_neck(c: Cartoon) -> Cartoon:
    return replace(c, parts={k: p for k, p in c.parts.items() if k != NECK})


def test_portraits_are_held_out():
    lists = portrait_lists()
    assert SHORT in lists["test"] and LONG in lists["test"]


@pytest.mark.parametrize("pid", [SHORT, LONG])
def test_a_real_photo_gets_a_neck_within_the_persons_neck(pid):
    """Both lines start on the jaw, run down past the chin, and lie on the person (the
    model-free backdrop mask, not the segmentation the neck is read from) between the jaw's
    corners; the neck is drawn behind the face (its part comes first)."""
    c, rgb = _cartoon(pid), photo(pid)
    part = c.parts[NECK]
    assert part.fill == "skin" and [ln.name for ln in part.lines] == ["left", "right"]
    assert list(c.parts)[0] == NECK
    assert all(ln.on for ln in part.lines)
    frame = FaceFrame.of(c.landmarks)
    f = to_face(frame, frame.lm)
    person = cv2.dilate(backdrop_mask(rgb).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    left, right = (to_face(frame, ln.points) for ln in part.lines)
    assert left[:, 0].max() < right[:, 0].min()  # two sides, not crossed
    for side, jaw in ((left, f[3:9]), (right, f[8:14])):
        jaw = jaw[np.argsort(jaw[:, 0])]
        assert abs(side[0, 1] - np.interp(side[0, 0], jaw[:, 0], jaw[:, 1])) < 0.05  # on the jaw
        assert side[-1, 1] > f[8, 1] + 0.3  # past the chin
        assert f[4, 0] < side[0, 0] < f[12, 0]
        p = np.round(to_photo(frame, side)).astype(int)
        p = p[(p[:, 1] < rgb.shape[0]) & (p[:, 1] >= 0)]
        assert person[p[:, 1], p[:, 0]].mean() >= 0.9


@pytest.mark.parametrize("pid", [SHORT, LONG])
def test_the_silhouette_gains_above_the_chin(pid):
    """Against the model-free backdrop mask, the filled head above the chin is closer with the
    neck than without it (the neck beside the jaw was the largest gap; the ears' skin, closed
    along the jaw, now fills part of it: B001228 gains 0.0085)."""
    c, rgb = _cartoon(pid), photo(pid)
    keep = above_chin(rgb.shape[:2], c.landmarks)
    ref = backdrop_mask(rgb) & keep
    with_neck = iou(filled(c) & keep, ref)
    without = iou(filled(_without_neck(c)) & keep, ref)
    assert with_neck > without + 0.005, (with_neck, without)


def test_switched_off_the_neck_is_neither_drawn_nor_filled():
    c = _cartoon(SHORT)
    off = set_part_on(c, NECK, False)
    assert all(not ln.on for ln in off.parts[NECK].lines)
    drawn = resolve(off)
    assert NECK not in {name for name, _ in drawn.lines}
    assert NECK not in {name for name, _ in resolve(off, fills=False).lines}
    assert NECK not in {name for name, _, _ in drawn.fills}
    assert NECK in {name for name, _ in resolve(c, fills=False).lines}
    assert {"skin", "neck_line"} <= {kind for name, kind, _ in resolve(c).fills if name == NECK}
    assert (filled(off) == filled(_without_neck(c))).all()


def test_old_documents_load_without_a_neck_and_new_ones_keep_it(tmp_path):
    c = _cartoon(SHORT)
    old = tmp_path / "old.toon.json"
    _without_neck(c).save(old)
    back = load(old)
    assert NECK not in back.parts
    assert all(name != NECK for name, _, _ in resolve(back).fills)
    new = tmp_path / "new.toon.json"
    c.save(new)
    again = load(new).parts[NECK]
    assert again.fill == "skin"
    for a, b in zip(again.lines, c.parts[NECK].lines):
        assert np.allclose(a.points, b.points)


def _mask(neck_half: float) -> tuple[np.ndarray, np.ndarray]:
    """A drawn person (head, a neck `neck_half` inter-ocular distances either side, shoulders
    from 0.5 below the chin) and 68 landmarks on it."""
    h, w, iod = 400, 400, 60.0
    frame = FaceFrame.of(_landmarks(iod, (200.0, 150.0)))
    mask = np.zeros((h, w), np.uint8)
    jaw = np.round(frame.lm[:17]).astype(np.int32)
    cv2.fillPoly(mask, [np.vstack([jaw, [[jaw[-1][0], 60], [jaw[0][0], 60]]])], 1)
    chin = frame.lm[8, 1]
    x0 = frame.lm[8, 0]
    cv2.rectangle(mask, (round(x0 - neck_half * iod), 150), (round(x0 + neck_half * iod),
                                                            round(chin + 0.5 * iod)), 1, -1)
    mask[round(chin + 0.5 * iod):, 30:370] = 1
    return mask.astype(bool), frame.lm


def _landmarks(iod: float, mid: tuple[float, float]) -> np.ndarray:
    """68 landmarks of an upright face: a jaw half-ellipse (0-16), eyes `iod` apart, the rest at
    the middle (the neck reads the jaw, the chin and the eyes only)."""
    lm = np.tile(np.array(mid) + [0.0, 0.8 * iod], (68, 1))
    a = np.linspace(np.pi, 0.0, 17)
    lm[:17] = np.stack([mid[0] + 1.0 * iod * np.cos(a), mid[1] + 0.2 * iod + 1.3 * iod * np.sin(a)],
                       axis=-1)
    for i, dx in ((range(36, 42), -0.5), (range(42, 48), 0.5)):
        lm[list(i)] = [mid[0] + dx * iod, mid[1]]
    return lm


def test_the_width_is_the_silhouettes_waist_held_within_the_jaws_priors():
    """A drawn neck 0.71 jaw widths wide (1 inter-ocular distance) is measured so; a waist narrower than the priors is held
    to the lower bound, a silhouette with no waist (shoulders at the jaw) to the upper."""
    for half, expect in ((0.5, 1.0), (0.3, None), (1.5, None)):
        mask, lm = _mask(half)
        fit = neck.measure(mask, lm)
        f = to_face(FaceFrame.of(lm), lm)
        jaw = f[12, 0] - f[4, 0]
        if expect is not None:
            assert fit.sure and abs(fit.width - expect) < 0.1, fit
            assert abs(fit.x - f[8, 0]) < 0.05 and abs(fit.lean) < 0.05
        else:
            bound = neck.WIDTH[0] if half < 0.5 else neck.WIDTH[1]
            assert not fit.sure and fit.width == pytest.approx(bound * jaw, abs=0.1 * jaw), fit


def test_no_person_under_the_chin_takes_the_prior_and_a_canvas_ending_at_the_jaw_no_neck():
    mask, lm = _mask(0.5)
    fit = neck.measure(np.zeros_like(mask), lm)
    f = to_face(FaceFrame.of(lm), lm)
    assert not fit.sure and fit.width == pytest.approx(neck.PRIOR * (f[12, 0] - f[4, 0]))
    assert neck.neck_part(fit, lm, (400, 400), 2.0) is not None
    assert neck.neck_part(fit, lm, (int(lm[4, 1]) + 1, 400), 2.0) is None  # ends at the jaw


def test_a_beard_covers_the_necks_top():
    mask, lm = _mask(0.5)
    part = neck.neck_part(neck.measure(mask, lm), lm, (400, 400), 2.0)
    assert part is not None
    chin = lm[8]
    beard = Part("beard", [Line("outline", np.array([[chin[0] - 80, chin[1] - 40], [chin[0] + 80, chin[1] - 40],
                                                     [chin[0] + 80, chin[1] + 15], [chin[0] - 80, chin[1] + 15]]),
                                closed=True)], fill="beard")
    covered = neck.under_beard(part, beard)
    for a, b in zip(covered.lines, part.lines):
        assert b.points[:, 1].min() < chin[1] + 15 <= a.points[:, 1].min()
        assert a.points[-1] == pytest.approx(b.points[-1])


def test_a_real_necks_fill_is_one_simple_region_between_its_lines():
    """Its outline does not cross itself (its signed area is the area it covers) and covers the
    point between the two lines below the chin."""
    from pictoon.protocol.geometry import signed_area

    c = _cartoon(SHORT)
    (poly,) = [p for name, kind, p in resolve(c).fills if name == NECK and kind == "skin"]
    mask = np.zeros((c.height, c.width), np.uint8)
    cv2.fillPoly(mask, [np.round(poly).astype(np.int32)], 1)
    assert abs(signed_area(poly)) == pytest.approx(mask.sum(), rel=0.1)
    left, right = (ln.points for ln in c.parts[NECK].lines)
    mid = np.round((left[-2] + right[-2]) / 2).astype(int)  # (a crossed outline leaves it out)
    assert mask[mid[1], mid[0]]


def test_the_fill_runs_between_the_sides_and_sags_below_their_ends():
    left = np.array([[0.0, 0.0], [0.0, 10.0]])
    right = np.array([[6.0, 10.0], [6.0, 0.0]])  # either way round
    poly = neck_fill([left, right])
    assert poly[:, 1].max() == pytest.approx(10.0 + 0.25 * 6.0, abs=0.05)
    inside = cv2.pointPolygonTest(poly.astype(np.float32), (3.0, 5.0), False)
    assert inside > 0


def _to_polyline(p: np.ndarray, pts: np.ndarray) -> float:
    """The distance of the point `p` (2,) from the polyline through `pts` (n, 2)."""
    a, b = pts[:-1], pts[1:]
    t = np.clip(((p - a) * (b - a)).sum(1) / np.maximum(((b - a) ** 2).sum(1), 1e-9), 0, 1)
    return float(np.hypot(*(a + t[:, None] * (b - a) - p).T).min())


def test_the_neck_hangs_from_the_jaw_an_edit_moves():
    """Scaled up in the editor, the face takes its neck along: each line moves whole, its top
    as near the moved jaw as it was to the jaw before (left behind, it would lie inside it)."""
    from pictoon.editor.follow import follow
    from pictoon.editor.ops import transform_part
    from pictoon.protocol.face import interocular

    c = _cartoon(SHORT)
    after = transform_part(c, "face", np.eye(2) * 1.25)
    moved = follow(c, after)
    iod = interocular(c.landmarks)
    jaw_a = c.parts["face"].line("contour").points
    jaw_b = after.parts["face"].line("contour").points
    for a, b in zip(c.parts[NECK].lines, moved.parts[NECK].lines):
        shift = b.points - a.points
        assert np.allclose(shift, shift[0]) and np.hypot(*shift[0]) > 0.05 * iod
        before = _to_polyline(a.points[0], jaw_a)
        assert _to_polyline(b.points[0], jaw_b) < before + 0.05 * iod
        assert _to_polyline(a.points[0], jaw_b) > before + 0.1 * iod  # left behind


EVERYDAY = ("grid-lrwp9a", "grid-brbk7n")
"""Everyday frames (held out) whose long hair hangs beside the neck, over the ends of its lines."""


@lru_cache(maxsize=2)
def _everyday(name: str) -> Cartoon:
    from everyday import DATA
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style

    return Cartoonizer(resolve_style(None))(*load_photo(DATA / f"{name}.jpg")).cartoon


def _widened(c: Cartoon, k: float = 1.4) -> Cartoon:
    """`c` with its neck `k` times as wide about its middle, so its lines run far under the hair
    hanging beside it (as an edit, or a wider neck, would put them)."""
    part = c.parts[NECK]
    middle = np.vstack([ln.points for ln in part.lines])[:, 0].mean()
    lines = []
    for ln in part.lines:
        moved = ln.copy()
        moved.points[:, 0] = middle + k * (moved.points[:, 0] - middle)
        lines.append(moved)
    return replace(c, parts={**c.parts, NECK: replace(part, lines=lines)})


def _raster(polys, shape: tuple[int, int], scale: float) -> np.ndarray:
    """The polygons `polys` (each (n, 2), canvas units) filled in a (h, w) bool mask of `shape`,
    `scale` pixels a canvas unit."""
    mask = np.zeros(shape, np.uint8)
    for p in polys:
        cv2.fillPoly(mask, [np.round(np.asarray(p) * scale * 8).astype(np.int32)], 1, shift=3)
    return mask > 0


def _shrunk(mask: np.ndarray, px: int) -> np.ndarray:
    return cv2.erode(mask.astype(np.uint8), np.ones((2 * px + 1, 2 * px + 1), np.uint8)) > 0


def _near(image: np.ndarray, colour: str, tol: float) -> np.ndarray:
    from pictoon.protocol.look import rgb

    return np.abs(image.astype(float) - 255 * np.array(rgb(colour))).max(axis=2) < tol


@pytest.mark.parametrize("widen", [1.0, 1.4])
@pytest.mark.parametrize("name", EVERYDAY)
def test_hair_in_front_of_the_neck_covers_its_lines_and_its_skin_stays_whole(name, widen):
    """At 600 px in colour: where the hair's fill lies over the neck's lines (away from every
    other line), no ink; elsewhere the lines are drawn; and between the lines' whole paths no
    paper (the lines cut inside the hair's outline once cut the fill too: paper under the chin).
    Widened, the neck's lines run far under the hair, whatever the generator draws."""
    from pictoon.render import render_image

    c = _everyday(name) if widen == 1.0 else _widened(_everyday(name), widen)
    image = render_image(c, 600, "ink", "colour")
    shape, scale = image.shape[:2], image.shape[1] / c.width
    plain, drawn = resolve(c, fills=False), resolve(c)  # lines only the neck's are strokes
    neck_ink = _raster([p for i, (part, _) in enumerate(plain.lines) if part == NECK
                        for p in plain.line_polygons(i)], shape, scale)
    strokes = [p for i, (part, _) in enumerate(drawn.lines) if part != NECK for p in drawn.line_polygons(i)]
    others = ~_shrunk(~_raster(strokes, shape, scale), 3)  # (3 px round every line stroked over)
    hair = _raster([p for _, kind, p in drawn.fills if kind == "hair"], shape, scale)
    ink = _near(image, theme_of("colour").ink, 40)
    under = neck_ink & _shrunk(hair, 2) & ~others
    assert under.sum() >= (15 if widen == 1.0 else 300), under.sum()  # (the test tests something)
    assert (under & ink).sum() == 0, f"{(under & ink).sum()} px of neck ink over the hair"
    bare = _shrunk(neck_ink, 1) & ~hair & ~others  # (the lines' cores: their edges are blended)
    assert widen > 1.0 or (bare & ink).sum() >= 0.7 * bare.sum() > 0
    sides = [catmull_rom(ln.points) for ln in c.parts[NECK].lines]
    between = _shrunk(_raster([neck_fill(sides)], shape, scale), 2)
    paper = between & _near(image, theme_of("colour").paper, 12)
    assert between.sum() > 3000 and paper.sum() == 0, f"{paper.sum()} px of paper in the neck"


def test_lines_only_the_neck_is_stroked_and_with_fills_painted_under_the_hair():
    """Without fills the neck's lines are strokes of their own, as before; with fills they are
    `neck_line` fills painted after the skin and before the hair, in the theme's ink, their
    skin the region between their whole centre paths."""
    from pictoon.protocol.look import FILL_ORDER, NECK_LINE

    c = _widened(_everyday(EVERYDAY[0]))
    assert NECK in {part for part, _ in resolve(c, fills=False).lines}
    drawn = resolve(c)
    assert NECK not in {part for part, _ in drawn.lines}
    kinds = [kind for _, kind, _ in drawn.fills]
    assert kinds.index(NECK_LINE) > max(i for i, k in enumerate(kinds) if k == "skin")
    assert kinds.index(NECK_LINE) < kinds.index("hair")
    assert FILL_ORDER.index("skin") < FILL_ORDER.index(NECK_LINE) < FILL_ORDER.index("hair")
    assert drawn.colour(theme_of("colour"), NECK_LINE) == theme_of("colour").ink
    (skin,) = [p for part, kind, p in drawn.fills if part == NECK and kind == "skin"]
    for ln in c.parts[NECK].lines:  # the fill's outline passes through both lines' ends
        for end in ln.points[[0, -1]]:
            assert np.hypot(*(skin - end).T).min() < 1.0
