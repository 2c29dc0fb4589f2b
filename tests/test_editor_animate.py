"""`pictoon animate` and the expression timelines: real speech, the shipped lip model, ffmpeg."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest
from PIL import Image

from pictoon.editor.expressions import Key, LiveExpressions, Timeline, parse_key
from pictoon.editor.templates import TemplateError, library
from pictoon.main import main
from pictoon.protocol.mouth import NEUTRAL_LIP, onto_mouth
from pictoon.render.pose import Pose

FPS = 25


@pytest.fixture(scope="module")
def speech(shared, tmp_path_factory):
    """A GRID sentence (real speech with silence either side) as a 16 kHz mono WAV."""
    out = tmp_path_factory.mktemp("speech") / "speech.wav"
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-i",
                    str(shared / "data" / "grid" / "lbax4n.mpg"), "-vn", "-ac", "1", "-ar",
                    "16000", str(out)], check=True)
    return out


@pytest.fixture(scope="module")
def lib():
    return library()


def probe(path) -> dict:
    out = subprocess.run(["ffprobe", "-v", "error", "-show_entries",
                          "stream=codec_type,codec_name,duration,r_frame_rate,nb_frames",
                          "-of", "json", str(path)], capture_output=True, text=True, check=True)
    return {s["codec_type"]: s for s in json.loads(out.stdout)["streams"]}


def frames_of(path, w: int, h: int) -> np.ndarray:
    raw = subprocess.run(["ffmpeg", "-loglevel", "error", "-i", str(path), "-f", "rawvideo",
                          "-pix_fmt", "rgb24", "-"], capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(-1, h, w, 3)


def loudness(wav, fps: int = FPS) -> np.ndarray:
    from pictoon.daemon.audio import read_audio
    samples, rate = read_audio(wav)
    hop = rate // fps
    n = len(samples) // hop
    return np.sqrt((samples[: n * hop].reshape(n, hop) ** 2).mean(axis=1))


def test_animate_mp4_lasts_as_long_as_the_audio_and_the_mouth_speaks(sample, speech, tmp_path):
    src = tmp_path / "face.toon.json"
    sample.save(src)
    out = tmp_path / "talk.mp4"
    assert main(["animate", str(src), str(speech), "-o", str(out), "--still"]) == 0  # the mouth
    streams = probe(out)
    assert streams["video"]["codec_name"] == "h264" and streams["audio"]["codec_name"] == "aac"
    assert streams["video"]["r_frame_rate"] == "25/1"
    audio_seconds = len(open(speech, "rb").read()[44:]) / 2 / 16000
    assert abs(float(streams["video"]["duration"]) - audio_seconds) <= 1 / FPS
    assert abs(float(streams["audio"]["duration"]) - audio_seconds) <= 1 / FPS

    video = frames_of(out, sample.width, sample.height).astype(np.int16)
    lo, hi = sample.mouth.lip.min(axis=0), sample.mouth.lip.max(axis=0)
    (x0, y0), (x1, y1) = np.floor(lo - 12).astype(int), np.ceil(hi + 30).astype(int)
    mouth = video[:, y0:y1, x0:x1]
    change = np.abs(mouth - mouth[0]).mean(axis=(1, 2, 3))  # the clip starts in silence
    loud = loudness(speech)
    n = min(len(change), len(loud))
    change, loud = change[:n], loud[:n]
    speaking = loud > 0.25 * loud.max()
    # the silence after the sentence (before it, this speaker's mouth is already open in the
    # video, and the lip model, learned from real mouths, opens it too)
    silent = np.arange(n) > np.flatnonzero(speaking)[-1] + 5
    assert speaking.sum() > 15 and silent.sum() > 5
    print("mouth change speaking / silent:", change[speaking].mean(), change[silent].mean())
    assert change[speaking].mean() > 3 * max(change[silent].mean(), 0.05)
    assert np.corrcoef(change, loud)[0, 1] > 0.4
    # the rest of the face stays put
    eyes = video[:, 150:200, 150:360]
    assert np.abs(eyes - eyes[0]).mean() < 0.5


def test_animate_with_expressions_gif_and_png_frames(sample, speech, tmp_path):
    src = tmp_path / "face.toon.json"
    sample.save(src)
    gif = tmp_path / "talk.gif"
    assert main(["animate", str(src), str(speech), "-o", str(gif), "--size", "128",
                 "--expr", "smile:1@0-1.2", "--expr", "surprise:0.8@1.5-2.5"]) == 0
    n = math.ceil(3.0 * FPS - 1e-6)
    with Image.open(gif) as im:  # identical frames merge into one longer frame
        total = 0
        for i in range(im.n_frames):
            im.seek(i)
            total += im.info["duration"]
        assert abs(total - n * 40) <= 40 and im.n_frames > 30
    folder = tmp_path / "frames"
    assert main(["animate", str(src), str(speech), "-o", str(folder), "--size", "128"]) == 0
    pngs = sorted(folder.glob("frame_*.png"))
    assert abs(len(pngs) - n) <= 1
    assert Image.open(pngs[0]).size == (128, 128)


@pytest.mark.parametrize("argv,needle", [
    (["--expr", "smile@2-1"], "START < END"),
    (["--expr", "smile:0.5"], "NAME[:SALIENCY]@START-END"),
    (["--expr", "nosuch@0-1"], "unknown template"),
    (["-o", "talk.txt"], "write a video"),
])
def test_animate_bad_input_is_one_line(sample, speech, tmp_path, capsys, argv, needle):
    src = tmp_path / "face.toon.json"
    sample.save(src)
    args = ["animate", str(src), str(speech), "-o", str(tmp_path / "t.mp4"), *argv]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1


def test_key_frames_ramp_smoothly(sample, lib):
    k = parse_key("smile:0.8@1-3", sample, lib, ramp=0.5)
    assert (k.template.name, k.saliency, k.start, k.end) == ("smile", 0.8, 1.0, 3.0)
    w = [k.weight(t) for t in np.linspace(0, 4, 81)]
    assert w[0] == 0 and w[-1] == 0 and max(w) == 1.0
    assert max(np.abs(np.diff(w))) < 0.2  # no jumps
    assert k.weight(1.25) == pytest.approx(0.5)
    short = Key(lib["sad"], 1.0, 0.0, 0.4, ramp=0.5)  # ramps over half a short key
    assert short.weight(0.2) == pytest.approx(1.0)


def test_lips_move_within_the_expression(sample, lib):
    """The pose pipeline: the expression's mouth first, the lip frame on top of it."""
    timeline = Timeline([Key(lib["smile"], 1.0, 0.0, 10.0, ramp=0.1)])
    open_lip = NEUTRAL_LIP.copy()
    open_lip[[17, 18, 19], 1] += 0.15  # inner lower lip down: mouth open
    pose = Pose(sample, timeline)
    posed = pose.pose(5.0, open_lip)
    smiling = lib["smile"].apply(sample, 1.0)
    np.testing.assert_allclose(posed.mouth.lip,
                               onto_mouth(open_lip, smiling.mouth.lip, pose.lip_gain))
    corners = posed.mouth.lip[[0, 6], 1]
    assert (corners < sample.mouth.lip[[0, 6], 1] - 5).all(), "the smile was lost"
    assert posed.mouth.lip[18, 1] - posed.mouth.lip[14, 1] > 10, "the mouth did not open"


def test_an_edited_cartoon_is_a_key_frame(sample, tmp_path, lib):
    from pictoon.editor import ops
    key = ops.scale_part(sample, "eye_left", 1.5)
    path = tmp_path / "face.key1.toon.json"
    key.save(path)
    k = parse_key(f"{path}@0-2", sample, lib)
    np.testing.assert_allclose(k.template.apply(sample, 1.0).parts["eye_left"].control_points(),
                               key.parts["eye_left"].control_points(), atol=1e-3)


def test_live_expressions_switch_with_ramps(sample, lib):
    now = [0.0]
    live = LiveExpressions([lib["smile"], lib["sad"]], ramp=0.4, clock=lambda: now[0])
    assert live.uses() == []
    live.select(1)
    now[0] = 0.2
    assert [(t.name, round(s, 3)) for t, s in live.uses()] == [("smile", 0.5)]
    now[0] = 1.0
    before = live(sample).mouth.lip
    live.select(2)  # smile ramps out while sad ramps in
    assert np.allclose(live(sample).mouth.lip, before)
    now[0] = 1.2
    assert {t.name for t, _ in live.uses()} == {"smile", "sad"}
    now[0] = 2.0
    assert [t.name for t, _ in live.uses()] == ["sad"]
    live.select_name("neutral")
    now[0] = 3.0
    assert live.uses() == []
    with pytest.raises(TemplateError):
        live.select_name("nosuch")
