"""The daemon's outputs besides OSC: the ZeroMQ lip stream with its once-a-second heartbeat,
the latency and level figures the heartbeat carries, and the live `--stats` line.

Everything here is called from the worker thread only (ZeroMQ sockets are not thread-safe).
Sending never blocks: a PUB socket drops frames for a subscriber whose queue is at its
high-water mark, so a slow or dead client costs the daemon nothing.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections import deque

import numpy as np
import zmq
from zmq.utils.monitor import recv_monitor_message

from pictoon.protocol.client import LipPublisher
from pictoon.protocol.wire import LipFrame, Status


class Percentiles:
    """The last `size` values of a measurement, summarised as percentiles."""

    def __init__(self, size: int = 250):
        self.values: deque[float] = deque(maxlen=size)

    def add(self, value: float) -> None:
        """Record one measurement `value` (the oldest falls out after `size`)."""
        self.values.append(value)

    def summary(self, scale: float = 1000.0) -> dict[str, float]:
        """The p50, p90, p99 and max of the kept values times `scale` (default: seconds to ms);
        empty before any value."""
        if not self.values:
            return {}
        p50, p90, p99 = np.percentile(np.fromiter(self.values, float), [50, 90, 99]) * scale
        return {"p50": round(p50, 3), "p90": round(p90, 3), "p99": round(p99, 3),
                "max": round(max(self.values) * scale, 3)}


class LevelMeter:
    """Input level between two readings, as RMS in dB relative to full scale."""

    def __init__(self):
        self._energy, self._count = 0.0, 0

    def add(self, samples: np.ndarray) -> None:
        """Count a block of `samples` (n,) in the level."""
        self._energy += float(np.dot(samples.astype(np.float64), samples))
        self._count += len(samples)

    def take(self) -> float:
        """dBFS since the last call (-120 for digital silence or no samples)."""
        rms = math.sqrt(self._energy / self._count) if self._count else 0.0
        self._energy, self._count = 0.0, 0
        return round(max(-120.0, 20 * math.log10(rms)), 1) if rms > 0 else -120.0


class StreamPublisher:
    """Lip frames and heartbeats on one PUB socket, numbered without gaps.

    `stream_id` is random per run, so subscribers see a restart; the socket monitor counts
    connected subscribers for the heartbeat (tcp:// and ipc://; inproc:// has no events).
    """

    def __init__(self, endpoint: str, hwm: int = 50, model_id: str = ""):
        self.pub = LipPublisher(endpoint, hwm=hwm)
        self.model_id = model_id
        self.stream_id = int.from_bytes(os.urandom(4), "little")
        self.seq = 0
        self.subscribers = 0
        self._monitor = self.pub.socket.get_monitor_socket(
            zmq.EVENT_ACCEPTED | zmq.EVENT_DISCONNECTED)

    @property
    def endpoint(self) -> str:
        """The endpoint the socket is bound at (with the port chosen for `tcp://*:0`)."""
        return self.pub.bound_endpoint

    def send(self, frame: LipFrame) -> float:
        """Number, stamp and send one frame; returns the wall-clock time it left."""
        frame.seq, frame.stream_id, frame.model_id = self.seq, self.stream_id, self.model_id
        self.pub.send(frame)
        self.seq += 1
        return time.time()

    def heartbeat(self, info: dict) -> None:
        """Publish a status message with `info` and the count of connected subscribers."""
        self._count_subscribers()
        info["subscribers"] = self.subscribers
        self.pub.send(Status(seq=max(self.seq - 1, 0), t_wall=time.time(),
                             stream_id=self.stream_id, info=info))

    def _count_subscribers(self) -> None:
        while self._monitor.poll(0):
            ev = recv_monitor_message(self._monitor)["event"]
            self.subscribers += 1 if ev == zmq.EVENT_ACCEPTED else -1
        self.subscribers = max(self.subscribers, 0)

    def close(self, linger: float = 0.0) -> None:
        """Stop counting subscribers and close the socket, waiting up to `linger` seconds for unsent
        frames."""
        self.pub.socket.disable_monitor()
        self._monitor.close(linger=0)
        self.pub.close(linger)


class StatsLine:
    """`--stats`: one line, rewritten in place on a terminal, appended once a second elsewhere."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()

    def show(self, info: dict, open_: float) -> None:
        """Show the heartbeat's `info` and the mouth's opening `open_` (0..1) as one line."""
        lat = info.get("latency_ms", {})
        bar = "▁▂▃▄▅▆▇█"[min(7, max(0, int(open_ * 8)))]
        line = (f"{info['uptime_s']:7.1f} s  {info['state']:<8}  frames {info['frames']:>7}  "
                f"in {info['level_dbfs']:6.1f} dBFS  open {bar} {open_:4.2f}  "
                f"latency p50 {lat.get('p50', 0):5.2f} p99 {lat.get('p99', 0):5.2f} ms  "
                f"subs {info.get('subscribers', 0)}  dropped {info['dropped']}")
        self.stream.write(("\r" + line + "\x1b[K") if self.tty else line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the line on a terminal."""
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
