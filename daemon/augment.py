"""Voices and microphones the training speech never had: random variations of a recording.

One speaker's 50 minutes must serve every user, so training hears each real clip several times,
each as another vocal tract, microphone, room and level (`vary`). The variations act on the
audio only; the mouth is the speaker's, timed to match (`Variation.tempo`).

* vocal tract: the samples are declared at another rate, which scales every formant (and the
  pitch) by the same factor — a shorter or longer tract — and plays the clip that much faster;
* microphone and line: telephone band, muffled, thin, spectral tilt, or a resonance of ±12 dB;
* room: exponentially decaying noise as the impulse response (reverberation 0.1–0.5 s);
* level −35…−8 dBFS and background noise (white, pink or brown) 10–45 dB below the speech;
* 60 % of the time, 1–3 s of noise alone (−50…−25 dBFS, or mains hum) after the speech: the
  mouth is shut there whatever a voice detector still says (its noise floor needs two seconds
  to rise from the quiet before), so the model learns that noise is not speech.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal


@dataclass
class Variation:
    """One augmented rendition of a recording: its samples, the rate to declare them at (a tempo
    change), and where the speech ends in them."""

    audio: np.ndarray  # float32 samples
    rate: int  # the rate to declare them at
    tempo: float  # how much faster than recorded they then play
    speech: int  # samples of the recording; noise alone after them


def noise(n: int, rng: np.random.Generator) -> np.ndarray:
    """`n` samples of unit-RMS white, pink or brown noise (the colour drawn from `rng`)."""
    white = rng.standard_normal(n)
    colour = rng.choice(["white", "pink", "brown"])
    if colour == "pink":
        white = signal.lfilter([0.049922, -0.095993, 0.050612, -0.004408],
                               [1, -2.494956, 2.017265, -0.522189], white)
    elif colour == "brown":
        white = signal.lfilter([1.0], [1.0, -0.98], white)
    return white / max(float(np.sqrt(np.mean(white ** 2))), 1e-12)


def channel(x: np.ndarray, rate: int, rng: np.random.Generator) -> np.ndarray:
    """Clean speech `x` (n,) at `rate` Hz through a microphone and room drawn from `rng` (level set
    by the caller)."""
    kind = rng.choice(["none", "telephone", "muffled", "thin", "tilt", "resonance"],
                      p=[.2, .15, .15, .15, .15, .2])
    if kind == "telephone":
        x = signal.sosfilt(signal.butter(4, [300, 3400], "bandpass", fs=rate, output="sos"), x)
    elif kind == "muffled":
        x = signal.sosfilt(signal.butter(2, rng.uniform(1500, 4000), fs=rate, output="sos"), x)
    elif kind == "thin":
        x = signal.sosfilt(signal.butter(2, rng.uniform(200, 600), "highpass", fs=rate,
                                         output="sos"), x)
    elif kind == "tilt":
        x = x + rng.uniform(-0.8, 0.8) * np.diff(x, prepend=0.0)
    elif kind == "resonance":
        f = float(np.exp(rng.uniform(np.log(200.0), np.log(3500.0))))
        band = signal.butter(2, [f / 1.4, min(f * 1.4, 0.45 * rate)], "bandpass", fs=rate,
                             output="sos")
        x = x + (10 ** (rng.uniform(-12, 12) / 20) - 1) * signal.sosfilt(band, x)
    if rng.random() < 0.35:  # a room: exponentially decaying noise as impulse response
        t = np.arange(int(rate * 0.5)) / rate
        ir = rng.standard_normal(t.size) * np.exp(-6.9 * t / rng.uniform(0.1, 0.5))
        ir[0] = 1.0 / 0.15
        x = signal.fftconvolve(x, ir * 0.15)[:x.size]
    return x


def vary(audio: np.ndarray, rate: int, rng: np.random.Generator,
         tract: tuple[float, float] = (0.88, 1.22)) -> Variation:
    """One variation of `audio` (n,) at `rate` Hz drawn from `rng` (see the module's list); `tract`
    bounds the vocal-tract stretch."""
    scale = float(np.exp(rng.uniform(*np.log(tract))))
    x = channel(np.asarray(audio, dtype=np.float64), rate, rng)
    level = 10 ** (rng.uniform(-35, -8) / 20)
    x *= level / max(float(np.sqrt(np.mean(x ** 2))), 1e-9)
    if rng.random() < 0.6:
        x = x + level * 10 ** (-rng.uniform(10, 45) / 20) * noise(x.size, rng)
    speech = x.size
    if rng.random() < 0.6:
        n = int(rng.uniform(1.0, 3.0) * rate)
        if rng.random() < 0.2:
            t = np.arange(n) / rate
            f = rng.choice([50.0, 60.0])
            tail = sum(np.sin(2 * np.pi * f * k * t) / k for k in (1, 2, 3)) * np.sqrt(2 / 1.36)
        else:
            tail = noise(n, rng)
        x = np.concatenate((x, 10 ** (rng.uniform(-50, -25) / 20) * tail))
    return Variation(np.clip(x, -1, 1).astype(np.float32), int(round(rate * scale)), scale,
                     speech)
