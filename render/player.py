"""The frame loop: clock → lip source → mouth motion → pose → pixels → sink.

Live sources run on the wall clock at a fixed frame rate (late frames are not made up by
skipping: every tick yields a frame, so a pipe gets a steady stream); a recording can be
rendered as fast as the machine goes, each frame at its exact time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from pictoon.protocol.cartoon import Cartoon

from .gl import Renderer
from .lips import LipMotion, LiveLips, RecordedLips
from .pose import Pose
from .sinks import Sink


@dataclass
class Stats:
    """What a run measured: frames, wall time, and lip latencies in seconds."""

    frames: int = 0
    seconds: float = 0.0
    latency: list[float] = field(default_factory=list)  # frame taken from the socket → pixels
    end_to_end: list[float] = field(default_factory=list)  # daemon's send (wall clock) → pixels

    @property
    def fps(self) -> float:
        """Frames a second over the run (0 before any time has passed)."""
        return self.frames / self.seconds if self.seconds > 0 else 0.0

    def summary(self) -> str:
        """One line for the log: frames, seconds, fps, and the latencies when they were measured."""
        text = f"{self.frames} frames in {self.seconds:.1f} s ({self.fps:.1f} fps)"
        if self.latency:
            text += f"; lip frame to pixels {1000 * np.mean(self.latency):.1f} ms mean"
        if self.end_to_end:
            text += f", daemon to pixels {1000 * np.median(self.end_to_end):.1f} ms median"
        return text


class Player:
    """Poses and renders frames of one cartoon driven by an optional lip source."""

    def __init__(self, pose: Pose, source: LiveLips | RecordedLips | None = None,
                 motion: LipMotion | None = None, fps: float = 25.0):
        self.pose, self.source, self.fps = pose, source, fps
        self.motion = motion or LipMotion()
        self.stats = Stats()
        self.first_lip_at: float | None = None  # clock time the first lip frame was taken
        self._fed = False

    def cartoon(self, t: float) -> Cartoon:
        """The cartoon to draw at time `t` (seconds on the player's clock)."""
        if self.source is None:
            return self.pose.pose(t)
        self._fed = self.source.poll(self.motion, t, self.pose.feed)
        if self._fed and self.first_lip_at is None:
            self.first_lip_at = t
        return self.pose.pose(t, self.motion.at(t))

    def frame_ready(self) -> None:
        """Note a finished frame (after its pixels exist) for the latency figures."""
        self.stats.frames += 1
        if self._fed and isinstance(self.source, LiveLips) and self.source.received is not None:
            self.stats.latency.append(time.perf_counter() - self.source.received)
            if self.source.sent_wall:
                self.stats.end_to_end.append(time.time() - self.source.sent_wall)
        self._fed = False

    def run(self, renderer: Renderer, sink: Sink, frames: int | None = None,
            realtime: bool = True) -> Stats:
        """Render `frames` frames (None: until interrupted) with `renderer` into `sink`, on the wall
        clock when `realtime` (else as fast as it goes, at the frames' own times); returns the
        run's stats."""
        start = time.perf_counter()
        k = 0
        try:
            while frames is None or k < frames:
                if realtime:
                    wait = start + k / self.fps - time.perf_counter()
                    if wait > 0:
                        time.sleep(wait)
                    t = time.perf_counter() - start
                else:
                    t = k / self.fps
                image = renderer.render(self.cartoon(t))
                self.frame_ready()
                sink.write(image)
                k += 1
        finally:
            self.stats.seconds = time.perf_counter() - start
            first = getattr(self.source, "first", None)
            if hasattr(sink, "audio_offset") and first is not None and self.first_lip_at is not None:
                sink.audio_offset = self.first_lip_at - first.t  # video time of sound time 0
        return self.stats
