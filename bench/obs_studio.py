"""Real screenshots of OBS Studio showing `pictoon serve`, the route Debian's OBS has: a
Chromium window (`--app`, the page on a green key colour) taken in by a *Screen Capture
(XSHM)* source cropped to that window, with a *Chroma Key* filter, over a slide and over a
game scene.

Debian's OBS (29.0.2) has no Browser Source (its plugin needs CEF, which Debian does not
package). Its *Window Capture (Xcomposite)* finds the window here but stays empty under
Xvfb with Mesa's llvmpipe, for any window: it takes the window in as an EGL image of its
pixmap, which that driver refuses (`obs --verbose`: "Cannot create EGLImage: One or more
argument values are invalid"), so these pictures use the screen capture, which copies pixels
and works on any X server. Everything runs under a private Xvfb
with Openbox; OBS gets a fresh HOME with its profile and a scene collection written here, so
nothing is clicked by hand; its WebSocket server (obs-websocket 5, built in) switches scenes
and opens the source's Properties and Filters dialogs. For docs only: `apt-get install
obs-studio openbox` (not part of `make setup`).

    .venv/bin/python bench/obs_studio.py [--out docs/img]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

import numpy as np
from PIL import Image
from websockets.sync.client import connect

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

from bench_serve import speech  # noqa: E402
from obs_screenshots import GAME, SLIDE, widest  # noqa: E402

from cdp import LIVE_FLAGS, Browser  # noqa: E402
from pictoon.protocol.atomic import atomic_path  # noqa: E402
from serve_fixtures import Daemon, Server, endpoint, free_port  # noqa: E402
from xvfb import Xvfb  # noqa: E402

SCREEN = (1920, 1080)  # the X server's
CANVAS = (1280, 720)  # OBS's base canvas
OBS_WINDOW = (1280, 860)  # the OBS main window, placed at (0, 0)
PAGE = 400  # px: the page's picture, the Chromium window's inside
KEY = "%2300ff00"  # the page's background: the Chroma Key filter's default green
COLLECTION = "Cartoon overlay"
MAX_BYTES = 300 * 1024  # a picture in docs/img


def item(name: str, at: tuple[float, float], scale: float, ident: int) -> dict:
    """A scene item: source `name` at `at` (canvas px, top left), scaled by `scale`."""
    return {"name": name, "id": ident, "visible": True, "locked": False, "align": 5,
            "pos": {"x": at[0], "y": at[1]}, "rot": 0.0, "scale": {"x": scale, "y": scale},
            "bounds_type": 0, "bounds_align": 0, "bounds": {"x": 0.0, "y": 0.0},
            "crop_left": 0, "crop_top": 0, "crop_right": 0, "crop_bottom": 0,
            "scale_filter": "disable", "blend_type": "normal", "private_settings": {}}


def source(kind: str, name: str, settings: dict, filters: list[dict] | None = None) -> dict:
    """A source of OBS's scene-collection JSON."""
    return {"id": kind, "versioned_id": kind, "name": name, "settings": settings,
            "enabled": True, "flags": 0, "mixers": 0, "volume": 1.0, "muted": False,
            "filters": filters or [], "hotkeys": {}, "private_settings": {}}


def collection(window: tuple[int, int, int, int], screen: tuple[int, int], slide: Path,
               game: Path) -> dict:
    """Two scenes, "Slide" and "Game", each an image with "pictoon" over it: a Screen Capture
    of `screen` (w, h) cropped to `window` (x, y, w, h), keyed by a Chroma Key filter."""
    w, h = CANVAS
    key = {"id": "chroma_key_filter_v2", "versioned_id": "chroma_key_filter_v2",
           "name": "Chroma Key", "enabled": True, "settings": {"key_color_type": "green"}}
    x, y, ww, wh = window
    capture = source("xshm_input", "pictoon", {
        "screen": 0, "show_cursor": False, "cut_left": x, "cut_top": y,
        "cut_right": screen[0] - x - ww, "cut_bot": screen[1] - y - wh}, [key])
    scenes = [("Slide", "Slide (image)", item("pictoon", (w - PAGE - 24, h - PAGE), 1.0, 2)),
              ("Game", "Game (image)", item("pictoon", (8, h - 0.9 * PAGE), 0.9, 2))]
    sources = [capture, source("image_source", "Slide (image)", {"file": str(slide)}),
               source("image_source", "Game (image)", {"file": str(game)})]
    for name, back, cartoon in scenes:
        sources.append(source("scene", name, {"id_counter": 2, "custom_size": False,
                                              "items": [item(back, (0, 0), 1.0, 1), cartoon]}))
    return {"name": COLLECTION, "current_scene": "Slide", "current_program_scene": "Slide",
            "scene_order": [{"name": n} for n, *_ in scenes], "sources": sources,
            "groups": [], "current_transition": "Fade", "transition_duration": 300,
            "transitions": [], "quick_transitions": [], "saved_projectors": [], "modules": {},
            "preview_locked": False, "scaling_enabled": False}


def obs_home(home: Path, window: tuple[int, int, int, int], screen: tuple[int, int],
             slide: Path, game: Path, port: int) -> None:
    """OBS's configuration under `home`: past its first-run wizard, a 1280x720 profile, the
    scene collection, and its WebSocket server on `port` without a password."""
    conf = home / ".config" / "obs-studio"
    (conf / "basic" / "profiles" / "Overlay").mkdir(parents=True)
    (conf / "basic" / "scenes").mkdir(parents=True)
    (conf / "global.ini").write_text(
        "[General]\nPre19Defaults=false\nPre21Defaults=false\nPre23Defaults=false\n"
        "Pre24.1Defaults=false\nFirstRun=true\n\n[Basic]\nProfile=Overlay\nProfileDir=Overlay\n"
        f"SceneCollection={COLLECTION}\nSceneCollectionFile=overlay\n\n[BasicWindow]\n"
        "gridMode=false\n\n[OBSWebSocket]\nFirstLoad=false\nServerEnabled=true\n"
        f"ServerPort={port}\nAlertsEnabled=false\nAuthRequired=false\n")
    (conf / "basic" / "profiles" / "Overlay" / "basic.ini").write_text(
        "[General]\nName=Overlay\n\n[Video]\n"
        f"BaseCX={CANVAS[0]}\nBaseCY={CANVAS[1]}\nOutputCX={CANVAS[0]}\nOutputCY={CANVAS[1]}\n")
    (conf / "basic" / "scenes" / "overlay.json").write_text(
        json.dumps(collection(window, screen, slide, game), indent=1))


class ObsSocket:
    """OBS's own WebSocket server (obs-websocket 5): one request at a time. Use as a context
    manager."""

    def __init__(self, port: int, timeout: float = 60.0):
        end = time.monotonic() + timeout
        while True:
            try:
                self.ws = connect(f"ws://127.0.0.1:{port}", open_timeout=5).__enter__()
                break
            except OSError:
                if time.monotonic() > end:
                    raise
                time.sleep(0.5)
        self.ws.recv(10)  # Hello
        self.ws.send(json.dumps({"op": 1, "d": {"rpcVersion": 1, "eventSubscriptions": 0}}))
        self.ws.recv(10)  # Identified
        self.n = 0

    def __enter__(self) -> "ObsSocket":
        return self

    def __exit__(self, *exc) -> None:
        self.ws.close()

    def request(self, kind: str, **data) -> dict:
        """Send request `kind` with `data`; its response's `d`, or RuntimeError if it failed."""
        self.n += 1
        self.ws.send(json.dumps({"op": 6, "d": {"requestType": kind, "requestId": str(self.n),
                                                "requestData": data}}))
        while True:
            msg = json.loads(self.ws.recv(10))
            if msg["op"] == 7 and msg["d"]["requestId"] == str(self.n):
                if not msg["d"]["requestStatus"]["result"]:
                    raise RuntimeError(f"OBS refused {kind}: {msg['d']['requestStatus']}")
                return msg["d"]


def inside(x: Xvfb, wid: str) -> tuple[int, int, int, int]:
    """(x, y, w, h) of window `wid`'s inside (no frame) on the screen, as xwininfo tells it
    (xdotool's position is off by the frame of a window that has none)."""
    out = subprocess.run(["xwininfo", "-id", wid], env=x.env, capture_output=True, text=True,
                         check=True).stdout
    field = {k.strip(): v.strip() for k, _, v in (line.partition(":")
                                                  for line in out.splitlines())}
    return (int(field["Absolute upper-left X"]), int(field["Absolute upper-left Y"]),
            int(field["Width"]), int(field["Height"]))


def grab(x: Xvfb, wid: str, folder: Path) -> np.ndarray:
    """Window `wid`'s inside as it is on the screen: (h, w, 3) uint8."""
    shot = x.screenshot(folder / "grab.png", *inside(x, wid))
    return np.asarray(Image.open(shot).convert("RGB"))


def save(image: np.ndarray, path: Path) -> Path:
    """`image` as PNG at `path`, or as JPEG beside it where the PNG is over `MAX_BYTES`."""
    picture = Image.fromarray(image)
    with atomic_path(path) as tmp:
        picture.save(tmp, format="PNG", optimize=True)
    if path.stat().st_size > MAX_BYTES:
        path.unlink()
        path = path.with_suffix(".jpg")
        with atomic_path(path) as tmp:
            picture.save(tmp, format="JPEG", quality=88, optimize=True)
    print(f"wrote {path} ({path.stat().st_size // 1024} KB)")
    return path


def backgrounds(folder: Path) -> tuple[Path, Path]:
    """The slide and the game scene of obs_screenshots.py, alone, as 1280x720 PNGs."""
    out = []
    with Browser() as browser:
        for name, html in (("slide", SLIDE), ("game", GAME)):
            page = folder / f"{name}.html"
            page.write_text(html.replace("OVERLAY", "about:blank"))
            tab = browser.page(page.as_uri(), *CANVAS)
            tab.wait_for("document.readyState === 'complete'", 30)
            time.sleep(0.5)
            shot = tab.screenshot()[..., :3]
            path = folder / f"{name}.png"
            Image.fromarray(shot).save(path)
            out.append(path)
    return out[0], out[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img")
    ap.add_argument("--log", action="store_true", help="print OBS's log at the end")
    args = ap.parse_args()
    for tool in ("obs", "openbox", "xwininfo", "chromium"):
        if not shutil.which(tool):
            print(f"obs_studio.py: {tool} is not installed (apt-get install obs-studio "
                  "openbox x11-utils chromium)", file=sys.stderr)
            sys.exit(2)
    with tempfile.TemporaryDirectory() as tmp, ExitStack() as stack:
        folder = Path(tmp)
        slide, game = backgrounds(folder)
        x = Xvfb(f"{SCREEN[0]}x{SCREEN[1]}x24").start()
        stack.callback(x.stop)
        wm = subprocess.Popen(["openbox"], env=x.env, stderr=subprocess.DEVNULL)
        stack.callback(wm.terminate)
        bind = endpoint()
        stack.enter_context(Daemon(speech(folder), bind, "--loop"))
        server = stack.enter_context(Server(connect=bind))
        url = server.page(theme="colour", size=str(PAGE)) + f"&bg={KEY}"
        _, wid = stack.enter_context(x.window(
            ["chromium", "--no-sandbox", "--test-type", "--no-first-run", "--disable-gpu", *LIVE_FLAGS,
             "--disable-background-networking", "--disable-sync", "--hide-scrollbars",
             "--force-device-scale-factor=1", f"--user-data-dir={folder / 'chrome'}",
             f"--app={url}", f"--window-size={PAGE},{PAGE}"], "^pictoon$",
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        x.xdotool("windowmove", wid, str(OBS_WINDOW[0] + 40), "0")
        x.xdotool("windowsize", wid, str(PAGE), str(PAGE))
        time.sleep(3.0)  # the page connects and starts talking
        port = free_port()
        obs_home(folder / "home", inside(x, wid), SCREEN, slide, game, port)
        obs = subprocess.Popen(["obs", "--collection", COLLECTION, "--profile", "Overlay"],
                               env={**x.env, "HOME": str(folder / "home"), "LANG": "C.UTF-8"},
                               stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        stack.callback(obs.kill)
        main_window = x.wait_window("^OBS ", proc=obs)
        x.xdotool("windowmove", main_window, "0", "0")
        x.xdotool("windowsize", main_window, *map(str, OBS_WINDOW))
        x.xdotool("mousemove", str(SCREEN[0] - 1), str(SCREEN[1] - 1))  # out of the pictures
        control = stack.enter_context(ObsSocket(port))
        time.sleep(4.0)
        save(widest(lambda: grab(x, main_window, folder), 12), args.out / "obs-slide.png")
        control.request("SetCurrentProgramScene", sceneName="Game")
        time.sleep(2.0)
        save(widest(lambda: grab(x, main_window, folder), 12), args.out / "obs-game.png")
        for kind, title, name in (("OpenInputPropertiesDialog", "Properties for 'pictoon'",
                                   "obs-screen-capture.png"),
                                  ("OpenInputFiltersDialog", "Filters for 'pictoon'",
                                   "obs-chroma-key.png")):
            control.request(kind, inputName="pictoon")
            dialog = x.wait_window(title, 20)
            x.xdotool("windowmove", dialog, "0", "0")
            time.sleep(2.0)
            save(grab(x, dialog, folder), args.out / name)
            x.xdotool("windowclose", dialog)
            time.sleep(1.0)
        if args.log:
            for log in sorted((folder / "home" / ".config" / "obs-studio" / "logs").glob("*")):
                print(log.read_text(errors="replace"))


if __name__ == "__main__":
    main()
