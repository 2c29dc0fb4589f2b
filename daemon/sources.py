"""Where the daemon's audio comes from: a microphone (PortAudio), a sound file, or raw PCM on
stdin. Each source fills a `SampleRing` with mono float32 blocks of 40 ms, stamped with the
wall-clock time they were captured, from its own thread; the worker does everything else.

A microphone never waits (its callback only copies); a file or a pipe waits for room instead,
so that nothing of it is lost however slow the worker is.
"""

from __future__ import annotations

import logging
import os
import select
import threading
import time
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError

from . import logs
from .logs import event
from .ring import SampleRing

BLOCK_SECONDS = 0.04
STALL_SECONDS = 2.0     # an open stream with no callback for this long counts as lost
BACKOFF = (0.25, 5.0)   # first and longest wait between attempts to reopen a lost device


class Source:
    """A producer of samples at `rate` Hz; `state` is shown in the heartbeat."""

    name: str = "source"
    rate: int = 0
    state: str = "starting"
    overflows: int = 0  # blocks the driver says it lost before we saw them

    def start(self, ring: SampleRing) -> None:
        """Start the producer thread writing into `ring`."""
        self.ring = ring
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._main, name=f"source-{self.name}",
                                        daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Ask the producer to stop and wait a moment for its thread."""
        self._stop.set()
        self._thread.join(timeout=0.5)

    def _main(self) -> None:
        try:
            self._run()
        except Exception as exc:  # a source that breaks ends the input; it never hangs it
            self.state = "failed"
            logs.log.exception("input failed", extra={"fields": {"source": self.name,
                                                                  "error": repr(exc)}})
            self.ring.close()

    def _run(self) -> None:
        raise NotImplementedError


# -- microphone -------------------------------------------------------------------------

def _sounddevice():
    try:
        import sounddevice
    except OSError as exc:  # the PortAudio library itself is missing
        raise PictoonError(f"PortAudio is not available ({exc}); install libportaudio2") from None
    return sounddevice


def input_devices() -> list[dict]:
    """PortAudio's capture devices, each with its host API's name, default first."""
    sd = _sounddevice()
    apis = sd.query_hostapis()
    default = sd.default.device[0]
    out = []
    for dev in sd.query_devices():
        if dev["max_input_channels"] > 0:
            out.append({**dev, "hostapi_name": apis[dev["hostapi"]]["name"],
                        "default": dev["index"] == default})
    return out


def list_devices() -> str:
    """The audio input devices PortAudio sees, one a line, for `lipsyncd --list-devices`."""
    devices = input_devices()
    if not devices:
        return "no audio input devices (PortAudio sees none)"
    return "\n".join(
        f"{'*' if d['default'] else ' '} {d['index']:2d}  {d['name']}  ({d['hostapi_name']}, "
        f"{d['max_input_channels']} ch, {d['default_samplerate']:.0f} Hz)" for d in devices)


class MicSource(Source):
    """A PortAudio capture stream of 40 ms blocks, reopened with backoff whenever it is lost.

    The device is remembered by name, not index: PortAudio renumbers devices when it rescans,
    and it only sees a device that came back after a rescan (`_terminate`/`_initialize`).
    """

    def __init__(self, device: str | int | None = None, rate: int | None = None):
        sd = _sounddevice()
        devices = input_devices()
        if not devices:
            raise PictoonError("no audio input device found (PortAudio sees none); connect a "
                               "microphone, or use --wav FILE or --stdin")
        try:
            info = sd.query_devices(int(str(device)) if str(device).isdigit() else device, "input")
        except (ValueError, sd.PortAudioError) as exc:
            names = ", ".join(f"{d['index']}:{d['name']}" for d in devices)
            raise PictoonError(f"input device {device!r}: {exc} (inputs: {names})") from None
        self.device = None if device is None else info["name"]
        self.name = f"mic:{info['name']}"
        self.rate = int(rate or info["default_samplerate"])
        self.block = round(self.rate * BLOCK_SECONDS)
        self._last_callback = 0.0

    def _callback(self, indata, frames, time_info, status) -> None:
        # PortAudio's thread: copy and go. Nothing here may wait or allocate much.
        if status.input_overflow:
            self.overflows += 1
        self._last_callback = time.monotonic()
        self.ring.write(indata[:, 0], time.time())

    def _open(self):
        sd = _sounddevice()
        if not any(d["max_input_channels"] > 0 for d in sd.query_devices()):
            raise RuntimeError("no input device")
        stream = sd.InputStream(device=self.device, samplerate=self.rate, channels=1,
                                dtype="float32", blocksize=self.block, callback=self._callback)
        stream.start()
        return stream

    def _rescan(self) -> None:
        sd = _sounddevice()
        sd._terminate()
        sd._initialize()

    def _run(self) -> None:
        wait, was_lost = BACKOFF[0], False
        while not self._stop.is_set():
            try:
                stream = self._open()
            except Exception as exc:  # device absent, busy or gone: all the same to us
                self.state = "waiting for device"
                event(logging.WARNING, "input unavailable", source=self.name,
                      error=str(exc).splitlines()[0] if str(exc) else type(exc).__name__,
                      retry_in=wait)
                if self._stop.wait(wait):
                    return
                wait = min(wait * 2, BACKOFF[1])
                self._rescan()
                continue
            self.state = "running"
            opened = self._last_callback = time.monotonic()
            event(logging.INFO, "input resumed" if was_lost else "input open",
                  source=self.name, rate=self.rate, block=self.block)
            while not self._stop.wait(0.1):
                if not stream.active or time.monotonic() - self._last_callback > STALL_SECONDS:
                    break
            lost = not self._stop.is_set()
            try:
                stream.abort()
                stream.close()
            except Exception:
                pass
            if not lost:
                return
            self.state = "waiting for device"
            was_lost = True
            if time.monotonic() - opened > 10:
                wait = BACKOFF[0]  # it ran well for a while: start the backoff afresh
            event(logging.WARNING, "input lost", source=self.name, retry_in=wait)
            if self._stop.wait(wait):
                return
            self._rescan()


# -- sound file -------------------------------------------------------------------------

def _mono(samples: np.ndarray) -> np.ndarray:
    samples = np.asarray(samples, dtype=np.float32)
    return samples.mean(axis=1, dtype=np.float32) if samples.ndim == 2 else samples


class WavSource(Source):
    """A sound file played into the ring in real time (`fast`: as fast as the worker takes
    it), once or in a loop. Pacing keeps a fixed schedule, so it never drifts."""

    def __init__(self, path: str | Path, fast: bool = False, loop: bool = False):
        from .audio import read_audio

        samples, rate = read_audio(path)
        self.samples = _mono(samples)
        if not len(self.samples):
            raise PictoonError(f"{path}: no audio samples")
        self.rate, self.fast, self.loop = int(rate), fast, loop
        self.name = f"wav:{Path(path).name}"
        self.block = round(self.rate * BLOCK_SECONDS)

    def _run(self) -> None:
        self.state = "running"
        written, start = 0, time.monotonic()
        while not self._stop.is_set():
            for i in range(0, len(self.samples), self.block):
                block = self.samples[i:i + self.block]
                written += len(block)
                if not self.fast:
                    due = start + written / self.rate  # when the block's last sample "arrives"
                    if self._stop.wait(max(0.0, due - time.monotonic())):
                        return
                if not self.ring.write_wait(block, time.time(), self._stop):
                    return
            if not self.loop:
                break
        self.state = "ended"
        self.ring.close()


# -- raw PCM on stdin --------------------------------------------------------------------

FORMATS = {"s16le": ("<i2", 32768.0), "f32le": ("<f4", 1.0)}


class StdinSource(Source):
    """Raw interleaved PCM from a pipe, so lipsyncd can sit behind ffmpeg, sox or arecord."""

    def __init__(self, rate: int = 16000, format: str = "s16le", channels: int = 1,
                 fd: int = 0):
        if format not in FORMATS:
            raise PictoonError(f"--format {format}: expected one of {', '.join(FORMATS)}")
        if not 1000 <= rate <= 384000:
            raise PictoonError(f"--rate {rate}: expected 1000 to 384000 Hz")
        if not 1 <= channels <= 32:
            raise PictoonError(f"--channels {channels}: expected 1 to 32")
        dtype, self._scale = FORMATS[format]
        self._dtype = np.dtype(dtype)
        self.rate, self.channels, self.fd = rate, channels, fd
        self.name = f"stdin:{format}"
        self._frame_bytes = self._dtype.itemsize * channels
        self._block_bytes = round(rate * BLOCK_SECONDS) * self._frame_bytes

    def _decode(self, data: bytes) -> np.ndarray:
        x = np.frombuffer(data, self._dtype).astype(np.float32)
        if self._scale != 1.0:
            x /= self._scale
        return x.reshape(-1, self.channels).mean(axis=1, dtype=np.float32)

    def _emit(self, data: bytes) -> bool:
        return self.ring.write_wait(self._decode(data), time.time(), self._stop)

    def _run(self) -> None:
        self.state = "running"
        pending = b""
        try:
            while not self._stop.is_set():
                if not select.select([self.fd], [], [], 0.1)[0]:
                    continue
                data = os.read(self.fd, self._block_bytes)
                if not data:
                    break
                pending += data
                while len(pending) >= self._block_bytes:
                    if not self._emit(pending[:self._block_bytes]):
                        return
                    pending = pending[self._block_bytes:]
        except OSError as exc:
            event(logging.ERROR, "stdin read failed", error=str(exc))
        if self._stop.is_set():
            return
        usable = len(pending) - len(pending) % self._frame_bytes
        if usable:
            self._emit(pending[:usable])
        if len(pending) > usable:
            event(logging.WARNING, "truncated input: dropped a partial sample frame",
                  bytes=len(pending) - usable, frame_bytes=self._frame_bytes)
        self.state = "ended"
        self.ring.close()
