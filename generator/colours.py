"""The cartoon's own fill colours, sampled from the photo: hair, skin and a hat.

The median colour (CIE Lab) inside the segmented hair and over the cheeks and forehead is
what the person looks like; a flat cartoon fill of exactly that colour looks dull (the
photo's shading pulls it down), so each is lifted the way an illustrator's palette is: skin
lighter and a little less red, hair a little lighter and richer, but grey or white hair
stays grey or white (its chroma is kept small) and dark skin stays dark relative to light.
A hat (`headwear`) keeps its median colour as it is: it is cloth, not shaded skin or hair.
Stored as `Cartoon.meta["colours"]` (`{"hair": "#rrggbb", "skin": ...}`), used by themes that
take the cartoon's own colours (`colour`).
"""

from __future__ import annotations

import cv2
import numpy as np

from . import light
from .hair_mask import Segmentation
from .line_template import FaceFrame
from .masks import skin_sample

GREY_PHOTO = 2.5
"""Mean Lab chroma below which a photo counts as greyscale: no colours are taken from it."""
SHADED = 0.6
"""The share of the hair's pixels, its darkest, that `lit_strands` leaves out: by eye a light
head looks like its 80-90th lightness percentile (five blond and grey calibration portraits),
and the median of the rest is the 80th."""
LIT_FROM, LIT_SPAN = 35.0, 10.0
"""Median hair L from which hair counts as light (fully from 45; the blond calibration portrait
B001276's is 39). Darker hair keeps its fill: lifted, its median is already as light as its lit
strands (the calibration portraits' dark heads: L 31.9 against 31.2, medians), and where its
mask takes in some bright backdrop (B000243, 33.4) the lit strands are the backdrop's."""
LIT_MOST = 12.0
"""The most (L) the lit strands lift the fill past its median's: where a light head's mask takes in
a bright backdrop or a scalp, its lit strands are theirs. On FS2K's web photos (development) the
blond heads coming back to their look were lifted up to 10.9, the masks holding a white or
beige backdrop, a hat's backdrop or a scalp 12.4-18.9."""
HUE_MOST = ((35.0, 80.0), (40.0, 92.0))
"""(L, hue) pairs: natural hair's hue (degrees in Lab a*, b*) is no greener than 80 up to L 35
and 92 from L 40 (linear between), chosen on the calibration portraits alone: their dark hair of
clear colour (chroma 8 and more, L under 35) reaches 78-80 (90th percentile; the two past it,
grey-brown, filled olive), their blond and grey heads (L 39-42) 91-92. A hue past it is the
photo's light (a video camera's colour), and dark hair at hue 95 is filled a khaki olive."""
DYED = 40.0
"""Lab chroma from which hair keeps whatever hue it has (dyed: no light makes that); natural hair
on the calibration portraits reaches 27 (95th percentile 22); 40 leaves a margin."""


def lab_hex(lab: np.ndarray) -> str:
    """`#rrggbb` of the CIE Lab colour `lab` (3,), L 0-100 (OpenCV's float scale)."""
    rgb = cv2.cvtColor(np.asarray(lab, np.float32).reshape(1, 1, 3), cv2.COLOR_LAB2RGB)[0, 0]
    return "#" + "".join(f"{round(255 * float(np.clip(c, 0, 1))):02x}" for c in rgb)


def skin_tone(lab: np.ndarray) -> np.ndarray:
    """A photo's median skin colour `lab` (3,) Lab → the cartoon's: lighter (shading gone), less
    red. The lift keeps most of the difference between skins (slope 0.9), and the chroma is not
    raised, so dark skin stays brown instead of turning a lighter orange."""
    lum, a, b = lab
    return np.array([np.clip(84.0 + 0.9 * (lum - 65.0), 40.0, 93.0), 0.7 * a, 0.95 * b])


def hair_tone(lab: np.ndarray, lit: np.ndarray | None = None) -> np.ndarray:
    """A photo's median hair colour `lab` (3,) Lab → the cartoon's: a little lighter and richer in
    colour; light hair of little colour (grey, silver, white, which the photo's shading greys
    down) lighter still and kept grey. Light hair (its median past `LIT_FROM` in L) is never
    darker than its `lit` strands (`lit_strands`), up to `LIT_MOST` lighter: a blond head's
    median is mostly its shaded strands, and the fill came out darker than the hair looks. Its
    hue is first brought within natural hair's (`natural`)."""
    lum, a, b = natural(lab)
    grey = np.clip((12.0 - np.hypot(a, b)) / 6.0, 0, 1) * np.clip((lum - 40.0) / 15.0, 0, 1)
    light = (1 - grey) * (12.0 + 0.95 * lum) + grey * (18.0 + 1.1 * lum)
    if lit is not None:
        light += np.clip((lum - LIT_FROM) / LIT_SPAN, 0, 1) * min(LIT_MOST, max(0.0, lit[0] - light))
    rich = 1.3 - 0.6 * grey
    return np.array([np.clip(light, 18.0, 92.0), rich * a, rich * b])


def natural(lab: np.ndarray) -> np.ndarray:
    """The hair colour `lab` (3,) Lab with its hue turned back to natural hair's greenest at its
    lightness (`HUE_MOST`) where it lies past it (its lightness and chroma kept; dyed hair, past
    `DYED`, kept as it is): the hair as seen without the photo's light."""
    lum, a, b = (float(v) for v in lab)
    chroma, hue = float(np.hypot(a, b)), float(np.degrees(np.arctan2(b, a)))
    (l0, h0), (l1, h1) = HUE_MOST
    most = float(np.interp(lum, [l0, l1], [h0, h1]))
    if chroma >= DYED or not most < hue <= 180.0:
        return np.array([lum, a, b])
    turn = np.radians(most)
    return np.array([lum, chroma * np.cos(turn), chroma * np.sin(turn)])


def lit_strands(lab: np.ndarray) -> np.ndarray:
    """The median Lab colour (3,) of the hair's pixels `lab` (n, 3) left when its darkest
    `SHADED` share (the strands in shade) is left out: how light the hair looks."""
    lum = lab[:, 0]
    return np.median(lab[lum >= np.quantile(lum, SHADED)], axis=0)


def photo_colours(rgb: np.ndarray, seg: Segmentation | None, landmarks: np.ndarray,
                  correction: light.Correction | None = None) -> dict[str, str]:
    """`{"skin": ..., "hair": ...}` as `#rrggbb` from the photo `rgb` (H, W, 3), its segmentation
    `seg` and face `landmarks` (68, 2), sampled under `correction` (default: the one that undoes
    the photo's own light, `light.measure`) (hair only where the head has hair; nothing from a
    greyscale photo, whose hues are unknown). The hair round a bald crown takes no lit strands:
    its lightest pixels are the scalp's."""
    lab = light.Correction().lab(rgb)  # the photo as it is
    if np.hypot(lab[..., 1], lab[..., 2]).mean() < GREY_PHOTO:
        return {}
    correction = correction or light.measure(rgb, landmarks)
    if correction != light.Correction():  # a good photo's Lab is the one just made
        lab = correction.lab(rgb)
    frame = FaceFrame.of(landmarks)
    out = {}
    skin = skin_sample(frame, rgb.shape[:2])
    if seg is not None:
        skin &= seg.head
    if skin.sum() >= 20:
        out["skin"] = lab_hex(skin_tone(np.median(lab[skin], axis=0)))
    if seg is not None and seg.hair.any():
        hair = inner(seg.hair, frame)
        if hair.sum() >= 20:
            lit = None if seg.bald else lit_strands(lab[hair])
            out["hair"] = lab_hex(hair_tone(np.median(lab[hair], axis=0), lit))
    if seg is not None and seg.headwear is not None:  # a hat keeps its own colour
        hat = inner(seg.headwear, frame)
        if hat.sum() >= 20:
            out["headwear"] = lab_hex(np.median(lab[hat], axis=0))
    return out


def inner(mask: np.ndarray, frame: FaceFrame) -> np.ndarray:
    """`mask` (h, w bool) shrunk away from its outline's mixed pixels (the mask itself where
    that leaves too little)."""
    r = max(1, int(round(0.05 * frame.iod)))
    inner = cv2.erode(mask.astype(np.uint8), np.ones((2 * r + 1, 2 * r + 1), np.uint8))
    return inner.astype(bool) if inner.sum() >= 20 else mask
