"""Ornaments worn on the hair (a flower crown, a headband, a tiara): the hair whole under them.

`headwear.find` keeps an ornament's own pixels only (`headwear.ornament`: the hair shows
between its pieces, where a hat covers the crown), but the hair mask it was found in
is already wrong: the crown band's colour that `hair.segment` took for the hair's was the
flowers'. Here the photo is segmented again with the ornament painted out (OpenCV's Telea
inpainting from the hair and backdrop round it), so the hair is found as it is without it; the
ornament stays head-wear, drawn over that hair (`hair.outline_part` outlines hair and ornament
as one head of hair, never a bald patch under it).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import cv2
import numpy as np

from . import hair, strands
from .headwear import ornament
from .line_template import FaceFrame

if TYPE_CHECKING:
    from .hair import HairModel, Segmentation

PAINT_OUT = 0.04
"""How far (iods) past the ornament's edge the photo is painted out too: its antialiased rim
and shadow would otherwise seed the inpainting with its colours."""


def worn_on_hair(seg: "Segmentation", landmarks: np.ndarray) -> bool:
    """Whether the segmentation `seg` of the face with `landmarks` (68, 2) holds head-wear that
    is an ornament (`headwear.ornament`)."""
    if seg.headwear is None or seg.person is None:
        return False
    return ornament(seg.headwear, hair._face_xy(FaceFrame.of(landmarks), seg.head.shape))


def rehair(photo: np.ndarray, seg: "Segmentation", landmarks: np.ndarray,
           model: "HairModel | None") -> "Segmentation":
    """`seg` (of the photo `photo` (h, w, 3) with `landmarks` (68, 2), by `hair.segment` with
    `model`) with the hair found again under an ornament, the ornament its head-wear; `seg`
    itself where there is no ornament."""
    if not worn_on_hair(seg, landmarks):
        return seg
    assert seg.headwear is not None and seg.person is not None
    iod = FaceFrame.of(landmarks).iod
    out = cv2.dilate(seg.headwear.astype(np.uint8), strands.disc(PAINT_OUT * iod))
    again = hair.segment(cv2.inpaint(photo, out, max(3.0, 0.1 * iod), cv2.INPAINT_TELEA),
                         landmarks, model)
    rim = out > 0  # the hair's colour is sampled from the photo: off the ornament's rim too
    return replace(again, hair=again.hair & ~rim, headwear=seg.headwear, person=seg.person,
                   head=again.head | seg.headwear)
