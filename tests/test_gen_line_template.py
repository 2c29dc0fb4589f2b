"""The line template: named details from landmarks, the mouth contract, priors from drawings."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pictoon.generator import line_template
from pictoon.protocol import mouth as m
from pictoon.protocol.cartoon import Cartoon, loads
from pictoon.protocol.geometry import split_strokes

from gen_b_fixtures import aligned_drawings, drawings

DETAILS = ["eye_left.crease", "eye_right.crease", "eye_left.lower_lid", "eye_right.lower_lid",
           "nose.nostril_left", "nose.nostril_right", "nose.wing_left", "nose.wing_right",
           "mouth.lip_line", "face.chin", "face.ear_left", "face.ear_right", "face.fold_left",
           "face.fold_right", "face.contour", "brow_left.brow", "eye_left.iris"]


def face_lm(scale: float = 80.0, offset=(128.0, 108.0)) -> np.ndarray:
    return m.MEAN_FACE * scale + np.array(offset)


def test_every_detail_the_paper_shows_is_a_template_line():
    parts = line_template.build_lines(face_lm())
    keys = {f"{p.name}.{ln.name}" for p in parts.values() for ln in p.lines}
    assert set(DETAILS) <= keys
    assert set(parts) >= {"face", "mouth", "nose", "eye_left", "eye_right", "brow_left",
                          "brow_right"}
    contour = parts["face"].line("contour")
    # the face contour in three strokes, as the paper
    assert len(split_strokes(contour.points, contour.closed, contour.splits)) == 3


def test_lines_start_where_their_landmarks_are_and_scale_with_the_face():
    lm = face_lm()
    parts = line_template.build_lines(lm)
    lid = parts["eye_left"].line("upper_lid").points
    assert np.allclose(lid[[0, -1]], lm[[36, 39]])
    crease = parts["eye_left"].line("crease").points
    assert (crease[:, 1] < lid[:, 1].max()).all()  # the double eyelid lies above the lid
    ear = parts["face"].line("ear_left").points
    jaw_x = np.interp(ear[:, 1], lm[0:4, 1], lm[0:4, 0])
    assert (ear[:, 0] < jaw_x + 0.5).all()  # the image-left ear is outside the jaw
    big = line_template.build_lines(face_lm(160.0))
    assert big["eye_left"].line("upper_lid").width == pytest.approx(
        2 * parts["eye_left"].line("upper_lid").width)


def test_mouth_lines_index_the_lip_so_lip_sync_moves_them():
    parts = line_template.build_lines(face_lm())
    mouth = parts["mouth"]
    assert mouth.lip.shape == (20, 2)
    assert all(ln.lip_indices is not None for ln in mouth.lines)
    # the resting lip is closed: inner lips met
    assert np.allclose(mouth.lip[list(m.INNER_UPPER)], mouth.lip[list(m.INNER_LOWER)])
    cartoon = Cartoon(256, 256, parts)
    opened = m.NEUTRAL_LIP.copy()
    opened[list(m.INNER_LOWER), 1] += 0.3
    moved = cartoon.with_lip(m.onto_mouth(opened, mouth.lip))
    inner = moved.parts["mouth"].line("inner_lower")
    assert inner.points[:, 1].max() > mouth.line("inner_lower").points[:, 1].max() + 5
    # and the contract survives a save and load
    again = loads(moved.dumps())
    assert again.parts["mouth"].line("lip_line").lip_indices == mouth.line("lip_line").lip_indices


def test_training_drawings_keep_the_mouth_contract():
    for c in drawings():
        mouth = c.parts["mouth"]
        assert mouth.lip is not None and mouth.lip.shape == (20, 2)
        assert all(ln.lip_indices is not None for ln in mouth.lines)


def test_priors_from_the_training_drawings():
    mean, aligned = aligned_drawings()
    priors = line_template.fit_priors(aligned, mean)
    n = len(aligned)
    assert priors.n_drawings == n
    for key in DETAILS:
        part, name = key.split(".")
        drawn = sum(any(ln.name == name and ln.on for ln in d[part].lines) for d in aligned)
        assert priors[key].p_on == pytest.approx((drawn + 1) / (n + 2))
    assert priors["eye_left.upper_lid"].p_on > 0.9
    assert priors["nose.bridge_left"].p_on < 0.1  # the default style never draws it
    assert 0.1 < priors["eye_left.crease"].p_on < 0.99
    # p(theta): mean of the drawn lines, a proper covariance
    lid = priors["eye_left.upper_lid"]
    drawn = np.stack([d["eye_left"].line("upper_lid").points for d in aligned])
    assert np.allclose(lid.mean, drawn.mean(axis=0))
    assert np.all(np.linalg.eigvalsh(lid.cov) > 0)
    assert lid.width == pytest.approx(np.median([d["eye_left"].line("upper_lid").width
                                                 for d in aligned]))
    fold = priors["face.fold_left"]
    assert np.sqrt(np.diag(fold.cov)).mean() > np.sqrt(np.diag(lid.cov)).mean()
    # serialisable as plain JSON
    back = line_template.TemplatePriors.from_dict(json.loads(json.dumps(priors.to_dict())))
    assert np.allclose(back["face.contour"].cov, priors["face.contour"].cov)
    assert back["face.contour"].splits == priors["face.contour"].splits == (3, 5)


def test_an_artists_own_lines_join_the_priors_and_points_are_resampled():
    mean, aligned = aligned_drawings()
    extra = []
    for d in aligned[:5]:
        d = {k: v.copy() for k, v in d.items()}
        lid = d["eye_left"].line("upper_lid")
        lid.points = line_template.resample(lid.points, 7)  # an artist using 7 points
        d["face"].lines.append(line_template.Line("freckles", d["face"].line("chin").points + 9))
        extra.append(d)
    priors = line_template.fit_priors(extra, mean)
    assert priors["face.freckles"].p_on > 0.8
    assert priors["eye_left.upper_lid"].mean.shape == (4, 2)
    pts = np.array([[0.0, 0], [10, 0], [20, 5], [30, 0]])
    r = line_template.resample(pts, 6)
    assert np.allclose(r[[0, -1]], pts[[0, -1]]) and len(r) == 6


def test_the_drawing_procedure_reproduces_a_committed_drawing(monkeypatch):
    """make_drawings is reproducible: one portrait redrawn equals its committed drawing. The
    drawings' hair was cut with the person model's padded framing alone (the second, cut framing
    of a tight crop came later, 3a10f63, and moves C000380's hair by up to 14 px): redrawing the
    drawings, and retraining the default style on them, is its own change, so the portrait is
    redrawn with the framing the drawings had."""
    import make_drawings  # tools/

    from gen_b_fixtures import TRAINING, landmarks, photo
    from pictoon.generator import person

    padded = person.framings
    monkeypatch.setattr(person, "framings", lambda rgb, box, both=True: padded(rgb, box, False))

    pid = "C000380"
    fixes = json.loads((TRAINING / "corrections.json").read_text()).get(pid, {})
    new = make_drawings.draw_portrait(photo(pid), landmarks(pid), fixes, pid)
    old = next(d for d in drawings() if d.meta.get("photo") == f"{pid}.jpg")
    assert set(new.parts) == set(old.parts)
    for name, part in old.parts.items():
        assert [ln.name for ln in new.parts[name].lines] == [ln.name for ln in part.lines]
        for ln in part.lines:
            got = new.parts[name].line(ln.name)
            assert got.on == ln.on, f"{name}.{ln.name}"
            assert got.points.shape == ln.points.shape and np.allclose(got.points, ln.points,
                                                                       atol=0.01)


def test_the_rest_mouth_keeps_each_lips_thickness():
    """A smile with teeth closes with each lip moved half the gap towards the other: the
    corners stay, the mouth's centre stays, both lips keep their thickness; meeting halfway
    (the committed drawings' way) thickened the upper lip by half the gap."""
    from gen_b_fixtures import landmarks
    from gen_fixtures import HELD_OUT

    lm = landmarks(HELD_OUT[0])
    photo_lip = lm[48:68]
    gap = (photo_lip[list(m.INNER_LOWER), 1] - photo_lip[list(m.INNER_UPPER), 1]).mean()
    assert gap > 2  # a smile with teeth
    lip = line_template.neutral_lip(lm)
    np.testing.assert_allclose(lip[list(m.INNER_LOWER)], lip[list(m.INNER_UPPER)])
    np.testing.assert_allclose(lip[[0, 6, 12, 16]], photo_lip[[0, 6, 12, 16]])  # corners
    centre = lambda p: p[:12].mean(axis=0)  # noqa: E731  (the outer outline's)
    assert np.hypot(*(centre(lip) - centre(photo_lip))) < 0.1 * gap
    lower = lambda p: p[[8, 9, 10], 1].mean() - p[[19, 18, 17], 1].mean()  # noqa: E731
    upper = lambda p: p[[13, 14, 15], 1].mean() - p[[2, 3, 4], 1].mean()  # noqa: E731
    assert lower(lip) == pytest.approx(lower(photo_lip), abs=0.3)
    assert upper(lip) == pytest.approx(upper(photo_lip), abs=0.3)
    halfway = line_template.neutral_lip(lm, halfway=True)
    assert upper(halfway) > upper(photo_lip) + 0.4 * gap
