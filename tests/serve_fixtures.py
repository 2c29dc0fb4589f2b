"""Helpers for the `pictoon serve` tests and bench: a server process, a daemon, free ports."""

from __future__ import annotations

import asyncio
import re
import socket
import subprocess
import sys
import tempfile
import threading
import uuid
from pathlib import Path
from typing import Callable

from polling import wait_until  # noqa: F401  (the serve tests import it from here)
from processes import terminate

BIN = Path(sys.executable).parent
SAMPLE = Path(__file__).resolve().parent.parent / "protocol" / "data" / "sample.toon.json"


def endpoint() -> str:
    """A fresh ipc:// endpoint nobody else uses."""
    return f"ipc://{tempfile.gettempdir()}/pictoon-serve-{uuid.uuid4().hex[:12]}.sock"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


_URL = re.compile(r"pictoon serve: (http://\S+)")  # the line `pictoon serve` prints when it listens


def follow_stderr(process: subprocess.Popen, ready_when: Callable[[str], bool]
                  ) -> tuple[list[str], threading.Event]:
    """The lines of `process`'s stderr (text), collected on a thread as they come, and an event
    set at the first line `ready_when` accepts, or when the stream ends (the process died)."""
    lines: list[str] = []
    ready = threading.Event()

    def read() -> None:
        for line in process.stderr:
            lines.append(line)
            if ready_when(line):
                ready.set()
        ready.set()

    threading.Thread(target=read, daemon=True).start()
    return lines, ready


class Server:
    """`pictoon serve` in a subprocess; `url` is the address it printed (token included).
    `cmd` runs another server in its place (a benchmark's baseline that prints the same
    line)."""

    def __init__(self, *args: str, cartoon: Path = SAMPLE, port: int = 0, connect: str = "",
                 timeout: float = 30.0, cmd: list[str] | None = None):
        self.connect = connect or endpoint()
        cmd = cmd or [str(BIN / "pictoon"), "serve", str(cartoon), "--connect", self.connect,
                      "--port", str(port), *args]
        self.process = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
        self.lines, ready = follow_stderr(self.process, lambda line: bool(_URL.search(line)))
        ready.wait(timeout)
        self.url = next((m.group(1) for m in map(_URL.search, self.lines) if m), "")
        if not self.url:
            self.stop()
            raise RuntimeError("pictoon serve did not start:\n" + "".join(self.lines))
        self.base = self.url.split("?")[0]
        self.port = int(re.search(r":(\d+)/", self.base).group(1))

    def page(self, **params: str) -> str:
        """The page's address with look parameters (and the token, if any)."""
        from urllib.parse import urlencode, urlsplit, parse_qsl
        query = dict(parse_qsl(urlsplit(self.url).query), **params)
        return self.base + ("?" + urlencode(query) if query else "")

    def stop(self) -> int:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode

    def __enter__(self) -> "Server":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


class InProcess:
    """A `WebServer` run on its own asyncio loop in a thread of the test, so a test can look
    inside it (its counters, what it computes) while real clients talk to it."""

    def __init__(self, server, timeout: float = 10.0):
        self.server = server
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        started = threading.Event()

        async def main() -> None:
            self._loop, self._stop = asyncio.get_running_loop(), asyncio.Event()
            await server.run(self._stop, lambda url: started.set())

        self._thread = threading.Thread(target=asyncio.run, args=(main(),), daemon=True)
        self._thread.start()
        if not started.wait(timeout):
            raise RuntimeError("the in-process server did not start")
        self.port = int(re.search(r":(\d+)/", server.url).group(1))

    def ws(self, path: str, **params: str) -> str:
        from urllib.parse import urlencode
        return f"ws://127.0.0.1:{self.port}{path}" + ("?" + urlencode(params) if params else "")

    def __enter__(self) -> "InProcess":
        return self

    def __exit__(self, *exc) -> None:
        assert self._loop is not None and self._stop is not None
        self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(15)


class Daemon:
    """`lipsyncd --wav` publishing at `bind`. With `--wait-subscriber` among `args` this
    returns once the daemon has loaded and waits (its INFO line says so): on a loaded
    machine its start-up takes seconds, which a subscriber's own clock should not count."""

    def __init__(self, wav: Path, bind: str, *args: str, timeout: float = 60.0):
        waits = "--wait-subscriber" in args
        self.process = subprocess.Popen([str(BIN / "lipsyncd"), "--wav", str(wav), "--bind", bind,
                                         *([] if waits else ["-q"]), *args],
                                        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                        text=True)
        self.lines, ready = follow_stderr(self.process,
                                          lambda line: "waiting for a subscriber" in line)
        if waits and not ready.wait(timeout):
            self.stop()
            raise RuntimeError("lipsyncd did not start:\n" + "".join(self.lines))

    def wait(self, timeout: float = 60.0) -> int:
        return self.process.wait(timeout)

    def stop(self) -> None:
        terminate(self.process)

    def __enter__(self) -> "Daemon":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


