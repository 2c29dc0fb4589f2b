"""`pictoon lipsync`: JSON lines equal to the streaming processor's, Rhubarb cues, plot, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.io import wavfile

from lip_fixtures import GRID, pictoon, speech
from pictoon.commands.lipsync import rhubarb_cues
from pictoon.daemon.model import LipModel
from pictoon.daemon.stream import LipSync


@pytest.fixture(scope="module")
def talk(tmp_path_factory):
    """Speech as a 16-bit stereo 44.1 kHz WAV, and the float samples it holds."""
    x, rate = speech()
    from pictoon.daemon.audio import Resampler
    y = Resampler(rate, 44100).push(x)
    pcm = (np.stack((y, y), axis=1) * 32767).astype(np.int16)
    path = tmp_path_factory.mktemp("talk") / "talk.wav"
    wavfile.write(path, 44100, pcm)
    return path, pcm.mean(axis=1) / 32768.0


def test_jsonl_is_what_the_daemon_would_publish(talk):
    path, samples = talk
    out = pictoon("lipsync", str(path), "--jsonl")
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    model = LipModel.load()
    sync = LipSync(model, rate=44100)
    frames = []
    for i in range(0, len(samples), 1764):  # the daemon's 40 ms blocks
        frames += sync.push(samples[i:i + 1764].astype(np.float32))
    frames += sync.flush()
    assert len(rows) == len(frames)
    for row, f in zip(rows, frames):
        assert set(row) >= {"t", "open", "width", "round", "voice", "pitch", "voiced", "accent",
                            "points", "weights"}
        assert row["pitch"] == pytest.approx(f.scalars["pitch"], abs=1e-4)
        assert row["t"] == pytest.approx(f.t)
        assert row["open"] == pytest.approx(f.scalars["open"], abs=1e-4)
        np.testing.assert_allclose(row["points"], f.points, atol=1e-4)
        assert len(row["weights"]) == model.n_classes


def test_posterior_paper_runs_the_papers_gaussians(talk):
    path, samples = talk
    out = pictoon("lipsync", str(path), "--jsonl", "--posterior", "paper")
    assert out.returncode == 0, out.stderr
    opened = np.array([json.loads(line)["open"] for line in out.stdout.splitlines()])
    sync = LipSync(LipModel.load(), rate=44100, posterior="paper")
    frames = sync.push(samples.astype(np.float32)) + sync.flush()
    np.testing.assert_allclose(opened, [f.scalars["open"] for f in frames], atol=1e-4)
    net = LipSync(LipModel.load(), rate=44100)  # the default: the network, and it differs
    other = [f.scalars["open"] for f in net.push(samples.astype(np.float32)) + net.flush()]
    assert np.abs(opened - np.array(other)).max() > 0.01


def test_rhubarb_cues_and_plot(talk, tmp_path):
    path, _ = talk
    cues_file, png = tmp_path / "cues.tsv", tmp_path / "plot.png"
    out = pictoon("lipsync", str(path), "--rhubarb", "-o", str(cues_file), "--plot", str(png))
    assert out.returncode == 0, out.stderr
    assert out.stdout == ""
    rows = [line.split("\t") for line in cues_file.read_text().splitlines()]
    times = [float(t) for t, _ in rows]
    shapes = [s for _, s in rows]
    assert times == sorted(times) and times[0] == 0.0
    assert set(shapes) <= set("ABCDEFX") and shapes[0] == "X" and shapes[-1] == "X"
    assert len(set(shapes) - {"X", "A"}) >= 2  # speech moves through open shapes
    assert all(a != b for a, b in zip(shapes, shapes[1:]))  # a cue only on a change
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000


def test_rhubarb_short_pauses_close_rather_than_rest():
    from pictoon.protocol.wire import LipFrame
    voice = [1, 1, 0, 1, 1, 0, 0, 0, 0, 1]
    frames = [LipFrame(i, i * 0.04, np.zeros((20, 2)), {"open": 0.1 * v, "width": 1.0,
                                                        "round": 0.0, "voice": float(v)},
                       np.ones(1)) for i, v in enumerate(voice)]
    assert rhubarb_cues(frames) == ["0.00\tC", "0.08\tA", "0.12\tC", "0.20\tX", "0.36\tC",
                                    "0.40\tX"]


def test_reads_video_through_ffmpeg():
    out = pictoon("lipsync", str(GRID / "brbk7n.mpg"))
    assert out.returncode == 0, out.stderr
    assert len(out.stdout.splitlines()) == 75  # 2.98 s of decoded audio in 40 ms frames


@pytest.mark.parametrize("name,content,message", [
    ("missing.wav", None, "no such file"),
    ("empty.wav", b"", "empty file"),
    ("notes.txt", b"these are not samples\n" * 10, "not readable audio"),
    ("cut.wav", "truncate", "truncated"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, talk, name, content, message):
    path = tmp_path / name
    if content == "truncate":
        path.write_bytes(talk[0].read_bytes()[:20000])
    elif content is not None:
        path.write_bytes(content)
    out = pictoon("lipsync", str(path))
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and name in lines[0]


def test_bad_model_exits_2(tmp_path, talk):
    bad = tmp_path / "bad.lipmodel.npz"
    bad.write_bytes(b"PK\x03\x04 not really a zip")
    out = pictoon("lipsync", str(talk[0]), "--model", str(bad))
    assert out.returncode == 2 and "not a lip model file" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
