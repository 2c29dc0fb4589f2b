"""Everyday photos (`tests/data/everyday/`, `tests/everyday.py`): what a user expects of the
cartoon of a photo like theirs — a cartoon at all, its head the photo's head and hair above the
chin, its eyes and mouth where the face's are, a rolled head drawn rolled, and no hair drawn
over a hat. Six real photos (public-domain portraits shipped inside matplotlib and
scikit-image, four GRID video frames under CC BY 4.0) and six synthetic variants of them
(rolled, a phone crop, a busy backdrop, low light, a call's thumbnail); none of them trained or
chose anything the generator ships. Each photo's expected head was made by
`tests/data/everyday/make_masks.py` and checked by eye."""

from __future__ import annotations

import numpy as np
import pytest

import everyday

pytestmark = pytest.mark.slow

NAMES = everyday.names()
HATS = [n for n in NAMES if everyday.has_hat(n)]


@pytest.fixture(scope="module")
def cartoons() -> dict:
    """name -> (Sample, Cartoon) for every everyday photo, cartoonized once by the default style
    (a refused photo is a failure here: every one of them is a frontal-ish face)."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style

    make = Cartoonizer(resolve_style(None))
    out = {}
    for name in NAMES:
        s = everyday.sample(name)
        out[name] = (s, make(s.rgb).cartoon)
    return out


@pytest.fixture(scope="module")
def measured(cartoons) -> dict:
    """name -> everyday.Measured."""
    return {n: everyday.measure(c, s) for n, (s, c) in cartoons.items()}


def test_the_set_is_what_it_says():
    """Every photo names its source and licence; at least six real ones and every variant named
    as synthetic; the expected heads hold the reference face (jaw and brows) and the hats lie in
    the person, so the masks follow each variant's own geometry."""
    import cv2

    m = everyday.manifest()
    assert len(m["photos"]) >= 6 and len(m["variants"]) >= 5
    for p in m["photos"]:
        assert p["source"] and p["licence"] and p["sha256"], p["name"]
    for name in NAMES:
        s = everyday.sample(name)
        assert bool(s.synthetic) == (name not in {p["name"] for p in m["photos"]}), name
        hull = cv2.convexHull(np.round(s.landmarks[:27]).astype(np.int32))
        face = np.zeros(s.person.shape, np.uint8)
        cv2.fillPoly(face, [hull], 1)
        face = face.astype(bool)
        assert (face & s.head()).sum() > 0.97 * face.sum(), name
        if s.hat is not None:
            assert (s.hat & s.person).sum() == s.hat.sum(), name


def test_the_expected_masks_are_what_the_documented_procedure_makes():
    """`masks.json` is what `tests/data/everyday/make_masks.py` makes from the photos and the
    hand-drawn corrections (so the procedure the docs describe is the one behind the figures):
    each real photo's expected head agrees at IoU >= 0.99 (polygons against pixels), the hats
    likewise, the landmarks as stored (rounded to 0.1 px)."""
    import importlib.util

    from gen_b_fixtures import iou
    from pictoon.generator.landmarks import LandmarkDetector

    spec = importlib.util.spec_from_file_location("make_masks", everyday.DATA / "make_masks.py")
    assert spec is not None and spec.loader is not None
    make_masks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_masks)
    detector = LandmarkDetector(light=False, dlib_predictor=True)
    fixes = make_masks.corrections()
    for entry in everyday.manifest()["photos"]:
        stored = everyday.real(entry["name"])
        _, person, not_head, hat, lm = make_masks.expected(entry, fixes.get(entry["name"], {}),
                                                           detector)
        assert np.abs(lm - stored.landmarks).max() <= 0.051, entry["name"]
        made = everyday.Sample(entry["name"], stored.rgb, person, not_head, hat, lm)
        assert iou(made.head(), stored.head()) >= 0.99, entry["name"]
        assert (hat is None) == (stored.hat is None), entry["name"]
        if hat is not None and stored.hat is not None:
            assert iou(hat, stored.hat) >= 0.99, entry["name"]


@pytest.mark.parametrize("name", NAMES)
def test_a_cartoon_with_the_photos_head_eyes_and_mouth(cartoons, measured, name, tmp_path):
    """The photo gives a cartoon that saves and loads, with the paper's parts and hair (under a
    hat: the hat; Grace Hopper's grey hair below her cap is not found, `hair_mask.py`'s side hair);
    its filled head covers the expected head above the chin (IoU >= 0.70, the issue's bar for
    90 % of photos); each eye within 0.08 and each mouth corner within 0.1 inter-ocular
    distances of the reference landmarks', every lid and lip point inside their landmarks'
    box."""
    from pictoon.protocol.cartoon import load

    s, cartoon = cartoons[name]
    cartoon.save(tmp_path / "c.toon.json")
    assert load(tmp_path / "c.toon.json").parts.keys() == cartoon.parts.keys()
    for part in ("face", "eye_left", "eye_right", "brow_left", "brow_right", "nose", "mouth",
                 "headwear" if name in HATS else "hair"):
        assert part in cartoon.parts, part
    m = measured[name]
    assert m.head_iou >= 0.70, m
    assert m.eye_error <= 0.08 and m.mouth_error <= 0.10 and m.in_bounds, m


def test_the_whole_set_reaches_the_issues_bars(measured):
    """Over all the photos: head IoU median >= 0.85 and >= 0.70 on 90 %; eyes and mouth corners
    together median <= 0.03 and p90 <= 0.07 inter-ocular distances (the issue asks 0.06 of
    independent landmarks; these references come from dlib's own detector and predictor)."""
    v = np.array([m.head_iou for m in measured.values()])
    assert np.median(v) >= 0.85 and (v >= 0.70).mean() >= 0.9, v
    place = np.array([[m.eye_error, m.mouth_error] for m in measured.values()]).ravel()
    assert np.median(place) <= 0.03 and np.percentile(place, 90) <= 0.07, place


@pytest.mark.parametrize("name", [n for n in NAMES if "rolled" in n])
def test_a_rolled_head_is_drawn_rolled(cartoons, name):
    """A head rolled by 15-18 degrees keeps its roll: the cartoon's eye line (its eyes' lid
    centres) runs within 3 degrees of the reference eyes' line."""
    s, cartoon = cartoons[name]

    def centre(part: str) -> np.ndarray:
        return np.vstack([ln.points for ln in cartoon.parts[part].lines
                          if ln.name in ("upper_lid", "lower_lid")]).mean(0)

    def angle(v: np.ndarray) -> float:  # of a line, either way along it: [0, 180)
        return float(np.degrees(np.arctan2(v[1], v[0])) % 180)

    drawn = angle(centre("eye_left") - centre("eye_right"))
    want = angle(s.landmarks[36:42].mean(0) - s.landmarks[42:48].mean(0))
    assert 10 < want < 170  # the variant is rolled
    off = abs(drawn - want)
    assert min(off, 180 - off) < 3, (drawn, want)


@pytest.mark.parametrize("name", HATS)
def test_no_hair_is_drawn_over_a_hat(cartoons, measured, name):
    """A photo with a hat (Grace Hopper's uniform cap, straight and rolled) gets a `headwear`
    part, and the hair fill covers under 5 % of the hat (was: her dark cap with its embroidered
    band drawn as hair; now the `cap` cue, `headwear._hair_below`)."""
    m = measured[name]
    assert m.headwear and m.hair_on_hat is not None and m.hair_on_hat < 0.05, m


@pytest.mark.xfail(strict=True, reason="a known defect (docs/generator.md, Grey hair and greyscale photos): "
                   "Hopper's grey hair below the cap is skin to the hair mask")
@pytest.mark.parametrize("name", HATS)
def test_the_grey_hair_below_a_cap_is_hair(cartoons, name):
    """Grace Hopper's grey hair shows below her cap at both temples; it is read as skin (the
    side bands the hair is sampled in lie under the cap, and the hair is hardly off her skin's
    colour in this warm photo) and her cartoon has no hair. The bar: the `hair` fill covers each
    temple, beside the eyes' outer corners (over 1.1 iods from the face's midline), from the
    eyes' level down to the nose's tip, at least 0.03 iod² on each side (0.0 today). A rule that
    met it (one side band enough under a hat, texture at the temples) drew ears and shaded
    temples under hats as hair on FS2K development photos, and was made looking at this test
    photo: not kept."""
    from gen_b_fixtures import filled

    from pictoon.generator.hair_model import face_xy
    from pictoon.generator.line_template import FaceFrame

    s, cartoon = cartoons[name]
    frame = FaceFrame.of(s.landmarks)
    f = face_xy(frame, s.rgb.shape[:2])
    fill = filled(cartoon, ("hair",))[: f.shape[0], : f.shape[1]]
    nose = f[np.round(s.landmarks[33, 1]).astype(int), np.round(s.landmarks[33, 0]).astype(int), 1]
    band = (f[..., 1] > 0) & (f[..., 1] < nose)
    got = [(fill & band & side).sum() / frame.iod ** 2 for side in (f[..., 0] < -1.1, f[..., 0] > 1.1)]
    assert min(got) >= 0.03, (name, got)


@pytest.mark.parametrize("name", NAMES)
def test_the_forehead_and_eyes_are_filled_whatever_the_hairs_split(cartoons, name):
    """The cartoon's fills (skin, hair, hat) cover the face between the brows and the eyes (the
    reference landmarks' brows, eyes and nose bridge, 17-47). On `sbia1a-busy` the hair's `back`
    stroke ran down the left side only and the skin, closed over it, stopped at a chord at eye
    level: the forehead and the eyes were left unfilled (51 % of this region covered)."""
    import cv2
    from gen_b_fixtures import filled

    s, cartoon = cartoons[name]
    region = np.zeros(s.rgb.shape[:2], np.uint8)
    cv2.fillConvexPoly(region, np.round(cv2.convexHull(s.landmarks[17:48].astype(np.float32))
                                        ).astype(np.int32), 1)
    fill = filled(cartoon)[: region.shape[0], : region.shape[1]]
    covered = (fill & region.astype(bool)).sum() / region.sum()
    assert covered >= 0.98, covered
