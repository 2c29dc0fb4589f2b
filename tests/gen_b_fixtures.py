"""Fixtures for the template, matching and hair tests: the default style's training drawings
mapped into an aligned frame, and portraits with their landmarks."""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from pictoon.protocol.cartoon import load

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
    from pictoon.generator import align, template

    cartoons = drawings()
    mean = align.mean_shape(np.stack([c.landmarks for c in cartoons]))
    aligner = align.Aligner(mean)
    out = []
    for c in cartoons:
        face = {k: v for k, v in c.parts.items() if k != "hair"}
        scale = align.interocular(mean) / align.interocular(c.landmarks)
        out.append(template.warp_parts(
            face, lambda q, lm=c.landmarks: aligner.points_to_aligned(q, lm), scale))
    return mean, out


def photo(pid: str) -> np.ndarray:
    from pictoon.generator.photo import load_photo

    return load_photo(PORTRAITS / f"{pid}.jpg")[0]


@lru_cache(maxsize=16)
def landmarks(pid: str) -> np.ndarray:
    from pictoon.generator.landmarks import find_landmarks

    return find_landmarks(photo(pid)).points
