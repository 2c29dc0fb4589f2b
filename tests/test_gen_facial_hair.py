"""Beard and moustache (`generator/facial_hair.py`): on the held-out portraits (never used to
set its thresholds) the three men with facial hair get it and every clean-shaven face gets
none; the parts lie on the lower face, switch off in the document and from `pictoon edit`,
and the colour theme fills them in the beard's colour and shades their strands."""

from __future__ import annotations

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

from pictoon.generator import facial_hair as fh
from pictoon.generator.line_template import FaceFrame

from gen_b_fixtures import cartoon_of, landmarks, photo, portrait_lists

BEARDED = {"H000324": {"beard", "moustache"}, "C001049": {"moustache"}, "C001061": {"moustache"}}
"""The held-out portraits with facial hair (found by looking at all 45 of them)."""


def held_out() -> list[str]:
    lists = portrait_lists()
    return lists["test"] + lists["test_hard"]


def test_bearded_held_out_portraits_get_their_facial_hair():
    for pid, want in BEARDED.items():
        parts, colour = fh.facial_hair_parts(photo(pid), landmarks(pid))
        assert set(parts) == want, pid
        assert colour is not None and colour.startswith("#")
        for part in parts.values():
            assert part.lines[0].name == "outline" and part.lines[0].closed
            assert part.fill == fh.FILL


def test_clean_shaven_held_out_portraits_get_none():
    clean = [p for p in held_out() if p not in BEARDED]
    assert len(clean) >= 40
    false = [p for p in clean if fh.facial_hair_parts(photo(p), landmarks(p))[0]]
    assert false == []


@pytest.mark.parametrize("pid", ["H000324", "A000014"])
def test_a_white_beard_is_one_whole_region(pid):
    """A white beard's smooth, bright strands are its colour though not hair's grain: the beard
    is one region over most of its zone (off the lower lip) with one outline, not blobs with
    holes and bites (H000324 held out, 0.72 of it before; A000014 a calibration portrait,
    three blobs over 0.59 of it before)."""
    from pictoon.generator.strands import disc

    img, lm = photo(pid), landmarks(pid)
    found = fh.find(img, lm)
    frame = FaceFrame.of(lm)
    zones = fh.zones(frame, img.shape[:2])
    lips = cv2.dilate(zones["lips"].astype(np.uint8), disc(fh.DEFAULT.margin * frame.iod)) > 0
    zone = zones["beard"] & ~lips
    assert cv2.connectedComponents(found.beard.astype(np.uint8), connectivity=8)[0] == 2
    assert found.beard[zone].mean() > 0.8
    parts, _ = fh.facial_hair_parts(img, lm)
    for part in parts.values():
        assert [ln.name for ln in part.lines if ln.name.startswith("outline")] == ["outline"]


def _lab(hex_colour: str) -> np.ndarray:
    rgb = np.array([[[int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)]]], np.float32) / 255
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB)[0, 0]


@pytest.mark.parametrize("pid, light", [("H000324", True), ("A000014", True), ("L000553", False),
                                        ("E000179", False), ("C001049", False)])
def test_the_beard_is_filled_in_its_own_photo_colour(pid, light):
    """A white beard is painted light and grey (its hair-like pixels are the shadows between its
    strands: H000324 came out #a68766 and A000014 #bba287, greyish-brown, not lighter than
    the skin by 10); a dark beard or moustache keeps its dark hair's colour, darker than the
    skin."""
    img, lm = photo(pid), landmarks(pid)
    _, colour = fh.facial_hair_parts(img, lm)
    assert colour is not None
    beard = _lab(colour)
    skin_mask = fh.zones(FaceFrame.of(lm), img.shape[:2])["skin"]
    skin = np.median(cv2.cvtColor(img.astype(np.float32) / 255, cv2.COLOR_RGB2LAB)[skin_mask], axis=0)
    if light:
        assert beard[0] > skin[0] + 10 and np.hypot(beard[1], beard[2]) < 12, colour
    else:
        assert beard[0] < skin[0] - 10, colour


def test_a_white_goatee_and_a_full_beards_moustache_are_found():
    """Calibration portraits the rule missed: B001279's white goatee (smooth, far lighter and less
    red than the skin: white hair, 0.25 of the zone between the mouth's corners) and L000553's
    moustache above his full beard (0.38 of its zone, under the 0.5 a moustache alone needs)."""
    for pid in ("B001279", "L000553"):
        parts, _ = fh.facial_hair_parts(photo(pid), landmarks(pid))
        assert set(parts) == {"beard", "moustache"}, pid
    img, lm = photo("B001279"), landmarks("B001279")
    found = fh.find(img, lm)
    goatee = fh.zones(FaceFrame.of(lm), img.shape[:2])["goatee"]
    assert found.beard[goatee].mean() > 0.5


def test_facial_hair_lies_on_the_lower_face():
    pid = "H000324"
    lm = landmarks(pid)
    frame = FaceFrame.of(lm)
    parts, _ = fh.facial_hair_parts(photo(pid), lm)
    jaw = np.zeros(photo(pid).shape[:2], np.uint8)
    cv2.fillPoly(jaw, [np.round(lm[0:17]).astype(np.int32)], 1)
    near = cv2.dilate(jaw, np.ones((5, 5), np.uint8))
    for part in parts.values():
        for line in part.lines:
            xy = np.round(line.points).astype(int)
            assert near[xy[:, 1], xy[:, 0]].all(), (part.name, line.name)
            below_eyes = (line.points - frame.mid) @ frame.ey / frame.iod
            assert below_eyes.min() > 0.6, (part.name, line.name)  # under the nose, not on it
    assert len(parts["beard"].lines) >= 3  # an outline and strands along the beard


def test_a_zone_needs_hair_like_texture():
    """The same face with its lower half smoothed flat (a shave) loses its beard."""
    pid = "H000324"
    img = photo(pid).copy()
    lm = landmarks(pid)
    zones = fh.zones(FaceFrame.of(lm), img.shape[:2])
    skin = np.median(img[zones["skin"]], axis=0)
    shaved = zones["beard"] | zones["moustache"]
    img[shaved] = skin
    img = cv2.GaussianBlur(img, (0, 0), 0.6)
    assert fh.facial_hair_parts(img, lm)[0] == {}


@pytest.fixture(scope="module")
def bearded_cartoon(tmp_path_factory):
    cartoon = cartoon_of("H000324")
    path = tmp_path_factory.mktemp("beard") / "h.toon.json"
    cartoon.save(path)
    return cartoon, path


def test_cartoonize_adds_the_parts_and_their_colour(bearded_cartoon):
    from pictoon.protocol import look

    cartoon, _ = bearded_cartoon
    assert {"beard", "moustache"} <= set(cartoon.parts)
    assert look.own_colours(cartoon)["beard"] == cartoon.meta["colours"]["beard"]
    drawing = look.resolve(cartoon)
    kinds = [k for _, k, _ in drawing.fills]
    assert "beard" in kinds and "beard_shade" in kinds
    rank = [look.FILL_ORDER.index(k) for k in kinds]
    assert rank == sorted(rank) and kinds[-1] in ("lips", "mouth", "teeth")  # mouth over beard
    colour = look.THEMES["colour"]
    assert drawing.colour(colour, "beard") == cartoon.meta["colours"]["beard"]
    assert drawing.colour(colour, "beard_shade") == look.shade(cartoon.meta["colours"]["beard"])
    # without fills (the paper theme) strands are ink lines like any other
    inked = {(p, ln.name) for p, ln in look.resolve(cartoon, fills=False).lines}
    assert ("beard", "strand_1") in inked and ("beard", "strand_1") not in {
        (p, ln.name) for p, ln in drawing.lines}


def test_switches_in_the_document_and_the_editor(bearded_cartoon, tmp_path):
    from pictoon.editor.ops import set_line_on
    from pictoon.protocol import look

    cartoon, path = bearded_cartoon
    one = set_line_on(cartoon, "beard", "outline", False)
    drawn = {(p, ln.name) for p, ln in look.resolve(one, fills=False).lines}
    assert ("beard", "outline") not in drawn and ("beard", "strand_1") in drawn
    fills = {(p, k) for p, k, _ in look.resolve(one).fills}
    assert ("beard", "beard") not in fills and ("moustache", "beard") in fills  # no outline, no fill
    out = tmp_path / "shaved.toon.json"
    subprocess.run([sys.executable, "-m", "pictoon", "edit", str(path), "--off", "beard",
                    "--off", "moustache.outline", "-o", str(out)], check=True, timeout=120)
    doc = json.loads(out.read_text())
    parts = {p["name"]: p for p in doc["parts"]} if isinstance(doc["parts"], list) else doc["parts"]
    assert not any(ln["on"] for ln in parts["beard"]["lines"])
    moustache = {ln["name"]: ln["on"] for ln in parts["moustache"]["lines"]}
    assert moustache["outline"] is False and all(v for k, v in moustache.items() if k != "outline")


@pytest.mark.parametrize("pid", ["C001061", "E000179"])  # held out; a calibration portrait
def test_a_dimmed_copys_beard_keeps_the_originals_colour(pid):
    """Under a fifth of the light (and noise) the beard's colour is sampled with the photo's light
    undone, as the hair's is: within 7 Delta E 2000 of the original's (12 and 11 off as the dim
    photo shows it, a beard of another colour than the hair)."""
    from skimage.color import deltaE_ciede2000

    from photo_light import Light
    from pictoon.generator import light
    from pictoon.generator.landmarks import default_detector

    img = photo(pid)
    original = fh.facial_hair_parts(img, landmarks(pid))[1]
    dim = Light("dim room", gain=0.2, noise=3.0, seed=5).apply(img)
    lm = default_detector().find(dim).points
    found = fh.find(dim, lm)
    as_shown, corrected = (fh.beard_colour(dim, found, lm, c) for c in (light.Correction(), None))
    assert original and as_shown and corrected
    de = [float(deltaE_ciede2000(_lab(original).astype(float), _lab(c).astype(float)))
          for c in (as_shown, corrected)]
    assert de[0] > 9 and de[1] < 7, (original, as_shown, corrected)
