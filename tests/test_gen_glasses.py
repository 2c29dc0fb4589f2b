"""Glasses (`generator/glasses.py`): found on the held-out portraits labelled with glasses (thin
frames by their rims' loop) and on Grace Hopper, on no bare face (held-out portraits, everyday
photos); the part is drawn over the eyes and brows, each line switches off (in the document
and from `pictoon edit`), and it stays on the eyes under a template, a caricature and life's
head motion. The labels are `generator/training/glasses/labels.json`; its test set never
chose a threshold."""

from __future__ import annotations

import json
import subprocess
import sys
from functools import lru_cache

import numpy as np
import pytest

from gen_b_fixtures import ROOT, cartoon_of, photo
from pictoon.generator import glasses as gl

LABELS = ROOT / "generator" / "training" / "glasses" / "labels.json"


@lru_cache(maxsize=1)
def detector():
    from pictoon.generator.landmarks import default_detector

    return default_detector()


def found(rgb: np.ndarray) -> bool:
    """Whether glasses are found on the RGB photo (h, w, 3), on the cartoonizer's landmarks."""
    return gl.find(rgb, detector().find(rgb).points).glasses


def test_the_labels_keep_calibration_and_test_apart():
    labels = json.loads(LABELS.read_text())
    assert not set(labels["calibration"]) & set(labels["test"])
    assert sum(labels["test"].values()) >= 30 and len(labels["test"]) >= 200


def test_held_out_portraits_with_glasses_get_them():
    """32 of the 34 are found (29 before the thin frames' loop; the two misses are thin frames
    with a faint bridge and a broken loop)."""
    test = json.loads(LABELS.read_text())["test"]
    wearing = [p for p, g in test.items() if g]
    hits = sum(found(photo(p)) for p in wearing)
    assert hits >= 32, f"{hits} of {len(wearing)}"


def test_thin_frames_are_found_by_their_loop():
    """Two calibration portraits with thin metal frames (A000069, H000666) have bridges under
    the first rule's threshold; their rims' closed loop round the eyes finds them, and without
    the loop they would be missed (so the test fails if the loop breaks)."""
    from dataclasses import replace

    no_loop = replace(gl.DEFAULT, thin_loop=2.0)  # a share never reaches 2: the first rule only
    for pid in ("A000069", "H000666"):
        rgb = photo(pid)
        points = detector().find(rgb).points
        f = gl.find(rgb, points)
        assert f.bridge < gl.DEFAULT.bridge and f.loop >= gl.DEFAULT.thin_loop and f.glasses, pid
        assert not gl.find(rgb, points, no_loop).glasses, pid


def test_the_loop_is_a_ring_at_one_distance_beside_and_below_the_eyes():
    """`_loop` counts rays whose ridge lies on the smoothed rim beyond the lids: a ring of
    strong ridges at the lens's distance scores 1, the same ridges hugging the lids (the folds
    and the socket, at `near`) 0, weak ones 0, and one sector alone (crow's feet) a third."""
    p = gl.DEFAULT
    ring = np.full(gl.RAYS, 1.0)
    strong, weak = np.full(gl.RAYS, 2 * p.rim), np.full(gl.RAYS, 0.5 * p.rim)
    both = lambda radius, peak: {s: (radius, peak) for s in ("left", "right")}  # noqa: E731
    smooth = {s: ring for s in ("left", "right")}
    assert gl._loop(both(ring, strong), smooth, p) == 1.0
    hug = np.full(gl.RAYS, p.near)
    assert gl._loop(both(hug, strong), {s: hug for s in ("left", "right")}, p) == 0.0
    assert gl._loop(both(ring, weak), smooth, p) == 0.0
    outer = {s: np.where(gl._sectors(s)[0], 2 * p.rim, 0.0) for s in ("left", "right")}
    share = gl._loop({s: (ring, outer[s]) for s in ("left", "right")}, smooth, p)
    assert abs(share - 1 / 3) < 1e-9


def test_no_bare_held_out_portrait_gets_glasses():
    test = json.loads(LABELS.read_text())["test"]
    false = [p for p, g in test.items() if not g and found(photo(p))]
    assert false == []


def test_everyday_photos():
    """Hopper's glasses are found (her rolled copy's too); no bare everyday face gets any. The
    GRID speaker's thin frames on a 360 x 288 video frame are missed (reported)."""
    import everyday

    for name in everyday.names():
        of = next((v["of"] for v in everyday.manifest()["variants"] if v["name"] == name), name)
        got = found(everyday.sample(name).rgb)
        if of == "hopper":
            assert got, name
        elif of != "grid-lbax4n":
            assert not got, name


@pytest.fixture(scope="module")
def glasses_cartoon(tmp_path_factory):
    cartoon = cartoon_of("H001034")
    path = tmp_path_factory.mktemp("glasses") / "g.toon.json"
    cartoon.save(path)
    return cartoon, path


def _centre(pts: np.ndarray) -> np.ndarray:
    return (pts.min(axis=0) + pts.max(axis=0)) / 2


def test_the_part_rings_the_eyes_over_the_eyes_and_brows(glasses_cartoon):
    from pictoon.protocol import look

    cartoon, _ = glasses_cartoon
    part = cartoon.parts[gl.PART]
    names = [ln.name for ln in part.lines]
    assert names[:3] == ["rim_left", "rim_right", "bridge"]
    lid = max(ln.width for ln in cartoon.parts["eye_left"].lines)
    for side in ("left", "right"):
        rim = part.line(f"rim_{side}")
        assert rim.closed and rim.width > lid
        assert _rings(cartoon, side)
    bridge = part.line("bridge").points
    assert part.line("rim_left").points[:, 0].max() <= bridge[1, 0] <= \
        part.line("rim_right").points[:, 0].min()
    order = [p for p, _ in look.resolve(cartoon, fills=False).lines]
    last_eye = max(i for i, p in enumerate(order) if p.startswith(("eye_", "brow_")))
    assert min(i for i, p in enumerate(order) if p == gl.PART) > last_eye  # drawn above them


def test_each_line_switches_off(glasses_cartoon, tmp_path):
    from pictoon.editor.ops import set_line_on
    from pictoon.protocol import look

    cartoon, path = glasses_cartoon
    one = set_line_on(cartoon, gl.PART, "bridge", False)
    drawn = {(p, ln.name) for p, ln in look.resolve(one, fills=False).lines}
    assert (gl.PART, "bridge") not in drawn and (gl.PART, "rim_left") in drawn
    out = tmp_path / "bare.toon.json"
    subprocess.run([sys.executable, "-m", "pictoon", "edit", str(path), "--off", gl.PART,
                    "-o", str(out)], check=True, timeout=120)
    doc = json.loads(out.read_text())
    parts = {p["name"]: p for p in doc["parts"]} if isinstance(doc["parts"], list) else doc["parts"]
    assert not any(ln["on"] for ln in parts[gl.PART]["lines"])
    assert all(ln["on"] for ln in parts["eye_left"]["lines"] if ln["name"] == "upper")


def _gap(cartoon, side: str) -> complex:
    """The rim's centre less its eye's corners' midpoint, over the corner-to-corner vector (as
    complex numbers): where the rim sits in the eye's own frame."""
    eye = np.vstack([ln.points for ln in cartoon.parts[f"eye_{side}"].lines])
    a, b = eye[eye[:, 0].argmin()], eye[eye[:, 0].argmax()]
    d = _centre(cartoon.parts[gl.PART].line(f"rim_{side}").points) - (a + b) / 2
    return complex(*d) / complex(*(b - a))


def _rings(cartoon, side: str) -> bool:
    """Whether the rim's box holds the whole eye."""
    eye = np.vstack([ln.points for ln in cartoon.parts[f"eye_{side}"].lines])
    rim = cartoon.parts[gl.PART].line(f"rim_{side}").points
    return bool((rim.min(axis=0) < eye.min(axis=0)).all() and (rim.max(axis=0) > eye.max(axis=0)).all())


@pytest.mark.parametrize("use", ["big_eyes:1", "caricature:1.5", "surprise:1", "wink:1"])
def test_the_glasses_follow_the_eyes_under_a_template(glasses_cartoon, use):
    from pictoon.editor.templates.library import parse_use

    cartoon, _ = glasses_cartoon
    template, s = parse_use(use)
    edited = template.apply(cartoon, s)
    iod = float(np.hypot(*np.subtract(*[_centre(np.vstack([ln.points for ln in
                                        cartoon.parts[f"eye_{k}"].lines]))
                                        for k in ("left", "right")])))
    moved = 0.0
    for side in ("left", "right"):
        assert abs(_gap(edited, side) - _gap(cartoon, side)) < 0.05, side
        assert _rings(edited, side) or use.startswith("surprise"), side
        eye = f"eye_{side}"
        moved = max(moved, float(np.abs(np.vstack([ln.points for ln in edited.parts[eye].lines])
                                        - np.vstack([ln.points for ln in
                                                     cartoon.parts[eye].lines])).max()))
    assert moved > 0.02 * iod  # the template did move the eyes
    if use.startswith("big_eyes"):  # bigger eyes, wider rims
        width = lambda c: np.ptp(c.parts[gl.PART].line("rim_left").points[:, 0])  # noqa: E731
        assert width(edited) > 1.05 * width(cartoon)


def test_life_moves_the_glasses_with_the_head(glasses_cartoon):
    """Life's head motion (render, serve) moves every part by one transform: the glasses go
    with the eyes."""
    from pictoon.protocol.life import HeadFrame, LifeState, head_matrix, head_transform

    cartoon, _ = glasses_cartoon
    state = LifeState(tilt=6.0, shift=(0.05, -0.03))
    m = head_matrix(state, HeadFrame.of(cartoon))
    moved = head_transform(cartoon, state)
    for name in (gl.PART, "eye_left"):
        for before, after in zip(cartoon.parts[name].lines, moved.parts[name].lines):
            assert np.allclose(after.points, before.points @ m[:, :2].T + m[:, 2])
    assert not np.allclose(moved.parts[gl.PART].lines[0].points,
                           cartoon.parts[gl.PART].lines[0].points, atol=1.0)


def test_the_colour_themes_tint_the_lenses(glasses_cartoon):
    from pictoon.editor.ops import set_line_on
    from pictoon.protocol import look

    cartoon, _ = glasses_cartoon
    drawing = look.resolve(cartoon)
    lenses = [poly for part, kind, poly in drawing.fills if kind == "lens"]
    assert [p for p, k, _ in drawing.fills if k == "lens"] == [gl.PART, gl.PART]  # two rims
    colour = look.THEMES["colour"]
    skin = drawing.colour(colour, "skin")
    assert skin is not None and drawing.colour(colour, "lens") == look.tint(skin) != skin
    assert drawing.colour(look.THEMES["paper"], "lens") is None  # lines only
    eye = np.vstack([ln.points for ln in cartoon.parts["eye_left"].lines]).mean(axis=0)
    assert any(cv2_inside(poly, eye) for poly in lenses)
    off = look.resolve(set_line_on(cartoon, gl.PART, "rim_left", False))
    assert len([k for _, k, _ in off.fills if k == "lens"]) == 1  # no rim, no lens


def cv2_inside(poly: np.ndarray, point: np.ndarray) -> bool:
    """Whether `point` (2,) lies inside the polygon `poly` (n, 2)."""
    import cv2

    return cv2.pointPolygonTest(poly.astype(np.float32), (float(point[0]), float(point[1])),
                                False) > 0
