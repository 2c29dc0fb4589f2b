"""Headless Chromium screenshots, for checking SVG the way a user's browser shows it."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from skimage.io import imread

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--hide-scrollbars", "--force-device-scale-factor=1"]


def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.fail("chromium is not installed (the Makefile's set-up installs it)")
    return exe


def screenshot_svg(svg_path: Path, width: int, height: int) -> np.ndarray:
    """Render an SVG file in headless Chromium; returns the RGB screenshot."""
    with tempfile.TemporaryDirectory() as profile:
        out = Path(profile) / "shot.png"
        subprocess.run([chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                        f"--screenshot={out}", f"--window-size={width},{height}",
                        svg_path.resolve().as_uri()],
                       check=True, capture_output=True, timeout=60)
        return imread(out)[..., :3]
