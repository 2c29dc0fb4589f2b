"""`pictoon edit` (scripted) and `pictoon templates`: outputs and one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from pictoon.editor import ops
from pictoon.editor.templates import apply_all, library
from pictoon.main import main
from pictoon.protocol.cartoon import load


@pytest.fixture
def face(sample, tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("PICTOON_TEMPLATES", "")
    path = tmp_path / "face.toon.json"
    sample.save(path)
    return path


def test_edit_applies_templates_and_part_edits(face, sample, tmp_path):
    out = tmp_path / "out.toon.json"
    assert main(["edit", str(face), "--apply", "smile:0.7", "--apply", "fat:0.4",
                 "--scale", "nose:1.2", "--off", "eye_left.iris", "-o", str(out)]) == 0
    lib = library()
    expected = apply_all(sample, [(lib["smile"], 0.7), (lib["fat"], 0.4)])
    expected = ops.set_line_on(ops.scale_part(expected, "nose", 1.2), "eye_left", "iris", False)
    got = load(out)
    for name, part in expected.parts.items():
        for a, b in zip(part.lines, got.parts[name].lines):
            assert (a.name, a.on) == (b.name, b.on)
            np.testing.assert_allclose(a.points, b.points, atol=1e-3)


@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_edit_writes_pictures(face, tmp_path, suffix):
    out = tmp_path / f"out{suffix}"
    assert main(["edit", str(face), "--apply", "surprise", "-o", str(out), "--size", "256"]) == 0
    if suffix == ".svg":
        assert out.read_text().startswith("<?xml")
    else:
        img = np.asarray(Image.open(out).convert("L"))
        assert img.shape == (256, 256) and (img < 128).mean() > 0.005


def test_templates_lists_draws_and_saves(face, sample, tmp_path, capsys):
    assert main(["templates"]) == 0
    listing = capsys.readouterr().out
    for name in ("smile", "grin", "rage", "sad", "surprise", "grimace", "wink", "disgust",
                 "sleepy", "fat", "thin", "big_eyes"):
        assert f"\n{name} " in listing
    sheet = tmp_path / "sheet.png"
    assert main(["templates", "--sheet", str(sheet), "--only", "smile,wink", "--cell", "120"]) == 0
    w, h = Image.open(sheet).size
    assert w > 3 * 120 and h > 120
    edited = tmp_path / "pout.toon.json"
    ops.scale_part(sample, "mouth", 0.8).save(edited)
    assert main(["templates", "--new", "pout", "--neutral", str(face), "--edited",
                 str(edited)]) == 0
    saved = tmp_path / "config" / "pictoon" / "templates" / "pout.json"
    assert json.loads(saved.read_text())["parts"].keys() == {"mouth"}
    assert "pout" in library()


@pytest.mark.parametrize("argv,needle", [
    (["--apply", "nosuch", "-o", "x.json"], "unknown template"),
    (["--apply", "smile:9", "-o", "x.json"], "saliency must be in"),
    (["--scale", "nose", "-o", "x.json"], "PART:FACTOR"),
    (["--scale", "ears:2", "-o", "x.json"], "no part 'ears'"),
    (["--off", "nose.bridge", "-o", "x.json"], "no line 'bridge'"),
    (["--apply", "smile"], "need -o"),
    (["--apply", "smile", "-o", "x.txt"], "write a .toon.json"),
])
def test_edit_bad_input_is_one_line(face, tmp_path, capsys, argv, needle, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["edit", str(face), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_edit_refuses_a_broken_cartoon(tmp_path, capsys):
    bad = tmp_path / "bad.toon.json"
    bad.write_text('{"schema": "pictoon.cartoon", "version": 1}')
    assert main(["edit", str(bad), "--apply", "smile", "-o", str(tmp_path / "x.json")]) == 2
    assert "canvas" in capsys.readouterr().err
