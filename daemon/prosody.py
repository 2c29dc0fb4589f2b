"""Prosody per 40 ms frame, causally: pitch, voicing and accent for a face that follows the voice.

The lip model says how the mouth moves; brows, nods and blinks follow the *melody* and *stress*
of speech instead, so the daemon publishes three more scalars in every lip frame:

* `pitch`: the frame's fundamental frequency in semitones against the speaker's running median
  (the median of the last `median_frames` voiced frames), 0 when the frame is not voiced;
* `voiced`: 0…1, how periodic the frame is (YIN's aperiodicity) times the features' voice
  activity, so steady hum or noise never counts as voice;
* `accent`: 0…1, how far the frame stands out of the recent speech — its pitch above the
  median or its level above the running voiced level, whichever is larger — times `voiced`.

Pitch is YIN (de Cheveigné & Kawahara 2002) on the frame and `history` samples before it (the
frame never looks into the next one), pairs of samples averaged to 8 kHz: the autocorrelation
at every lag of the range, computed directly (`np.correlate`, about 65,000 products: a quarter
less time than an rfft/irfft pair took here), both energies from one cumulative sum, then the
cumulative-mean-normalised difference, the first dip below `threshold` walked down to its
minimum, and a parabola through it. The energies, the normalisation and (for more than one
frame) the pick work on all the frames of a batch at once; the correlation, the running median
and the accent's running level are a loop over frames (one C call and a few scalar operations
each).
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from pictoon.protocol.wire import PROSODY_SCALARS as SCALARS  # noqa: F401  (re-exported: the names this adds, in order)


@dataclass(frozen=True)
class ProsodyConfig:
    """The tracker's fixed settings (none of them is learned)."""

    rate: int = 16000  # of the frames that come in (the lip features' rate)
    frame: int = 640  # samples per frame (40 ms at 16 kHz)
    history: int = 320  # samples before the frame the analysis also sees (20 ms)
    decimate: int = 2  # YIN runs at rate / decimate (runs of samples summed): voice
    # periodicity lives below 4 kHz, and half the samples halve the work
    fmin: float = 60.0  # Hz: the lowest pitch found (a deep male voice)
    fmax: float = 500.0  # Hz: the highest (a child)
    threshold: float = 0.2  # YIN's absolute threshold on the normalised difference
    periodic: tuple[float, float] = (0.55, 0.25)  # aperiodicity → voiced 0 … 1, linearly
    min_voice: float = 0.05  # voice activity below which a frame is not analysed (voiced = 0)
    median_frames: int = 250  # voiced frames in the running median (10 s of speech)
    level_halflife: float = 2.0  # seconds of voiced speech of the accent's running level
    accent_pitch: tuple[float, float] = (1.0, 5.0)  # semitones over the median → accent 0 … 1
    accent_level: tuple[float, float] = (3.0, 9.0)  # dB over the running level → accent 0 … 1

    @property
    def yin_rate(self) -> float:
        """The rate YIN runs at: the feature rate decimated (8 kHz by default)."""
        return self.rate / self.decimate

    @property
    def window(self) -> int:
        """Samples of one analysis window at the YIN rate (the frame and its history)."""
        return (self.frame + self.history) // self.decimate

    @property
    def lags(self) -> tuple[int, int]:
        """The lag range searched, YIN-rate samples: the period of fmax to that of fmin."""
        return int(self.yin_rate // self.fmax), int(math.ceil(self.yin_rate / self.fmin))


@dataclass(frozen=True)
class Pitch:
    """Frame pitch before the speaker's reference: f0 in Hz (0 where none was found) and
    YIN's aperiodicity at it (0 = perfectly periodic, 1 = noise)."""

    f0: np.ndarray
    aperiodicity: np.ndarray


class PitchTracker:
    """YIN on whole frames with their history; feed it consecutive frames (N, frame)."""

    def __init__(self, config: ProsodyConfig = ProsodyConfig()):
        self.cfg = config
        lo, hi = config.lags
        w = config.window
        if not (2 <= lo < hi < w // 2) or config.frame % config.decimate or (
                config.history % config.decimate):
            raise ValueError("prosody config: lag range or decimation does not fit the window")
        self.lo, self.hi = lo, hi
        self.padded = np.zeros(w + hi + 1)  # a window and zeros after: lags 0 … hi + 1
        lags = np.arange(1, hi + 2, dtype=np.float64)  # τ = 1 … hi + 1
        self.per_term = 1.0 / (w - lags)  # each lag's sum holds w − τ products
        self.lags = lags
        self.floor = 1e-12 * w  # energy of a window that is silence
        self.tail = np.zeros(config.history // config.decimate)

    def windows(self, frames: np.ndarray) -> np.ndarray:
        """Each frame with its history at the YIN rate (N, window): a view, oldest first."""
        cfg, k = self.cfg, self.cfg.decimate
        new = ((frames[:, 0::2] + frames[:, 1::2]).ravel() if k == 2 else  # the usual: fast
               frames.reshape(len(frames), -1, k).sum(axis=2).ravel())
        flat = np.concatenate((self.tail, new))
        self.tail = flat[flat.size - self.tail.size:]
        return np.ndarray((len(frames), cfg.window), np.float64, flat,
                          strides=(8 * (cfg.frame // k), 8))

    def normalised_difference(self, x: np.ndarray) -> np.ndarray:
        """YIN's d'(τ) for τ = 1 … hi + 1 of each window (N, hi + 1)."""
        h, w = self.hi + 1, self.cfg.window
        r = np.empty((len(x), h + 1))  # r(τ), τ = 0 … hi + 1
        for i, row in enumerate(x):  # direct, in C: faster here than an rfft/irfft pair
            self.padded[:w] = row
            r[i] = np.correlate(self.padded, row, "valid")
        q = x * x
        both = np.add.accumulate(q + q[:, ::-1], axis=1)  # (np.cumsum: a Python call more)
        # d(τ) = Σ_{j<w−τ} (x_j − x_{j+τ})² = Σ_{j<w−τ} x_j² + Σ_{j≥τ} x_j² − 2 r(τ): the two
        # energies are one cumulative sum of x² + its mirror, read backwards; per product
        d = (both[:, w - 2:w - h - 2:-1] - 2.0 * r[:, 1:h + 1] + self.floor) * self.per_term
        return d * (self.lags / np.add.accumulate(d, axis=1))

    def push(self, frames: np.ndarray) -> Pitch:
        """Pitch of each frame of 16 kHz samples (N, frame) or (N * frame,), its windows
        continuing the previous push's."""
        frames = np.asarray(frames, dtype=np.float64).reshape(-1, self.cfg.frame)
        x = self.windows(frames)
        if not len(x):
            return Pitch(np.zeros(0), np.ones(0))
        return Pitch(*self.picks(self.normalised_difference(x)))

    def picks(self, dn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """`pick` for every row of d' (N, hi + 1) at once, the same numbers: (f0, aperiodicity).
        A batch (a file) costs a few array operations instead of a Python loop per frame; one
        frame (the stream's step) goes through `pick`, which makes fewer calls."""
        if len(dn) == 1:
            f0, ap = self.pick(dn[0])
            return np.array([f0]), np.array([ap])
        lo, hi, thr = self.lo - 1, self.hi - 1, self.cfg.threshold
        seg = dn[:, lo:hi + 1]
        below = seg < thr
        first = below.argmax(axis=1)  # the first dip below the threshold …
        downhill = np.arange(seg.shape[1] - 1) >= first[:, None]
        stop = downhill & (seg[:, 1:] >= seg[:, :-1])  # … walked down until the next rises
        walked = np.where(stop.any(axis=1), stop.argmax(axis=1), seg.shape[1] - 1)
        t = lo + np.where(below.any(axis=1), walked, seg.argmin(axis=1))
        rows = np.arange(len(dn))
        a, b, c = dn[rows, t - 1], dn[rows, t], dn[rows, t + 1]
        den = a - 2.0 * b + c
        curved = den > 1e-12
        shift = np.zeros(len(dn))
        shift[curved] = np.clip(0.5 * (a - c)[curved] / den[curved], -0.5, 0.5)
        return (self.cfg.yin_rate / (t + 1 + shift),
                np.clip(b - 0.25 * (a - c) * shift, 0.0, 1.0))

    def pick(self, dn: np.ndarray) -> tuple[float, float]:
        """(f0, aperiodicity) from one frame's d': YIN's first dip below the threshold in the
        lag range walked down to its bottom (else the range's lowest point), refined by a
        parabola."""
        lo, hi, thr = self.lo - 1, self.hi - 1, self.cfg.threshold  # d'[i] is τ = i + 1
        v = dn.tolist()  # in floats: one call, then a Python loop that a cold cache barely slows
        t = next((i for i in range(lo, hi + 1) if v[i] < thr), None)
        if t is not None:
            while t < hi and v[t + 1] < v[t]:
                t += 1
        else:
            span = v[lo:hi + 1]
            t = lo + span.index(min(span))
        a, b, c = v[t - 1], v[t], v[t + 1]
        den = a - 2.0 * b + c
        shift = min(max(0.5 * (a - c) / den, -0.5), 0.5) if den > 1e-12 else 0.0
        return (self.cfg.yin_rate / (t + 1 + shift),
                min(max(b - 0.25 * (a - c) * shift, 0.0), 1.0))


class Prosody:
    """Frames (16 kHz, as the lip features see them) and their voice activity and level in;
    `pitch`, `voiced`, `accent` per frame out (N, 3), in `SCALARS` order."""

    def __init__(self, config: ProsodyConfig = ProsodyConfig()):
        self.cfg = config
        self.tracker = PitchTracker(config)
        self.recent: deque[float] = deque()  # voiced frames' semitones (re 1 Hz), in order
        self.ranked: list[float] = []  # the same, sorted
        self.level: float | None = None  # running level of voiced frames, dB
        self.alpha = 1.0 - 0.5 ** (config.frame / config.rate / config.level_halflife)
        self.f0 = np.zeros(0)  # Hz per frame of the last push, 0 where not voiced (to measure)

    def push(self, frames: np.ndarray, voice: np.ndarray, level: np.ndarray) -> np.ndarray:
        """The scalars (N, 3) — pitch in semitones against the running median, voiced, accent —
        of frames (N, frame) with their voice probability (N,) and level in dBFS (N,)."""
        cfg = self.cfg
        frames = np.asarray(frames, dtype=np.float64).reshape(-1, cfg.frame)
        x = self.tracker.windows(frames)
        n = len(frames)
        rows, f0s = [[0.0, 0.0, 0.0] for _ in range(n)], [0.0] * n
        active = [i for i, v in enumerate(np.asarray(voice).tolist()) if v >= cfg.min_voice]
        if active:  # the rest have voiced < min_voice: 0
            dn = self.tracker.normalised_difference(x if len(active) == n else x[active])
            voices, levels = np.asarray(voice).tolist(), np.asarray(level).tolist()
            picked = zip(*(a.tolist() for a in self.tracker.picks(dn)))
            for i, (f0, ap) in zip(active, picked):
                f0s[i], rows[i] = self._frame(f0, ap, voices[i], levels[i])
        self.f0 = np.array(f0s)
        return np.array(rows).reshape(n, 3)

    def _frame(self, f0: float, ap: float, voice: float, level: float
               ) -> tuple[float, list[float]]:
        """One analysed frame, from its pitch pick (f0, aperiodicity): (f0 or 0, [pitch,
        voiced, accent]); voiced frames update the running median and level."""
        cfg = self.cfg
        (ap_lo, ap_hi), (p_lo, p_hi), (l_lo, l_hi) = cfg.periodic, cfg.accent_pitch, \
            cfg.accent_level
        voiced = min(max((ap_lo - ap) / (ap_lo - ap_hi), 0.0), 1.0) * voice
        if voiced < 0.5:  # the running references follow voiced frames only
            return 0.0, [0.0, voiced, 0.0]
        rel = self._relative(12.0 * math.log2(f0))
        self.level = level if self.level is None else self.level + self.alpha * (
            level - self.level)
        prominence = max((rel - p_lo) / (p_hi - p_lo), (level - self.level - l_lo) / (
            l_hi - l_lo))
        return f0, [rel, voiced, voiced * min(max(prominence, 0.0), 1.0)]

    def _relative(self, semis: float) -> float:
        """A voiced frame's semitones (re 1 Hz) against the running median, which it joins."""
        self.recent.append(semis)
        bisect.insort(self.ranked, semis)
        if len(self.recent) > self.cfg.median_frames:
            del self.ranked[bisect.bisect_left(self.ranked, self.recent.popleft())]
        k = len(self.ranked)
        median = self.ranked[k // 2] if k % 2 else 0.5 * (self.ranked[k // 2 - 1] +
                                                          self.ranked[k // 2])
        return semis - median
