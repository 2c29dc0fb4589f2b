"""Shared fixtures: the sample cartoon, the shared data folder, a scratch directory."""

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
