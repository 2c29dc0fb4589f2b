"""The person against the background: MediaPipe's selfie-segmentation model.

Colour clustering alone loses hair that looks like the backdrop, and long hair, so the hair
step starts from a trained person mask: MediaPipe's general selfie-segmentation model
(`data/selfie_segmentation.tflite`, Apache-2.0, from the npm package
`@mediapipe/selfie_segmentation`), run by the `ai-edge-litert` runtime. It takes a 256 x 256
RGB picture in [0, 1] and gives the probability of *person* per pixel; it was trained on
head-and-shoulders selfies, so it is shown a crop of that framing round the face
(`head_box`), squeezed to 256 x 256 as MediaPipe does, and its answer is stretched back; where
that crop reaches past the photo, also the crop cut to the photo's frame (`segment_person`;
that framing alone, from the same run (`framings`), widens the person for hair hanging beside
the neck).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from pictoon.protocol.face import eye_centres, interocular

from .tflite import TfliteModel

SIZE = 256
"""The model's input and output side."""
FRAME = (-3.2, 4.8, 4.0)
"""The crop round a face, in inter-ocular distances from the eyes' midpoint: top, bottom and
half-width (a selfie's head-and-shoulders framing; hair down to the chest stays inside)."""


class _Model:
    """The segmentation model, loaded once (about 10 ms); `__call__` per 256 x 256 RGB
    picture (about 7 ms) gives the probability of *person* per pixel."""

    def __init__(self):
        self._model = TfliteModel("selfie_segmentation.tflite")

    def __call__(self, rgb256: np.ndarray) -> np.ndarray:
        (out,) = self._model(np.asarray(rgb256, np.float32)[None] / 255.0).values()
        return out[0, :, :, 0]


@lru_cache(maxsize=1)
def _model() -> _Model:
    return _Model()


def head_box(landmarks: np.ndarray) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) photo pixels of the head-and-shoulders crop round the face with `landmarks`
    (68, 2) (upright, `FRAME`); it may reach past the photo's border."""
    a, b = eye_centres(landmarks)
    iod = interocular(landmarks)
    mid = (a + b) / 2
    top, bottom, half = FRAME
    return (mid[0] - half * iod, mid[1] + top * iod, mid[0] + half * iod, mid[1] + bottom * iod)


def segment_person(rgb: np.ndarray, box: tuple[float, float, float, float],
                   both: bool = True) -> np.ndarray:
    """Probability of *person* (float32 (H, W), the size of `rgb` (H, W, 3)) from the model run on
    `box` of the photo; the photo outside the box gets 0.

    Where the box reaches past the photo (a tight crop: the face fills it), the model is run on
    two framings (`framings`) and a pixel is person only as far as both say so (the lower
    probability, `joint`). Each alone takes a busy backdrop for the person where the other does
    not: black round a small photo makes its whole rectangle read as the person, and a dark
    crowd filling a tight crop reads as hair down to the shoulders. The cut framing also leaves
    out things worn atop the head at the photo's top (a flower crown: `ornament.rehair`); `both`
    False: the first framing alone."""
    return joint(*framings(rgb, box, both))


def framings(rgb: np.ndarray, box: tuple[float, float, float, float], both: bool = True
             ) -> tuple[np.ndarray, np.ndarray | None]:
    """The model's probability of *person* (float32 (H, W) each, the size of `rgb` (H, W, 3)) on
    `box` with black past the photo's border (as MediaPipe pads), and on the box cut to the
    photo's frame (only what the photo shows, squeezed as MediaPipe squeezes any picture): None
    where the box lies inside the photo (the two are one) or with `both` False. The hair step
    takes the cut framing alone beside the person both found (hair hanging beside the neck that
    the padded one misses: `hair_mask._loose_person`)."""
    h, w = rgb.shape[:2]
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
    cut = (max(x0, 0), max(y0, 0), min(x1, w), min(y1, h))
    padded = _framed(rgb, (x0, y0, x1, y1))
    if both and cut != (x0, y0, x1, y1) and cut[2] > cut[0] and cut[3] > cut[1]:
        return padded, _framed(rgb, cut)
    return padded, None


def joint(padded: np.ndarray, cut: np.ndarray | None) -> np.ndarray:
    """Person where both framings (`framings`) say so: the lower of their probabilities
    (float32 (H, W)), the `padded` one alone where there is no `cut`."""
    return padded if cut is None else np.minimum(padded, cut)


def _framed(rgb: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
    """The model's probability of *person* (float32, the size of `rgb` (H, W, 3)) on the integer
    `box` (x0, y0, x1, y1) squeezed to `SIZE`; black past the photo's border, 0 outside the box."""
    import cv2

    h, w = rgb.shape[:2]
    x0, y0, x1, y1 = box
    pad = (max(0, -y0), max(0, y1 - h), max(0, -x0), max(0, x1 - w))
    crop = rgb[max(y0, 0):min(y1, h), max(x0, 0):min(x1, w), :3]
    crop = cv2.copyMakeBorder(np.ascontiguousarray(crop), *pad, cv2.BORDER_CONSTANT, value=0)
    small = cv2.resize(crop, (SIZE, SIZE), interpolation=cv2.INTER_AREA)
    prob = cv2.resize(_model()(small), (x1 - x0, y1 - y0), interpolation=cv2.INTER_LINEAR)
    out = np.zeros((h, w), np.float32)
    out[max(y0, 0):min(y1, h), max(x0, 0):min(x1, w)] = prob[pad[0]:prob.shape[0] - pad[1],
                                                              pad[2]:prob.shape[1] - pad[3]]
    return out
