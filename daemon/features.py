"""Speech features for the lip model, computed causally: 40 ms frames → 18 numbers each.

The paper's α is "18 dimensions of MFCC plus delta coefficients"; here that is 9 static
coefficients and their 9 deltas (`FeatureConfig`):

* audio is high-passed at 60 Hz (removes DC offset and rumble) and resampled to 16 kHz (the
  high-pass runs in the anti-alias filter's cascade, at the input rate), then pre-emphasised
  (0.97), all with state kept across chunks;
* each 40 ms frame holds four 25 ms Hamming windows with a 10 ms hop, the last ending at the
  frame's end (so a frame looks 15 ms into the previous one and never into the next);
* per window, python_speech_features' mel filterbank (26 bands, 100–4000 Hz) gives log band
  energies; the DCT keeps c1…c8 (liftered) and c0 is replaced by the log of the summed band
  energy; the four windows are averaged. The band stops at 4 kHz so that telephone-rate (8 kHz)
  input and full-band input land on the same features: lip shape lives in the formants below it;
* deltas are causal: the least-squares slope over the current and two previous frames,
  (s_t − s_{t−2}) / 2;
* normalisation is causal too (`RunningNorm`): a decaying mean and variance per dimension,
  updated only on frames with voice, starting from the training corpus' statistics, so level and
  microphone colour are adapted away while silence never drags the statistics down.

Voice activity (`voice`, 0…1) compares each frame's in-band level (c0) with a noise floor, its
minimum over the last two seconds, and the broadband level with an absolute floor of −55 dBFS.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np
from python_speech_features import base as psf
from scipy import signal
from scipy.fftpack import dct
from scipy.ndimage import minimum_filter1d

from pictoon.protocol.errors import PictoonError

from .audio import Resampler, to_mono_float

_FLOOR = 1e-10  # band-energy floor (about −100 dBFS), so digital silence stays finite
_DITHER = 1e-9 * np.array([1.0, 1.0, -1.0, -1.0])
# A long input (a file) is filtered and resampled _PIECE samples at a time and its features made
# _GROUP frames at a time: the same numbers as in one go (nothing here depends on chunking), but
# working sets of a few hundred kB that stay in cache instead of arrays of tens of MB
_PIECE = 1 << 15
_GROUP = 128


@dataclass(frozen=True)
class FeatureConfig:
    """Everything that fixes the feature vector; a model file records it."""

    rate: int = 16000
    frame: float = 0.04
    winlen: float = 0.025
    winstep: float = 0.01
    numcep: int = 9
    nfilt: int = 26
    nfft: int = 512
    lowfreq: float = 100.0
    highfreq: float = 4000.0
    preemph: float = 0.97
    ceplifter: int = 22
    highpass: float = 60.0
    norm_halflife: float = 3.0  # seconds of voiced speech
    floor_window: float = 2.0  # seconds over which the noise floor is the minimum level
    voice_snr: float = 6.0  # dB above the noise floor for voice = 0.5
    voice_abs: float = -55.0  # dBFS below which nothing is voice
    voice_slope: float = 2.0  # dB per logistic unit

    @property
    def dim(self) -> int:
        """Features per frame: the cepstra and as many deltas."""
        return 2 * self.numcep

    @property
    def frame_len(self) -> int:
        """Samples in one 40 ms frame at the feature rate."""
        return round(self.frame * self.rate)

    def to_dict(self) -> dict:
        """The configuration as plain JSON values, as a model file stores it."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "FeatureConfig":
        """The configuration a model file stored; unknown keys are refused (a newer file)."""
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise PictoonError(f"feature config: unknown keys {sorted(unknown)}")
        cfg = cls(**d)
        win, hop, frame = (round(x * cfg.rate) for x in (cfg.winlen, cfg.winstep, cfg.frame))
        if frame % hop or win < hop or win > cfg.nfft or cfg.numcep > cfg.nfilt:
            raise PictoonError("feature config: inconsistent frame, window, hop or sizes")
        return cfg


@dataclass
class FeatureBatch:
    """Raw (un-normalised) features of consecutive frames, with their level and voice."""

    raw: np.ndarray  # (N, dim)
    level: np.ndarray  # (N,) dBFS
    voice: np.ndarray  # (N,) 0…1
    samples: np.ndarray | None = None  # (N, frame_len) the frames at 16 kHz, high-passed

    def __len__(self) -> int:
        return len(self.raw)

    @classmethod
    def join(cls, batches: list["FeatureBatch"]) -> "FeatureBatch":
        """Consecutive batches as one."""
        samples = [b.samples for b in batches if b.samples is not None]
        return cls(np.concatenate([b.raw for b in batches]),
                   np.concatenate([b.level for b in batches]),
                   np.concatenate([b.voice for b in batches]),
                   np.concatenate(samples) if samples else None)


class FeatureStream:
    """Samples at any rate in, whole frames' features out; holds the partial frame.

    Everything fixed is precomputed (`FeatureMaps`), so a frame costs a handful of array
    operations: one FFT of its four windows, the filterbank and the band sum in one product,
    one log, and one product that makes the averaged cepstra and the deltas together.
    """

    def __init__(self, config: FeatureConfig, rate: int, samples: bool = False):
        """`samples`: also hand out each frame's 16 kHz samples (`FeatureBatch.samples`, for the
        prosody); off, a batch holds no audio, so features kept for training stay small."""
        self.cfg = config
        self.keep_samples = samples
        self.maps = FeatureMaps.of(config)
        # the 60 Hz high-pass runs in the resampler's anti-alias cascade, at the higher rate
        self.resampler = Resampler(rate, config.rate, highpass=config.highpass)
        self.win = round(config.winlen * config.rate)
        self.hop = round(config.winstep * config.rate)
        self.per_frame = config.frame_len // self.hop
        self.padded = np.zeros((self.per_frame, config.nfft))  # frames' windows, FFT-sized
        # high-passed tail of the last frame: the pre-emphasised history the first window needs
        self.tail = np.zeros(self.win - self.hop + 1)
        self.pending = np.zeros(0)
        self.samples_in = 0
        self.prev_logs: np.ndarray | None = None  # the two previous frames' log band energies
        self.levels = np.zeros(0)  # recent frame levels, for the noise floor
        self.dither = np.tile(_DITHER, _PIECE // 4 + 1)  # a piece's worth, at any phase

    def push(self, samples: np.ndarray) -> FeatureBatch:
        """Features of every frame `samples` (N,) complete, at the stream's input rate, any
        dtype or channel layout `to_mono_float` takes; a partial frame waits for the next push."""
        x = np.asarray(samples)
        if x.dtype != np.float32 or x.ndim != 1 or not math.isfinite(np.add.reduce(x)):
            x = to_mono_float(x)  # (finite mono float32, the daemon's blocks, is that already)
        if x.size > _PIECE:  # a file: in pieces whose arrays stay in cache; the same numbers
            x = np.concatenate([self._audio(x[i:i + _PIECE]) for i in range(0, x.size, _PIECE)])
        else:
            x = self._audio(x)
        if self.pending.size:
            x = np.concatenate((self.pending, x))
        n, size = x.size // self.cfg.frame_len, self.cfg.frame_len
        self.pending = x[n * size:]
        if n <= _GROUP:
            return self._frames(x[:n * size])
        return FeatureBatch.join([self._frames(x[i * size:min(i + _GROUP, n) * size])
                                  for i in range(0, n, _GROUP)])

    def _audio(self, x: np.ndarray) -> np.ndarray:
        """One piece of finite mono float32 input → 16 kHz, high-passed float64 samples."""
        # A −180 dBFS pattern keeps the filters' states out of subnormal numbers after
        # digital silence (which would make them ~50× slower); far below every feature floor.
        phase = self.samples_in % 4
        # clipped in float32 (clip's own SIMD loop: twice as fast here as maximum/minimum into
        # float64), then float32 + float64 → a new float64 array
        y = np.add(x.clip(-1.0, 1.0), self.dither[phase:phase + x.size])
        self.samples_in += x.size
        return self.resampler.push(y, overwrite=True)

    def flush(self) -> FeatureBatch:
        """Complete the partial last frame with silence."""
        if self.pending.size == 0:
            return self._frames(np.zeros(0))
        x = np.concatenate((self.pending, np.zeros(self.cfg.frame_len - self.pending.size)))
        self.pending = np.zeros(0)
        return self._frames(x)

    def _frames(self, x: np.ndarray) -> FeatureBatch:
        cfg, maps, n = self.cfg, self.maps, x.size // self.cfg.frame_len
        if n == 0:
            return FeatureBatch(np.zeros((0, cfg.dim)), np.zeros(0), np.zeros(0),
                                np.zeros((0, cfg.frame_len)) if self.keep_samples else None)
        frames = x.reshape(n, -1)
        if n == 1:  # the stream's usual step: one dot product, the rest in floats
            level = np.array([10 * math.log10(max(float(np.dot(x, x)) / cfg.frame_len, 1e-10))])
        else:
            power = np.einsum("ij,ij->i", frames, frames) / cfg.frame_len
            level = 10 * np.log10(np.maximum(power, 1e-10))
        ext = np.concatenate((self.tail, x))
        self.tail = ext[ext.size - self.tail.size:]
        emph = ext[1:] - cfg.preemph * ext[:-1]
        rows = n * self.per_frame  # windowed straight into zero-padded FFT rows (no copies),
        if rows > len(self.padded):  # kept between calls: their padding stays zero
            self.padded = np.zeros((rows, cfg.nfft))
        padded = self.padded[:rows]
        np.multiply(np.ndarray((rows, self.win), np.float64, emph, strides=(8 * self.hop, 8)),
                    maps.window, out=padded[:, :self.win])
        spec = np.fft.rfft(padded).view(np.float64)[:, maps.bins]
        bands = np.square(spec, out=spec) @ maps.power_bank  # (matmul: BLAS; einsum is not)
        logs = np.empty((n + 2, maps.log_width))  # the two previous frames, then these
        width = cfg.nfilt + 1
        np.matmul(np.maximum(bands, _FLOOR, out=bands), maps.with_sum,
                  out=logs[2:].reshape(-1, width))
        np.log(logs[2:], out=logs[2:])
        logs[:2] = logs[2] if self.prev_logs is None else self.prev_logs
        self.prev_logs = logs[-2:]
        history = np.ndarray((n, 3 * maps.log_width), np.float64, logs,
                             strides=(8 * maps.log_width, 8))  # frames t−2, t−1, t side by side
        raw = history @ maps.cepstra
        voice = self._voice(level, raw[:, 0] * (10 / np.log(10)))
        return FeatureBatch(raw, level, voice, frames if self.keep_samples else None)

    def _voice(self, level: np.ndarray, band_db: np.ndarray) -> np.ndarray:
        """Voice from the in-band level (c0 in dB) over its recent minimum, and the broadband
        level over an absolute floor."""
        cfg = self.cfg
        keep = max(round(cfg.floor_window / cfg.frame) - 1, 0)
        ext = np.concatenate((self.levels, band_db))
        before = self.levels.size
        self.levels = ext[ext.size - min(keep, ext.size):]
        s = cfg.voice_slope
        if band_db.size == 1:  # the stream's usual step: one minimum, the rest in floats
            floor = float(np.minimum.reduce(ext))
            band, lvl = float(band_db[0]), float(level[0])
            return np.array([0.25 * (1.0 + math.tanh(0.5 * (band - floor - cfg.voice_snr) / s))
                             * (1.0 + math.tanh(0.5 * (lvl - cfg.voice_abs) / s))])
        pad = np.concatenate((np.full(keep, np.inf), ext))
        floor = minimum_filter1d(pad, keep + 1, origin=keep // 2, mode="nearest")[keep + before:]
        return (_sigmoid((band_db - floor - cfg.voice_snr) / s)
                * _sigmoid((level - cfg.voice_abs) / s))


@dataclass(frozen=True)
class FeatureMaps:
    """The fixed linear maps of the features, built from python_speech_features' own pieces
    (`get_filterbanks`, `lifter`) and SciPy's DCT, so the fast path computes the same numbers
    as calling them (tests/test_lip_features.py holds the two equal):

    * `power_bank`: squared real and imaginary parts of the FFT bins the filterbank touches →
      band energies (the filterbank with its 1/nfft power scaling, each bin's row twice);
    * `with_sum`: floored band energies → the bands and their sum (which becomes c0);
    * `cepstra`: the log bands of frames t−2, t−1 and t (each four windows of bands + log sum)
      → 9 statics (DCT-II, orthonormal, liftered; c0 = log band sum; averaged over the four
      windows) and their 9 deltas (s_t − s_{t−2}) / 2, in one product.
    """

    window: np.ndarray
    bins: slice
    power_bank: np.ndarray
    with_sum: np.ndarray
    cepstra: np.ndarray

    @property
    def log_width(self) -> int:
        """Columns of one frame's log bands (four windows of bands and their sums)."""
        return self.cepstra.shape[0] // 3

    @classmethod
    def of(cls, cfg: FeatureConfig) -> "FeatureMaps":
        """The fixed matrices of configuration `cfg`, made once per stream."""
        win, hop = round(cfg.winlen * cfg.rate), round(cfg.winstep * cfg.rate)
        per_frame = cfg.frame_len // hop
        fbank = psf.get_filterbanks(cfg.nfilt, cfg.nfft, cfg.rate, cfg.lowfreq, cfg.highfreq)
        used = np.flatnonzero(fbank.any(axis=0))
        lo, hi = int(used[0]), int(used[-1]) + 1
        power_bank = np.repeat(fbank[:, lo:hi].T / cfg.nfft, 2, axis=0)
        with_sum = np.hstack((np.eye(cfg.nfilt), np.ones((cfg.nfilt, 1))))
        one = np.zeros((cfg.nfilt + 1, cfg.numcep))
        lift = psf.lifter(np.ones((1, cfg.numcep)), cfg.ceplifter)[0]
        one[:-1] = dct(np.eye(cfg.nfilt), type=2, axis=1, norm="ortho")[:, :cfg.numcep] * lift
        one[:, 0] = 0.0
        one[-1, 0] = 1.0  # c0 ← log of the band sum
        static = np.tile(one, (per_frame, 1)) / per_frame
        zero = np.zeros_like(static)
        cepstra = np.block([[zero, -0.5 * static], [zero, zero], [static, 0.5 * static]])
        return cls(np.hamming(win), slice(2 * lo, 2 * hi), power_bank, with_sum, cepstra)


def _sigmoid(z: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * z))


class RunningNorm:
    """Causal per-dimension normalisation: each frame is scaled by the decaying mean and variance
    of the voiced frames before it, starting from (mean, var) of the training corpus."""

    def __init__(self, mean: np.ndarray, var: np.ndarray, alpha: float):
        self.mean = np.asarray(mean, dtype=np.float64).copy()
        self.sq = self.mean ** 2 + np.asarray(var, dtype=np.float64)
        self.alpha = float(alpha)
        self.var_floor = 1e-3 * np.asarray(var, dtype=np.float64)

    @classmethod
    def for_config(cls, cfg: FeatureConfig, mean: np.ndarray, var: np.ndarray) -> "RunningNorm":
        """A normaliser starting from a model's training `mean` and `var` (dim,), adapting with
        the half-life of `cfg`."""
        return cls(mean, var, 1.0 - 0.5 ** (cfg.frame / cfg.norm_halflife))

    def push(self, raw: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Normalise frames (N, dim); `active` (N,) marks the voiced ones that update the stats."""
        active = np.asarray(active, dtype=bool)
        if len(raw) == 1:  # the stream's usual step: lfilter's recursion, written out
            out = (raw - self.mean) / np.sqrt(np.maximum(self.sq - self.mean ** 2,
                                                         self.var_floor))
            if active[0]:
                a, x = self.alpha, raw[0]
                self.mean = a * x + (1.0 - a) * self.mean
                self.sq = a * x ** 2 + (1.0 - a) * self.sq
            return out
        means, squares = self.mean[None], self.sq[None]
        if active.any():
            a, xa = self.alpha, raw[active]
            m = signal.lfilter([a], [1.0, a - 1.0], xa, axis=0, zi=[(1 - a) * self.mean])[0]
            q = signal.lfilter([a], [1.0, a - 1.0], xa ** 2, axis=0, zi=[(1 - a) * self.sq])[0]
            means, squares = np.vstack((means, m)), np.vstack((squares, q))
            self.mean, self.sq = m[-1], q[-1]
        before = np.cumsum(active) - active  # voiced frames strictly before each frame
        m, q = means[before], squares[before]
        return (raw - m) / np.sqrt(np.maximum(q - m ** 2, self.var_floor))
