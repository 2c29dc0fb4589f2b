"""Ornaments worn on the hair (a flower crown, a headband, a tiara): the hair whole under them.

`headwear.find` keeps an ornament's own pixels only (`headwear.ornament`: the hair shows
between its pieces, where a hat covers the crown), but the hair mask it was found in
is already wrong: the crown band's colour that `hair_mask.segment` took for the hair's was the
flowers'. Here the photo is segmented again with the ornament painted out (OpenCV's Telea
inpainting from the hair and backdrop round it), so the hair is found as it is without it; the
ornament stays head-wear, drawn over that hair (`hair.outline_part` outlines hair and ornament
as one head of hair, never a bald patch under it).

Where the person model's head-and-shoulders box reaches past the photo (a tight crop), its
second framing (the box cut to the photo's frame, `person.segment_person`) leaves out much of
an ornament atop the head at the photo's top: the person mask then ends below the flowers, and
neither they nor the hair under them are found. There the ornament is looked for in the
segmentation from the first framing alone, and the hair under it in the photo painted out
the same way (painted out, its place reads as backdrop to the cut framing too); the person
stays the one from both framings, with the ornament added.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import cv2
import numpy as np

from pictoon.protocol.cartoon import Part
from pictoon.protocol.look import ORNAMENT, piece_kind

from . import hair_mask, hair_model, light, strands
from .colours import inner, lab_hex
from .headwear import UNLIKE, ornament, vivid_pixels
from .line_template import FaceFrame
from .masks import poly_mask, skin_sample
from .person import head_box

if TYPE_CHECKING:
    from .hair_mask import Segmentation
    from .hair_model import HairModel

CROWNED = 0.6
"""Least area (iods squared) of the colourful pixels above the brows (`_crowned`) for a tight
crop with no ornament found to be segmented again from the first framing alone: flower crowns
painted on the 81 training and test portraits (the tests' nine discs) measured 1.04-1.58, the
plain portraits at most 0.29; 27 of FS2K's 356 photos reach it (colourful hats and backdrops).
Chosen without H000067 and B000611, the test's photos."""
PAINT_OUT = 0.04
"""How far (iods) past the ornament's edge the photo is painted out too: its antialiased rim
and shadow would otherwise seed the inpainting with its colours."""


def worn_on_hair(seg: "Segmentation", landmarks: np.ndarray) -> bool:
    """Whether the segmentation `seg` of the face with `landmarks` (68, 2) holds head-wear that
    is an ornament (`headwear.ornament`)."""
    if seg.headwear is None or seg.person is None:
        return False
    return ornament(seg.headwear, hair_model.face_xy(FaceFrame.of(landmarks), seg.head.shape))


def rehair(photo: np.ndarray, seg: "Segmentation", landmarks: np.ndarray,
           model: "HairModel | None") -> "Segmentation":
    """`seg` (of the photo `photo` (h, w, 3) with `landmarks` (68, 2), by `hair_mask.segment` with
    `model`) with the hair found again under an ornament, the ornament its head-wear; `seg`
    itself where there is no ornament."""
    both = True  # the person from both of the model's framings
    if not worn_on_hair(seg, landmarks):
        if (seg.person is None or not _past_photo(photo.shape[:2], landmarks)
                or not _crowned(photo, seg, landmarks)):
            return seg
        first = hair_mask.segment(photo, landmarks, model, both=False)
        if not worn_on_hair(first, landmarks):
            return seg
        assert first.headwear is not None
        seg, both = replace(first, person=seg.person | first.headwear), False
    assert seg.headwear is not None and seg.person is not None
    iod = FaceFrame.of(landmarks).iod
    out = cv2.dilate(seg.headwear.astype(np.uint8), strands.disc(PAINT_OUT * iod))
    # painted out, the ornament's place reads as backdrop to the cut framing as well
    again = hair_mask.segment(cv2.inpaint(photo, out, max(3.0, 0.1 * iod), cv2.INPAINT_TELEA),
                         landmarks, model, both)
    rim = out > 0  # the hair's colour is sampled from the photo: off the ornament's rim too
    return replace(again, hair=again.hair & ~rim, headwear=seg.headwear, person=seg.person,
                   head=again.head | seg.headwear)


def piece_colours(photo: np.ndarray, seg: "Segmentation", part: Part, landmarks: np.ndarray,
                  correction: light.Correction) -> dict[str, str]:
    """Each piece's own colour (`#rrggbb` by its fill kind, `look.piece_kind`) of the ornament
    `part` (the `headwear` part of fill kind `ornament`, in the photo's pixels) found in the
    segmentation `seg` of the photo `photo` (h, w, 3 RGB) with `landmarks` (68, 2): the median
    of the head-wear's pixels inside each piece's outline, off its rim, under the photo's light
    `correction` as the other fills are (`colours.photo_colours`). A crown of red, pink, white
    and yellow flowers is drawn so, not all in its median's red. Empty for a hat."""
    if part.fill != ORNAMENT or seg.headwear is None:
        return {}
    frame = FaceFrame.of(landmarks)
    lab = correction.lab(photo)
    out = {}
    for line in part.lines:
        piece = inner(poly_mask(seg.headwear.shape, line.points) & seg.headwear, frame)
        if piece.sum() >= 10:
            out[piece_kind(line.name)] = lab_hex(np.median(lab[piece], axis=0))
    return out


def _past_photo(shape: tuple[int, int], landmarks: np.ndarray) -> bool:
    """Whether the person model's box round the face with `landmarks` (68, 2) reaches past a
    photo of `shape` (h, w): the model is shown two framings (`person.segment_person`)."""
    x0, y0, x1, y1 = head_box(landmarks)
    return x0 < 0 or y0 < 0 or x1 > shape[1] or y1 > shape[0]


def _crowned(photo: np.ndarray, seg: "Segmentation", landmarks: np.ndarray) -> bool:
    """Whether the photo `photo` (h, w, 3) with `landmarks` (68, 2) and its segmentation `seg`
    holds `CROWNED` iods squared of colourful pixels in the band above the brows round the
    crown (0.4-3 iods above the eyes, 2 iods each side of the middle): beyond hair's chroma and
    unlike the skin (`headwear.vivid_pixels`, as the ornament cue), and unlike the hair's own colour
    there (Lab distance over `headwear.UNLIKE` from its median) - a cheap test on the photo
    before segmenting it again."""
    frame = FaceFrame.of(landmarks)
    f = hair_model.face_xy(frame, photo.shape[:2])
    band = (f[..., 1] < -0.4) & (f[..., 1] > -3.0) & (np.abs(f[..., 0]) < 2.0)
    own = seg.hair & (f[..., 1] < -0.4)
    lab = _lab_of(photo, band | own | skin_sample(frame, band.shape))
    vivid = vivid_pixels(lab, frame, band)
    if own.sum() >= 10:
        vivid &= np.linalg.norm(lab - np.median(lab[own], axis=0), axis=-1) > UNLIKE
    return bool(vivid.sum() >= CROWNED * frame.iod ** 2)


def _lab_of(photo: np.ndarray, need: np.ndarray) -> np.ndarray:
    """The photo `photo` (h, w, 3 RGB) in 8-bit Lab (h, w, 3 float), converted at the pixels
    `need` (h, w bool) only, zero elsewhere: the gate runs on every tight crop, and most of the
    photo (the backdrop, the clothes) is none of the band's, the hair's or the skin's."""
    lab = np.zeros(photo.shape, np.float64)
    if need.any():
        lab[need] = cv2.cvtColor(photo[need].reshape(-1, 1, 3), cv2.COLOR_RGB2LAB).reshape(-1, 3)
    return lab
