"""Audio in: read any file to mono float32, and resample a stream chunk by chunk.

WAV files are read directly (any width, rate and channel count), FLAC and Ogg through libsndfile
(`soundfile`: a thousand training clips in seconds, not a process each); everything else goes
through ffmpeg. The resampler keeps its filter state between chunks, so a stream cut into 40 ms blocks
gives exactly the samples the whole file gives, which keeps `pictoon lipsync` and the daemon equal.
"""

from __future__ import annotations

import json
import math
import shutil
import struct
import subprocess
import warnings
from pathlib import Path

import numpy as np
from scipy import signal
from scipy.io import wavfile

from pictoon.protocol.errors import PictoonError


def to_mono_float(samples: np.ndarray) -> np.ndarray:
    """Any PCM array (int or float, 1-D or frames × channels) → mono float32, NaN/Inf → 0."""
    a = np.asarray(samples)
    if a.dtype.kind == "u":
        bits = 8 * a.dtype.itemsize
        a = (a.astype(np.float64) - 2 ** (bits - 1)) / 2 ** (bits - 1)
    elif a.dtype.kind == "i":
        a = a.astype(np.float64) / 2 ** (8 * a.dtype.itemsize - 1)
    elif a.dtype.kind not in "f":
        raise PictoonError(f"audio samples of type {a.dtype} are not numbers")
    if a.ndim == 2:
        a = a.mean(axis=1)
    elif a.ndim != 1:
        raise PictoonError(f"audio must be 1-D or frames × channels, not shape {a.shape}")
    return np.nan_to_num(a.astype(np.float32), nan=0.0, posinf=0.0, neginf=0.0)


def read_audio(path: str | Path) -> tuple[np.ndarray, int]:
    """The file's audio as (mono float32 samples, sample rate); PictoonError if it has none."""
    path = Path(path)
    if not path.is_file():
        raise PictoonError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise PictoonError(f"{path}: empty file")
    with open(path, "rb") as f:
        head = f.read(12)
    if head[:4] == b"RIFF" and head[8:12] == b"WAVE":
        _check_wav(path)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", wavfile.WavFileWarning)
                rate, data = wavfile.read(path)
            samples = to_mono_float(data)
        except (ValueError, EOFError, OSError, struct.error) as exc:
            samples, rate = _read_ffmpeg(path, str(exc))  # e.g. µ-law or ADPCM WAV
    elif head[:4] in (b"fLaC", b"OggS"):
        samples, rate = _read_sndfile(path)
    else:
        samples, rate = _read_ffmpeg(path)
    if samples.size == 0:
        raise PictoonError(f"{path}: the audio stream has no samples")
    return samples, int(rate)


def _check_wav(path: Path) -> None:
    """Refuse a WAV whose chunks are cut short (a truncated download or an unfinished
    recording), rather than playing whatever part of it is there."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        f.seek(12)
        while True:
            head = f.read(8)
            if len(head) < 8:
                raise PictoonError(f"{path}: truncated WAV file (no audio data chunk)")
            name, length = struct.unpack("<4sI", head)
            if name == b"data":
                if length not in (0, 0xFFFFFFFF) and f.tell() + length > size:
                    raise PictoonError(f"{path}: truncated WAV file ({size - f.tell()} of "
                                       f"{length} bytes of audio data)")
                return
            f.seek(length + (length & 1), 1)


def _read_sndfile(path: Path) -> tuple[np.ndarray, int]:
    import soundfile

    try:
        data, rate = soundfile.read(path, dtype="float32", always_2d=False)
    except (soundfile.LibsndfileError, RuntimeError, ValueError) as exc:
        raise PictoonError(f"{path}: cannot decode audio ({exc})") from None
    return to_mono_float(data), rate


def _read_ffmpeg(path: Path, why: str = "") -> tuple[np.ndarray, int]:
    if not shutil.which("ffmpeg") or not shutil.which("ffprobe"):
        raise PictoonError(f"{path}: not a WAV file ({why or 'other format'}) and ffmpeg is not "
                           "installed to read it")
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-select_streams", "a:0", "-show_entries",
         "stream=sample_rate", "-of", "json", str(path)], capture_output=True, text=True)
    try:
        rate = int(json.loads(probe.stdout)["streams"][0]["sample_rate"])
    except (ValueError, KeyError, IndexError, TypeError):
        last = (probe.stderr.strip().splitlines() or [why or "no audio stream"])[-1]
        raise PictoonError(f"{path}: not readable audio ({last.replace(f'{path}: ', '')})"
                           ) from None
    run = subprocess.run(["ffmpeg", "-v", "error", "-nostdin", "-i", str(path), "-map", "0:a:0",
                          "-ac", "1", "-f", "f32le", "-"], capture_output=True)
    if run.returncode != 0:
        last = (run.stderr.decode(errors="replace").strip().splitlines() or ["ffmpeg failed"])[-1]
        raise PictoonError(f"{path}: cannot decode audio ({last})")
    return to_mono_float(np.frombuffer(run.stdout, dtype="<f4")), rate


try:  # the C kernel of `signal.sosfilt`: its wrapper's checks cost more than filtering 40 ms
    from scipy.signal._sosfilt import _sosfilt
except ImportError:  # pragma: no cover - another SciPy layout: the public function, same numbers
    _sosfilt = None


class SosFilter:
    """A stateful cascade of biquads (what `signal.sosfilt` with `zi` computes), started in the
    steady state of its first input sample, so a stream cut anywhere gives the same output."""

    def __init__(self, sos: np.ndarray):
        self.sos = np.ascontiguousarray(sos, dtype=np.float64)
        self.zi: np.ndarray | None = None  # (1, sections, 2), the kernel's layout

    def __call__(self, x: np.ndarray, overwrite: bool = False) -> np.ndarray:
        """Filter the next non-empty chunk (float64); `overwrite` lets a contiguous float64
        chunk that the caller no longer needs be filtered in place, saving a copy."""
        if self.zi is None:
            self.zi = (signal.sosfilt_zi(self.sos) * x[0])[None]
        if _sosfilt is None:  # pragma: no cover
            y, zi = signal.sosfilt(self.sos, x, zi=self.zi[0])
            self.zi = zi[None]
            return y
        inplace = overwrite and x.dtype == np.float64 and x.flags.c_contiguous
        y = x[None] if inplace else np.array(x, dtype=np.float64, ndmin=2)  # filtered in place
        _sosfilt(self.sos, y, self.zi)
        return y[0]


class Resampler:
    """Streaming resampler to `rate_out`: an anti-alias low-pass that keeps its state, then
    linear interpolation at the output instants. Chunking never changes the output.

    The low-pass (8th-order Butterworth at 45% of the lower rate) runs at the higher rate:
    before interpolating when going down, after when going up. `highpass` (Hz) adds a
    2nd-order Butterworth high-pass to that same cascade (the features' rumble filter), so the
    audio goes through one filter call, not two: SciPy's kernel costs about the same per sample
    for one section as for five (measured: 41 vs 53 ms for 120 s at 48 kHz; one section at
    16 kHz afterwards cost 14 ms and a copy), and the step makes one call less. Without
    resampling, the high-pass alone runs. The interpolation's indices and fractions depend
    only on the phase and the chunk size, which repeat in a stream of equal blocks, so they are
    computed once per (phase, size).
    """

    def __init__(self, rate_in: int, rate_out: int, highpass: float | None = None):
        if rate_in <= 0 or rate_out <= 0:
            raise PictoonError(f"sample rates must be positive, got {rate_in} → {rate_out}")
        self.rate_in, self.rate_out = int(rate_in), int(rate_out)
        g = math.gcd(self.rate_in, self.rate_out)
        self.up, self.down = self.rate_out // g, self.rate_in // g  # out step = down/up inputs
        self.same = self.rate_in == self.rate_out
        high = max(self.rate_in, self.rate_out)
        sections = [] if self.same else [signal.butter(
            8, 0.45 * min(self.rate_in, self.rate_out), fs=high, output="sos")]
        if highpass is not None:
            sections.append(signal.butter(2, highpass, "highpass", fs=high, output="sos"))
        self.lowpass = SosFilter(np.vstack(sections)) if sections else None
        self.filter_first = self.rate_in > self.rate_out
        self.prev = np.zeros(1)  # last input sample of the previous chunk
        self.pos = self.up  # next output instant in 1/up input samples; 0 = the sample before
        self._plans: dict[tuple[int, int], tuple] = {}

    def _plan(self, size: int) -> tuple:
        """(next phase, output count, left indices, right indices, fractions) for a chunk."""
        key = (self.pos, size)
        plan = self._plans.get(key)
        if plan is None:
            last = size * self.up  # ext holds the previous sample and the chunk: size + 1
            count = (last - self.pos) // self.down + 1 if last >= self.pos else 0
            plan = (int(self.pos + count * self.down - size * self.up), count)
            if self.up > 1:
                i, frac = np.divmod(self.pos + np.arange(count) * self.down, self.up)
                plan += (i, np.minimum(i + 1, size), frac / self.up)
            if size <= 1 << 16:  # stream blocks repeat; a whole file's chunk does not
                if len(self._plans) >= 64:  # irregular block sizes: keep the cache small
                    self._plans.clear()
                self._plans[key] = plan
        return plan

    def push(self, x: np.ndarray, overwrite: bool = False) -> np.ndarray:
        """The next resampled samples (float64) for the next input chunk (`overwrite`: the
        chunk may be filtered in place)."""
        x = np.asarray(x, dtype=np.float64)
        if x.size == 0:
            return x
        lowpass = self.lowpass
        if lowpass is None:  # the same rate and no high-pass: nothing to do
            return x
        if self.same:
            return lowpass(x, overwrite)
        if self.filter_first:
            x = lowpass(x, overwrite)
        # Output instant k sits at input position (pos + k*down)/up, counted from the sample
        # before this chunk (index 0 = self.prev), so interpolation never needs future input.
        pos, count, *interpolation = self._plan(x.size)
        if self.up == 1:  # integer decimation: every down-th sample (pos is 1…down here)
            y = x[self.pos - 1::self.down][:count]
        else:
            ext = np.concatenate((self.prev, x))
            i, i1, frac = interpolation
            left = ext[i]
            y = left + (ext[i1] - left) * frac
            self.prev = ext[-1:]
        self.pos = pos
        if not self.filter_first:
            y = lowpass(y, overwrite=True)  # y is this call's own
        return y
