"""Helpers for measuring life (tests/test_life.py, bench/bench_life.py): a long talking sound,
an accent schedule standing in for the daemon's prosody, and what the frames of a run show."""

from __future__ import annotations

import math
import wave
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pictoon.animate import LipTrack
from pictoon.demo import data
from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.life import HeadFrame, LifeState, eye_gap

EYES = ("eye_left", "eye_right")
SECONDS = 60.0


def accent_schedule(track: LipTrack, every: float = 0.9, length: float = 0.2) -> LipTrack:
    """The track with prosody added: an accent (and 3 semitones of pitch) for `length`
    seconds every `every` seconds of voice, `voiced` where the voice is."""
    scalars, talk = [], 0.0
    for t, s in zip(track.times, track.scalars):
        voiced = float(s.get("voice", 0.0) >= 0.5)
        talk = talk + 0.04 if voiced else 0.0
        accent = float(voiced and talk % every < length)
        scalars.append({**s, "voiced": voiced, "accent": accent, "pitch": 3.0 * accent})
    return LipTrack(track.times, track.points, track.duration, scalars)


def long_speech(path: Path, seconds: float = SECONDS) -> Path:
    """The demo sentence, with a pause after each saying, over and over for `seconds`."""
    with wave.open(str(data("speech.wav"))) as w:
        rate, pcm = w.getframerate(), np.frombuffer(w.readframes(w.getnframes()), np.int16)
    piece = np.concatenate([pcm, np.zeros(int(1.3 * rate), np.int16)])
    whole = np.tile(piece, math.ceil(seconds * rate / len(piece)))[: int(seconds * rate)]
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate)
        w.writeframes(whole.tobytes())
    return path


def fit(base: np.ndarray, moved: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The rotation (degrees) and its matrix, and the translation, that take `base` onto
    `moved` (Procrustes, no scale)."""
    a, b = base - base.mean(axis=0), moved - moved.mean(axis=0)
    angle = math.atan2((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(), (a * b).sum())
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return math.degrees(angle), rot, moved.mean(axis=0) - rot @ base.mean(axis=0)


@dataclass
class Watched:
    """What the frames of one animate run showed, frame by frame."""

    base: Cartoon
    head: HeadFrame = field(init=False)
    t: list[float] = field(default_factory=list)
    gaps: list[tuple[float, float]] = field(default_factory=list)  # eye openings / the base's
    tilt: list[float] = field(default_factory=list)   # degrees
    shift: list[np.ndarray] = field(default_factory=list)  # the pivot's, in face heights
    brow: list[float] = field(default_factory=list)   # brows above the nose, face heights, − base

    def __post_init__(self) -> None:
        self.head = HeadFrame.of(self.base)
        self._nose = self.base.parts["nose"].control_points()
        self._brow0 = self._brow_height(self.base, np.eye(2))

    def _brow_height(self, c: Cartoon, rot: np.ndarray) -> float:
        brows = np.vstack([c.parts[b].control_points() for b in ("brow_left", "brow_right")])
        up = rot.T @ (c.parts["nose"].control_points().mean(axis=0) - brows.mean(axis=0))
        return float(up[1]) / self.head.height

    def __call__(self, t: float, c: Cartoon, _state: LifeState | None) -> None:
        self.t.append(t)
        self.gaps.append(tuple(eye_gap(c, e) / eye_gap(self.base, e) for e in EYES))
        angle, rot, move = fit(self._nose, c.parts["nose"].control_points())
        self.tilt.append(angle)
        self.shift.append((rot @ self.head.pivot + move - self.head.pivot) / self.head.height)
        self.brow.append(self._brow_height(c, rot) - self._brow0)

    def blinks(self, away: list[tuple[float, float]] = ()) -> list[tuple[int, int]]:
        """(first, last) frame of every run of frames with both eyes under 3/4 open, but for
        runs within the time spans `away` (where an expression shuts the eyes)."""
        shut = np.array([max(g) < 0.75 for g in self.gaps] + [False])
        runs, start = [], None
        for k, s in enumerate(shut):
            if s and start is None:
                start = k
            elif not s and start is not None:
                runs.append((start, k - 1))
                start = None
        return [(a, b) for a, b in runs if not any(
            lo <= self.t[a] and self.t[b] < hi for lo, hi in away)]
