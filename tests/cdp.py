"""Headless Chromium driven over the DevTools protocol (CDP), for testing live pages.

Debian's Chromium, started with a private profile and `--remote-debugging-port=0`; one
WebSocket to the browser carries every page's session (flattened). Nothing is downloaded.
"""

from __future__ import annotations

import base64
import contextlib
import io
import itertools
import json
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from PIL import Image
from websockets.sync.client import connect

from browser import CHROMIUM_FLAGS, chromium
from processes import terminate

LIVE_FLAGS = ["--disable-background-timer-throttling", "--disable-renderer-backgrounding",
              "--disable-backgrounding-occluded-windows", "--mute-audio",
              "--disable-features=Translate,MediaRouter"]


class CdpError(RuntimeError):
    pass


class Browser:
    """A headless Chromium; `page(url, w, h)` opens a tab. Use as a context manager."""

    def __init__(self, timeout: float = 30.0, idle: bool = False):
        """`idle` runs the browser under the idle scheduling class: many pages animating at
        60 fps would take both cores of this machine from the server and daemon a test
        measures. (`nice` does not hold: Chromium sets its own processes' nice values.)"""
        self._profile = tempfile.TemporaryDirectory(ignore_cleanup_errors=True)
        self.process = subprocess.Popen(
            [*(["chrt", "--idle", "0"] if idle else []), chromium(), *CHROMIUM_FLAGS,
             *LIVE_FLAGS, f"--user-data-dir={self._profile.name}", "--remote-debugging-port=0",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = Path(self._profile.name) / "DevToolsActivePort"
        deadline = time.monotonic() + timeout
        while not (port_file.exists() and len(port_file.read_text().splitlines()) >= 2):
            if time.monotonic() > deadline or self.process.poll() is not None:
                self.close()
                raise CdpError("chromium did not open its debugging port")
            time.sleep(0.05)
        port, path = port_file.read_text().splitlines()[:2]
        self._stack = contextlib.ExitStack()
        self._ws = self._stack.enter_context(
            connect(f"ws://127.0.0.1:{port}{path}", max_size=None, open_timeout=timeout))
        self._ids = itertools.count(1)
        self._waiting: dict[int, tuple[threading.Event, list]] = {}
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        try:
            for raw in self._ws:
                msg = json.loads(raw)
                slot = self._waiting.get(msg.get("id"))
                if slot is not None:
                    slot[1].append(msg)
                    slot[0].set()
        except Exception:  # the browser went away: wake everyone waiting
            for event, _ in list(self._waiting.values()):
                event.set()

    def call(self, method: str, session: str | None = None, timeout: float = 30.0, **params):
        """Send one CDP command and wait for its result."""
        n = next(self._ids)
        slot = (threading.Event(), [])
        self._waiting[n] = slot
        msg = {"id": n, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        with self._lock:
            self._ws.send(json.dumps(msg))
        if not slot[0].wait(timeout) or not slot[1]:
            raise CdpError(f"{method}: no answer in {timeout} s")
        del self._waiting[n]
        reply = slot[1][0]
        if "error" in reply:
            raise CdpError(f"{method}: {reply['error'].get('message')}")
        return reply.get("result", {})

    def page(self, url: str, width: int, height: int, transparent: bool = False) -> "Page":
        target = self.call("Target.createTarget", url="about:blank", newWindow=True,
                            width=width, height=height)
        session = self.call("Target.attachToTarget", targetId=target["targetId"],
                            flatten=True)["sessionId"]
        page = Page(self, target["targetId"], session)
        self.call("Emulation.setDeviceMetricsOverride", session, width=width, height=height,
                  deviceScaleFactor=1, mobile=False)
        if transparent:
            self.call("Emulation.setDefaultBackgroundColorOverride", session,
                      color={"r": 0, "g": 0, "b": 0, "a": 0})
        self.call("Page.enable", session)
        self.call("Page.navigate", session, url=url, timeout=90)
        return page

    def close(self) -> None:
        stack = getattr(self, "_stack", None)
        if stack is not None:
            try:
                stack.close()
            except Exception:  # the browser may be gone already
                pass
        terminate(self.process)
        self._profile.cleanup()

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Page:
    """One tab: evaluate JavaScript, wait for a condition, take screenshots."""

    def __init__(self, browser: Browser, target: str, session: str):
        self.browser, self.target, self.session = browser, target, session

    def evaluate(self, expression: str):
        result = self.browser.call("Runtime.evaluate", self.session, expression=expression,
                                   returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise CdpError(f"{expression}: {result['exceptionDetails'].get('text')}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 20.0, interval: float = 0.05):
        """Poll until `expression` is truthy; returns its value."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                value = self.evaluate(expression)
            except CdpError:
                value = None
            if value:
                return value
            if time.monotonic() > deadline:
                raise CdpError(f"timed out waiting for {expression}")
            time.sleep(interval)

    def screenshot(self, clip: tuple[int, int, int, int] | None = None) -> np.ndarray:
        """The page as an (H, W, 4) RGBA uint8 array; `clip` is x, y, w, h in CSS pixels."""
        params = {"format": "png"}
        if clip is not None:
            x, y, w, h = clip
            params["clip"] = {"x": x, "y": y, "width": w, "height": h, "scale": 1}
        data = self.browser.call("Page.captureScreenshot", self.session, **params)["data"]
        return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGBA"))

    def key(self, key: str) -> None:
        """Press and release a printable key."""
        for kind in ("keyDown", "keyUp"):
            self.browser.call("Input.dispatchKeyEvent", self.session, type=kind, key=key,
                              text=key if kind == "keyDown" else "", code=f"Digit{key}")

    def close(self) -> None:
        self.browser.call("Target.closeTarget", targetId=self.target)
