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
                            "stream=codec_type,codec_name,duration,width,height", "-of", "json",
                            str(out / "talk.mp4")], capture_output=True, text=True, check=True)
    streams = {s["codec_type"]: s for s in json.loads(probe.stdout)["streams"]}
    assert streams["video"]["codec_name"] == "h264" and streams["audio"]["codec_name"] == "aac"
    assert abs(float(streams["video"]["duration"]) - float(streams["audio"]["duration"])) <= 0.04
    # the talking video blinks and moves its head: the eyes' ink drops in some frames (lids
    # shut over the irises) and the nose moves about (it nods too where the lip frames carry
    # the daemon's `accent`)
    # H.264 frames have even sides: an odd-sized picture (339 x 512) loses its last column
    w, h = int(streams["video"]["width"]), int(streams["video"]["height"])
    assert abs(w - png.shape[1]) <= 1 and abs(h - png.shape[0]) <= 1
    raw = subprocess.run(["ffmpeg", "-loglevel", "error", "-i", str(out / "talk.mp4"), "-f",
                          "rawvideo", "-pix_fmt", "gray", "-"], capture_output=True,
                         check=True).stdout
    video = np.frombuffer(raw, np.uint8).reshape(-1, h, w).astype(float)
    k = w / cartoon.width

    def box(*parts: str, pad: float = 4) -> tuple[slice, slice]:
        pts = np.vstack([cartoon.parts[p].control_points() for p in parts]) * k
        (x0, y0), (x1, y1) = pts.min(axis=0) - pad, pts.max(axis=0) + pad
        return slice(int(y0), int(y1)), slice(int(x0), int(x1))

    eyes = (255 - video[(slice(None), *box("eye_left", "eye_right"))]).sum(axis=(1, 2))
    assert (eyes < 0.7 * np.median(eyes)).sum() >= 2, "the demo never blinks"
    nose = video[(slice(None), *box("nose"))]  # the mouth does not reach it: only the head
    assert np.abs(nose - nose[0]).mean(axis=(1, 2)).max() > 2.0, "the demo's head never moves"
