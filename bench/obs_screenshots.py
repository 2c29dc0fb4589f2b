"""Make docs/obs.md's Chromium pictures: the live page mid-speech, and the transparent page as
an overlay over a slide and over a game scene, composited by headless Chromium the way OBS's
Browser Source composites it (Debian's OBS Studio has no Browser Source to take them in; the
real OBS screenshots, of the Debian route, are obs_studio.py's).

    .venv/bin/python bench/obs_screenshots.py [--out docs/img]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

from bench_serve import speech  # noqa: E402

from cdp import Browser  # noqa: E402
from pictoon.protocol import look  # noqa: E402
from pictoon.protocol.atomic import atomic_path  # noqa: E402
from serve_fixtures import Daemon, Server, endpoint  # noqa: E402

SLIDE = """<!doctype html><html><body style="margin:0;width:1280px;height:720px;
font-family:DejaVu Sans,sans-serif;background:linear-gradient(#f7f9fc,#e4ebf5)">
<div style="padding:56px 72px"><div style="font-size:46px;font-weight:bold;color:#1f3b63">
Quarterly results</div><ul style="font-size:28px;color:#2d3e50;line-height:1.8">
<li>Revenue up 12 %</li><li>Two new markets</li><li>Next: the roadmap</li></ul>
<div style="display:flex;align-items:flex-end;gap:28px;height:220px;margin-top:20px">
<div style="width:70px;height:90px;background:#7aa6d8"></div>
<div style="width:70px;height:130px;background:#5b8fcb"></div>
<div style="width:70px;height:165px;background:#3f77bd"></div>
<div style="width:70px;height:210px;background:#255fa8"></div></div></div>
<iframe src="OVERLAY" style="position:absolute;right:24px;bottom:0;width:400px;height:400px;
border:0;background:transparent" allowtransparency="true"></iframe></body></html>"""

GAME = """<!doctype html><html><body style="margin:0;width:1280px;height:720px;overflow:hidden;
background:linear-gradient(#2b5f9e 0%,#7fb3e6 55%,#3e7d3a 55%,#2e5e2b 100%)">
<div style="position:absolute;left:140px;top:300px;width:260px;height:140px;background:#7b5a3a;
box-shadow:inset 0 -20px #5e4329"></div><div style="position:absolute;left:600px;top:250px;
width:120px;height:190px;background:#9b9b9b;box-shadow:inset -16px 0 #777"></div>
<div style="position:absolute;left:820px;top:80px;width:90px;height:90px;border-radius:50%;
background:#ffe68a"></div><div style="position:absolute;left:40px;top:24px;font:bold 30px
DejaVu Sans,sans-serif;color:#fff;text-shadow:2px 2px #000">SCORE 004200 &nbsp; LIVES 3</div>
<iframe src="OVERLAY" style="position:absolute;left:8px;bottom:0;width:360px;height:360px;
border:0;background:transparent" allowtransparency="true"></iframe></body></html>"""


def save(image: np.ndarray, path: Path) -> None:
    with atomic_path(path) as tmp:
        Image.fromarray(image).save(tmp, format="PNG", optimize=True)
    print(f"wrote {path}")


def widest(grab: Callable[[], np.ndarray], shots: int = 40) -> np.ndarray:
    """The picture (h, w, 3) uint8, out of `shots` taken by `grab`, whose mouth is open widest
    (the most pixels of the colour theme's dark inside of the mouth)."""
    inside = np.array(look.rgb(look.theme("colour").fills["mouth"])) * 255
    best, score = None, -1
    for _ in range(shots):
        shot = grab()[..., :3]
        n = int((np.abs(shot.astype(float) - inside).max(axis=2) < 40).sum())
        if n > score:
            best, score = shot, n
        time.sleep(0.03)
    return np.asarray(best)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        wav = speech(folder)
        bind = endpoint()
        with Daemon(wav, bind, "--loop"), Server(connect=bind) as server, Browser() as browser:
            page = browser.page(server.page(theme="colour", size="480"), 480, 480)
            page.wait_for("window.pictoon && pictoon.frames > 20", 60)
            save(widest(page.screenshot), args.out / "serve-page.png")
            overlay = server.page(theme="colour", bg="transparent", size="400")
            for name, html in (("serve-overlay-slide.png", SLIDE), ("serve-overlay-game.png", GAME)):
                scene = folder / name.replace(".png", ".html")
                scene.write_text(html.replace("OVERLAY", overlay))
                shot = browser.page(scene.as_uri(), 1280, 720)
                time.sleep(3.0)  # the frame loads, connects and starts talking
                save(widest(shot.screenshot, 25), args.out / name)


if __name__ == "__main__":
    main()
