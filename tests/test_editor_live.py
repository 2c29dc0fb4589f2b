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
from polling import wait_until


def endpoint() -> str:
    return f"ipc:///tmp/pictoon-test-cues-{uuid.uuid4().hex[:12]}"


def test_cues_on_a_socket_switch_expressions_and_garbage_is_ignored():
    lib = library()
    live = LiveExpressions([lib["smile"]], ramp=0.0)
    ep = endpoint()
    listener = CueListener(live, ep)
    try:
        send_cue(ep, "surprise", 0.7)
        wait_until(lambda: [(t.name, s) for t, s in live.uses()] == [("surprise", 0.7)])
        raw = zmq.Context.instance().socket(zmq.PUSH)
        raw.setsockopt(zmq.LINGER, 1000)
        raw.connect(ep)
        for junk in (b"", b"pexp\x01{not json", b"pexp\x01[]", b"plip\x01", b"\xff" * 40):
            raw.send(junk)
        raw.close()
        send_cue(ep, "neutral")
        wait_until(lambda: live.uses() == [])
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
    args = [sys.executable, "-m", "pictoon.main", "render", str(src), "--window",
            "--expressions", "surprise,smile", "--control", ep, "--ramp", "0.2", "--still"]
    with xvfb.window(args, "pictoon render", stdout=subprocess.PIPE,
                     stderr=subprocess.STDOUT, text=True) as (proc, wid):
        def shot(name: str, until=None) -> np.ndarray:
            end = time.monotonic() + 8
            while True:  # retaken until it holds: a loaded machine redraws late
                path = xvfb.screenshot(tmp_path / f"live-{name}.png", 0, 0, 512, 512)
                img = np.asarray(Image.open(path).convert("RGB"))
                if until is None or until(img):
                    return img
                assert time.monotonic() < end, f"screenshot {name}: never as expected"
                time.sleep(0.2)

        def change(img) -> float:
            return np.abs(mouth_crop(img) - mouth_crop(plain)).mean()

        last: list[np.ndarray] = []

        def settled(img) -> bool:  # drawn, and the same as the screenshot before it
            same = bool(last) and np.array_equal(img, last[-1])
            last.append(img)
            return same and (img.sum(axis=2) < 200).mean() > 0.005

        plain = shot("plain", until=settled)
        xvfb.xdotool("key", "--window", wid, "1")  # surprise
        shot("key1", until=lambda img: change(img) > 8)
        send_cue(ep, "neutral")
        shot("neutral", until=lambda img: change(img) < 1)
        xvfb.xdotool("key", "--window", wid, "2")  # smile
        shot("key2", until=lambda img: change(img) > 4)
        xvfb.xdotool("key", "--window", wid, "q")
        assert proc.wait(15) == 0
