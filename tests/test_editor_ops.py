"""Part operations and their undo/redo, on the sample cartoon."""

from __future__ import annotations

import numpy as np
import pytest

from pictoon.editor import ops
from pictoon.editor.history import Document
from pictoon.protocol.cartoon import Line, load


def same(a, b) -> bool:
    """Two cartoons draw the same: parts, line names, switches and points."""
    if list(a.parts) != list(b.parts):
        return False
    for name, pa in a.parts.items():
        pb = b.parts[name]
        if [(ln.name, ln.on) for ln in pa.lines] != [(ln.name, ln.on) for ln in pb.lines]:
            return False
        if not all(x.points.shape == y.points.shape and np.allclose(x.points, y.points)
                   for x, y in zip(pa.lines, pb.lines)):
            return False
        if (pa.lip is None) != (pb.lip is None) or (pa.lip is not None
                                                     and not np.allclose(pa.lip, pb.lip)):
            return False
    return True


def check_undo(sample, op, *args, **kw):
    """Run an op through a Document: it changes the cartoon, undo restores, redo repeats."""
    before = sample.copy()
    doc = Document(sample)
    after = doc.do(op, *args, **kw)
    assert not same(after, before), "the operation changed nothing"
    assert same(sample, before), "the operation changed its input"
    assert doc.undo() == op.__name__
    assert same(doc.cartoon, before)
    assert doc.redo() == op.__name__
    assert same(doc.cartoon, after)
    return after


def test_delete_line_and_undo(sample):
    out = check_undo(sample, ops.delete_line, "nose", "wing_left")
    assert [ln.name for ln in out.parts["nose"].lines] == ["tip", "wing_right"]


def test_add_line_and_undo(sample):
    line = Line("freckle", [[200, 220], [205, 222], [210, 220]], width=1.5)
    out = check_undo(sample, ops.add_line, "nose", line)
    assert out.parts["nose"].lines[-1].name == "freckle"
    again = ops.add_line(out, "nose", line)
    assert again.parts["nose"].lines[-1].name == "freckle_2"
    beard = ops.add_line(sample, "beard", line)
    assert list(beard.parts)[-1] == "beard"


def test_switch_line_and_undo(sample):
    out = check_undo(sample, ops.set_line_on, "eye_left", "iris", False)
    assert not out.parts["eye_left"].line("iris").on
    assert out.parts["eye_left"].line("iris").points.shape == (8, 2)


def test_scale_part_about_its_centre_and_undo(sample):
    centre = ops.part_centre(sample.parts["eye_right"])
    out = check_undo(sample, ops.scale_part, "eye_right", 1.5)
    assert np.allclose(ops.part_centre(out.parts["eye_right"]), centre)
    a = sample.parts["eye_right"].control_points()
    b = out.parts["eye_right"].control_points()
    assert np.allclose(b - centre, 1.5 * (a - centre))
    assert out.parts["eye_left"] is sample.parts["eye_left"]  # untouched parts are shared


def test_rotate_mouth_keeps_lip_contract_and_undo(sample):
    out = check_undo(sample, ops.rotate_part, "mouth", np.radians(20))
    mouth = out.parts["mouth"]
    frame = ops.Frame.of(mouth.lip)
    assert frame.angle == pytest.approx(ops.Frame.of(sample.mouth.lip).angle + np.radians(20))
    for ln in mouth.lines:  # lines still follow the lip
        assert np.allclose(ln.points, mouth.lip[list(ln.lip_indices)])


def test_move_point_and_undo(sample):
    out = check_undo(sample, ops.move_point, "brow_left", "brow", 2, (190.0, 120.0))
    assert np.allclose(out.parts["brow_left"].line("brow").points[2], [190, 120])
    # a mouth point is a lip point: every line through it follows
    corner = (180.0, 280.0)
    out = check_undo(sample, ops.move_point, "mouth", "upper_lip", 0, corner)
    mouth = out.parts["mouth"]
    assert np.allclose(mouth.lip[0], corner)
    assert np.allclose(mouth.line("lower_lip").points[-1], corner)


def test_drag_is_one_undo_step(sample):
    doc = Document(sample)
    doc.begin("drag")
    for y in range(130, 100, -5):
        doc.preview(ops.move_point(doc.cartoon, "brow_left", "brow", 2, (190.0, y)))
    doc.commit()
    assert np.allclose(doc.cartoon.parts["brow_left"].line("brow").points[2], [190, 105])
    assert doc.undo() == "drag"
    assert same(doc.cartoon, sample)
    assert not doc.can_undo


def test_redo_is_cleared_by_a_new_edit(sample):
    doc = Document(sample)
    doc.do(ops.scale_part, "nose", 1.2)
    doc.undo()
    doc.do(ops.translate_part, "nose", (3.0, 0.0))
    assert not doc.can_redo


def test_save_writes_and_clears_dirty(sample, tmp_path):
    doc = Document(sample, tmp_path / "a.toon.json")
    doc.do(ops.scale_part, "mouth", 1.3)
    assert doc.dirty
    path = doc.save()
    assert not doc.dirty
    assert same(load(path), doc.cartoon)


@pytest.mark.parametrize("call", [
    lambda c: ops.delete_line(c, "ears", "left"),
    lambda c: ops.delete_line(c, "nose", "bridge"),
    lambda c: ops.move_point(c, "nose", "tip", 9, (0, 0)),
    lambda c: ops.scale_part(c, "nose", 0.0),
    lambda c: ops.add_line(c, "nose", Line("dot", [[1, 1]])),
])
def test_bad_edits_name_the_problem(sample, call):
    with pytest.raises(ops.EditError):
        call(sample)


def test_naming_a_template_types_checks_and_saves(sample, tmp_path, monkeypatch):
    """The editor's name entry: the default goes with the first letter, odd keys are ignored,
    an empty or taken name is refused and typing goes on, Esc keeps nothing."""
    from pictoon.editor.session import Editor

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("PICTOON_TEMPLATES", "")
    path = tmp_path / "face.toon.json"
    sample.save(path)
    ed = Editor(path)
    ed.select("nose", "tip")
    ed.toggle_line()
    folder = tmp_path / "config" / "pictoon" / "templates"

    ed.name_template()
    assert ed.naming.text == "face-nose-1"
    for ch in "my nose/!":
        ed.type_name(ch)
    assert ed.naming.text == "my-nose"
    ed.erase_name()
    ed.finish_naming()
    assert (folder / "my-nos.json").is_file() and ed.naming is None
    assert "my-nos" in ed.lib

    ed.name_template("replace")
    for ch in "my-nos":
        ed.type_name(ch)
    ed.finish_naming()  # taken: still typing
    assert ed.naming is not None and "exists" in ed.status
    for _ in range(10):
        ed.erase_name()
    ed.finish_naming()  # empty: still typing
    assert ed.naming is not None and "needs a name" in ed.status
    ed.cancel_naming()
    assert ed.naming is None and sorted(p.name for p in folder.iterdir()) == ["my-nos.json"]
