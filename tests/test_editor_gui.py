"""The interactive editor for real: a glfw window on Xvfb, driven by xdotool mouse and keys.

One window per scenario. What the window did is read back from the files it saves and from
screenshots, each asserted on (and kept in the test's tmp folder, `editor-*.png`); no test
sleeps for a fixed time to let the window catch up: each polls on what it waits for.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pictoon.editor.app import PANEL
from polling import wait_until
from pictoon.protocol.cartoon import load
from pictoon.protocol.sample import sample_cartoon

pytestmark = pytest.mark.slow


class Session:
    """One editor window: where things are on screen, and how to poke it."""

    def __init__(self, x, folder: Path, cartoon=None):
        self.x, self.folder = x, folder
        self.path = folder / "face.toon.json"
        c = cartoon or sample_cartoon()
        c.save(self.path)
        self.env = {**x.env, "XDG_CONFIG_HOME": str(folder / "config"), "PICTOON_TEMPLATES": ""}
        self.stats = folder / "stats.json"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "pictoon.main", "-v", "edit", str(self.path),
             "--stats", str(self.stats)],
            env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.wid = x.wait_window("pictoon edit", proc=self.proc)
        x.xdotool("windowmove", "--sync", self.wid, "0", "0")
        geo = dict(line.split("=") for line in
                   x.xdotool("getwindowgeometry", "--shell", self.wid).splitlines())
        self.w, self.h = int(geo["WIDTH"]), int(geo["HEIGHT"])
        cw = self.w - PANEL
        self.k = min(cw / c.width, self.h / c.height)
        self.off = np.array([(cw - c.width * self.k) / 2, (self.h - c.height * self.k) / 2])
        self.shot("start", until=self.drawn)  # the first frame is up

    def drawn(self, img: np.ndarray) -> bool:
        """The window shows its panel and a cartoon (not a blank or half-made first frame)."""
        panel = img[:, self.w - PANEL + 20:]
        has_panel = (np.abs(panel - [246, 246, 243]).sum(axis=2) < 10).mean() > 0.3
        return has_panel and (img[:, : self.w - PANEL].sum(axis=2) < 200).mean() > 0.005

    def screen(self, xy) -> tuple[int, int]:
        s = np.asarray(xy, float) * self.k + self.off
        return int(round(s[0])), int(round(s[1]))

    def click(self, xy, button: str = "1") -> None:
        self.x.xdotool("mousemove", "--sync", *map(str, self.screen(xy)), "click", button)

    def drag(self, src, dst, steps: int = 12) -> None:
        a, b = np.array(self.screen(src)), np.array(self.screen(dst))
        self.x.xdotool("mousemove", "--sync", *map(str, a), "mousedown", "1")
        for t in np.linspace(0, 1, steps)[1:]:
            p = np.round(a + t * (b - a)).astype(int)
            self.x.xdotool("mousemove", "--sync", *map(str, p))
            time.sleep(0.03)  # a hand's pace, so the window draws frames during the drag
        self.x.xdotool("mouseup", "1")

    def key(self, *keys: str) -> None:
        for k in keys:  # the window handles input in order: what follows polls on its effect
            self.x.xdotool("key", "--window", self.wid, k)

    def save(self):
        """ctrl+s, then the cartoon the window wrote."""
        before = self.path.stat().st_mtime_ns
        self.key("ctrl+s")
        wait_until(lambda: self.path.stat().st_mtime_ns != before, "the editor did not save")
        return load(self.path)

    def shot(self, name: str, until=None, timeout: float = 8.0) -> np.ndarray:
        """A screenshot; with `until`, retaken until it holds (a loaded machine redraws late)."""
        end = time.monotonic() + timeout
        while True:
            path = self.x.screenshot(self.folder / f"editor-{name}.png", 0, 0, self.w, self.h)
            img = np.asarray(Image.open(path).convert("RGB")).astype(int)
            if until is None or until(img):
                return img
            assert time.monotonic() < end, f"screenshot {name}: never as expected"
            time.sleep(0.2)

    def close(self) -> int:
        if self.proc.poll() is None:
            self.key("q")
            self.key("q")
        try:
            return self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise


def blue(img: np.ndarray) -> np.ndarray:
    """Pixels of the selection colour."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (b > 180) & (r < 120) & (g > 70) & (g < 160)


@pytest.fixture
def session(xvfb, tmp_path):
    s = Session(xvfb, tmp_path)
    yield s
    if s.proc.poll() is None:
        s.proc.kill()
        s.proc.wait()


def test_a_brow_point_is_selected_dragged_undone_and_redone(session):
    s, c0 = session, sample_cartoon()
    brow = c0.parts["brow_left"].line("brow").points
    s.click(brow[1])  # selected: highlighted with handles and points
    s.shot("brow-selected", until=lambda img: blue(img).sum() > 300)
    s.drag(brow[2], brow[2] + [0, -24])  # its middle control point up 24 cartoon pixels
    moved = s.save().parts["brow_left"].line("brow").points
    np.testing.assert_allclose(moved[2], brow[2] + [0, -24], atol=1.5)
    np.testing.assert_allclose(moved[[0, 1, 3, 4]], brow[[0, 1, 3, 4]], atol=1e-3)
    s.key("ctrl+z")
    np.testing.assert_allclose(s.save().parts["brow_left"].line("brow").points, brow, atol=1e-3)
    s.key("ctrl+y")
    np.testing.assert_allclose(s.save().parts["brow_left"].line("brow").points[2], moved[2],
                               atol=1e-3)
    assert s.close() == 0
    stats = json.loads(s.stats.read_text())
    assert stats["drag_frames"] > 5 and stats["frames"] > 10


def test_a_palette_template_raised_with_the_wheel_is_kept(session, monkeypatch):
    s, c0 = session, sample_cartoon()
    from pictoon.editor.templates import library
    monkeypatch.setenv("XDG_CONFIG_HOME", s.env["XDG_CONFIG_HOME"])
    monkeypatch.setenv("PICTOON_TEMPLATES", "")
    lib = library()
    s.key(str(list(lib).index("smile") + 1))  # its number key
    s.x.xdotool("mousemove", "--sync", str(s.w - 40), "200")
    for _ in range(4):
        s.x.xdotool("click", "4")  # wheel up: +0.05 each, 1.0 -> 1.2
    s.key("Return")
    expected = lib["smile"].apply(c0, 1.2)
    np.testing.assert_allclose(s.save().mouth.lip, expected.mouth.lip, atol=2e-3)


def test_the_mouths_corner_handle_scales_it_about_its_centre(session):
    s, c0 = session, sample_cartoon()
    s.click(c0.mouth.lip[9])
    below = s.screen(c0.mouth.lip[9])[1] - 60
    s.shot("mouth-selected", until=lambda img: blue(img[below:]).sum() > 300)
    mouth = c0.parts["mouth"]
    lo, hi = mouth.lip.min(axis=0), mouth.lip.max(axis=0)
    corner = hi + 8 / s.k  # the handle sits 8 screen pixels outside the box
    centre = (lo + hi) / 2
    s.drag(corner, centre + 1.3 * (corner - centre))
    grown = s.save().parts["mouth"].lip
    np.testing.assert_allclose(grown - grown.mean(axis=0),
                               1.3 * (mouth.lip - mouth.lip.mean(axis=0)), rtol=0.05, atol=1.5)


def test_a_line_switched_off_is_saved_as_a_template(session, tmp_path):
    s, c0 = session, sample_cartoon()
    s.click(c0.parts["nose"].line("tip").points[2])
    s.key("o")
    assert not s.save().parts["nose"].line("tip").on
    s.key("t")  # name it: the default name goes with the first letter typed
    s.x.xdotool("type", "--window", s.wid, "--delay", "60", "no nose tip")
    s.key("BackSpace", "Return")
    folder = tmp_path / "config" / "pictoon" / "templates"
    saved = wait_until(lambda: [p for p in folder.glob("*.json") if not p.name.startswith(".")],
                       "the template was not saved")  # (a dot-file is the atomic write's temp)
    assert [p.name for p in saved] == ["no-nose-ti.json"]
    assert json.loads(saved[0].read_text())["parts"]["nose"]["off"]


def test_help_overlay_and_exports(session, tmp_path):
    s = session
    s.key("h")
    s.shot("help", until=lambda img: (img[:, : s.w - PANEL].sum(axis=2) < 240).mean() > 0.5)
    s.key("h", "e", "p")
    wait_until(lambda: (tmp_path / "face.svg").exists() and (tmp_path / "face.png").exists(),
             "exports not written")
    assert s.close() == 0


def test_a_tall_cartoon_is_centred_and_picked_where_it_is_drawn(xvfb, tmp_path):
    """A canvas of another shape than the window's: strokes and selection line up."""
    from pictoon.editor.picture import framed
    tall = framed(sample_cartoon(), (81, 0, 431, 512))  # 350 x 512
    s = Session(xvfb, tmp_path, tall)
    try:
        lip = tall.mouth.lip
        s.click(lip[9])
        img = s.shot("tall", until=lambda im: blue(im).sum() > 300)
        for p in lip[[0, 3, 6, 9]]:  # ink (or the selection's marks) where the lip is drawn
            x, y = s.screen(p)
            patch = img[y - 3:y + 4, x - 3:x + 4]
            assert (patch.sum(axis=2) < 500).any(), f"nothing drawn at lip point {p}"
        margin = img[:, : int(s.off[0]) - 4]
        assert (margin.sum(axis=2) > 740).mean() > 0.99, "the side margins are not paper"
        assert s.close() == 0
    finally:
        if s.proc.poll() is None:
            s.proc.kill()
            s.proc.wait()
