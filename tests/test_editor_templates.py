"""Expression templates: the library, change/replace modes, saliency, round trips."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from pictoon.editor import ops
from pictoon.editor import templates as T
from pictoon.protocol.cartoon import Line

REQUIRED = ("smile", "grin", "rage", "sad", "surprise", "grimace", "wink", "disgust", "sleepy",
            "fat", "thin", "big_eyes")


def points(cartoon, part):
    return {ln.name: ln.points for ln in cartoon.parts[part].lines}


def drawn_same(a, b, atol=1e-6):
    for name, pa in a.parts.items():
        pb = b.parts[name]
        assert [(ln.name, ln.on) for ln in pa.lines] == [(ln.name, ln.on) for ln in pb.lines], name
        for x, y in zip(pa.lines, pb.lines):
            np.testing.assert_allclose(x.points, y.points, atol=atol, err_msg=f"{name}.{x.name}")


def similarity(cartoon, scale, angle, shift):
    """The same cartoon on another canvas: scaled, turned and moved."""
    c, s = np.cos(angle), np.sin(angle)
    m = scale * np.array([[c, -s], [s, c]])
    for name in cartoon.parts:
        cartoon = ops.transform_part(cartoon, name, m, about=np.zeros(2), shift=shift)
    return replace(cartoon, landmarks=cartoon.landmarks @ m.T + shift)


@pytest.fixture(scope="module")
def lib():
    return T.library()


def test_library_has_the_predefined_templates(lib):
    assert set(REQUIRED) <= set(lib)
    assert lib["grimace"].mode == "replace" and lib["fat"].mode == "change"
    assert "tongue" in [ln.name for ln in lib["grimace"].parts["mouth"].lines]


def test_shipped_files_are_what_build_templates_makes(lib):
    import build_templates  # tools/

    for made in build_templates.build():
        shipped = lib[made.name]
        assert shipped.path.parent == T.builtin_dir()
        assert json.loads(T.dumps_template(made)) == json.loads(shipped.path.read_text())


def test_life_templates_are_what_build_templates_makes_and_stay_off_the_palette(lib):
    import build_templates  # tools/

    from pictoon.editor.expressions import life_template
    for made in build_templates.build(build_templates.LIFE):
        assert made.name not in lib  # a blink is not an expression to pick
        assert json.loads(T.dumps_template(made)) == json.loads(life_template(made.name).path.read_text())


@pytest.mark.parametrize("name", REQUIRED)
def test_each_template_changes_its_parts_and_zero_is_identity(sample, lib, name):
    t = lib[name]
    assert t.apply(sample, 0.0) is sample
    out = t.apply(sample, 1.0)
    for part in t.parts:
        moved = max(np.abs(out.parts[part].control_points()
                           - sample.parts[part].control_points()).max()
                    if out.parts[part].control_points().shape
                    == sample.parts[part].control_points().shape else np.inf, 0)
        assert moved > 1.0, f"{name} barely changes {part}"
    untouched = set(sample.parts) - set(t.parts)
    assert all(out.parts[p] is sample.parts[p] for p in untouched)


@pytest.mark.parametrize("name", [n for n in REQUIRED if n != "grimace"])
def test_change_mode_is_linear_in_saliency(sample, lib, name):
    t = lib[name]
    assert t.mode == "change"
    p0 = {k: points(sample, k) for k in t.parts}
    at = {s: t.apply(sample, s) for s in (0.25, 1.0, 2.0)}
    for part, lines in p0.items():
        p1, pq, p2 = (points(at[s], part) for s in (1.0, 0.25, 2.0))
        for ln, base in lines.items():
            if ln not in p1:
                continue
            delta = p1[ln] - base
            np.testing.assert_allclose(pq[ln], base + 0.25 * delta, atol=1e-9)
            np.testing.assert_allclose(p2[ln], base + 2.0 * delta, atol=1e-9)


def test_added_lines_grow_with_saliency(sample, lib):
    small, full = (points(lib["grin"].apply(sample, s), "mouth")["teeth"] for s in (0.3, 1.0))
    anchor = (full[0] + full[-1]) / 2
    np.testing.assert_allclose(small - anchor, 0.3 * (full - anchor), atol=1e-9)
    assert "teeth" not in points(sample, "mouth")


def test_wink_switches_the_iris_off_late(sample, lib):
    iris = {s: lib["wink"].apply(sample, s).parts["eye_right"].line("iris").on
            for s in (0.5, 0.69, 0.7, 1.5)}
    assert iris == {0.5: True, 0.69: True, 0.7: False, 1.5: False}


def test_replace_mode_morphs_and_swaps(sample, lib):
    t = lib["grimace"]
    half = t.apply(sample, 0.4).parts["mouth"]
    full = t.apply(sample, 1.0).parts["mouth"]
    assert "lower_lip" in [ln.name for ln in half.lines]  # not yet swapped
    assert "lower_lip" not in [ln.name for ln in full.lines]
    assert {"tongue", "lower_lip_left", "lower_lip_right"} <= {ln.name for ln in full.lines}
    frame = ops.part_frame(sample, "mouth")
    np.testing.assert_allclose(full.lip, frame.from_canonical(t.parts["mouth"].lip), atol=1e-9)
    np.testing.assert_allclose(half.lip, sample.mouth.lip + 0.4 * (full.lip - sample.mouth.lip))
    for ln in full.lines:  # still a lip-syncable mouth
        if ln.lip_indices is not None:
            np.testing.assert_allclose(ln.points, full.lip[list(ln.lip_indices)])


@pytest.mark.parametrize("mode", T.EDIT_MODES)
def test_save_load_apply_round_trip(sample, tmp_path, mode):
    edited = ops.scale_part(sample, "eye_left", 1.3)
    edited = ops.rotate_part(edited, "mouth", 0.15)
    edited = ops.move_point(edited, "mouth", "inner_lower", 3, (256.0, 320.0))
    edited = ops.move_point(edited, "brow_right", "brow", 1, (300.0, 130.0))
    edited = ops.set_line_on(edited, "eye_right", "iris", False)
    edited = ops.delete_line(edited, "nose", "wing_left")
    edited = ops.add_line(edited, "nose", Line("bridge", [[250, 200], [252, 230]]))
    t = T.template_from_edit(sample, edited, "mine", mode, description="test edit")
    assert set(t.parts) == {"eye_left", "eye_right", "mouth", "brow_right", "nose"}
    loaded = T.load_template(T.save_template(t, tmp_path / "mine.json"))
    assert loaded.mode == mode and loaded.description == "test edit"
    drawn_same(loaded.apply(sample, 1.0), edited, atol=1e-3)
    drawn_same(loaded.apply(sample, 0.7), t.apply(sample, 0.7), atol=1e-3)


def test_a_user_template_joins_the_library(sample, tmp_path, monkeypatch):
    monkeypatch.setenv("PICTOON_TEMPLATES", str(tmp_path))
    edited = ops.scale_part(sample, "nose", 1.4)
    T.save_template(T.template_from_edit(sample, edited, "big_nose"), tmp_path / "big_nose.json")
    (tmp_path / "broken.json").write_text("{")  # skipped, with a warning
    t, s = T.parse_use("big_nose:0.5")
    assert s == 0.5 and t.path == tmp_path / "big_nose.json"
    assert set(T.library()) >= set(REQUIRED) | {"big_nose"}


@pytest.mark.parametrize("name", REQUIRED)
def test_templates_fit_any_face_size_position_and_tilt(sample, lib, name):
    """Part-normalised: on a scaled, turned, moved face a template does the same thing."""
    move = dict(scale=0.55, angle=np.radians(12), shift=np.array([40.0, -25.0]))
    expected = similarity(lib[name].apply(sample, 0.8), **move)
    got = lib[name].apply(similarity(sample, **move), 0.8)
    drawn_same(got, expected, atol=1e-6)


def test_lines_named_otherwise_are_matched_by_shape(sample, lib):
    renamed = sample.copy()
    for e in ("eye_left", "eye_right"):
        for ln in renamed.parts[e].lines:
            ln.name = {"upper_lid": "lid_top", "lower_lid": "lid_bottom", "iris": "pupil"}[ln.name]
    assert all(ln.name in ("lid_top", "lid_bottom", "pupil")
               for e in ("eye_left", "eye_right") for ln in renamed.parts[e].lines)
    a = lib["surprise"].apply(sample, 1.0)
    b = lib["surprise"].apply(renamed, 1.0)
    for e in ("eye_left", "eye_right"):
        for x, y in zip(a.parts[e].lines, b.parts[e].lines):
            np.testing.assert_allclose(x.points, y.points, atol=1e-9)


def test_templates_on_different_parts_combine(sample, lib):
    ab = T.apply_all(sample, [(lib["smile"], 0.7), (lib["fat"], 0.4)])
    ba = T.apply_all(sample, [(lib["fat"], 0.4), (lib["smile"], 0.7)])
    drawn_same(ab, ba, atol=1e-9)
    assert not np.allclose(points(ab, "face")["contour"], points(sample, "face")["contour"])
    assert not np.allclose(ab.mouth.lip, sample.mouth.lip)


@pytest.mark.parametrize("text,needle", [
    ("nosuch:0.5", "unknown template"),
    ("smile:lots", "not a number"),
    ("smile:4", "saliency must be in"),
    ("smile:-0.1", "saliency must be in"),
])
def test_bad_uses(lib, text, needle):
    with pytest.raises(T.TemplateError, match=needle):
        T.parse_use(text, lib)


@pytest.mark.parametrize("content,needle", [
    ("{", "cannot read"),
    ('{"schema": "pictoon.cartoon"}', "not a pictoon template"),
    ('{"schema": "pictoon.template", "version": 1, "name": "x", "mode": "warp", "parts": {}}',
     "'mode' must be"),
    ('{"schema": "pictoon.template", "version": 1, "name": "x", "mode": "change", '
     '"parts": {"mouth": {"lip": [[0, 0]]}}}', "parts.mouth.lip"),
    ('{"schema": "pictoon.template", "version": 1, "name": "x", "mode": "replace", '
     '"parts": {"nose": {"lines": [{"name": "a", "points": [[0, "x"]]}]}}}', "points"),
])
def test_bad_template_files(tmp_path, content, needle):
    p = tmp_path / "bad.json"
    p.write_text(content)
    with pytest.raises(T.TemplateError, match=needle):
        T.load_template(p)


def test_lines_the_template_does_not_know_move_with_their_neighbours(sample, lib):
    """A style's extra line (a crease over the lid) follows the lid; known still lines stay."""
    lid = sample.parts["eye_left"].line("upper_lid").points
    creased = ops.add_line(sample, "eye_left", Line("crease", lid + [0.0, -4.0]))
    out = lib["surprise"].apply(creased, 1.0)
    lid_shift = (points(out, "eye_left")["upper_lid"] - lid)[1:3]
    crease_shift = (points(out, "eye_left")["crease"] - (lid + [0.0, -4.0]))[1:3]
    assert lid_shift[:, 1].mean() < -3
    np.testing.assert_allclose(crease_shift, lid_shift, atol=0.35 * np.abs(lid_shift).max())
    np.testing.assert_allclose(points(out, "eye_left")["iris"],
                               points(sample, "eye_left")["iris"], atol=1e-9)
