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
    for side in ("left", "right"):  # H001034's thin metal frame: closed, lighter than the lids
        rim = part.line(f"rim_{side}")
        assert rim.closed and rim.width < lid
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
    complex numbers): where the rim sits in the eye's own frame. The corners are the lids' ends
    (`follow.CORNER_LINES`): the followed lids' crease can end past them."""
    from pictoon.editor.follow import CORNER_LINES

    eye = np.vstack([ln.points for ln in cartoon.parts[f"eye_{side}"].lines
                     if ln.name in CORNER_LINES])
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


# -- the frame as the photo shows it (`glasses_look`) -----------------------------------------
@lru_cache(maxsize=4)
def kinds_cartoon(pid: str):
    """A calibration portrait's cartoon (`F000455`: thick dark plastic; `B000410`: thin metal;
    `B001234`: rimless lenses; labelled so in labels.json's `frames`)."""
    return cartoon_of(pid)


def _weight(cartoon) -> float:
    """The rims' width over the lids' widest line."""
    lid = max(ln.width for ln in cartoon.parts["eye_left"].lines)
    return cartoon.parts[gl.PART].line("rim_left").width / lid


def test_the_labelled_kinds_are_the_drawn_ones():
    labels = json.loads(LABELS.read_text())["frames"]
    for pid in ("F000455", "B000410", "B001234"):
        rgb = photo(pid)
        assert gl.frame_look(rgb, detector().find(rgb).points).kind == labels[pid], pid


def test_narrow_bold_frames_are_drawn_thick():
    """The held-out thick frames (K000220, L000579: black, but their dips measure narrow, so
    their depth times width stays under the thick cut) are drawn thick: their dips are under
    0.4 of the skin's lightness, which no thin or rimless frame of the calibration portraits
    and FS2K's reaches (`LookParams.bold`); the held-out thin frames stay thin."""
    labels = json.loads(LABELS.read_text())["frames"]
    test = json.loads(LABELS.read_text())["test"]
    for pid in ("K000220", "L000579"):
        assert labels[pid] == "thick" and pid in test
        rgb = photo(pid)
        assert gl.frame_look(rgb, detector().find(rgb).points).kind == "thick", pid
    for pid in [p for p in test if labels.get(p) == "thin"][:8]:
        rgb = photo(pid)
        look = gl.frame_look(rgb, detector().find(rgb).points)
        assert look is None or look.kind != "thick", pid


def test_a_thin_frame_draws_a_lighter_rim_than_a_thick_one():
    """Widths from the frame's weight, and ink on the page: the thick frame's rims put more
    ink round its eyes (per IOD squared) than the thin frame's."""
    from pictoon.protocol.face import interocular
    from pictoon.render import render_image

    thick, thin = kinds_cartoon("F000455"), kinds_cartoon("B000410")
    assert _weight(thick) > 1.2 > _weight(thin) > 0.5
    ink = []
    for cartoon in (thick, thin):
        rims = [ln for ln in cartoon.parts[gl.PART].lines if ln.name.startswith("rim")]
        only = _only(cartoon, gl.PART)
        img = render_image(only, (cartoon.width, cartoon.height), theme="paper")[..., :3]
        dark = (img.mean(axis=2) < 128).sum()
        ink.append(dark / interocular(cartoon.landmarks) ** 2)
        assert all(ln.closed for ln in rims)
    assert ink[0] > 1.5 * ink[1]


def _only(cartoon, name: str):
    """The cartoon with only the part `name` (to render its ink alone)."""
    from dataclasses import replace

    return replace(cartoon, parts={name: cartoon.parts[name]})


def test_a_rimless_pair_has_no_closed_dark_rim():
    """Rimless lenses: each rim a faint open lens edge (no top, thinner than a thin frame's
    rim), the bridge kept, the lenses still tinted in the colour theme."""
    from pictoon.protocol import look

    cartoon = kinds_cartoon("B001234")
    part = cartoon.parts[gl.PART]
    assert "bridge" in [ln.name for ln in part.lines]
    eye_top = cartoon.landmarks[36:48, 1].min()
    for side in ("left", "right"):
        rim = part.line(f"rim_{side}")
        assert not rim.closed and rim.taper[0] > 0
        top = rim.points[:, 1].min()
        assert top > eye_top - 0.25 * np.ptp(rim.points[:, 1])  # the top quarter is left out
    assert _weight(cartoon) < 0.5 < _weight(kinds_cartoon("B000410"))
    drawing = look.resolve(cartoon)
    assert [k for _, k, _ in drawing.fills].count("lens") == 2
    assert not any(p == gl.PART for p, _ in drawing.lines)  # painted as fills, not ink


def test_the_frame_colour_paints_the_lines_in_the_colour_themes():
    """The thick dark frame's colour is stored with the other fill colours; the colour theme
    paints the glasses' lines in it (a `frame` fill over the lenses), the paper theme in ink;
    the renderer, the SVG and the serve page's layers all show it."""
    from pictoon.protocol import look, outlines, svg
    from pictoon.render import render_image

    cartoon = kinds_cartoon("F000455")
    frame = cartoon.meta["colours"]["frame"]
    assert sum(look.rgb(frame)) < 0.6  # a dark frame
    colour, paper = look.THEMES["colour"], look.THEMES["paper"]
    drawing = look.resolve(cartoon)
    kinds = [k for p, k, _ in drawing.fills if p == gl.PART]
    assert "frame" in kinds and kinds.index("lens") < kinds.index("frame")
    assert drawing.colour(colour, "frame") == frame
    assert drawing.colour(look.THEMES["sepia"], "frame") == look.THEMES["sepia"].ink
    assert (gl.PART, "rim_left") in {(p, ln.name) for p, ln in look.resolve(cartoon, fills=False)
                                     .lines}
    assert f'data-fill="frame" fill="{frame}"' in svg.to_svg(cartoon, theme="colour")
    assert 'data-fill="frame"' not in svg.to_svg(cartoon, theme=paper)
    layers = [ly for ly in outlines.layers(drawing, colour) if ly.kind == "frame"]
    assert layers and outlines.paint(layers[0], colour, look.stroke_look("ink"),
                                     look.own_colours(cartoon))["fill"] == frame
    img = render_image(_only(cartoon, gl.PART), (cartoon.width, cartoon.height),
                       theme="colour")[..., :3].astype(float)
    want = np.array(look.rgb(frame)) * 255
    near = np.abs(img - want).max(axis=2) < 24
    assert near.sum() > 0.02 * np.hypot(cartoon.width, cartoon.height) ** 1.5


def test_dark_lenses_and_old_documents():
    """A sunglass's dark lens colour is the `lens` fill in the personal theme and the skin's
    tint darkened in the others; a document without the glasses' colours (written before
    them) draws clear lenses and an ink frame."""
    from pictoon.protocol import look

    own = {"skin": "#f0c8a8", "lens": "#202020", "frame": "#8a5a20"}
    colour, sepia = look.THEMES["colour"], look.THEMES["sepia"]
    assert colour.fill("lens", own) == "#202020"
    assert sepia.fill("lens", own) == look.dim(look.tint(sepia.fills["skin"]))
    assert sum(look.rgb(sepia.fill("lens", own))) < 0.5 * sum(look.rgb(sepia.fills["skin"]))
    old = {"skin": "#f0c8a8"}
    assert colour.fill("lens", old) == look.tint("#f0c8a8")
    assert colour.fill("frame", old) == colour.ink and colour.fill("frame", own) == "#8a5a20"


def test_the_document_round_trips(tmp_path):
    from pictoon.protocol import look
    from pictoon.protocol.cartoon import load

    for pid in ("F000455", "B001234"):
        cartoon = kinds_cartoon(pid)
        path = tmp_path / f"{pid}.toon.json"
        cartoon.save(path)
        back = load(path)
        assert back.meta["colours"] == cartoon.meta["colours"]
        for a, b in zip(cartoon.parts[gl.PART].lines, back.parts[gl.PART].lines):
            assert (a.name, a.closed, a.taper) == (b.name, b.closed, b.taper)
            assert abs(a.width - b.width) < 1e-3 and np.allclose(a.points, b.points, atol=1e-3)
        kinds = lambda c: [(p, k) for p, k, _ in look.resolve(c).fills]  # noqa: E731
        assert kinds(back) == kinds(cartoon)


def test_the_serve_page_scene_paints_the_frame():
    """The browser source's scene (`pictoon serve`, colour theme): the glasses' lenses and
    frame as layers of their own, the frame in its colour; with fills off, ink lines."""
    from pictoon.protocol import outlines
    from pictoon.render.web.channel import Channel
    from pictoon.render.web.query import page_look

    cartoon = kinds_cartoon("F000455")
    for fill, want in (("1", {"lens", "frame"}), ("0", {"line"})):
        lk = page_look({"size": ["256"], "theme": ["colour"], "fill": [fill]})
        channel = Channel(lk, lk.picture(cartoon, None), cartoon)
        header, polys = outlines.decode(channel.scene({}))
        mine = [(ly, ex) for ly, ex in zip(channel.layers.values(), header["layers"])
                if ly.part == gl.PART]
        assert {ly.kind for ly, _ in mine} == want and all(polys[ly.id] for ly, _ in mine)
        if fill == "1":
            assert {ex["fill"] for ly, ex in mine if ly.kind == "frame"} == \
                {cartoon.meta["colours"]["frame"]}


def test_an_old_document_draws_an_ink_frame_and_clear_lenses(tmp_path):
    """A cartoon written before the glasses' colours (its `frame` and `lens` taken out of the
    file) loads and draws: the colour theme paints its frame in ink and its lenses clear."""
    from pictoon.protocol import look
    from pictoon.protocol.cartoon import load

    path = tmp_path / "old.toon.json"
    kinds_cartoon("F000455").save(path)
    doc = json.loads(path.read_text())
    for k in ("frame", "lens"):
        doc["meta"]["colours"].pop(k, None)
    path.write_text(json.dumps(doc))
    old = load(path)
    colour = look.THEMES["colour"]
    drawing = look.resolve(old)
    assert "frame" in [k for _, k, _ in drawing.fills]
    assert drawing.colour(colour, "frame") == colour.ink
    assert drawing.colour(colour, "lens") == look.tint(drawing.colour(colour, "skin"))


def test_a_rimless_pair_rides_the_eyes_too():
    """Its open lens edges follow the eyes under a template as closed rims do."""
    from pictoon.editor.templates.library import parse_use

    cartoon = kinds_cartoon("B001234")
    template, s = parse_use("big_eyes:1")
    edited = template.apply(cartoon, s)
    for side in ("left", "right"):
        assert abs(_gap(edited, side) - _gap(cartoon, side)) < 0.05, side
    width = lambda c: np.ptp(c.parts[gl.PART].line("rim_left").points[:, 0])  # noqa: E731
    assert width(edited) > 1.05 * width(cartoon)
