"""Shared fixtures (every fixture lives here; the *_fixtures.py modules hold plain helpers):
the shared data folder, the sample cartoon, spoken test sentences, PulseAudio and X servers."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


@pytest.fixture(scope="session")
def shared() -> Path:
    """`../shared`, the data sets laid beside the checkout (read-only)."""
    if not (SHARED / "data").is_dir():
        pytest.fail(f"{SHARED}/data is missing: the tests need the shared data sets")
    return SHARED


@pytest.fixture
def sample():
    from pictoon.protocol.sample import sample_cartoon
    return sample_cartoon()


@pytest.fixture(scope="session")
def speech_wav(tmp_path_factory) -> Path:
    """A spoken sentence (about 6 s) between `daemon_fixtures.SILENCE` seconds of silence."""
    from daemon_fixtures import SENTENCE, SILENCE, speak
    return speak(tmp_path_factory.mktemp("speech"), SENTENCE, SILENCE)


@pytest.fixture(scope="session")
def short_wav(tmp_path_factory) -> Path:
    """Two words between half a second of silence: about 2 s in all."""
    from daemon_fixtures import speak
    return speak(tmp_path_factory.mktemp("short"), "Open wide.", 0.5)


@pytest.fixture(scope="session")
def pulse():
    """A private PulseAudio server whose default source is a virtual microphone that hears
    whatever is played into its null sink (see tests/virtual_mic.py)."""
    from virtual_mic import PulseServer
    server = PulseServer().start()
    yield server
    server.cleanup()


@pytest.fixture(scope="session")
def xvfb():
    """A private X server for window tests (see tests/xvfb.py): `.display`, `.env`,
    `.xdotool(...)`, `.screenshot(...)`."""
    from xvfb import Xvfb
    server = Xvfb().start()
    yield server
    server.stop()


@pytest.fixture(scope="session")
def pencil_style(tmp_path_factory) -> Path:
    """`pictoon train-style` run once on `gen_fixtures.FS2K_PAIRS` (photos with their artist's pencil
    drawings, named `<photo>.drawing.jpg`): the style file it wrote."""
    fs2k = SHARED / "data" / "fs2k_train"
    if not fs2k.is_dir():
        pytest.skip(f"no {fs2k}")
    from gen_fixtures import FS2K_PAIRS
    from pictoon.main import main
    tmp = tmp_path_factory.mktemp("pencil_style")
    pairs = tmp / "pairs"
    pairs.mkdir()
    for n in FS2K_PAIRS:
        (pairs / f"{n}.jpg").symlink_to(fs2k / "photo" / f"{n}.jpg")
        (pairs / f"{n}.drawing.jpg").symlink_to(fs2k / "drawing" / f"{n}.jpg")
    out = tmp / "fs2k.style.npz"
    assert main(["train-style", "--pairs", str(pairs), "-o", str(out), "--no-calibrate"]) == 0
    return out
