"""A private X server (Xvfb) for window tests, with xdotool input and ffmpeg screenshots."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import time
from pathlib import Path


class Xvfb:
    """`Xvfb -displayfd` picks a free display, so parallel test runs never collide."""

    def __init__(self, size: str = "1280x1024x24"):
        self.size = size
        self.proc: subprocess.Popen | None = None
        self.display = ""

    def start(self) -> "Xvfb":
        for tool in ("Xvfb", "xdotool", "ffmpeg"):
            if not shutil.which(tool):
                raise RuntimeError(f"{tool} is not installed (make setup installs it)")
        r, w = os.pipe()
        self.proc = subprocess.Popen(
            ["Xvfb", "-displayfd", str(w), "-screen", "0", self.size, "-nolisten", "tcp"],
            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(w)
        with os.fdopen(r) as f:
            number = f.readline().strip()
        if not number:
            raise RuntimeError("Xvfb did not start")
        self.display = f":{number}"
        return self

    @property
    def env(self) -> dict[str, str]:
        return {**os.environ, "DISPLAY": self.display}

    def xdotool(self, *args: str) -> str:
        out = subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True,
                             timeout=30)
        return out.stdout.strip()

    def screenshot(self, path: Path, x: int, y: int, w: int, h: int) -> Path:
        subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-f", "x11grab",
                        "-video_size", f"{w}x{h}", "-i", f"{self.display}+{x},{y}",
                        "-frames:v", "1", str(path)], env=self.env, check=True, timeout=30)
        return path

    def wait_window(self, name: str, timeout: float = 60.0,
                    proc: subprocess.Popen | None = None) -> str:
        """The id of the first window named `name`; fails at once, with what `proc` printed
        (when its output is piped as text), if the program meant to open it has exited."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            found = self.xdotool("search", "--name", name)
            if found:
                return found.splitlines()[0]
            if proc is not None and proc.poll() is not None:
                said = proc.stdout.read()[-2000:] if proc.stdout is not None else ""
                raise RuntimeError(f"exit {proc.returncode} before a window named {name!r} "
                                   f"appeared:\n{said}")
            time.sleep(0.2)
        raise TimeoutError(f"no window named {name!r} appeared in {timeout:.0f} s")

    @contextlib.contextmanager
    def window(self, args: list[str], title: str, **popen):
        """Run a windowed program; yields (process, window id) with the window at (0, 0),
        and kills the program if the test leaves it running."""
        proc = subprocess.Popen(args, env=self.env, **popen)
        try:
            wid = self.wait_window(title, proc=proc)
            self.xdotool("windowmove", "--sync", wid, "0", "0")
            yield proc, wid
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()

    def stop(self) -> None:
        if self.proc is not None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
            self.proc = None
