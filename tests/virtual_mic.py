"""A private PulseAudio server with a virtual microphone, for tests and benchmarks.

A null sink swallows what is played into it (`paplay`), and a remap source of the sink's
monitor turns it into an ordinary capture device, so a program that opens "the microphone"
through PortAudio (ALSA's pulse plugin) hears exactly what the test plays. The server lives in
its own runtime directory and socket, so it never meets a user's or another helper's server.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from processes import terminate

SINK, SOURCE = "pictoon_sink", "pictoon_mic"


class PulseServer:
    """Start with `start()`, stop with `stop()`; `env` is what a client process needs."""

    def __init__(self, root: Path | None = None, rate: int = 48000):
        self.root = Path(root or tempfile.mkdtemp(prefix="pictoon-pulse-"))
        self.rate = rate
        self.root.mkdir(parents=True, exist_ok=True)
        self.socket = self.root / "native"
        self.proc: subprocess.Popen | None = None
        (self.root / "client.conf").write_text("autospawn = no\n")
        (self.root / "server.pa").write_text(
            f"load-module module-native-protocol-unix auth-anonymous=1 socket={self.socket}\n"
            f"load-module module-null-sink sink_name={SINK} rate={rate} channels=2\n"
            f"load-module module-remap-source master={SINK}.monitor source_name={SOURCE}\n"
            f"set-default-sink {SINK}\nset-default-source {SOURCE}\n")

    @property
    def env(self) -> dict[str, str]:
        """Environment for a client: points PulseAudio clients (and ALSA's pulse plugin) here."""
        return {**os.environ, "PULSE_SERVER": f"unix:{self.socket}",
                "PULSE_CLIENTCONFIG": str(self.root / "client.conf"),
                "PULSE_SOURCE": SOURCE, "PULSE_SINK": SINK,
                "XDG_RUNTIME_DIR": str(self.root), "HOME": str(self.root)}

    def start(self, timeout: float = 10.0) -> "PulseServer":
        exe = shutil.which("pulseaudio")
        if exe is None:
            raise RuntimeError("pulseaudio is not installed (the Makefile's set-up installs it)")
        self.socket.unlink(missing_ok=True)
        self.proc = subprocess.Popen(
            [exe, "--daemonize=no", "--exit-idle-time=-1", "--use-pid-file=no",
             "--disable-shm=yes", "--log-target=stderr", "--log-level=error", "-n",
             "-F", str(self.root / "server.pa")],
            env=self.env, stdout=subprocess.DEVNULL, stderr=open(self.root / "server.log", "ab"))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"pulseaudio exited: {(self.root / 'server.log').read_text()}")
            if self.pactl("list", "short", "sources", check=False).returncode == 0:
                return self
            time.sleep(0.05)
        raise RuntimeError("pulseaudio did not come up")

    def pactl(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        return subprocess.run(["pactl", *args], env=self.env, capture_output=True, text=True,
                              check=check, timeout=10)

    def play(self, wav: Path) -> subprocess.Popen:
        """Play a sound file into the sink (and so into the virtual microphone)."""
        return subprocess.Popen(["paplay", f"--device={SINK}", str(wav)], env=self.env,
                                stderr=subprocess.PIPE)

    def stop(self) -> None:
        terminate(self.proc, 5)
        self.proc = None

    def cleanup(self) -> None:
        self.stop()
        shutil.rmtree(self.root, ignore_errors=True)
