"""Fixtures for the template, matching and hair tests: the default style's training drawings
mapped into an aligned frame, and portraits with their landmarks."""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from pictoon.protocol.cartoon import load
from pictoon.protocol.face import interocular

ROOT = Path(__file__).resolve().parent.parent
TRAINING = ROOT / "generator" / "training" / "default"
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"


def portrait_lists() -> dict:
    return json.loads((TRAINING / "portraits.json").read_text())


@lru_cache(maxsize=1)
def drawings():
    """The committed training drawings, in the order of the training list."""
    return [load(TRAINING / f"{pid}.toon.json") for pid in portrait_lists()["train"]]


@lru_cache(maxsize=1)
def aligned_drawings():
    """(mean shape, drawings without hair in the aligned frame) as train-style makes them."""
    from pictoon.generator import align, line_template

    cartoons = drawings()
    mean = align.mean_shape(np.stack([c.landmarks for c in cartoons]))
    aligner = align.Aligner(mean)
    out = []
    for c in cartoons:
        face = {k: v for k, v in c.parts.items() if k != "hair"}
        scale = interocular(mean) / interocular(c.landmarks)
        out.append(line_template.warp_parts(
            face, lambda q, lm=c.landmarks: aligner.points_to_aligned(q, lm), scale))
    return mean, out


def photo(pid: str) -> np.ndarray:
    from pictoon.generator.photo import load_photo

    return load_photo(PORTRAITS / f"{pid}.jpg")[0]


def cartoon_of(pid: str):
    """The default style's cartoon of portrait `pid` (a held-out one in the tests that use
    this: one with glasses, a beard, teeth or a full head of hair), made at run time."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style

    return Cartoonizer(resolve_style(None))(photo(pid)).cartoon


@lru_cache(maxsize=16)
def landmarks(pid: str) -> np.ndarray:
    """The 68 landmarks the committed drawings were made from: dlib's HOG box (the
    `make drawings` path), not BlazeFace's mapped one, which moves them within noise."""
    return hog_detector().find(photo(pid)).points


@lru_cache(maxsize=1)
def hog_detector():
    from pictoon.generator.landmarks import LandmarkDetector

    return LandmarkDetector(light=False)


def backdrop_mask(rgb: np.ndarray) -> np.ndarray:
    """A person mask made without any model, for plain studio backdrops: what a flood fill
    from the top corners and the upper sides does not reach (neighbours within 3 levels, so
    it follows the backdrop's vignette but stops at the head's outline). Agrees with the
    segmentation model at IoU 0.97 (median) on the held-out portraits."""
    import cv2

    img = cv2.GaussianBlur(rgb, (5, 5), 0)
    h, w = img.shape[:2]
    mask = np.zeros((h + 2, w + 2), np.uint8)
    flags = 4 | cv2.FLOODFILL_MASK_ONLY | (1 << 8)
    for x, y in ((1, 1), (w - 2, 1), (w // 2, 1), (1, h // 3), (w - 2, h // 3)):
        if not mask[y + 1, x + 1]:
            cv2.floodFill(img, mask, (x, y), 0, (3, 3, 3), (3, 3, 3), flags)
    return ~mask[1:-1, 1:-1].astype(bool)


def above_chin(shape: tuple[int, int], landmarks: np.ndarray) -> np.ndarray:
    """Pixels above the chin (landmark 8) along the face's own up direction."""
    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(landmarks)
    ys, xs = np.mgrid[:shape[0], :shape[1]]
    return (np.stack([xs, ys], -1) - f.lm[8]) @ f.ey < 0


def filled(cartoon, kinds: tuple[str, ...] = ("skin", "hair", "headwear")) -> np.ndarray:
    """The cartoon's fills of these kinds (the filled head: skin, hair and a hat), rasterised in
    its canvas."""
    import cv2
    from pictoon.protocol.look import resolve

    out = np.zeros((cartoon.height, cartoon.width), np.uint8)
    for _, kind, poly in resolve(cartoon).fills:
        if kind in kinds:
            cv2.fillPoly(out, [np.round(poly).astype(np.int32)], 1)
    return out.astype(bool)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))
