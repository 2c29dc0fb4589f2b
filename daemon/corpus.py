"""The default model's paired training corpus: espeak-ng speech with articulated real lips.

For each sentence and rendition a seeded random draw picks a voice variant, rate, pitch and
pitch range, an articulation style, and an acoustic condition: level, silence around the
sentence, band-limiting or EQ (telephone, muffled, thin, tilted), a little room reverberation
and background noise. The same seed always gives the same corpus.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources

import numpy as np
from scipy import ndimage

from . import espeak
from .articulation import Articulator, ShapeBank
from .augment import channel, noise
from .features import FeatureBatch, FeatureConfig, FeatureStream

VARIANTS = ("", "+m1", "+m2", "+m3", "+m4", "+m5", "+m6", "+m7", "+f1", "+f2", "+f3", "+f4",
            "+f5", "+klatt", "+klatt2", "+croak", "+whisper")
DEFAULT_LANGUAGES = ("en", "de", "fr", "es", "pt", "nl", "sv", "ru")
HELD_OUT_LANGUAGES = ("it", "pl", "fi", "tr")


def sentences() -> dict[str, list[str]]:
    """The shipped training sentences, by language code."""
    text = resources.files("pictoon.daemon").joinpath("data", "sentences.json").read_text("utf-8")
    return {k: v for k, v in json.loads(text).items() if k != "note"}


@dataclass
class Clip:
    """One training utterance: audio, its raw features and the canonical lips of each frame."""

    audio: np.ndarray
    rate: int
    features: FeatureBatch
    lips: np.ndarray  # (frames, 20, 2)
    language: str
    voice: str


def frame_times(n_frames: int, cfg: FeatureConfig) -> np.ndarray:
    """The instant (seconds) each of `n_frames` feature frames describes under `cfg`: the mean
    centre of its analysis windows; (n_frames,)."""
    hop, win = cfg.winstep, cfg.winlen
    per = round(cfg.frame / hop)
    centre = np.mean([(j + 1) * hop - win / 2 for j in range(per)])
    return np.arange(n_frames) * cfg.frame + centre


def slow_modulation(n: int, rng: np.random.Generator, depth: float = 0.25,
                    frames: float = 8.0) -> np.ndarray:
    """`n` values of a slowly wandering gain around 1 from `rng` (log-normal, spread `depth`,
    correlated over ~`frames` frames): phrase by phrase a real speaker opens more or less, which
    the real tracks' slow correlation shows."""
    z = ndimage.gaussian_filter1d(rng.standard_normal(n + 64), frames)[32:32 + n]
    return np.exp(depth * z / max(float(z.std()), 1e-9))


def draw_request(text: str, language: str, rng: np.random.Generator) -> espeak.Request:
    """A random espeak-ng rendition of `text` in `language`, drawn from `rng`: voice variant, words
    per minute, pitch, range."""
    voice = language + str(rng.choice(VARIANTS))
    return espeak.Request(text, voice, rate=int(rng.uniform(120, 280)),
                          pitch=int(rng.uniform(15, 85)), range_=int(rng.uniform(20, 90)))


def make_clip(utt: espeak.Utterance, request: espeak.Request, language: str, bank: ShapeBank,
              cfg: FeatureConfig, rng: np.random.Generator) -> Clip:
    """The spoken rendition `utt` of `request` (in `language`) → one training clip: a random
    microphone and room and silence around it from `rng`, lips articulated from `bank` for every
    feature frame of `cfg`."""
    # declaring another sample rate scales every formant and duration: a different vocal tract
    rate = int(round(utt.rate * rng.uniform(0.86, 1.16)))
    pad = [int(rng.uniform(0.2, 0.8) * rate), int(rng.uniform(0.2, 0.8) * rate)]
    speech = channel(utt.audio.astype(np.float64), rate, rng)
    speech *= 10 ** (rng.uniform(-32, -8) / 20) / max(float(np.sqrt(np.mean(speech ** 2))), 1e-9)
    x = np.concatenate((np.zeros(pad[0]), speech, np.zeros(pad[1])))
    if rng.random() < 0.7:
        level = 10 ** (rng.uniform(-75, -40) / 20)
        x = x + level * noise(x.size, rng)
    x = np.clip(x, -1, 1).astype(np.float32)
    phonemes = [(name, (pad[0] + s) / rate) for name, s in utt.phonemes]
    phonemes.insert(0, ("_", 0.0))
    feats = FeatureStream(cfg, rate).push(x)
    art = Articulator(tau=rng.uniform(0.022, 0.038), effort=rng.uniform(0.95, 1.45),
                      spread=rng.uniform(0.6, 1.4))
    targets = art.track(phonemes, x.size / rate, frame_times(len(feats), cfg))
    targets[:, 0] *= slow_modulation(len(targets), rng)
    return Clip(x, rate, feats, bank.shapes(targets), language, request.voice)
