"""Helpers the lip-model tests share: synthetic signals, speech, GRID clips with their tracks."""

from __future__ import annotations

import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

GRID = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "grid"
CLIPS = ("brbk7n", "lbax4n", "lrwp9a", "sbia1a")


def tone(seconds: float, rate: int, freq: float = 220.0, amp: float = 0.3) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    return (amp * np.sin(2 * np.pi * freq * t)).astype(np.float32)


def dbfs_noise(seconds: float, rate: int, dbfs: float, seed: int = 0) -> np.ndarray:
    """White noise of the given RMS level (dBFS)."""
    x = np.random.default_rng(seed).standard_normal(int(seconds * rate))
    return (x * 10 ** (dbfs / 20)).astype(np.float32)


@lru_cache(maxsize=None)
def speech(text: str = "Please call Stella and ask her to bring these things with her.",
           voice: str = "en") -> tuple[np.ndarray, int]:
    """Speech from espeak-ng at a usual microphone level (−20 dBFS RMS), with half a second of
    silence on both sides."""
    from pictoon.daemon import espeak

    utt = espeak.speak(text, voice)
    pad = np.zeros(utt.rate // 2, np.float32)
    gain = 0.1 / max(float(np.sqrt(np.mean(utt.audio.astype(np.float64) ** 2))), 1e-6)
    x = np.concatenate((pad, utt.audio * gain, pad))
    return x.astype(np.float32), utt.rate


def pictoon(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pictoon", *args], capture_output=True,
                          text=True, timeout=timeout)


@lru_cache(maxsize=None)
def grid_tracks():
    """The four GRID clips read as training would read them: audio + landmarks per frame."""
    from pictoon.commands.train_lips import read_video
    from pictoon.generator.landmarks import LandmarkDetector

    detector = LandmarkDetector(light=False, dlib_predictor=True)  # tracks as the figures were made
    return {name: read_video(GRID / f"{name}.mpg", detector) for name in CLIPS}


def opening_correlations(model, tracks) -> tuple[list[float], list[float]]:
    """Per clip: Pearson r of our `open` and of log-RMS with the tracked mouth opening."""
    from pictoon.daemon.lipspace import canonical_track, inner_gap
    from pictoon.daemon.stream import LipSync

    ours, rms = [], []
    for tr in tracks.values():
        tracked = inner_gap(canonical_track(tr.faces))
        sync = LipSync(model, rate=tr.rate)
        frames = sync.push(tr.audio) + sync.flush()
        hop = round(tr.rate / tr.fps)
        n = min(len(frames), len(tracked), len(tr.audio) // hop)
        opening = np.array([f.scalars["open"] for f in frames[:n]])
        level = np.log(np.sqrt(np.mean(
            tr.audio[:n * hop].reshape(n, hop).astype(np.float64) ** 2, axis=1)) + 1e-5)
        ours.append(float(np.corrcoef(opening, tracked[:n])[0, 1]))
        rms.append(float(np.corrcoef(level, tracked[:n])[0, 1]))
    return ours, rms
