"""The photo's mouth as it is (`generator/teeth.py`): on the held-out portraits, labelled by eye
and never used to set a threshold, open mouths with teeth are drawn open with teeth and closed
ones closed; the still cartoon shows them, lip sync rests on the mouth closed, and when the lip
stream opens it the upper teeth show, riding the upper lip."""

from __future__ import annotations

import json
import subprocess
import sys
from functools import lru_cache

import numpy as np
import pytest

from pictoon.generator import teeth
from pictoon.generator.line_template import neutral_lip
from pictoon.protocol import mouth as m
from pictoon.protocol.geometry import signed_area
from pictoon.protocol.look import resolve

from gen_b_fixtures import photo
from gen_fixtures import ROOT, portrait

LABELS = json.loads((ROOT / "generator" / "training" / "default" / "mouths.json").read_text())
OPEN_TEETH, CLOSED = "A000361", "B001239"  # held out: a smile with teeth, closed lips


@lru_cache(maxsize=1)
def _detector():
    from pictoon.generator.landmarks import default_detector
    return default_detector()


@lru_cache(maxsize=1)
def _maker():
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    return Cartoonizer(resolve_style(None))


@lru_cache(maxsize=None)
def _cartoon(pid: str):
    return _maker()(photo(pid)).cartoon


def _fills(cartoon, kind: str) -> float:
    """The summed area of the colour theme's fills of `kind` (canvas pixels)."""
    return sum(abs(signed_area(p)) for _, k, p in resolve(cartoon).fills if k == kind)


def test_held_out_mouths_agree_with_the_eye():
    """Teeth (lips apart, teeth showing) or closed, as labelled by eye: at least 35 of the 40
    held-out portraits agree (36 when measured: faint teeth in shade are missed), and no
    closed mouth is drawn open."""
    agree, wrong_open = 0, []
    for pid, label in LABELS["test"].items():
        reading = teeth.read_mouth(photo(pid), _detector().find(photo(pid)).points)
        agree += reading.teeth == (label == "teeth")
        if label == "closed" and reading.open:
            wrong_open.append(pid)
    assert not wrong_open
    assert agree >= 35


def test_the_still_shows_the_photos_mouth_open_with_teeth():
    """A smile with teeth is drawn with the photo's own lips apart and the teeth filling most
    of the opening; a closed mouth stays closed, its teeth hidden (and waiting for lip sync)."""
    smile = _cartoon(OPEN_TEETH)
    lip = smile.parts["mouth"].lip
    photo_gap = m.inner_gaps(smile.landmarks[48:68]).mean()
    assert m.inner_gaps(lip).mean() == pytest.approx(photo_gap, abs=1e-6) and photo_gap > 0.1
    assert smile.meta[m.PHOTO_MOUTH]["teeth"] is True
    opening = abs(signed_area(lip[12:]))
    assert _fills(smile, "teeth") > 0.6 * opening
    closed = _cartoon(CLOSED)
    assert np.abs(m.inner_gaps(closed.parts["mouth"].lip)).max() < 1e-6
    assert closed.parts["mouth"].line(m.TEETH).on
    assert _fills(closed, "teeth") < 1e-6
    assert not [ln for name, ln in resolve(closed).lines if ln.name == m.TEETH]


def test_small_webcam_teeth_below_the_lips_shadow_are_drawn():
    """A webcam's small mouth (GRID lrwp9a, 44 pixels wide), rolled and saved as a JPEG: its teeth
    begin two pixels below the upper lip's landmarks (its shadow, the JPEG's blur), five samples
    of the mouth's frame. They are read as teeth and drawn as teeth, filling at least a quarter
    of the opening (drawn as an empty dark opening when the teeth had to begin within two
    samples of the lip), as on the photo as it is."""
    import everyday

    for name in ("grid-lrwp9a", "lrwp9a-rolled"):
        cartoon = _maker()(everyday.sample(name).rgb).cartoon
        assert cartoon.meta[m.PHOTO_MOUTH]["teeth"] is True, name
        opening = abs(signed_area(cartoon.parts["mouth"].lip[12:]))
        assert _fills(cartoon, "teeth") > 0.25 * opening, name


def test_lip_sync_rests_on_the_closed_mouth_and_opens_with_teeth():
    """The renderer's pose in silence (the neutral lip frame) is the photo's mouth closed,
    exactly the rest mouth of before; an open lip frame opens it, and the upper teeth show
    under the upper lip, on the photo that showed teeth and on the one that did not."""
    from pictoon.render.pose import Pose

    talking = m.NEUTRAL_LIP.copy()
    talking[list(m.LOWER_LIP), 1] += 0.15
    for pid in (OPEN_TEETH, CLOSED):
        cartoon = _cartoon(pid)
        pose = Pose(cartoon)
        rest = pose.pose(0.0, m.NEUTRAL_LIP.copy())
        np.testing.assert_allclose(rest.mouth.lip, neutral_lip(cartoon.landmarks), atol=1e-3)
        assert _fills(rest, "teeth") < 0.05
        opened = pose.pose(0.0, talking)
        assert m.inner_gaps(opened.mouth.lip).mean() > 0.1
        assert _fills(opened, "teeth") > 0.1 * abs(signed_area(opened.mouth.lip[12:]))
        upper = opened.mouth.lip[list(m.INNER_UPPER)]
        edge = opened.mouth.line(m.TEETH).points
        assert edge[:, 1].mean() > upper[:, 1].mean()  # hanging from the upper lip
        assert edge[:, 1].mean() < upper[:, 1].mean() + 0.2 * m.MouthFrame.of(opened.mouth.lip).width


def _hang(cartoon) -> float:
    """How far the teeth line hangs below the upper inner lip (mean over the middle half of the
    mouth), in pixels."""
    mouth = cartoon.parts["mouth"]
    frame = m.MouthFrame.of(mouth.lip)
    edge = frame.to_canonical(mouth.line(m.TEETH).points)
    top = m._across(frame, [mouth.lip[list(m.INNER_UPPER_CHAIN)]], edge[:, 0])[0]
    mid = np.abs(edge[:, 0]) < 0.25
    return float(((edge[:, 1] - top) * frame.width)[mid].mean())


def test_templates_carry_the_teeth_on_the_upper_lip():
    """Surprise drops the jaw into an O: the teeth go up with the upper lip, hanging as far
    below it as before (the teeth left where they were filled a third of the O more: a white
    band), and fill less than half the O; a template that adds teeth (grin) switches the
    mouth's own on, one row, on an open mouth with teeth and on a closed one."""
    from pictoon.editor.templates import library

    lib = library()
    smile = _cartoon(OPEN_TEETH)
    o = lib["surprise"].apply(smile, 1.0)
    assert _hang(o) == pytest.approx(_hang(smile), rel=0.3)
    assert _fills(o, "teeth") < 0.45 * abs(signed_area(o.parts["mouth"].lip[12:]))
    for grin in (lib["grin"].apply(_cartoon(pid), 1.0) for pid in (OPEN_TEETH, CLOSED)):
        rows = [ln for ln in grin.parts["mouth"].lines if ln.name == m.TEETH]
        assert len(rows) == 1 and rows[0].on
        assert 0 < _hang(grin) < 0.2 * m.MouthFrame.of(grin.parts["mouth"].lip).width
        assert _fills(grin, "teeth") > 0


def test_rest_takes_out_only_the_photos_opening():
    """`closed_lip` with the photo's gaps closes the photo's mouth, keeps an expression's extra
    opening, and a cartoon without `meta.photo_mouth` rests on its mouth as drawn."""
    lm = _detector().find(photo(OPEN_TEETH)).points
    lip = lm[48:68]
    gaps = m.inner_gaps(lip)
    np.testing.assert_allclose(m.inner_gaps(m.closed_lip(lip, gaps)), 0.0, atol=1e-9)
    np.testing.assert_allclose(m.closed_lip(lip), m.closed_lip(lip, gaps))
    wider = lip.copy()
    width = m.MouthFrame.of(lip).width
    wider[list(m.INNER_LOWER), 1] += 0.1 * width  # an expression opens it a tenth more
    assert m.inner_gaps(m.closed_lip(wider, gaps)).mean() == pytest.approx(0.1, abs=0.01)
    np.testing.assert_array_equal(m.rest_lip(lip, {}), lip)
    np.testing.assert_allclose(m.rest_lip(lip, {m.PHOTO_MOUTH: {"gaps": gaps.tolist()}}),
                               m.closed_lip(lip), atol=1e-9)


def test_teeth_show_only_inside_the_opening():
    """`teeth_shape`: nothing at all for a shut mouth, and an edge lying on the lower lip (teeth
    filling the opening) is no stroke, only the fill."""
    lip = _detector().find(photo(OPEN_TEETH)).points[48:68]
    shut = m.closed_lip(lip)
    edge = shut[list(m.INNER_UPPER_CHAIN)] + [0.0, 5.0]
    poly, pieces = m.teeth_shape(shut, edge)
    assert len(poly) == 0 and pieces == []
    poly, pieces = m.teeth_shape(lip, lip[list(m.INNER_LOWER_CHAIN)] + [0.0, 3.0])
    assert abs(signed_area(poly)) == pytest.approx(abs(signed_area(lip[12:])), rel=0.25)
    assert pieces == []
    poly, pieces = m.teeth_shape(lip, (lip[list(m.INNER_UPPER_CHAIN)]
                                       + lip[list(m.INNER_LOWER_CHAIN)][::-1]) / 2)
    assert len(pieces) == 1 and len(pieces[0]) > 10


def test_teeth_switch_off_from_the_editor(tmp_path):
    """`pictoon edit --off mouth.teeth` draws the open mouth without its teeth (dark inside)."""
    src = tmp_path / "smile.toon.json"
    assert subprocess.run([sys.executable, "-m", "pictoon", "cartoonize", str(portrait(OPEN_TEETH)),
                           "-o", str(src)], capture_output=True).returncode == 0
    out = tmp_path / "plain.toon.json"
    run = subprocess.run([sys.executable, "-m", "pictoon", "edit", str(src), "--off", "mouth.teeth",
                          "-o", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    from pictoon.protocol.cartoon import load
    before, after = load(src), load(out)
    assert _fills(before, "teeth") > 0 and _fills(after, "teeth") == 0
    assert _fills(after, "mouth") > 0


def test_a_template_switches_the_teeth_off():
    """A template saying `off: {"teeth": s}` switches the mouth's own teeth off from `s` (they
    ride the upper lip, but its switches still hold)."""
    from dataclasses import replace

    from pictoon.editor.templates import library

    grin = library()["grin"]
    spec = replace(grin.parts["mouth"], add=[], off={m.TEETH: 0.5})
    bare = replace(grin, parts={"mouth": spec})
    smile = _cartoon(OPEN_TEETH)
    assert bare.apply(smile, 0.4).parts["mouth"].line(m.TEETH).on
    assert not bare.apply(smile, 0.6).parts["mouth"].line(m.TEETH).on
    assert _fills(bare.apply(smile, 0.6), "teeth") == 0
