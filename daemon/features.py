"""Speech features for the lip model, computed causally: 40 ms frames → 18 numbers each.

The paper's α is "18 dimensions of MFCC plus delta coefficients"; here that is 9 static
coefficients and their 9 deltas (`FeatureConfig`):

* audio is resampled to 16 kHz, high-passed at 60 Hz (removes DC offset and rumble) and
  pre-emphasised (0.97), all with state kept across chunks;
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

from dataclasses import asdict, dataclass, fields

import numpy as np
from python_speech_features import base as psf
from python_speech_features import sigproc
from scipy import signal
from scipy.fftpack import dct
from numpy.lib.stride_tricks import sliding_window_view
from scipy.ndimage import minimum_filter1d

from pictoon.protocol.errors import PictoonError

from .audio import Resampler, to_mono_float

_FLOOR = 1e-10  # band-energy floor (about −100 dBFS), so digital silence stays finite
_DITHER = 1e-9 * np.array([1.0, 1.0, -1.0, -1.0])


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
        return 2 * self.numcep

    @property
    def frame_len(self) -> int:
        return round(self.frame * self.rate)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "FeatureConfig":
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

    def __len__(self) -> int:
        return len(self.raw)


class FeatureStream:
    """Samples at any rate in, whole frames' features out; holds the partial frame."""

    def __init__(self, config: FeatureConfig, rate: int):
        self.cfg = config
        self.resampler = Resampler(rate, config.rate)
        self.sos = signal.butter(2, config.highpass, "highpass", fs=config.rate, output="sos")
        self.zi: np.ndarray | None = None
        self.last = 0.0  # previous high-passed sample, for pre-emphasis
        self.win = round(config.winlen * config.rate)
        self.hop = round(config.winstep * config.rate)
        self.per_frame = config.frame_len // self.hop
        self.history = np.zeros(self.win - self.hop)  # pre-emphasised tail of the last frame
        self.pending = np.zeros(0)
        self.samples_in = 0
        self.prev_static: np.ndarray | None = None  # the two previous frames' statics
        self.levels = np.zeros(0)  # recent frame levels, for the noise floor
        self.window = np.hamming(self.win)
        self.fbank = psf.get_filterbanks(config.nfilt, config.nfft, config.rate,
                                         config.lowfreq, config.highfreq)

    def push(self, samples: np.ndarray) -> FeatureBatch:
        x = np.clip(to_mono_float(samples), -1.0, 1.0).astype(np.float64)
        # A −180 dBFS pattern keeps the filters' states out of subnormal numbers after
        # digital silence (which would make them ~50× slower); far below every feature floor.
        phase = self.samples_in % 4
        x += np.tile(_DITHER, x.size // 4 + 2)[phase:phase + x.size]
        self.samples_in += x.size
        x = self.resampler.push(x)
        if x.size:
            if self.zi is None:
                self.zi = signal.sosfilt_zi(self.sos) * x[0]
            x, self.zi = signal.sosfilt(self.sos, x, zi=self.zi)
        x = np.concatenate((self.pending, x))
        n = x.size // self.cfg.frame_len
        self.pending = x[n * self.cfg.frame_len:]
        return self._frames(x[:n * self.cfg.frame_len])

    def flush(self) -> FeatureBatch:
        """Complete the partial last frame with silence."""
        if self.pending.size == 0:
            return self._frames(np.zeros(0))
        x = np.concatenate((self.pending, np.zeros(self.cfg.frame_len - self.pending.size)))
        self.pending = np.zeros(0)
        return self._frames(x)

    def _frames(self, x: np.ndarray) -> FeatureBatch:
        cfg, n = self.cfg, x.size // self.cfg.frame_len
        if n == 0:
            return FeatureBatch(np.zeros((0, cfg.dim)), np.zeros(0), np.zeros(0))
        level = 10 * np.log10(np.maximum((x.reshape(n, -1) ** 2).mean(axis=1), 1e-10))
        emph = np.empty_like(x)
        emph[0] = x[0] - cfg.preemph * self.last
        emph[1:] = x[1:] - cfg.preemph * x[:-1]
        self.last = float(x[-1])
        buf = np.concatenate((self.history, emph))
        self.history = buf[buf.size - self.history.size:]
        windows = sliding_window_view(buf, self.win)[::self.hop] * self.window
        bands = np.maximum(sigproc.powspec(windows, cfg.nfft) @ self.fbank.T, _FLOOR)
        cep = psf.lifter(dct(np.log(bands), type=2, axis=1, norm="ortho")[:, :cfg.numcep],
                         cfg.ceplifter)
        cep[:, 0] = np.log(bands.sum(axis=1))
        static = cep.reshape(n, self.per_frame, cfg.numcep).mean(axis=1)
        prev = self.prev_static if self.prev_static is not None else np.repeat(static[:1], 2, 0)
        ext = np.concatenate((prev, static))
        delta = (ext[2:] - ext[:-2]) / 2
        self.prev_static = ext[-2:]
        voice = self._voice(level, static[:, 0] * (10 / np.log(10)))
        return FeatureBatch(np.hstack((static, delta)), level, voice)

    def _voice(self, level: np.ndarray, band_db: np.ndarray) -> np.ndarray:
        """Voice from the in-band level (c0 in dB) over its recent minimum, and the broadband
        level over an absolute floor."""
        cfg = self.cfg
        keep = max(round(cfg.floor_window / cfg.frame) - 1, 0)
        ext = np.concatenate((self.levels, band_db))
        pad = np.concatenate((np.full(keep, np.inf), ext))
        floor = minimum_filter1d(pad, keep + 1, origin=keep // 2, mode="nearest")[keep:]
        floor = floor[self.levels.size:]
        self.levels = ext[ext.size - min(keep, ext.size):]
        s = cfg.voice_slope
        return (_sigmoid((band_db - floor - cfg.voice_snr) / s)
                * _sigmoid((level - cfg.voice_abs) / s))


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
        return cls(mean, var, 1.0 - 0.5 ** (cfg.frame / cfg.norm_halflife))

    def push(self, raw: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Normalise frames (N, dim); `active` (N,) marks the voiced ones that update the stats."""
        active = np.asarray(active, dtype=bool)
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
