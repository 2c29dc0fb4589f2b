"""A single-producer, single-consumer ring of mono float32 samples with capture stamps.

The audio callback must never wait for the worker: it copies its block in and returns. Only
the producer moves the write position and only the consumer moves the read position, and each
position is published by one attribute assignment (atomic under the interpreter), so the two
sides need no lock. Each write also leaves a stamp (its end position and wall-clock time) in a
small ring of its own, so the worker can tell when any recent sample was captured: that is how
a lip frame gets the moment its audio was complete, whatever pace the source keeps.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Chunk:
    """Samples taken from the ring; `end` counts every sample ever written up to their last."""

    samples: np.ndarray
    end: int


class SampleRing:
    """A single-producer, single-consumer ring of float32 samples that never blocks the audio
    callback: it drops (and counts) a block that does not fit, and remembers when each block
    arrived."""

    STAMPS = 1024  # writes remembered for `capture_time` (40 s of 40 ms blocks)

    def __init__(self, capacity: int):
        if capacity <= 0:
            raise ValueError("ring capacity must be positive")
        self.capacity = capacity
        self._buf = np.zeros(capacity, np.float32)
        self._ends = np.zeros(self.STAMPS, np.int64)
        self._times = np.zeros(self.STAMPS, np.float64)
        self._head: tuple[int, int] = (0, 0)  # (samples written in total, writes in total)
        self._read = 0
        self._ready = threading.Event()
        self.dropped = 0  # samples the producer found no room for (consumer far behind)
        self.closed = False

    # -- producer side ------------------------------------------------------------------
    def free(self) -> int:
        """Samples the producer can write now without dropping."""
        return self.capacity - (self._head[0] - self._read)

    def write(self, samples: np.ndarray, t_wall: float) -> bool:
        """Copy the block `samples` (n,) in, arrived at wall time `t_wall`, never waiting; a block
        that does not fit is dropped and counted (False)."""
        n = len(samples)
        if n > self.free():
            self.dropped += n
            self._ready.set()
            return False
        w, writes = self._head
        i = w % self.capacity
        first = min(n, self.capacity - i)
        self._buf[i:i + first] = samples[:first]
        self._buf[:n - first] = samples[first:]
        self._ends[writes % self.STAMPS] = w + n
        self._times[writes % self.STAMPS] = t_wall
        self._head = (w + n, writes + 1)  # publish data and stamp in one step
        self._ready.set()
        return True

    def write_wait(self, samples: np.ndarray, t_wall: float, stop: threading.Event) -> bool:
        """Copy the block `samples` (n,) in, arrived at `t_wall`, waiting for room (file and pipe
        sources lose nothing); False if `stop` was set first."""
        for start in range(0, len(samples), self.capacity):
            part = samples[start:start + self.capacity]
            while len(part) > self.free():
                if stop.wait(0.002):
                    return False
            self.write(part, t_wall)
        return True

    def close(self) -> None:
        """The producer has no more samples (end of file or pipe)."""
        self.closed = True
        self._ready.set()

    # -- consumer side ------------------------------------------------------------------
    def available(self) -> int:
        """Samples waiting to be read."""
        return self._head[0] - self._read

    @property
    def exhausted(self) -> bool:
        """Whether the producer has closed and every sample has been read."""
        return self.closed and self.available() == 0

    def wait(self, timeout: float) -> bool:
        """Wait up to `timeout` seconds until samples (or the end) may be there; True when they are.
        """
        self._ready.clear()
        if self.available() or self.closed:
            return True
        self._ready.wait(timeout)
        return self.available() > 0 or self.closed

    def read(self) -> Chunk:
        """Take everything written so far (a copy)."""
        end = self._head[0]
        n = end - self._read
        i = self._read % self.capacity
        first = min(n, self.capacity - i)
        out = np.empty(n, np.float32)
        out[:first] = self._buf[i:i + first]
        out[first:] = self._buf[:n - first]
        self._read = end
        return Chunk(out, end)

    def capture_time(self, sample: int) -> float:
        """Wall-clock time at which the `sample`-th sample (counting from 1) was written; for
        one not written yet, the newest write's time; 0.0 before any write."""
        writes = self._head[1]
        if not writes:
            return 0.0
        found = self._times[(writes - 1) % self.STAMPS]
        for j in range(writes - 2, max(writes - self.STAMPS, 0) - 1, -1):
            if self._ends[j % self.STAMPS] < sample:
                break
            found = self._times[j % self.STAMPS]
        return float(found)
