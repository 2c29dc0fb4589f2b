"""A fringe over the forehead is hair: the skin's colour sample leaves out a forehead strip that a
fringe covers (`hair_mask._skin_sample`), so the fringe is not taken for skin and the cartoon's hair
comes down over the forehead as the photo's does."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from pictoon.generator import hair, hair_mask, hair_model, masks
from pictoon.generator.line_template import FaceFrame
from pictoon.protocol.cartoon import Cartoon

from gen_b_fixtures import filled, landmarks, photo

FS2K = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "fs2k_train" / "photo"


def _strip_dropped(rgb: np.ndarray, lm: np.ndarray) -> bool:
    """Whether the skin sample of the photo `rgb` with `landmarks` `lm` leaves out the forehead
    strip (within the segmented head, its crown band as `segment` takes it)."""
    seg = hair_mask.segment(rgb, lm)
    frame = FaceFrame.of(lm)
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.float64)
    band = hair_mask._band(frame, seg.head, hair_model.points_to_radii(seg.back), 40, 140)
    sample = hair_mask._skin_sample(lab, frame, seg.head, band)
    return not (sample & masks.forehead_sample(frame, rgb.shape[:2])).any()


@pytest.mark.parametrize("pid, fringe", [
    ("M001143", True), ("H000762", True),  # bangs over the forehead
    ("A000367", False), ("D000197", False),  # a bare forehead under dark and light hair
    ("D000388", False), ("G000563", False),  # grey hair: a forehead nearer its colour than the
])                                           # cheeks', but as smooth as they are
def test_a_fringe_is_left_out_of_the_skin_sample(pid, fringe):
    assert _strip_dropped(photo(pid), landmarks(pid)) == fringe


def test_the_skin_sample_is_the_cheeks_and_the_forehead_strip():
    """`masks.skin_sample` is the union of its two parts (the colour fills sample it whole)."""
    lm = landmarks("A000367")
    frame, shape = FaceFrame.of(lm), photo("A000367").shape[:2]
    cheeks, fore = masks.cheek_sample(frame, shape), masks.forehead_sample(frame, shape)
    assert cheeks.sum() > 4 * fore.sum() > 0 and not (cheeks & fore).any()
    assert (masks.skin_sample(frame, shape) == (cheeks | fore)).all()


def _fringe_cover(rgb: np.ndarray, lm: np.ndarray) -> float:
    """Share of the forehead strip under the cartoon's hair fill."""
    seg = hair_mask.segment(rgb, lm)
    h, w = rgb.shape[:2]
    fill = filled(Cartoon(w, h, {"hair": hair.outline_part(seg, lm)}, landmarks=lm), ("hair",))
    strip = masks.forehead_sample(FaceFrame.of(lm), (h, w))
    return float((fill & strip).sum() / strip.sum())


@pytest.mark.skipif(not FS2K.is_dir(), reason="FS2K (research use) is not here")
@pytest.mark.parametrize("name", ["image0172", "image0215", "image0328"])
def test_bangs_down_to_the_brows_are_filled_as_hair(name):
    """FS2K photos (research use, read at run time, nothing kept) with bangs down to the brows
    (wispy dark, blond, straight brown): the hair fill covers most of the strip just above the
    brows (0.14-0.28 while the fringe was in the skin sample; 0.39-0.77 now: image0172's wispy
    fringe ends a few pixels higher, 0.49 -> 0.39, since the person model's second framing,
    `person.segment_person`)."""
    from pictoon.generator.landmarks import default_detector
    from pictoon.generator.photo import load_photo

    rgb = load_photo(FS2K / f"{name}.jpg")[0]
    lm = default_detector().find(rgb).points
    assert _fringe_cover(rgb, lm) > 0.35


def test_a_bare_forehead_stays_skin():
    """Without a fringe the strip above the brows is not hair."""
    for pid in ("A000367", "D000388"):
        assert _fringe_cover(photo(pid), landmarks(pid)) < 0.05
