"""Measuring the daemon's pitch tracker against signals of known pitch and against pYIN.

Shared by tests/test_lip_prosody.py and bench/bench_lipsync.py, so the test and the benchmark
measure the same thing. pYIN (librosa, a test dependency only) is the reference; its frames are
read at the centres of ours (each lip frame's window is the 40 ms frame and the 20 ms before
it). pYIN has no level gate and calls steady background hum voiced, so its voicing only counts
on frames within `GATE_DB` of the clip's loudest, and not where its f0 sits on the edge of the
search range (its HMM's voiced state pinned at `FMIN` or `FMAX` is no pitch).

An *octave jump* is f0 halving or doubling between consecutive voiced frames: a step of at
least `JUMP` semitones.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

RATE = 16000
HOP = 640  # samples of a 40 ms lip frame at 16 kHz
CENTRE = 160  # a frame's analysis window [i·HOP − 320, (i+1)·HOP) is centred here past i·HOP
GATE_DB = 35.0
FMIN, FMAX = 60.0, 500.0
JUMP = 11.0


@dataclass
class Track:
    """Per lip frame: f0 in Hz (0 where not voiced) and the published scalars."""

    f0: np.ndarray
    pitch: np.ndarray
    voiced: np.ndarray
    accent: np.ndarray


@lru_cache(maxsize=1)
def _model():
    from pictoon.daemon.model import LipModel

    return LipModel.load()


def track(x: np.ndarray, rate: int) -> Track:
    """The daemon's own path: `LipSync` with the shipped model, the whole signal at once."""
    from pictoon.daemon.stream import LipSync

    sync = LipSync(_model(), rate=rate, lookahead=0)
    frames = sync.push(x)
    f0 = sync.prosody.f0.copy()
    frames = frames[:len(f0)]
    col = {k: np.array([f.scalars[k] for f in frames]) for k in ("pitch", "voiced", "accent")}
    return Track(f0[:len(frames)], col["pitch"], col["voiced"], col["accent"])


def reference(x: np.ndarray, rate: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """pYIN's f0 (Hz, 0 where unvoiced) and voicing at the centres of our first n frames."""
    import librosa

    y = np.asarray(x, dtype=np.float64)
    if rate != RATE:
        y = librosa.resample(y, orig_sr=rate, target_sr=RATE)
    f0, voiced, _ = librosa.pyin(y, fmin=FMIN, fmax=FMAX, sr=RATE, frame_length=1024,
                                 hop_length=CENTRE)
    at = np.minimum(np.arange(n) * (HOP // CENTRE) + 1, len(f0) - 1)
    frames = np.zeros((n, HOP))
    usable = y[:min(len(y), n * HOP)]
    frames.ravel()[:usable.size] = usable
    level = 10 * np.log10(np.maximum(np.mean(frames ** 2, axis=1), 1e-12))
    loud = level > level.max() - GATE_DB
    f0 = np.nan_to_num(f0[at])
    inside = (f0 > FMIN * 1.02) & (f0 < FMAX / 1.02)
    return f0, voiced[at] & loud & inside


@dataclass
class Comparison:
    errors: np.ndarray  # semitones, ours − reference, on frames both call voiced
    agree: int  # frames whose voicing agrees
    frames: int
    jumps: int  # octave jumps: consecutive voiced frames of ours at least JUMP semitones apart
    largest_step: float  # semitones, the largest step between consecutive voiced frames

    @property
    def median_error(self) -> float:
        return float(np.median(np.abs(self.errors))) if self.errors.size else float("nan")

    @property
    def octave_errors(self) -> int:
        return int(np.sum(np.abs(self.errors) > 6.0))


def compare(x: np.ndarray, rate: int) -> Comparison:
    ours = track(x, rate)
    ref_f0, ref_voiced = reference(x, rate, len(ours.f0))
    voiced = ours.voiced >= 0.5
    both = voiced & ref_voiced & (ours.f0 > 0) & (ref_f0 > 0)
    errors = 12.0 * np.log2(ours.f0[both] / ref_f0[both])
    semis = 12.0 * np.log2(np.where(voiced & (ours.f0 > 0), ours.f0, np.nan))
    steps = np.abs(np.diff(semis))
    steps = steps[np.isfinite(steps)]
    return Comparison(errors, int(np.sum(voiced == ref_voiced)), len(voiced),
                      int(np.sum(steps >= JUMP)), float(steps.max(initial=0.0)))


def pooled(results: list[Comparison]) -> Comparison:
    return Comparison(np.concatenate([r.errors for r in results]),
                      sum(r.agree for r in results), sum(r.frames for r in results),
                      sum(r.jumps for r in results), max(r.largest_step for r in results))


def espeak_voices() -> list[tuple[str, np.ndarray, int]]:
    """One sentence from espeak-ng voices at set pitches (its -p 20, 50, 80)."""
    from pictoon.daemon import espeak

    text = "Please call Stella and ask her to bring these things with her."
    out = []
    for voice in ("en", "en+f3", "de"):
        for p in (20, 50, 80):
            u = espeak.speak(text, voice, 175, p, 50)
            out.append((f"{voice} -p {p}", u.audio, u.rate))
    return out


def grid_clips() -> list[tuple[str, np.ndarray, int]]:
    from lip_fixtures import CLIPS, GRID
    from pictoon.daemon.audio import read_audio

    return [(name, *read_audio(GRID / f"{name}.mpg")) for name in CLIPS]
