"""The mouth over time: 25 fps lip frames in, a smooth canonical lip at any display rate out.

`LipMotion` glides from the mouth as shown to each new frame over that frame's duration, so the
newest frame always wins and nothing queues; when frames stop it holds the last pose, then
eases to the closed neutral mouth, and the next frame (a restarted daemon's too) takes over from
wherever the mouth is. Sources feed it: `LiveLips` from a daemon over ZeroMQ, `RecordedLips`
from a JSONL recording on its own clock (for rendering video frame-exactly).
"""

from __future__ import annotations

import json
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from pictoon.protocol.client import LipSubscriber
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.geometry import smoothstep
from pictoon.protocol.mouth import NEUTRAL_LIP
from pictoon.protocol.wire import FRAME_SECONDS, LipFrame

log = logging.getLogger("pictoon.render")
MAX_CANONICAL = 4.0  # a lip point further than this (mouth widths) from the centre is garbage


def valid_lip(points) -> np.ndarray | None:
    """The points as a (20, 2) float array if they are a plausible canonical lip, else None."""
    try:
        p = np.asarray(points, dtype=np.float64).reshape(NEUTRAL_LIP.shape)
    except (ValueError, TypeError):
        return None
    if not np.abs(p).max() <= MAX_CANONICAL:  # (NaN is not <=: one test for both)
        return None
    return p


@dataclass
class LipMotion:
    """A canonical lip that follows pushed frames smoothly; `at(now)` is the lip to draw."""

    hold: float = 0.3   # seconds the last pose stays after frames stop
    ease: float = 0.4   # seconds it then takes to close
    _from: np.ndarray = field(default_factory=lambda: NEUTRAL_LIP.copy(), repr=False)
    _to: np.ndarray = field(default_factory=lambda: NEUTRAL_LIP.copy(), repr=False)
    _t0: float = -math.inf
    _glide: float = FRAME_SECONDS
    frames: int = 0

    def push(self, points: np.ndarray, now: float, duration: float = FRAME_SECONDS) -> bool:
        """A new frame's canonical lip `points` (20, 2) at time `now`, glided to over `duration`
        seconds (bounded to 5-200 ms); returns False (and ignores it) when it is malformed."""
        lip = valid_lip(points)
        if lip is None:
            return False
        self._from = self.at(now)
        self._to = lip
        self._t0 = now
        self._glide = min(max(float(duration), 0.005), 0.2)
        self.frames += 1
        return True

    @property
    def glide(self) -> float:
        """Seconds the mouth takes to reach the newest frame (its duration, bounded)."""
        return self._glide

    def at(self, now: float) -> np.ndarray:
        """The canonical lip (20, 2) at time `now`: gliding to the newest frame, then easing shut
        once frames stop."""
        w = min(max((now - self._t0) / self._glide, 0.0), 1.0)  # linear: no pulsing at 25 Hz
        lip = self._from + (self._to - self._from) * w
        close = smoothstep((now - self._t0 - self._glide - self.hold) / max(self.ease, 1e-6))
        return lip + (NEUTRAL_LIP - lip) * close if close else lip  # (while it talks: 0)

    def silent(self, now: float) -> bool:
        """True once the mouth has eased shut after the last frame, at time `now`."""
        return now - self._t0 >= self._glide + self.hold + self.ease


Feed = Callable[[float, dict], None]
"""Takes a lip frame's named scalars with the time they take effect (`Pose.feed`, for life)."""


class LiveLips:
    """Lip frames from `lipsyncd` over ZeroMQ; only the newest is kept (CONFLATE)."""

    def __init__(self, endpoint: str):
        self.subscriber = LipSubscriber(endpoint, conflate=True)
        self.received: float | None = None   # perf_counter when the last frame was taken
        self.sent_wall: float | None = None  # the daemon's wall time of that frame
        self.first: LipFrame | None = None

    def poll(self, motion: LipMotion, now: float, feed: Feed | None = None) -> bool:
        """Feed the newest waiting frame, if any, to `motion` (and its scalars to `feed`) at
        time `now`."""
        frame = self.subscriber.latest()
        if frame is None:
            return False
        if not motion.push(frame.points, now, frame.duration):
            log.warning("ignored a lip frame with malformed points (seq %d)", frame.seq)
            return False
        if feed is not None:
            feed(now, frame.scalars)
        self.first = self.first or frame
        self.received = time.perf_counter()
        self.sent_wall = frame.t_wall or None
        return True

    def close(self) -> None:
        """Close the subscriber socket."""
        self.subscriber.close()


class RecordedLips:
    """Lip frames from a JSONL recording (one `LipFrame.to_json` object a line: `t`, `points`),
    replayed on the recording's own clock; the frames' named scalars go to `feed`. Each frame is
    fed one frame early, so the mouth has finished gliding to it at its own time: a video frame
    at time t shows the lip of the sound under it."""

    def __init__(self, path: str | Path):
        self.times, self.points, self.scalars = load_jsonl(path)
        self._next = 0

    @property
    def duration(self) -> float:
        """Seconds the recording lasts (its last frame's time plus one frame)."""
        return float(self.times[-1] + FRAME_SECONDS) if len(self.times) else 0.0

    def poll(self, motion: LipMotion, now: float, feed: Feed | None = None) -> bool:
        """Feed `motion` every frame due by time `now` (each one frame early, so the glide ends on
        time), their scalars to `feed`; True when any was fed."""
        fed = False
        while self._next < len(self.times) and self.times[self._next] - FRAME_SECONDS <= now + 1e-9:
            at = self.times[self._next] - FRAME_SECONDS
            motion.push(self.points[self._next], at)
            if feed is not None:
                feed(at, self.scalars[self._next])
            self._next += 1
            fed = True
        return fed

    def close(self) -> None:
        """Nothing to release (the recording is in memory): every lip source closes alike."""
        pass


def load_jsonl(path: str | Path) -> tuple[np.ndarray, list[np.ndarray], list[dict]]:
    """The times (n,), canonical lips (20, 2) each and named scalars (every other number on a line)
    of the recording at `path`; a malformed line raises `PictoonError`."""
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise PictoonError(f"{p}: cannot read ({exc})") from None
    times: list[float] = []
    points: list[np.ndarray] = []
    scalars: list[dict[str, float]] = []
    for n, text in enumerate(lines, 1):
        if not text.strip():
            continue
        try:
            d = json.loads(text)
            t = float(d["t"])
            lip = valid_lip(d["points"])
        except (json.JSONDecodeError, KeyError, TypeError, ValueError):
            raise PictoonError(f"{p}:{n}: expected a JSON lip frame with 't' and 'points'") from None
        if lip is None or not math.isfinite(t):
            raise PictoonError(f"{p}:{n}: 'points' must be 20 finite [x, y] canonical lip points")
        if times and t < times[-1]:
            raise PictoonError(f"{p}:{n}: time {t} goes backwards")
        times.append(t)
        points.append(lip)
        scalars.append({k: float(v) for k, v in d.items() if k != "t"
                        and isinstance(v, (int, float)) and not isinstance(v, bool)})
    if not times:
        raise PictoonError(f"{p}: no lip frames")
    return np.array(times), points, scalars
