"""The caricature template: identity at 0, linear growth away from the mean face, no new line
crossings on the 40 held-out portraits, the document's own mean face, and the command line."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from gen_fixtures import HELD_OUT, portrait, rgb
from pictoon.editor.caricature import FEATURES, deviation, symmetric_mean
from pictoon.editor.templates import apply_all, library
from pictoon.main import main
from pictoon.protocol.cartoon import MEAN_FACE, load, mean_face_meta, mean_face_of
from pictoon.protocol.geometry import catmull_rom, polylines_cross

GROUPS = {"face": range(0, 17), "brows": range(17, 27), "nose": range(27, 36),
          "eyes": range(36, 48), "mouth": range(48, 60)}  # each part's feature landmarks


@pytest.fixture(scope="module")
def caricature():
    return library()["caricature"]


@pytest.fixture(scope="module")
def style():
    from pictoon.generator.style import resolve_style
    return resolve_style(None)


@pytest.fixture(scope="module")
def held_out(style):
    """The 40 held-out portraits as cartoons (cartoonized once for the module: ~15 s)."""
    from pictoon.generator.cartoonize import Cartoonizer

    maker = Cartoonizer(style)
    return {name: maker(rgb(name)).cartoon for name in HELD_OUT}


def points(c):
    """Every control point of the cartoon (lip included), in a fixed order."""
    out = [ln.points for _, ln in c.lines()]
    out += [p.lip for p in c.parts.values() if p.lip is not None]
    return np.vstack(out)


def part_distances(c, mean):
    """Per part: mean distance of its feature landmarks from the mean face fitted onto them
    (the deviation's left-right symmetric part: what the caricature exaggerates)."""
    dev = np.linalg.norm(deviation(c.landmarks, mean), axis=1)
    return np.array([dev[list(g)].mean() for g in GROUPS.values()])


def test_saliency_zero_is_the_identity(held_out, caricature):
    c = held_out[HELD_OUT[0]]
    assert caricature.apply(c, 0.0) is c
    face = symmetric_mean(c.landmarks)  # a face that is its style's mean face: nothing moves
    own = replace(c, landmarks=face, meta={**c.meta, MEAN_FACE: mean_face_meta("self", face)})
    np.testing.assert_allclose(points(caricature.apply(own, 1.0)), points(own), atol=1e-3)


def test_distances_from_the_mean_face_grow_linearly(held_out, caricature, style):
    for name in HELD_OUT[:5]:
        c = held_out[name]
        base, full = part_distances(c, style.mean_shape), points(caricature.apply(c, 1.0))
        assert base.min() > 0.5  # every part differs from the mean by more than half a pixel
        for s in (0.25, 0.5, 1.0, 2.0):
            out = caricature.apply(c, s)
            np.testing.assert_allclose(part_distances(out, style.mean_shape), (1 + s) * base,
                                       rtol=1e-6)
            if s <= 1.0:  # every point moves linearly in s (past 1, a part pulled back
                # from a line it would cut through moves less: `_keep_apart`)
                np.testing.assert_allclose(points(out) - points(c), s * (full - points(c)),
                                           atol=1e-6)


def test_caricatures_of_caricatures_multiply_the_deviation(held_out, caricature):
    c = held_out[HELD_OUT[1]]
    twice = caricature.apply(caricature.apply(c, 0.5), 0.2)
    once = caricature.apply(c, 1.5 * 1.2 - 1)
    np.testing.assert_allclose(twice.landmarks[FEATURES], once.landmarks[FEATURES], atol=1e-6)


def _polylines(c):
    return [(f"{p.name}/{ln.name}", catmull_rom(ln.points, ln.closed, 6), ln.width)
            for p, ln in c.lines() if ln.on and len(ln.points) >= 2]


def crossing_pairs(c, touching: bool = False) -> set[tuple[str, str]]:
    """Pairs of drawn lines that cross; with `touching`, also those whose strokes come closer
    than the sum of their widths (an ear on the contour, a fringe on a brow: drawn as joined)."""
    lines = _polylines(c)
    out = set()
    for i, (na, a, wa) in enumerate(lines):
        for nb, b, wb in lines[i + 1:]:
            near = touching and np.sqrt(((a[:, None] - b[None]) ** 2).sum(-1)).min() < wa + wb
            if near or polylines_cross(a, b):
                out.add((na, nb))
    return out


def test_no_line_crosses_another_at_full_strength_on_the_held_out_portraits(held_out,
                                                                             caricature):
    new, crossed = {}, 0
    for name, c in held_out.items():
        after = crossing_pairs(caricature.apply(c, 1.0))
        crossed += len(after - crossing_pairs(c))
        made = after - crossing_pairs(c, touching=True)
        if made:
            new[name] = sorted(made)
    assert len(held_out) == 40 and not new
    # the lines that touched before and now cross by a hair are few: 9 before the lids' follow
    # and the neck; G000556's crease, followed up with its lid, touches its low thick brow, and
    # B001228's neck line lies against a hair strand the field moves 1.7 px further (both
    # touching before; the necks that crossed the contour they hang from no longer do)
    assert crossed <= 11


def test_the_cartoon_records_its_mean_face_and_old_ones_use_the_default(held_out, caricature,
                                                                        style):
    c = held_out[HELD_OUT[2]]
    np.testing.assert_allclose(mean_face_of(c), style.mean_shape, atol=1e-4)
    old = replace(c, meta={k: v for k, v in c.meta.items() if k != MEAN_FACE})
    assert mean_face_of(old) is None
    np.testing.assert_allclose(points(caricature.apply(old, 0.8)),
                               points(caricature.apply(c, 0.8)), atol=1e-3)
    # the shipped fallback is the default style's mean face (tools/make_caricature_template.py)
    np.testing.assert_allclose(caricature.mean_face, style.mean_shape, atol=1e-4)
    assert caricature.mode == "caricature" and len(caricature.sheet) == 3


def test_it_combines_with_expressions(held_out, caricature):
    c = held_out[HELD_OUT[3]]
    smile = library()["smile"]
    both = apply_all(c, [(caricature, 0.6), (smile, 0.7)])
    assert not np.allclose(points(both), points(smile.apply(c, 0.7)))
    assert not np.allclose(points(both), points(caricature.apply(c, 0.6)))
    mouth = both.parts["mouth"]
    for ln in mouth.lines:  # still a lip-syncable mouth
        if ln.lip_indices is not None:
            np.testing.assert_allclose(ln.points, mouth.lip[list(ln.lip_indices)])


def test_command_line_applies_it_and_draws_three_strengths(tmp_path, capsys):
    face = tmp_path / "face.toon.json"
    assert main(["cartoonize", str(portrait(HELD_OUT[4])), "-o", str(face)]) == 0
    out = tmp_path / "car.toon.json"
    assert main(["edit", str(face), "--apply", "caricature:0.6", "--apply", "smile:0.7",
                 "-o", str(out)]) == 0
    lib = library()
    expected = apply_all(load(face), [(lib["caricature"], 0.6), (lib["smile"], 0.7)])
    np.testing.assert_allclose(points(load(out)), points(expected), atol=2e-3)
    sheet = tmp_path / "sheet.png"
    assert main(["templates", "--sheet", str(sheet), "--only", "caricature", "--cartoon",
                 str(face), "--cell", "100"]) == 0
    assert Image.open(sheet).size[0] > 4 * 100  # the original and three strengths
    bare = tmp_path / "bare.toon.json"
    replace(load(face), landmarks=None).save(bare)
    capsys.readouterr()
    assert main(["edit", str(bare), "--apply", "caricature", "-o", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert "landmarks" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_the_editor_palette_previews_it_with_the_saliency_slider(held_out, caricature, tmp_path,
                                                                 monkeypatch):
    from pictoon.editor.session import Editor

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("PICTOON_TEMPLATES", "")
    c = held_out[HELD_OUT[5]]
    path = tmp_path / "face.toon.json"
    c.save(path)
    ed = Editor(path)
    base = ed.cartoon
    ed.pick_template([t.name for t in ed.palette].index("caricature"))
    for s in (0.4, 1.0):
        ed.set_saliency(s)
        np.testing.assert_allclose(points(ed.cartoon), points(caricature.apply(base, s)),
                                   atol=1e-9)
    assert "every part" in ed.status
    ed.keep_preview()
    np.testing.assert_allclose(points(ed.cartoon), points(caricature.apply(base, 1.0)))
    bare = tmp_path / "bare.toon.json"
    replace(c, landmarks=None).save(bare)
    ed = Editor(bare)
    ed.pick_template([t.name for t in ed.palette].index("caricature"))
    assert ed.preview is None and "landmarks" in ed.status
