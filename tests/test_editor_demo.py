"""`pictoon demo`: from the shipped portrait and sentence to every output, offline."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from pictoon.protocol.cartoon import load

pytestmark = pytest.mark.slow


def test_demo_makes_every_output(tmp_path):
    out = tmp_path / "demo-out"
    r = subprocess.run([sys.executable, "-m", "pictoon.main", "demo", "-o", str(out)],
                       capture_output=True, text=True, timeout=300,
                       env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert r.returncode == 0, r.stderr
    for name in ("cartoon.toon.json", "cartoon.svg", "cartoon.png", "expressions.png",
                 "talk.mp4"):
        assert str(out / name) in r.stdout, name
    cartoon = load(out / "cartoon.toon.json")
    assert cartoon.landmarks is not None and {"mouth", "eye_left", "face"} <= set(cartoon.parts)
    assert (out / "cartoon.svg").read_text().startswith("<?xml")
    png = np.asarray(Image.open(out / "cartoon.png").convert("L"))
    assert max(png.shape) == 512 and (png < 128).mean() > 0.005
    sheet = Image.open(out / "expressions.png")
    assert sheet.width > 1000 and sheet.height > 800
    probe = subprocess.run(["ffprobe", "-v", "error", "-show_entries",
                            "stream=codec_type,codec_name,duration", "-of", "json",
                            str(out / "talk.mp4")], capture_output=True, text=True, check=True)
    streams = {s["codec_type"]: s for s in json.loads(probe.stdout)["streams"]}
    assert streams["video"]["codec_name"] == "h264" and streams["audio"]["codec_name"] == "aac"
    assert abs(float(streams["video"]["duration"]) - float(streams["audio"]["duration"])) <= 0.04
