"""The eyelids follow the photo's eye (`TemplatePriors.lid_follow`, `matching.follow_lids`):
matched on a sketch of the mean eye, they used to flatten each eye by a share of its own."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_fixtures import HELD_OUT, rgb  # noqa: E402

EYES = ("eye_left", "eye_right")


def _aspect(part, lm) -> float:
    """Height / width of an eye part's upper and lower lids in the face's axes."""
    from pictoon.generator.hair_model import to_face
    from pictoon.generator.line_template import FaceFrame
    from pictoon.protocol.geometry import catmull_rom

    pts = np.vstack([to_face(FaceFrame.of(lm), catmull_rom(part.line(n).points, False, 16))
                     for n in ("upper_lid", "lower_lid")])
    return float(np.ptp(pts[:, 1]) / np.ptp(pts[:, 0]))


@pytest.fixture(scope="module")
def style():
    from pictoon.generator.style import resolve_style
    return resolve_style(None)


def _matched(priors):
    """Aligned-frame parts as a match might leave them: every eye line off its prior mean."""
    off = {lp.key: lp.mean + np.array([1.5, -2.0]) for lp in priors.lines
           if lp.part in EYES}
    return priors.parts(off, {f"{e}.crease": True for e in EYES})


def test_follow_lids_moves_the_lids_the_share_and_the_crease_with_the_upper_lid(style):
    from pictoon.generator.matching import LIDS, follow_lids

    priors = style.template_priors
    parts = _matched(priors)
    for share in (0.0, 0.5, 1.0):
        moved = follow_lids(parts, priors, share)
        for side in EYES:
            for name in LIDS:
                was, mean = parts[side].line(name).points, priors[f"{side}.{name}"].mean
                assert np.allclose(moved[side].line(name).points, was + share * (mean - was))
            shift = share * np.array([-1.5, 2.0])
            assert np.allclose(moved[side].line("crease").points,
                               parts[side].line("crease").points + shift)
            assert np.allclose(moved[side].line("iris").points, parts[side].line("iris").points)
        assert all(moved[k] is parts[k] for k in parts if k not in EYES)


def test_old_style_files_load_with_the_default_share_and_a_bad_share_is_refused(style, tmp_path):
    from pictoon.generator.line_template import LID_FOLLOW, TemplatePriors
    from pictoon.generator.style import StyleError, load_style

    d = style.template_priors.to_dict()
    assert d["lid_follow"] == LID_FOLLOW
    del d["lid_follow"]
    assert TemplatePriors.from_dict(d).lid_follow == LID_FOLLOW
    assert TemplatePriors.from_dict({**d, "lid_follow": 0.25}).lid_follow == 0.25
    kept, style.priors = style.priors, {**style.priors, "lid_follow": 1.5}
    try:
        style.save(tmp_path / "bad.style.npz")
    finally:
        style.priors = kept
    with pytest.raises(StyleError, match="lid_follow 1.5 is outside"):
        load_style(tmp_path / "bad.style.npz")


def _stretched(photo: np.ndarray, lm: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """`photo` (h, w, 3) with both eyes opened (`k` > 1) or narrowed (< 1) `k` times across the
    eye line, smoothly (a Gaussian window round each eye), and its landmarks `lm` (68, 2) so."""
    import cv2

    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(lm)
    yy, xx = np.mgrid[0:photo.shape[0], 0:photo.shape[1]].astype(np.float64)
    src_y, out = yy.copy(), lm.copy()
    for eye in (slice(36, 42), slice(42, 48)):
        c = lm[eye].mean(axis=0)
        dx, dy = xx - c[0], yy - c[1]
        g = np.exp(-dx ** 2 / (2 * (0.3 * f.iod) ** 2) - dy ** 2 / (2 * (0.22 * f.iod) ** 2))
        src_y += dy * g * (1 / k - 1)
        out[eye, 1] = c[1] + (lm[eye, 1] - c[1]) * k
    return cv2.remap(photo, xx.astype(np.float32), src_y.astype(np.float32),
                     cv2.INTER_LINEAR), out


class _Known:
    """A detector that reports the stretched photo's own landmarks."""

    def __init__(self, points: np.ndarray):
        self.points = points

    def find(self, image: np.ndarray):
        from pictoon.generator.landmarks import Face
        return Face(self.points, (0.0, 0.0, 1.0, 1.0))


@pytest.mark.parametrize("k", [0.6, 1.6], ids=["narrow", "open"])
def test_the_lids_follow_an_unusually_open_or_narrow_eye(style, k):
    """A held-out portrait whose matched lids flatten its eye more than most (A000367: the
    cartoon's eye 0.74 of the photo's at `lid_follow` 0, the template on its landmarks' 0.87),
    its eyes stretched: the cartoon's eyes are the template's on the landmarks, not flatter."""
    from pictoon.generator import align, line_template
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.landmarks import default_detector
    from pictoon.protocol.face import interocular

    name = "A000367"
    assert name in HELD_OUT
    photo = rgb(name)
    img, lm = _stretched(photo, default_detector().find(photo).points, k)
    priors = style.template_priors
    on_landmarks = line_template.warp_parts(priors.parts(),
                                            lambda q: style.aligner.points_to_photo(q, lm),
                                            interocular(lm) / align.IOD)
    want = np.mean([_aspect(on_landmarks[e], lm) for e in EYES])
    got = {}
    for share in (priors.lid_follow, 0.0):
        was, priors.lid_follow = priors.lid_follow, share
        try:
            cartoon = Cartoonizer(style, detector=_Known(lm))(img).cartoon
        finally:
            priors.lid_follow = was
        got[share] = np.mean([_aspect(cartoon.parts[e], lm) for e in EYES])
    assert abs(got[priors.lid_follow] / want - 1) < 0.05
    assert got[0.0] / want < 0.9  # as matched alone, the eye came out flatter
