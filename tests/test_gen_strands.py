"""Hair strands (`generator/strands.py`): on a synthetic hair of known flow they run along it,
stay inside the hair and apart from each other; a bald head and tiny hair get none; on real
portraits they are a switchable part of the document that loads, renders and exports."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pictoon.generator import hair, hair_mask, strands
from pictoon.generator.line_template import FaceFrame

from gen_b_fixtures import cartoon_of, landmarks, photo

IOD = 60.0


def swirl(size: int = 400, period: float = 5.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A grey texture of rings round the picture's centre (hair combed round a crown: the
    flow at each pixel is the tangent of its circle), a ring-shaped hair mask, and the
    centre (2,)."""
    rng = np.random.default_rng(3)
    c = np.array([size / 2, size / 2])
    ys, xs = np.mgrid[:size, :size].astype(np.float64)
    r = np.hypot(xs - c[0], ys - c[1])
    grey = 0.5 + 0.3 * np.sin(2 * np.pi * r / period) + rng.normal(0, 0.05, r.shape)
    mask = (r > 60) & (r < 180)
    return grey.astype(np.float32), mask, c


def _tangent_error(pts: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Per segment of a polyline, degrees between its direction and the circle's tangent."""
    seg = np.diff(pts, axis=0)
    mid = (pts[1:] + pts[:-1]) / 2 - centre
    tangent = np.stack([-mid[:, 1], mid[:, 0]], axis=1)
    cos = np.abs((seg * tangent).sum(1)) / (np.hypot(*seg.T) * np.hypot(*tangent.T) + 1e-12)
    return np.degrees(np.arccos(np.clip(cos, 0, 1)))


def test_strands_follow_a_known_flow_and_stay_inside_and_apart():
    grey, mask, centre = swirl()
    none = np.zeros_like(mask)
    found = strands.find_strands(grey, mask, none, IOD)
    assert 4 <= len(found) <= strands.DEFAULT.count
    for pts in found:
        assert np.median(_tangent_error(pts, centre)) < 8
        assert _tangent_error(pts, centre).max() < 25
        r = np.hypot(*(pts - centre).T)  # inside the ring, by the margin
        margin = strands.DEFAULT.margin * IOD
        assert r.min() > 60 + margin - 2 and r.max() < 180 - margin + 2
        length = np.hypot(*np.diff(pts, axis=0).T).sum()
        assert strands.DEFAULT.min_length * IOD <= length <= strands.DEFAULT.max_length * IOD + 2
    # no strand runs along another: every point keeps its distance from the other strands
    for i, a in enumerate(found):
        others = np.vstack([b for j, b in enumerate(found) if j != i])
        d = np.hypot(*(a[:, None, :] - others[None]).transpose(2, 0, 1)).min(axis=1)
        assert np.mean(d < 0.25 * strands.DEFAULT.spacing * IOD) < 0.1


def test_strands_keep_out_of_the_face_and_need_a_flow():
    grey, mask, centre = swirl()
    face = np.zeros_like(mask)
    face[:, :200] = True  # the left half is "face"
    found = strands.find_strands(grey, mask, face, IOD)
    assert found and all((pts[:, 0] > 200 - 1).all() for pts in found)
    flat = np.full_like(grey, 0.5)  # no texture at all: no flow to follow
    assert strands.find_strands(flat, mask, np.zeros_like(mask), IOD) == []


def test_tiny_hair_gets_no_strands():
    grey, mask, _ = swirl()
    small = np.zeros_like(mask)
    small[100:130, 300:330] = True  # 0.25 IOD^2, under the area that holds strands
    assert strands.find_strands(grey, small, np.zeros_like(mask), IOD) == []


@pytest.fixture(scope="module")
def model():
    from pictoon.generator.style import resolve_style

    return resolve_style(None).hair_model


@pytest.mark.parametrize("pid", ["H000324", "S001184", "C001088"])  # bald; bald with side hair
def test_a_bald_head_gets_no_strands(model, pid):
    rgb, lm = photo(pid), landmarks(pid)
    parts = hair.hair_parts(rgb, hair_mask.segment(rgb, lm, model), lm)
    assert "hair" in parts and strands.PART not in parts


@pytest.fixture(scope="module")
def cartoon():
    """A held-out portrait with a full head of hair, cartoonized."""
    return cartoon_of("K000367")


def test_a_head_of_hair_gets_strands_inside_its_hair_and_off_the_face(cartoon, model):
    part = cartoon.parts[strands.PART]
    assert part.fill is None and 3 <= len(part.lines) <= strands.DEFAULT.count
    rgb, lm = photo("K000367"), landmarks("K000367")
    seg = hair_mask.segment(rgb, lm, model)
    frame = FaceFrame.of(lm)
    face = strands.face_mask(frame, seg.hair.shape, 0.0)
    for ln in part.lines:
        assert ln.on and ln.name.startswith("strand_") and ln.taper[0] > 0.3
        x, y = np.round(ln.points).astype(int).T
        assert seg.hair[y, x].all() and not face[y, x].any()


def test_the_switch_removes_the_strands_from_every_picture(cartoon):
    from pictoon.editor.ops import set_part_on
    from pictoon.protocol.look import resolve
    from pictoon.protocol.svg import to_svg

    drawn = {name for name, _ in resolve(cartoon, fills=False).lines}
    shaded = {name for name, _, _ in resolve(cartoon).fills}  # filled themes: the hair's shade
    svg = to_svg(cartoon)
    assert strands.PART in drawn and 'id="hair_strands"' in svg and 'data-line="strand_1"' in svg
    off = set_part_on(cartoon, strands.PART, False)
    assert strands.PART in shaded and strands.PART not in {n for n, _, _ in resolve(off).fills}
    assert strands.PART not in {name for name, _ in resolve(off, fills=False).lines}
    assert 'id="hair_strands"' not in to_svg(off)
    assert len(off.parts[strands.PART].lines) == len(cartoon.parts[strands.PART].lines)  # kept
    assert cartoon.parts[strands.PART].lines[0].on  # the input is untouched


def test_the_rendered_picture_shows_the_strands_in_the_hair(cartoon):
    """OpenGL's picture: where only a strand's ribbon lies the picture is darker than with the
    strands switched off, and away from the strands the two pictures are the same."""
    import cv2

    from pictoon.editor.ops import set_part_on
    from pictoon.generator.draw import ink
    from pictoon.render import render_image

    on = render_image(cartoon, None, "ink", "paper").mean(axis=2)
    off = render_image(set_part_on(cartoon, strands.PART, False), None, "ink", "paper").mean(axis=2)
    mine = ink({strands.PART: cartoon.parts[strands.PART]}, on.shape)
    others = ink({k: p for k, p in cartoon.parts.items() if k != strands.PART}, on.shape)
    only = (mine > 0.5) & (others < 0.05)
    assert only.sum() > 100 and (off - on)[only].mean() > 60
    far = cv2.dilate((mine > 0).astype(np.uint8), np.ones((5, 5), np.uint8)) == 0
    assert np.abs(off - on)[far].max() < 8


def test_documents_with_and_without_strands_load(cartoon, tmp_path):
    from pictoon.protocol.cartoon import load, loads

    cartoon.save(tmp_path / "a.toon.json")
    back = load(tmp_path / "a.toon.json")
    assert [ln.name for ln in back.parts[strands.PART].lines] == \
        [ln.name for ln in cartoon.parts[strands.PART].lines]
    doc = json.loads(cartoon.dumps())  # an old document: no strands part at all
    doc["parts"] = [p for p in doc["parts"] if p["name"] != strands.PART]
    old = loads(json.dumps(doc))
    assert strands.PART not in old.parts and "hair" in old.parts


def test_edit_switches_the_strands_off_from_the_command_line(cartoon, tmp_path):
    from pictoon.main import main
    from pictoon.protocol.cartoon import load

    src, out = tmp_path / "a.toon.json", tmp_path / "b.toon.json"
    cartoon.save(src)
    assert main(["edit", str(src), "--off", strands.PART, "-o", str(out)]) == 0
    assert not any(ln.on for ln in load(out).parts[strands.PART].lines)


def test_the_editor_switches_the_selected_part_off_and_on_again(cartoon, tmp_path):
    """In the editor (no window): `o` with the part selected and no line switches every
    strand, one undo step; with a strand selected, that strand alone."""
    from pictoon.editor.session import Editor

    path = tmp_path / "a.toon.json"
    cartoon.save(path)
    ed = Editor(path)
    ed.select(strands.PART)
    ed.toggle_line()
    assert not any(ln.on for ln in ed.cartoon.parts[strands.PART].lines)
    ed.undo()
    assert all(ln.on for ln in ed.cartoon.parts[strands.PART].lines)
    ed.select(strands.PART, "strand_2")
    ed.toggle_line()
    assert [ln.on for ln in ed.cartoon.parts[strands.PART].lines][:3] == [True, False, True]
