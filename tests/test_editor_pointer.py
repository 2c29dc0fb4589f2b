"""The editor's pointer handling without a window: presses, drags and releases in canvas pixels
(through a `View` that shows the cartoon larger than life and off-centre, as a window does)
move, scale and turn parts or move one control point, each drag one undo step; presses on
nothing change nothing. The window (tests/test_editor_gui.py) only forwards its events here."""

from __future__ import annotations

import numpy as np
import pytest

from pictoon.editor.pointer import PICK, View, handles, nearest_line, part_box
from pictoon.editor.session import Editor

VIEW = View(1.25, (40.0, 12.0))  # canvas pixels per cartoon pixel, where the cartoon's origin is


@pytest.fixture
def ed(sample, tmp_path, monkeypatch) -> Editor:
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("PICTOON_TEMPLATES", "")
    path = tmp_path / "face.toon.json"
    sample.save(path)
    return Editor(path)


def points(cartoon, part: str) -> np.ndarray:
    return np.vstack([ln.points for ln in cartoon.parts[part].lines])


def others_same(a, b, part: str) -> bool:
    return all(np.array_equal(points(a, n), points(b, n)) for n in a.parts if n != part)


def drag(ed: Editor, src, dst, steps: int = 6, view: View = VIEW) -> None:
    """Press at cartoon point `src`, move to `dst` in steps as a hand does, release."""
    a, b = view.to_screen(src), view.to_screen(dst)
    ed.press(a, view)
    for t in np.linspace(0, 1, steps)[1:]:
        ed.drag_to(a + t * (b - a), view)
    ed.release()
    assert ed.drag is None and not ed.doc.stepping  # the release closed the step


def click(ed: Editor, xy) -> None:
    ed.press(VIEW.to_screen(xy), VIEW)
    ed.release()


def empty_spot_in_box(ed: Editor, view: View = VIEW) -> np.ndarray:
    """A cartoon point inside the selected part's box, far from every stroke, point and
    handle."""
    box = part_box(ed.cartoon.parts[ed.part], view)
    knobs = np.array(list(handles(box).values()))
    lo, hi = box
    for x in np.linspace(lo[0] + 1, hi[0] - 1, 25):
        for y in np.linspace(lo[1] + 1, hi[1] - 1, 25):
            s = np.array([x, y])
            if (nearest_line(s, ed.cartoon.parts.values(), view)[0] > 2 * PICK
                    and np.hypot(*(knobs - s).T).min() > 2 * PICK):
                return view.to_cartoon(s)
    raise AssertionError("no empty spot in the box")


def test_the_view_maps_both_ways_and_fits_the_canvas(sample):
    xy = np.array([[10.0, 20.0], [500.0, 3.0]])
    np.testing.assert_allclose(VIEW.to_cartoon(VIEW.to_screen(xy)), xy)
    fit = View.fit(sample, 900, 600)  # the sample is square: fits the height, centred across
    assert fit.scale == pytest.approx(600 / 512)
    np.testing.assert_allclose(fit.to_screen([[0, 0], [512, 512]]), [[150, 0], [750, 600]])


def test_a_click_on_a_stroke_selects_its_part_and_line_and_changes_nothing(ed, sample):
    tip = sample.parts["nose"].line("tip").points
    click(ed, (tip[1] + tip[2]) / 2)  # between two control points, on the stroke
    assert (ed.part, ed.line) == ("nose", "tip")
    assert not ed.doc.can_undo and not ed.doc.dirty


def test_dragging_a_control_point_moves_that_point_alone_and_undo_restores_it(ed, sample):
    click(ed, sample.parts["nose"].line("tip").points[0])
    assert ed.part == "nose"
    start = sample.parts["nose"].line("tip").points[2]
    drag(ed, start, start + [12.0, -7.0])
    moved = ed.cartoon.parts["nose"].line("tip").points
    np.testing.assert_allclose(moved[2], start + [12.0, -7.0], atol=1e-9)
    np.testing.assert_array_equal(np.delete(moved, 2, axis=0),
                                  np.delete(sample.parts["nose"].line("tip").points, 2, axis=0))
    assert others_same(ed.cartoon, sample, "nose") and ed.line == "tip"
    assert ed.doc.undo() is not None and not ed.doc.can_undo  # the whole drag: one step
    np.testing.assert_array_equal(points(ed.cartoon, "nose"), points(sample, "nose"))


def test_dragging_a_mouth_point_moves_the_lip_point_every_mouth_line_shares(ed, sample):
    click(ed, sample.mouth.lip[3])
    assert ed.part == "mouth"
    drag(ed, sample.mouth.lip[3], sample.mouth.lip[3] + [0.0, -9.0])
    lip = ed.cartoon.mouth.lip
    np.testing.assert_allclose(lip[3], sample.mouth.lip[3] + [0.0, -9.0], atol=1e-9)
    np.testing.assert_array_equal(np.delete(lip, 3, axis=0), np.delete(sample.mouth.lip, 3, axis=0))
    for ln in ed.cartoon.mouth.lines:  # the lines follow the lip they index
        np.testing.assert_allclose(ln.points, lip[list(ln.lip_indices)])


def test_dragging_the_box_moves_the_whole_part_by_the_pointers_travel(ed, sample):
    click(ed, sample.parts["nose"].line("tip").points[0])
    spot = empty_spot_in_box(ed)
    drag(ed, spot, spot + [15.0, -8.0], steps=9)
    np.testing.assert_allclose(points(ed.cartoon, "nose"), points(sample, "nose") + [15.0, -8.0],
                               atol=1e-9)
    assert others_same(ed.cartoon, sample, "nose")
    ed.undo()
    np.testing.assert_array_equal(points(ed.cartoon, "nose"), points(sample, "nose"))
    ed.redo()
    np.testing.assert_allclose(points(ed.cartoon, "nose"), points(sample, "nose") + [15.0, -8.0])


def test_a_corner_handle_scales_the_part_about_its_centre(ed, sample):
    click(ed, sample.parts["eye_left"].line("upper_lid").points[1])
    assert ed.part == "eye_left"
    pts = points(sample, "eye_left")
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    corner = VIEW.to_cartoon(handles(part_box(ed.cartoon.parts["eye_left"], VIEW))["scale2"])
    drag(ed, corner, centre + 1.5 * (corner - centre))
    np.testing.assert_allclose(points(ed.cartoon, "eye_left"), centre + 1.5 * (pts - centre),
                               atol=1e-9)
    assert others_same(ed.cartoon, sample, "eye_left")
    ed.undo()
    np.testing.assert_array_equal(points(ed.cartoon, "eye_left"), pts)


def test_the_turn_handle_turns_the_part_about_its_centre(ed, sample):
    click(ed, sample.parts["nose"].line("tip").points[0])
    pts = points(sample, "nose")
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    knob = VIEW.to_cartoon(handles(part_box(ed.cartoon.parts["nose"], VIEW))["rotate"])
    r = np.hypot(*(knob - centre))
    assert knob[1] < centre[1] and knob[0] == pytest.approx(centre[0])  # above the centre
    drag(ed, knob, centre + [r, 0.0], steps=12)  # a quarter turn, clockwise on screen
    d = pts - centre
    np.testing.assert_allclose(points(ed.cartoon, "nose"), centre + np.column_stack(
        [-d[:, 1], d[:, 0]]), atol=1e-9)
    ed.undo()
    np.testing.assert_array_equal(points(ed.cartoon, "nose"), pts)


def test_a_drag_on_empty_canvas_does_nothing_and_drops_the_selection(ed, sample):
    click(ed, sample.parts["nose"].line("tip").points[0])
    drag(ed, (3.0, 3.0), (200.0, 260.0))  # the canvas corner: outside every part
    assert ed.part is None and ed.drag is None
    assert ed.cartoon is ed.doc.base and not ed.doc.can_undo and not ed.doc.dirty
    assert all(np.array_equal(points(ed.cartoon, n), points(sample, n)) for n in sample.parts)
    ed.drag_to(VIEW.to_screen((100.0, 100.0)), VIEW)  # no button down: nothing either
    ed.release()
    assert not ed.doc.can_undo


def test_a_stroke_of_another_part_inside_the_box_selects_that_part_without_moving(ed, sample):
    click(ed, sample.parts["face"].line("contour").points[8])
    assert ed.part == "face"
    tip = sample.parts["nose"].line("tip").points
    drag(ed, (tip[0] + tip[1]) / 2, (tip[0] + tip[1]) / 2 + [30.0, 30.0])
    assert (ed.part, ed.line) == ("nose", "tip") and not ed.doc.can_undo


def test_adding_a_line_takes_the_presses_as_its_points(ed, sample):
    click(ed, sample.parts["nose"].line("tip").points[0])
    ed.start_line()
    for xy in ([100.0, 100.0], [120.0, 90.0], [140.0, 100.0]):
        click(ed, xy)
    ed.finish_line()
    added = ed.cartoon.parts["nose"].lines[-1]
    np.testing.assert_allclose(added.points, [[100, 100], [120, 90], [140, 100]], atol=1e-9)
    assert ed.line == added.name and ed.doc.can_undo


@pytest.fixture(scope="module")
def glasses_path(tmp_path_factory):
    """A cartoon with glasses (a held-out portrait's), saved."""
    from gen_b_fixtures import cartoon_of

    path = tmp_path_factory.mktemp("glasses") / "g.toon.json"
    cartoon_of("H001034").save(path)
    return path


def lines(cartoon, part: str) -> dict[str, np.ndarray]:
    return {ln.name: ln.points for ln in cartoon.parts[part].lines}


def test_the_glasses_ride_a_dragged_eye_and_come_back_with_undo(glasses_path, tmp_path,
                                                                monkeypatch):
    """Dragging the left eye moves its rim and temple as far (the rim stays round the eye),
    the bridge's left end with them and its right end not, the other rim not at all; undo puts
    the glasses back exactly, redo moves them again; scaling the right eye widens its rim."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("PICTOON_TEMPLATES", "")
    ed = Editor(glasses_path)
    start = ed.cartoon
    assert "glasses" in start.parts
    ed.select("eye_left")
    close = View(6.0, (40.0, 12.0))  # a small eye, zoomed in on as a user would
    spot, shift = empty_spot_in_box(ed, close), np.array([6.0, -4.0])
    drag(ed, spot, spot + shift, view=close)
    moved, before = lines(ed.cartoon, "glasses"), lines(start, "glasses")
    np.testing.assert_allclose(points(ed.cartoon, "eye_left"), points(start, "eye_left") + shift)
    for name in before:
        if name.endswith("_left"):
            np.testing.assert_allclose(moved[name], before[name] + shift, atol=1e-9)
        elif name.endswith("_right"):
            np.testing.assert_array_equal(moved[name], before[name])
    bridge = before["bridge"]
    ends = bridge[:, 0].argmin(), bridge[:, 0].argmax()
    np.testing.assert_allclose(moved["bridge"][ends[0]], bridge[ends[0]] + shift, atol=1e-9)
    np.testing.assert_allclose(moved["bridge"][ends[1]], bridge[ends[1]], atol=1e-9)
    ed.undo()
    for name, pts in lines(ed.cartoon, "glasses").items():
        np.testing.assert_array_equal(pts, before[name])
    ed.redo()
    for name, pts in lines(ed.cartoon, "glasses").items():
        np.testing.assert_array_equal(pts, moved[name])
    ed.select("eye_right")
    ed.nudge(scale=1.2)
    old, new = (np.ptp(lines(c, "glasses")["rim_right"][:, 0]) for c in (start, ed.cartoon))
    assert new == pytest.approx(1.2 * old, rel=0.02)


def test_the_command_line_scale_and_rotate_carry_the_glasses(glasses_path, tmp_path):
    """`pictoon edit --scale eye_right:1.2 --rotate eye_left:10`: the right rim widens as its
    eye, the left rim turns with its eye, as in the window."""
    from pictoon.main import main
    from pictoon.protocol.cartoon import load

    out = tmp_path / "edited.toon.json"
    assert main(["edit", str(glasses_path), "--scale", "eye_right:1.2",
                 "--rotate", "eye_left:10", "-o", str(out)]) == 0
    start, edited = load(glasses_path), load(out)
    old, new = (np.ptp(lines(c, "glasses")["rim_right"][:, 0]) for c in (start, edited))
    assert new == pytest.approx(1.2 * old, rel=0.02)
    turned = lines(edited, "glasses")["rim_left"] - lines(start, "glasses")["rim_left"]
    assert np.abs(turned).max() > 0.5  # the rim went with its eye; without carrying: 0
