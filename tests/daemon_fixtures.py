"""Helpers for the lipsyncd tests: speech to feed it, a daemon process, a frame collector."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pythonosc.dispatcher import Dispatcher
from pythonosc.osc_server import ThreadingOSCUDPServer
from scipy.io import wavfile

from pictoon.protocol.client import LipSubscriber
from pictoon.protocol.wire import LipFrame, Status

BIN = Path(sys.executable).parent
LIPSYNCD = [str(BIN / "lipsyncd")]


def load_model():
    """The shipped default lip model, the one lipsyncd runs without --model."""
    from pictoon.daemon.model import LipModel
    return LipModel.load()
SENTENCE = "Hello there. Please move the red block onto the blue square, and then wait for me."
SILENCE = 1.5  # seconds of silence before and after the speech in `speech_wav`


def endpoint() -> str:
    """A fresh ipc:// endpoint nobody else uses."""
    return f"ipc://{tempfile.gettempdir()}/lipsyncd-test-{uuid.uuid4().hex[:12]}.sock"


def speak(folder: Path, text: str, silence: float) -> Path:
    """`text` spoken by espeak-ng between `silence` seconds of digital silence."""
    raw = folder / "raw.wav"
    subprocess.run(["espeak-ng", "-v", "en", "-s", "150", "-w", str(raw), text],
                   check=True, capture_output=True)
    rate, x = wavfile.read(raw)
    pad = np.zeros(int(silence * rate), x.dtype)
    out = folder / "speech.wav"
    wavfile.write(out, rate, np.concatenate([pad, x, pad]))
    return out


@dataclass
class Collected:
    frames: list[LipFrame] = field(default_factory=list)
    status: list[Status] = field(default_factory=list)
    received: list[float] = field(default_factory=list)  # wall-clock receipt of each frame

    def gaps(self) -> int:
        """Sequence numbers missing within each stream (a restart starts a new one)."""
        missing = 0
        for a, b in zip(self.frames, self.frames[1:]):
            if a.stream_id == b.stream_id:
                missing += b.seq - a.seq - 1
        return missing

    def opens(self) -> np.ndarray:
        return np.array([f.scalars["open"] for f in self.frames])


class Collector:
    """A subscriber on its own thread, gathering everything it receives until stopped."""

    def __init__(self, address: str, **kwargs):
        self.sub = LipSubscriber(address, **kwargs)
        self.data = Collected()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self.sub.recv(timeout=0.05)
            if isinstance(msg, LipFrame):
                self.data.frames.append(msg)
                self.data.received.append(time.time())
            elif isinstance(msg, Status):
                self.data.status.append(msg)

    def wait_for(self, predicate, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate(self.data):
                return True
            time.sleep(0.02)
        return predicate(self.data)

    def stop(self) -> Collected:
        self._stop.set()
        self._thread.join(2)
        self.sub.close()
        return self.data


class Daemon:
    """`lipsyncd ARGS --bind ENDPOINT` as a child process; `stop()` sends SIGTERM."""

    def __init__(self, *args: str, address: str | None = None, env: dict | None = None,
                 stdin=None):
        self.address = address or endpoint()
        self.log = tempfile.NamedTemporaryFile("w+", prefix="lipsyncd-", suffix=".log")
        self.proc = subprocess.Popen([*LIPSYNCD, *args, "--bind", self.address],
                                     env=env or os.environ.copy(), stdin=stdin,
                                     stdout=subprocess.PIPE, stderr=self.log)

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 5.0) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        return self.wait(timeout)

    def wait(self, timeout: float = 30.0) -> int:
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"lipsyncd did not stop:\n{self.stderr()}") from None

    def stderr(self) -> str:
        self.log.flush()
        return Path(self.log.name).read_text()

    def __enter__(self) -> "Daemon":
        return self

    def __exit__(self, *exc) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


class VmcReceiver:
    """A real OSC server on a random UDP port that records VMC blendshape frames, and the
    bones (name -> position and quaternion) sent with each."""

    def __init__(self):
        self.values: dict[str, float] = {}
        self.frames: list[dict[str, float]] = []
        self.bone: dict[str, tuple[float, ...]] = {}
        self.bones: list[dict[str, tuple[float, ...]]] = []
        self.other: list[str] = []
        d = Dispatcher()
        d.map("/VMC/Ext/Blend/Val", lambda _addr, name, value: self.values.__setitem__(name, value))
        d.map("/VMC/Ext/Bone/Pos", lambda _addr, name, *pq: self.bone.__setitem__(name, pq))
        d.map("/VMC/Ext/Blend/Apply", self._apply)
        d.set_default_handler(lambda addr, *args: self.other.append(addr))
        self.server = ThreadingOSCUDPServer(("127.0.0.1", 0), d)
        self.target = "127.0.0.1:%d" % self.server.server_address[1]
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    def _apply(self, _addr: str) -> None:  # (a handler's return value would be sent back)
        self.frames.append(dict(self.values))
        self.bones.append(dict(self.bone))

    def wait(self, n: int, timeout: float = 10.0) -> list[dict[str, float]]:
        deadline = time.monotonic() + timeout
        while len(self.frames) < n and time.monotonic() < deadline:
            time.sleep(0.01)
        return self.frames

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()
