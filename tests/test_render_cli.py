"""`pictoon render` for real: PNG, frames, MP4 with sound, raw video, replay, window, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from skimage.io import imread

from pictoon.protocol.mouth import INNER_LOWER, NEUTRAL_LIP
from polling import wait_until
from pictoon.protocol.sample import sample_cartoon
from pictoon.render import render_image

SAMPLE = Path(__file__).resolve().parent.parent / "protocol" / "data" / "sample.toon.json"


def pictoon(*args, cwd=None, env=None, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pictoon.main", "render", *map(str, args)],
                          capture_output=True, cwd=cwd, env=env, timeout=timeout)


def test_png_is_the_rendered_picture(tmp_path):
    out = tmp_path / "me.png"
    r = pictoon(SAMPLE, "--png", out, "--strokes", "brush", "--theme", "sepia", "--size", "300")
    assert r.returncode == 0, r.stderr.decode()
    image = imread(out)[..., :3]
    assert image.shape == (300, 300, 3)
    expected = render_image(sample_cartoon(), 300, "brush", "sepia")
    assert np.abs(image.astype(int) - expected).mean() < 0.5


def test_the_old_style_spelling_of_the_stroke_look_still_works_with_a_warning(tmp_path):
    old, new = tmp_path / "old.png", tmp_path / "new.png"
    r = pictoon(SAMPLE, "--png", old, "--style", "pen", "--size", "64")
    assert r.returncode == 0 and b"--style is now --strokes" in r.stderr
    assert pictoon(SAMPLE, "--png", new, "--strokes", "pen", "--size", "64").returncode == 0
    assert np.array_equal(imread(old), imread(new))
    assert b"--style" not in pictoon("--help").stdout  # hidden


@pytest.mark.parametrize("content,field", [
    ('{"schema": "pictoon.cartoon", "version": 1, "canvas": {"width": 10}}', "canvas.height"),
    ("not json at all", "not JSON"),
])
def test_malformed_cartoon_exits_2_and_writes_nothing(tmp_path, content, field):
    bad = tmp_path / "bad.toon.json"
    bad.write_text(content)
    out = tmp_path / "out.png"
    r = pictoon(bad, "--png", out)
    assert r.returncode == 2
    err = r.stderr.decode().strip()
    assert len(err.splitlines()) == 1 and field in err
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


@pytest.mark.parametrize("args,message", [
    ([], "choose one output"),
    (["--png", "a.png", "--window"], "choose one output"),
    (["--window", "--headless"], "exclude each other"),
    (["--png", "a.png", "--strokes", "crayon"], "invalid choice"),
    (["--png", "a.png", "--size", "0x5"], "--size"),
    (["--out", "d", "--lips", "missing.jsonl"], "missing.jsonl"),
    (["--png", "a.png", "--audio", "x.wav"], "--audio"),
])
def test_bad_options_exit_2_with_one_line(tmp_path, args, message):
    r = pictoon(SAMPLE, *args, cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr.decode()
    assert not any(tmp_path.iterdir())


def test_headless_frames_into_a_folder(tmp_path):
    r = pictoon(SAMPLE, "--headless", "--frames", "3", "--out", tmp_path / "frames", "--size", "128x96")
    assert r.returncode == 0, r.stderr.decode()
    files = sorted((tmp_path / "frames").iterdir())
    assert [f.name for f in files] == ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    assert imread(files[0]).shape[:2] == (96, 128)


def _recording(path: Path, frames: int = 30) -> Path:
    lines = []
    for k in range(frames):
        lip = NEUTRAL_LIP.copy()
        amount = 0.25 * abs(np.sin(k * 0.35))
        lip[list(INNER_LOWER), 1] += amount
        lip[[8, 9, 10], 1] += amount
        lines.append(json.dumps({"t": 0.04 * k, "open": amount, "points": lip.tolist()}))
    path.write_text("\n".join(lines) + "\n")
    return path


def _probe(path: Path) -> dict:
    out = subprocess.run(["ffprobe", "-v", "error", "-show_streams", "-of", "json", str(path)],
                         capture_output=True, text=True, check=True)
    return {s["codec_type"]: s for s in json.loads(out.stdout)["streams"]}


def test_mp4_from_a_recording_with_its_sound(tmp_path):
    lips = _recording(tmp_path / "lips.jsonl")
    sound = tmp_path / "speech.wav"
    subprocess.run(["ffmpeg", "-v", "error", "-f", "lavfi", "-i", "sine=frequency=220:duration=1.2",
                    str(sound)], check=True)
    video = tmp_path / "talk.mp4"
    r = pictoon(SAMPLE, "--lips", lips, "--out", video, "--audio", sound, "--size", "256")
    assert r.returncode == 0, r.stderr.decode()
    streams = _probe(video)
    assert streams["video"]["codec_name"] == "h264"
    assert (streams["video"]["width"], streams["video"]["height"]) == (256, 256)
    assert streams["audio"]["codec_name"] == "aac"
    # the whole recording plus the mouth closing: 1.2 s + hold 0.3 + ease 0.4 + 0.1 at 25 fps
    assert int(streams["video"]["nb_frames"]) == 50
    assert float(streams["audio"]["duration"]) == pytest.approx(1.2, abs=0.1)
    frames = subprocess.run(["ffmpeg", "-v", "error", "-i", str(video), "-f", "rawvideo",
                             "-pix_fmt", "rgb24", "-"], capture_output=True, check=True).stdout
    frames = np.frombuffer(frames, np.uint8).reshape(-1, 256, 256, 3).astype(float)
    mouth = frames[:, 140:175, 85:171]
    assert np.abs(mouth - mouth[-1]).mean(axis=(1, 2, 3)).max() > 3, "the mouth never moved"
    assert not list(tmp_path.glob(".*")), "temporary files left behind"


def test_rawvideo_is_exact_frames_on_stdout(tmp_path):
    r = pictoon(SAMPLE, "--rawvideo", "-", "--frames", "4", "--size", "64x48", "--fps", "50")
    assert r.returncode == 0, r.stderr.decode()
    assert len(r.stdout) == 4 * 64 * 48 * 3
    first = np.frombuffer(r.stdout[:64 * 48 * 3], np.uint8).reshape(48, 64, 3)
    assert np.array_equal(first, render_image(sample_cartoon(), (64, 48), supersample=1))
    assert b"rgb24" in r.stderr.lower() or b"RGB24" in r.stderr


def test_bad_recording_exits_2(tmp_path):
    bad = tmp_path / "lips.jsonl"
    bad.write_text('{"t": 0, "points": [[0, 0]]}\n')
    r = pictoon(SAMPLE, "--lips", bad, "--out", tmp_path / "f")
    assert r.returncode == 2 and b"lips.jsonl:1" in r.stderr


def test_virtual_camera(tmp_path):
    if not list(Path("/dev").glob("video*")):
        pytest.skip("no v4l2loopback device (modprobe v4l2loopback) on this machine")
    r = pictoon(SAMPLE, "--virtual-cam", "--frames", "10", "--size", "320x240")
    assert r.returncode == 0, r.stderr.decode()
    assert b"virtual camera" in r.stderr


@pytest.mark.slow
def test_window_keys_screenshot_overlay_resize_and_quit(xvfb, tmp_path):
    args = [sys.executable, "-m", "pictoon.main", "render", str(SAMPLE), "--window",
            "--size", "320x320", "--still"]  # no blinks: the screen must settle
    with xvfb.window(args, "pictoon render", cwd=tmp_path, stdout=subprocess.PIPE,
                     stderr=subprocess.PIPE) as (proc, wid):

        def key_and_shot(key: str) -> np.ndarray:
            """The window's own screenshot (written atomically) after pressing `key`."""
            before = set(tmp_path.glob("pictoon-*.png"))
            xvfb.xdotool("key", "--window", wid, key)
            new = wait_until(lambda: set(tmp_path.glob("pictoon-*.png")) - before,
                           "no screenshot was saved")
            return imread(new.pop())[..., :3]

        def screen(name: str, until) -> np.ndarray:
            """An X screenshot, retaken until `until` holds (a loaded machine redraws late)."""
            def take() -> tuple[np.ndarray] | None:
                img = imread(xvfb.screenshot(tmp_path / f"x-{name}.png", 0, 0, 320, 320))
                return (img[..., :3],) if until(img[..., :3]) else None
            return wait_until(take, f"screen {name}: never as expected", 10.0)[0]

        last: list[np.ndarray] = []

        def settled(img) -> bool:  # drawn, and the same as the screenshot before it
            same = bool(last) and np.array_equal(img, last[-1])
            last.append(img)
            return same and (img.sum(axis=2) < 200).mean() > 0.005

        plain = screen("plain", settled)
        shot = key_and_shot("s")
        assert shot.shape == (320, 320, 3)
        assert np.abs(shot.astype(int) - render_image(sample_cartoon(), 320)).mean() < 1.5
        xvfb.xdotool("key", "--window", wid, "i")
        info = screen("info", lambda img: np.abs(img[:30, :160].astype(int)
                                                 - plain[:30, :160]).mean() > 20)  # overlay
        assert np.abs(info[100:].astype(int) - plain[100:]).mean() < 1
        xvfb.xdotool("windowsize", "--sync", wid, "480", "240")
        wait_until(lambda: key_and_shot("s").shape == (240, 480, 3), "the window kept its size")
        xvfb.xdotool("key", "--window", wid, "q")
        assert proc.wait(15) == 0
