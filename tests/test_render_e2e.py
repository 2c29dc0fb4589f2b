"""End to end: `lipsyncd --wav` on real speech drives `pictoon render --connect --headless`.

The mouth must move while the person speaks and rest closed in silence: a GRID clip (3 s of a
real speaker) followed by a second of silence, then the daemon stops and the mouth eases shut.
"""

from __future__ import annotations

import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest
from skimage.io import imread

from pictoon.protocol.sample import sample_cartoon
from pictoon.render import render_image
from serve_fixtures import Daemon

pytestmark = pytest.mark.slow
BIN = Path(sys.executable).parent
SAMPLE = Path(__file__).resolve().parent.parent / "protocol" / "data" / "sample.toon.json"
FPS, FRAMES, SIZE = 25, 300, 256  # 12 s: a daemon slow to start (a loaded machine) still ends in view
MOUTH = (slice(135, 175), slice(85, 171))  # the sample's mouth at 256 px


@pytest.fixture
def speech(shared, tmp_path) -> Path:
    """A GRID sentence (real speech, 16 kHz mono) and one second of silence after it."""
    out = tmp_path / "speech.wav"
    subprocess.run(["ffmpeg", "-v", "error", "-i", str(shared / "data/grid/sbia1a.mpg"),
                    "-af", "apad=pad_dur=1", "-ac", "1", "-ar", "16000", str(out)], check=True)
    return out


def test_lipsyncd_drives_the_rendered_mouth(speech, tmp_path):
    address = f"ipc:///tmp/pictoon-e2e-{uuid.uuid4().hex[:12]}"
    frames = tmp_path / "frames"
    # the daemon loads first and waits for the renderer: the frames' clock starts with it
    daemon = Daemon(speech, address, "--wait-subscriber")
    render = subprocess.Popen(
        [str(BIN / "pictoon"), "render", str(SAMPLE), "--connect", address, "--headless",
         "--frames", str(FRAMES), "--fps", str(FPS), "--out", str(frames), "--size", str(SIZE),
         "--still"],  # only the mouth moves: it is compared with the drawn face
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert daemon.wait(60) == 0, "".join(daemon.lines)
        _, err = render.communicate(timeout=60)
        assert render.returncode == 0, err.decode()
    finally:
        daemon.stop()
        if render.poll() is None:
            render.kill()
            render.wait()
    images = [imread(frames / f"frame_{k:05d}.png")[..., :3].astype(float) for k in range(FRAMES)]
    closed = render_image(sample_cartoon(), SIZE, supersample=1).astype(float)  # as live frames
    change = np.array([np.abs(im[MOUTH] - closed[MOUTH]).mean() for im in images])
    moving = np.flatnonzero(change > 0.05)
    assert len(moving), "the mouth never moved"
    assert change.max() > 10, f"the mouth hardly moved (at most {change.max():.2f})"
    # while the sentence is spoken the mouth is open and keeps changing shape
    speaking = np.flatnonzero(change > 0.5 * change.max())
    assert len(speaking) >= 10
    shapes = np.stack([images[k][MOUTH] for k in speaking])
    assert shapes.std(axis=0).mean() > 2, "an open mouth that does not follow the speech"
    # after the daemon stops it rests exactly closed, and it had already nearly shut during the
    # trailing second of silence (hold 0.3 s + ease 0.4 s before the last change)
    last = moving[-1]
    assert last < FRAMES - 10, "the mouth did not come to rest before the end"
    assert change[last + 1:].max() < 0.05
    # (the daemon's resting mouth is its own closed shape, a little off the drawn one)
    silence = change[max(0, last - 17 - 15):last - 17]
    assert silence.max() < 0.4 * change.max(), "the mouth stayed open in silence"
    assert silence.std() < 0.1, "the mouth kept moving in silence"
    assert b"lip frame to pixels" in err
