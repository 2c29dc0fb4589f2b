"""Expressions in the live renderer: keys 0-9 in the window and cues on a ZeroMQ socket."""

from __future__ import annotations

import subprocess
import sys
import time
import uuid

import numpy as np
import pytest
import zmq
from PIL import Image

from pictoon.editor.expressions import CueListener, LiveExpressions, send_cue
from pictoon.editor.templates import library


def endpoint() -> str:
    return f"ipc:///tmp/pictoon-test-cues-{uuid.uuid4().hex[:12]}"


def wait_for(cond, timeout: float = 5.0) -> None:
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


def test_cues_on_a_socket_switch_expressions_and_garbage_is_ignored():
    lib = library()
    live = LiveExpressions([lib["smile"]], ramp=0.0)
    ep = endpoint()
    listener = CueListener(live, ep)
    try:
        send_cue(ep, "surprise", 0.7)
        wait_for(lambda: [(t.name, s) for t, s in live.uses()] == [("surprise", 0.7)])
        raw = zmq.Context.instance().socket(zmq.PUSH)
        raw.setsockopt(zmq.LINGER, 1000)
        raw.connect(ep)
        for junk in (b"", b"pexp\x01{not json", b"pexp\x01[]", b"plip\x01", b"\xff" * 40):
            raw.send(junk)
        raw.close()
        send_cue(ep, "neutral")
        wait_for(lambda: live.uses() == [])
        assert listener.received == 2
    finally:
        listener.close()


def mouth_crop(img: np.ndarray) -> np.ndarray:
    return img[270:350, 180:340].astype(int)


@pytest.mark.slow
def test_render_window_keys_and_control_cues_change_the_face(xvfb, sample, tmp_path):
    src = tmp_path / "face.toon.json"
    sample.save(src)
    ep = endpoint()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pictoon.main", "render", str(src), "--window",
         "--expressions", "surprise,smile", "--control", ep, "--ramp", "0.2"],
        env=xvfb.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        wid = xvfb.wait_window("pictoon render")
        xvfb.xdotool("windowmove", "--sync", wid, "0", "0")
        time.sleep(1.0)

        def shot(name: str) -> np.ndarray:
            path = xvfb.screenshot(tmp_path / f"live-{name}.png", 0, 0, 512, 512)
            return np.asarray(Image.open(path).convert("RGB"))

        plain = shot("plain")
        xvfb.xdotool("key", "--window", wid, "1")  # surprise
        time.sleep(0.8)
        surprised = shot("key1")
        assert np.abs(mouth_crop(surprised) - mouth_crop(plain)).mean() > 8
        send_cue(ep, "neutral")
        time.sleep(0.8)
        back = shot("neutral")
        assert np.abs(mouth_crop(back) - mouth_crop(plain)).mean() < 1
        xvfb.xdotool("key", "--window", wid, "2")  # smile
        time.sleep(0.8)
        smiling = shot("key2")
        assert np.abs(mouth_crop(smiling) - mouth_crop(plain)).mean() > 4
        xvfb.xdotool("key", "--window", wid, "q")
        assert proc.wait(15) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
