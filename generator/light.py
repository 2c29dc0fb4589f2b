"""The photo's light, undone for the colours: exposure and white balance from the whole photo.

Everyday photos are under- or over-exposed and tinted (tungsten, shade, a phone's white
balance), and the cartoon's fills would carry that: a dark grey-brown skin from a dim room.
The correction is judged from cues of the whole picture, never from the face's skin (a dark
face on a bright backdrop stays dark, a dark backdrop is not a dim room): the exposure from its
brightest pixels (a shirt, a lit backdrop: a well-exposed photo has some near white) or, where
those are clipped, from how much of it is clipped white (over-exposure clips more), each only
where the whites of the eyes agree; the white balance from its mean colour (grey-world over the
whole photo) where the whites of the eyes show the same cast. Each acts only past the range
the calibration portraits span, so a good photo is left as it is. It is applied to the colour
sampling alone: the line drawing sees the photo unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

BRIGHT = 99.9
"""Percentile of the photo's linear luminance read as its white (the brightest surfaces)."""
WHITE_LOW = 0.7
"""Linear white below which the photo counts as under-exposed: a dim photo is lifted only into
the range the calibration portraits span, its white to this and its eyes to `EYES_DARK`
(whichever asks less)."""
CLIPPED = 0.98
"""Linear value from which a channel counts as clipped white."""
CLIP_FREE = 0.05
"""Share of clipped pixels (a channel at white) the calibration portraits reach as they are
(at most 0.051): more is over-exposure."""
CLIP_SLOPE = 7.3
"""Over-exposure per share of clipped pixels past `CLIP_FREE` (the exposure is divided by
1 + slope x excess; on the calibration portraits made 1.8 and 2.2 times brighter)."""
EYES_DARK = 0.175
"""Linear luminance of the whites of the eyes (their 90th percentile) below every calibration
portrait's (0.175 the lowest): only then is a photo lifted (its white alone cannot tell a dim
room from a dark backdrop, nor a dark face from a dim one)."""
EYES_BRIGHT = 0.49
"""The same above every calibration portrait's (0.49 the highest): only then is it darkened."""
MAX_GAIN = 8.0
"""Most the exposure is lifted (a near-black photo is noise, not a face to recover)."""
NEUTRAL = (0.23, 0.009)
"""The calibration portraits' median grey-world chromaticity (log red / green, log blue / green
of the photo's mean linear colour): what a photo under daylight white balance averages to."""
EYES_NEUTRAL = (0.467, -0.231)
"""The calibration portraits' median chromaticity of the whites of the eyes (`EyeWhites`)."""
EYES_FREE = (0.12, 0.12)
"""How far the eye whites' cast must lie from `EYES_NEUTRAL` too (a red backdrop is no tungsten
light: the eyes do not turn red with it). On the calibration variants 0.12 leaves the originals
as they are (0.25, half the originals' 5-95 % range, undid only half of a tungsten cast)."""
CAST_FREE = (0.17, 0.12)
"""How far (same units) the calibration portraits' own grey-world strays from `NEUTRAL` (their
5-95 % range): only a cast beyond it is corrected."""


@dataclass(frozen=True)
class Correction:
    """A correction of linear RGB: per-channel white-balance `gains` (keeping luminance) and an
    `exposure` gain."""

    gains: tuple[float, float, float] = (1.0, 1.0, 1.0)
    exposure: float = 1.0

    def lab(self, rgb: np.ndarray) -> np.ndarray:
        """CIE Lab (float32, L 0-100) of the uint8 RGB photo `rgb` (h, w, 3) under this correction
        (clipped at white: the photo's highlights hold no more). Darkened, a pixel with a channel
        clipped keeps the colour (a, b) it shows white-balanced: it holds no hue to darken, and
        darkening it alone would grey a washed-out face. The others are darkened as they are
        (keeping their over-exposed a, b too turned a light face beige and silver hair brown)."""
        if self == Correction():  # as it is, exactly
            return cv2.cvtColor(rgb.astype(np.float32) / 255.0, cv2.COLOR_RGB2LAB)
        raw = (rgb.astype(np.float32) / 255.0) ** 2.2
        lin = raw * np.asarray(self.gains, np.float32)
        out = _lab(lin * self.exposure)
        if self.exposure < 1.0:
            clipped = raw.max(-1) >= CLIPPED
            out[clipped, 1:] = _lab(lin[clipped][None])[0, :, 1:]
        return out


def _lab(lin: np.ndarray) -> np.ndarray:
    """CIE Lab of linear RGB `lin` (clipped to white)."""
    return cv2.cvtColor((np.clip(lin, 0.0, 1.0) ** (1 / 2.2)).astype(np.float32), cv2.COLOR_RGB2LAB)


def _luminance(lin: np.ndarray) -> np.ndarray:
    return lin @ np.array([0.2126, 0.7152, 0.0722], np.float32)


@dataclass(frozen=True)
class EyeWhites:
    """The whites of the eyes: their linear luminance (the 90th percentile inside both eyes'
    outlines) and chromaticity (log red / green, log blue / green of the brightest quarter's mean;
    nan where the eyes hold no pixel)."""

    luminance: float
    chroma: np.ndarray

    @classmethod
    def of(cls, rgb: np.ndarray, landmarks: np.ndarray) -> EyeWhites:
        """The eye whites of the photo `rgb` (h, w, 3 uint8) with face `landmarks` (68, 2)."""
        from .masks import poly_mask

        shape = rgb.shape[:2]
        eyes = poly_mask(shape, landmarks[36:42]) | poly_mask(shape, landmarks[42:48])
        if not eyes.any():
            return cls(float("nan"), np.zeros(2))
        lin = (rgb[eyes] / 255.0).astype(np.float32) ** 2.2
        y = _luminance(lin)
        mean = lin[y >= np.percentile(y, 75)].mean(0) + 1e-6
        return cls(float(np.percentile(y, 90)), np.log(mean[[0, 2]] / mean[1]))


def _excess(cast: np.ndarray, free: tuple[float, float]) -> np.ndarray:
    """How far each of `cast` (2,) lies past +-`free`, signed (0 inside)."""
    return np.sign(cast) * np.maximum(np.abs(cast) - np.asarray(free), 0.0)


def measure(rgb: np.ndarray, landmarks: np.ndarray) -> Correction:
    """The correction that undoes the everyday light of the photo `rgb` (h, w, 3 uint8) with face
    `landmarks` (68, 2): changed exposure only where the photo's white (or its clipped share)
    and the whites of the eyes agree, and a cast only where its grey-world and the whites of the
    eyes both lie past the calibration portraits' range, by the lesser of the two."""
    small = rgb[:: max(1, rgb.shape[0] // 160), :: max(1, rgb.shape[1] // 160)]
    lin = (small.reshape(-1, 3).astype(np.float32) / 255.0) ** 2.2
    y = _luminance(lin)
    white = float(np.percentile(y, BRIGHT))
    clipped = float(np.mean(lin.max(1) >= CLIPPED))
    eyes = EyeWhites.of(rgb, landmarks)
    gain = 1.0
    if white < WHITE_LOW and eyes.luminance < EYES_DARK:
        gain = min(MAX_GAIN, WHITE_LOW / max(white, 1e-4), EYES_DARK / max(eyes.luminance, 1e-4))
    elif clipped > CLIP_FREE and eyes.luminance > EYES_BRIGHT:
        gain = 1.0 / (1.0 + CLIP_SLOPE * (clipped - CLIP_FREE))
    # clipped pixels count as the white they show (left out, an over-exposed photo's grey-world
    # is its coloured backdrop's alone)
    mean = lin.mean(0) + 1e-6
    world = _excess(np.log(mean[[0, 2]] / mean[1]) - np.asarray(NEUTRAL), CAST_FREE)
    seen = _excess(eyes.chroma - np.asarray(EYES_NEUTRAL), EYES_FREE)
    cast = np.where(np.sign(world) == np.sign(seen), np.sign(world) * np.minimum(
        np.abs(world), np.abs(seen)), 0.0)
    balance = np.exp(-np.array([cast[0], 0.0, cast[1]]))
    balance /= float(_luminance(balance.astype(np.float32)[None])[0])  # white balance keeps Y
    return Correction((float(balance[0]), float(balance[1]), float(balance[2])), float(gain))
