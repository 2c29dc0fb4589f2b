"""The hair's fill has natural hair's hue, not the photo's light's: a video camera's olive (GRID's
frames, their cyan backdrop) is left out (issue #12)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from everyday import sample
from pictoon.generator import hair_mask, light
from pictoon.generator.colours import hair_tone, photo_colours
from pictoon.generator.landmarks import default_detector
from pictoon.generator.line_template import FaceFrame
from pictoon.generator.style import resolve_style


def _lab(colour: str) -> np.ndarray:
    c = np.array([[[int(colour[i:i + 2], 16) for i in (1, 3, 5)]]], np.float32) / 255
    return cv2.cvtColor(c, cv2.COLOR_RGB2LAB)[0, 0].astype(float)


def _hue(lab: np.ndarray) -> float:
    return float(np.degrees(np.arctan2(lab[2], lab[1])))


@pytest.fixture(scope="module")
def seen():
    """(landmarks, segmentation) of a photo, as the cartoon finds them."""
    model, detector = resolve_style(None).hair_model, default_detector()

    def of(photo: np.ndarray):
        lm = detector.find(photo).points
        return lm, hair_mask.segment(photo, lm, model)
    return of


def _core(photo: np.ndarray, lm: np.ndarray, seg: hair_mask.Segmentation) -> np.ndarray:
    """A robust estimate of the photo's hair: the median Lab of its mask 0.3 inter-ocular
    distances and more inside the outline, in the 10-90 % lightness band."""
    dist = cv2.distanceTransform(np.pad(seg.hair, 1).astype(np.uint8), cv2.DIST_L2, 5)[1:-1, 1:-1]
    pix = light.measure(photo, lm).lab(photo)[seg.hair & (dist >= 0.3 * FaceFrame.of(lm).iod)]
    lo, hi = np.percentile(pix[:, 0], [10, 90])
    return np.median(pix[(pix[:, 0] >= lo) & (pix[:, 0] <= hi)], axis=0)


@pytest.mark.parametrize("name", ["grid-sbia1a", "grid-brbk7n"])
def test_a_grid_frames_brown_hair_is_filled_brown_not_olive(seen, name):
    """GRID's video shows his dark-brown and her light-brown hair at hue 96-97 in its core (a
    khaki olive, filled so before: hue 96-98); the fill is of natural hair's hue, no greener than
    `HUE_MOST` at the core's lightness and not turned red, and as light as that core toned
    (within 4.5 L: the turn keeps the lightness; the rim lit by the backdrop, in the sample, makes
    his 2.8 L lighter, and her locks beside the neck, lit by it too, hers 4.0 L)."""
    from pictoon.generator.colours import HUE_MOST

    photo = sample(name).rgb
    lm, seg = seen(photo)
    core = _core(photo, lm, seg)
    assert _hue(core) > 92  # the photo's own olive
    fill = _lab(photo_colours(photo, seg, lm)["hair"])
    assert abs(fill[0] - hair_tone(core)[0]) < 4.5, (fill, core)
    most = np.interp(core[0], *zip(*HUE_MOST))
    assert 65 < _hue(fill) < most + 2, (fill, core)


def test_only_hair_greener_than_natural_hair_is_turned():
    """`natural` turns an olive (dark hair at hue 97) to `HUE_MOST`'s hue at its lightness,
    keeping its lightness and chroma; a brown, a blond, black and dyed green hair keep theirs."""
    from pictoon.generator.colours import DYED, HUE_MOST, natural

    olive = np.array([30.0, -1.8, 14.3])
    turned = natural(olive)
    assert turned[0] == 30.0 and np.hypot(*turned[1:]) == pytest.approx(np.hypot(*olive[1:]))
    assert _hue(turned) == pytest.approx(HUE_MOST[0][1])
    blond = np.array([70.0, 2.0, 25.0])  # hue 85, under the 90 of light hair
    for kept in (np.array([28.0, 7.0, 12.0]), blond, np.array([8.0, 0.5, -1.0]),
                 np.array([45.0, -40.0, 20.0])):  # dyed green: chroma past DYED
        np.testing.assert_allclose(natural(kept), kept)
    assert np.hypot(-40.0, 20.0) >= DYED
