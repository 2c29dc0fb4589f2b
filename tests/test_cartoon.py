"""The cartoon document: round trips, the mouth contract, and refusing bad files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pictoon.protocol import CORE_PARTS, CartoonError, load, loads
from pictoon.protocol.sample import build_sample
from pictoon.protocol import mouth


def test_sample_has_the_seven_parts_and_hair(sample):
    assert set(CORE_PARTS) <= set(sample.parts)
    assert "hair" in sample.parts
    assert sample.landmarks.shape == (68, 2)


def test_shipped_sample_is_what_build_sample_makes(sample):
    built = build_sample()
    assert json.loads(built.dumps()) == json.loads(sample.dumps())


def test_save_load_round_trip(tmp_path, sample):
    path = tmp_path / "a.toon.json"
    sample.save(path)
    again = load(path)
    assert again.dumps() == sample.dumps()
    for (p1, l1), (p2, l2) in zip(sample.lines(), again.lines()):
        assert p1.name == p2.name and l1.name == l2.name
        np.testing.assert_allclose(l1.points, l2.points, atol=1e-3)


def test_mouth_lines_follow_the_lip(sample):
    mouth_part = sample.parts["mouth"]
    moved = mouth_part.lip + [0, 5]
    after = sample.with_lip(moved).parts["mouth"]
    for line in after.lines:
        np.testing.assert_allclose(line.points, moved[list(line.lip_indices)])
    # the original is untouched
    np.testing.assert_allclose(sample.parts["mouth"].lip, mouth_part.lip)


def test_other_mouth_lines_move_with_the_lips_nearest_them(sample):
    """A template's teeth or tongue (lines without lip indices) open with the speaking mouth."""
    from pictoon.protocol.cartoon import Line

    mouth_part = sample.parts["mouth"].copy()
    lip = mouth_part.lip
    top, bottom = lip[[2, 3, 4]].mean(axis=0), lip[[8, 9, 10]].mean(axis=0)
    size = np.ptp(lip[:, 0])
    mouth_part.lines += [Line("teeth", [top + [-0.1 * size, 0.03 * size], top + [0.1 * size,
                                                                              0.03 * size]]),
                         Line("tongue", [bottom + [0, 0.2 * size]])]
    opened = lip.copy()
    opened[8:11] += [0, 0.3 * size]  # the middle of the lower lip drops, outer and inner
    opened[17:20] += [0, 0.3 * size]
    after = {ln.name: ln for ln in mouth_part.with_lip(opened).lines}
    before = {ln.name: ln for ln in mouth_part.lines}
    teeth = after["teeth"].points - before["teeth"].points
    tongue = after["tongue"].points - before["tongue"].points
    assert np.abs(teeth).max() < 0.05 * size  # under the still upper lip: stays
    assert 0.2 * size < tongue[0, 1] <= 0.3 * size + 1e-9  # over the dropping lower lip: drops
    same = {ln.name: ln for ln in mouth_part.with_lip(lip).lines}
    np.testing.assert_allclose(same["tongue"].points, before["tongue"].points)


def test_canonical_round_trip_and_onto_mouth(sample):
    lip = sample.parts["mouth"].lip
    frame = mouth.MouthFrame.of(lip)
    np.testing.assert_allclose(frame.from_canonical(frame.to_canonical(lip)), lip, atol=1e-9)
    # the neutral canonical mouth leaves a cartoon's mouth where it is
    np.testing.assert_allclose(mouth.onto_mouth(mouth.NEUTRAL_LIP, lip), lip, atol=1e-9)
    opened = mouth.NEUTRAL_LIP.copy()
    opened[list(mouth.INNER_LOWER), 1] += 0.2
    assert mouth.lip_scalars(opened)["open"] == pytest.approx(0.2)
    moved = mouth.onto_mouth(opened, lip)
    gap = moved[list(mouth.INNER_LOWER), 1] - moved[list(mouth.INNER_UPPER), 1]
    assert np.allclose(gap, 0.2 * frame.width, atol=1e-6)


def test_neutral_mouth_is_closed():
    s = mouth.lip_scalars(mouth.NEUTRAL_LIP)
    assert s["open"] == 0 and s["width"] == pytest.approx(1) and s["round"] == 0


def _doc(sample):
    return json.loads(sample.dumps())


@pytest.mark.parametrize("mutate, field", [
    (lambda d: d.update(version=99), "version"),
    (lambda d: d.update(schema="other"), "schema"),
    (lambda d: d.pop("canvas"), "canvas"),
    (lambda d: d["canvas"].update(width=-3), "canvas.width"),
    (lambda d: d["canvas"].update(height="big"), "canvas.height"),
    (lambda d: d.update(landmarks=[[0, 0]] * 67), "landmarks"),
    (lambda d: d["parts"][1]["lines"][0].update(points=[[0, 0], [1]]), "parts[1].lines[0].points[1]"),
    (lambda d: d["parts"][1]["lines"][0].update(points=[[0, 0], [float("nan"), 1]]),
     "parts[1].lines[0].points[1]"),
    (lambda d: d["parts"][1]["lines"][0].update(width="thick"), "parts[1].lines[0].width"),
    (lambda d: d["parts"][1]["lines"][0].update(taper=[0.2]), "parts[1].lines[0].taper"),
    (lambda d: d["parts"][1]["lines"][0].update(on="yes"), "parts[1].lines[0].on"),
    (lambda d: d["parts"][1]["lines"][0].update(splits=[400]), "parts[1].lines[0].splits"),
    (lambda d: d["parts"][1]["lines"][0].pop("name"), "parts[1].lines[0].name"),
    (lambda d: d["parts"].append(d["parts"][0]), "parts[8].name"),
    (lambda d: d["parts"][-1].pop("lip"), "parts[7].lines[0].lip_indices"),
    (lambda d: d["parts"][-1]["lines"][0].update(lip_indices=[0, 25]), "parts[7].lines[0].lip_indices"),
])
def test_malformed_documents_name_the_field(sample, mutate, field):
    doc = _doc(sample)
    assert doc["parts"][7]["name"] == "mouth"
    mutate(doc)
    with pytest.raises(CartoonError) as err:
        loads(json.dumps(doc))
    assert err.value.field == field
    assert field in str(err.value)


def test_not_json_and_missing_file(tmp_path):
    bad = tmp_path / "bad.toon.json"
    bad.write_text("{not json")
    with pytest.raises(CartoonError, match="not JSON"):
        load(bad)
    with pytest.raises(CartoonError, match="no such file"):
        load(tmp_path / "missing.toon.json")


def test_save_is_atomic(tmp_path, sample, monkeypatch):
    path = tmp_path / "keep.toon.json"
    sample.save(path)
    before = path.read_text()

    def boom(*a, **k):
        raise RuntimeError("disk full")
    monkeypatch.setattr(type(sample), "dumps", boom)
    with pytest.raises(RuntimeError):
        sample.save(path)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["keep.toon.json"]


def test_framed_crops_to_the_drawing_and_records_the_shift(sample):
    framed = sample.framed(margin=0.1)
    pts = np.vstack([ln.points for _, ln in framed.lines() if ln.on])
    assert pts.min() >= 0 and (pts.max(axis=0) <= [framed.width, framed.height]).all()
    assert framed.width < sample.width and framed.height < sample.height
    offset = np.array(framed.meta["offset"])
    np.testing.assert_allclose(framed.landmarks - offset, sample.landmarks)
    np.testing.assert_allclose(framed.parts["mouth"].lip - offset, sample.parts["mouth"].lip)
    # mouth lines still follow the lip
    mouth_part = framed.parts["mouth"]
    for line in mouth_part.lines:
        np.testing.assert_allclose(line.points, mouth_part.lip[list(line.lip_indices)])
    again = framed.framed(margin=0.1)
    assert (again.width, again.height) == (framed.width, framed.height)
    np.testing.assert_allclose(np.array(again.meta["offset"]), offset)
