"""Age lines (`generator/age_lines.py`): a face's skin made smooth gets none; thin dark valleys
drawn across its forehead come back as forehead lines where they were drawn, and none leaves
the face; the part is switchable."""

from __future__ import annotations

import cv2
import numpy as np

from pictoon.generator import age_lines as al
from pictoon.generator.hair_model import to_face, to_photo
from pictoon.generator.line_template import FaceFrame

from gen_b_fixtures import landmarks, photo

PID = "C001102"  # a held-out portrait


def smooth_face() -> tuple[np.ndarray, np.ndarray]:
    """The portrait with its face's skin replaced by its mean colour, softly shaded (a face
    with no wrinkle at all), and its landmarks."""
    img, lm = photo(PID).astype(np.float64), landmarks(PID)
    h, w = img.shape[:2]
    ys = np.mgrid[:h, :w][0] / h
    skin = img[int(lm[29, 1]), int(lm[29, 0])]
    return np.clip(skin * (1.05 - 0.1 * ys[..., None]), 0, 255).astype(np.uint8), lm


def test_a_smooth_face_gets_none():
    img, lm = smooth_face()
    assert al.find_lines(img, lm) == {}
    assert al.age_part(img, lm) is None


def test_forehead_valleys_come_back_as_forehead_lines():
    img, lm = smooth_face()
    frame = FaceFrame.of(lm)
    brow_top = min(to_face(frame, lm[i])[1] for i in range(17, 27))
    drawn = []
    for dy in (0.3, 0.5):
        ends = to_photo(frame, np.array([[-0.45, brow_top - dy], [0.45, brow_top - dy]]))
        cv2.line(img, *[tuple(int(v) for v in np.round(p)) for p in ends], (120, 90, 80), 2,
                 cv2.LINE_AA)
        drawn.append(brow_top - dy)
    found = al.find_lines(img, lm)
    assert set(found) == {"forehead"} and len(found["forehead"]) == 2
    heights = sorted(float(np.median(to_face(frame, p)[:, 1])) for p in found["forehead"])
    np.testing.assert_allclose(heights, sorted(drawn), atol=0.06)
    part = al.age_part(img, lm)
    assert part is not None and [ln.name for ln in part.lines] == ["forehead_1", "forehead_2"]
    # none past the hair: the same lines under a hair mask are gone
    hair = np.zeros(img.shape[:2], bool)
    hair[: int(to_photo(frame, np.array([0.0, brow_top]))[1]), :] = True
    assert al.find_lines(img, lm, keep_out=hair) == {}


def test_the_part_switches_off():
    from pictoon.editor.ops import set_part_on
    from pictoon.protocol.cartoon import Cartoon
    from pictoon.protocol.look import resolve

    img, lm = smooth_face()
    frame = FaceFrame.of(lm)
    brow_top = min(to_face(frame, lm[i])[1] for i in range(17, 27))
    ends = to_photo(frame, np.array([[-0.45, brow_top - 0.4], [0.45, brow_top - 0.4]]))
    cv2.line(img, *[tuple(int(v) for v in np.round(p)) for p in ends], (120, 90, 80), 2,
             cv2.LINE_AA)
    part = al.age_part(img, lm)
    assert part is not None
    cartoon = Cartoon(img.shape[1], img.shape[0], {al.PART: part}, landmarks=lm)
    assert len(resolve(cartoon, fills=False).lines) == 1
    assert resolve(set_part_on(cartoon, al.PART, False), fills=False).lines == []


def test_the_ridge_filter_is_scikit_images_sato():
    """`ridges` stands in for `skimage.filters.sato` (too slow to import per command)."""
    from skimage.filters import sato

    from pictoon.generator.age_lines import ridges

    rng = np.random.default_rng(3)
    grey = cv2.GaussianBlur(rng.random((70, 90)), (0, 0), 1.0)
    for sigma in (1.2, 2.2):
        want = sato(grey, sigmas=[sigma], black_ridges=True, mode="reflect")
        assert np.allclose(ridges(grey, sigma), want, rtol=1e-6, atol=1e-9)


def test_the_face_crop_maps_back_onto_the_photo():
    """`masks.face_crop` (the age lines' and the glasses' resampled face box): the landmarks'
    frame in the crop maps back onto the photo's landmarks, the box stays in the photo, and the
    crop is at the asked inter-ocular distance; a mask cut to it keeps where it lies."""
    from pictoon.generator.masks import face_crop

    pid = "A000361"
    rgb, lm = photo(pid), landmarks(pid)
    crop = face_crop(rgb, lm, 0.2, 1.0, 64.0)
    np.testing.assert_allclose(crop.to_photo(crop.frame.lm), lm, atol=1e-9)
    x0, y0, x1, y1 = crop.box
    assert 0 <= x0 < x1 <= rgb.shape[1] and 0 <= y0 < y1 <= rgb.shape[0]
    assert abs(crop.frame.iod - 64.0) < 1.5
    mask = np.zeros(rgb.shape[:2], bool)
    mask[: round(lm[27, 1])] = True  # above the nose's top
    cut = crop.cut(mask)
    assert cut.shape == crop.grey.shape
    assert cut[0].all() and not cut[-1].any()
