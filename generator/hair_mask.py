"""The hair's segmentation: which pixels of the photo are the head, its hair and a hat.

Hair varies too much for the example-based sketch, so it has its own algorithm (paper,
section 1); this module finds it as masks, and `hair.py` draws their outline. A trained
segmentation model (`person.py`) gives the person; the head's back contour is where the person
ends round the face (the shape model, `hair_model.py`, stands in where the person reaches past
any head). A band just inside the crown gives a hair colour sample and the face (from the
landmarks) a skin sample; unless the band's colour hardly differs from the skin's in hue and
chroma (a bald crown, which may keep hair at both sides), the hair is the person outside the
face nearer the band's colour than skin joined to the face, however far it hangs; a lock beside
the neck that the face's outline cut from it over the cheeks is joined back where it continues
down the band beside them (`_beside_neck`). A hat is told from it (`headwear.py`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from . import strands
from .hair_model import (
    ANGLES,
    CENTRE,
    HairModel,
    angles_of,
    face_xy,
    fit_back,
    radii_to_points,
    to_face,
    to_photo,
)
from .headwear import GRAIN
from .headwear import find as find_headwear
from .line_template import FaceFrame
from .masks import (
    Gauss,
    cheek_sample,
    fill_holes,
    fine_texture,
    forehead_sample,
    poly_mask,
    skin_sample,
)

NEAR = 0.15  # hair pieces this close (iods) to the hair joined to the crown are the same hair
EARS = -0.15
"""Face-frame height of the ears' tops: a bald head's outline is drawn above it."""
SKULL = 0.5
"""A measured head radius farther than this (iods) from the shape model's fit is not the
head's (a hand, a shoulder, someone beside): the fit stands in for it."""
SIDES = ((15, 50), (130, 165))
"""Angles (degrees) of the side bands, above the ears on the image's right and left: where
a balding head keeps its hair."""
HAIR_CONTRAST = 5.3
"""Least `contrast` between the crown band and the skin (and the backdrop) that reads as
hair: on the colour portraits not trained on, the 10 bald crowns measured 2.7-4.9, the
faintest hair (blond, grey, white, a fringe over the forehead) 5.8, then 6.2 and up."""
SIDE_GRAIN = 1.0
"""Least fine texture of each side band, in units of the skin sample's (`masks.fine_texture` at
`headwear.GRAIN`), for it to be side hair: hair is never smoother than the cheeks, while a bald
crown's shaded rim is skin. On the calibration portraits the side bands of real side hair measured
1.13 (W000215's fainter side) to 4.0, the shaded temples of the shaved S001184 0.61 and 0.88."""
SHOULDERS = 2.2
"""Least distance (iods) from the face's midline of the shoulders' outer ends, where the clothes
are sampled: hair over the shoulders hangs nearer the face."""
CLOTHES = 25.0
"""Least Lab distance (8-bit units, lightness counted) of the shoulders' colour from the crown's
for them to be taken as clothes: a dark jacket under grey or brown hair differs by 40 and
more, while the shoulders of hair hanging over them are the hair's colour."""
LOOSE = 0.3
"""How far (iods) outside the person found the hair step takes the person from the framing cut
to the photo (`_loose_person`): hair hanging beside the neck that the black-padded framing left
out lies within it."""
SIDE = 0.5
"""Least distance (iods) from the face's midline of hair joined beside the neck (`_beside_neck`):
what lies nearer is in front of the neck."""
BRIDGE = 0.3
"""Longest gap (iods, down the photo: hair falls plumb) bridged in hair hanging beside the cheeks and the
neck (`_beside_neck`): an earring, strands over the jaw's outline."""
HANG = 0.3
"""How far (iods) below the chin hair joined beside the neck must reach on its side of the face
(`_beside_neck`): a collar met at the jaw is not hanging hair."""
MARGIN = 0.07
"""Width (iods) of the band outside the face's landmark outline that hair joined beside the neck
(`_beside_neck`) leaves out: the jaw's landmarks lie inside its edge, and the skin between,
shaded, read as blond hair from an earring down to a collar."""
GREY_CHROMA = 4.0
"""Most chroma (Lab, 8-bit units: distance of a and b from neutral) of the skin's median colour
for the photo to be read as colourless (a greyscale photo, about 0 after JPEG): there hue and
chroma, which tell hair from a shaded bald crown in colour, are gone, and texture must tell them
(`CROWN_GRAIN`). Colour skin measured 8.5 and up on the development photos."""
CROWN_GRAIN = 1.3
"""Least fine texture of the crown band, in units of the cheeks' (`masks.fine_texture` at
`headwear.GRAIN`), for it to read as hair in a colourless photo whatever its lightness: strands
are grainier than skin. Chosen on greyscale copies of the development photos (the 41 training
portraits, the 173 unreviewed ones, 40 FS2K photos): the 8 bald crowns measured 0.33-1.22, the
crowns with hair that lightness alone took for bald mostly 1.3 and up."""
SHADE = 12.0
"""Lightness counts 1/SHADE as much as colour in `contrast`: a bald crown's rim is shaded
(up to 47 levels darker than the cheeks) but keeps the skin's hue."""


# -- segmentation ----------------------------------------------------------------------------
@dataclass
class Segmentation:
    """What the hair step found: the head against the backdrop, the hair within it, the
    rough back contour (face frame) and whether the crown reads as bald (its hair, if any,
    then the patches round its sides)."""

    head: np.ndarray
    hair: np.ndarray
    back: np.ndarray
    bald: bool
    person: np.ndarray | None = None  # the whole person (None: the head alone)
    headwear: np.ndarray | None = None  # a hat's pixels, not in `hair` (None: no hat)


def _face_region(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """The face below the brows (from the landmarks): surely not hair."""
    lm = frame.lm
    brows = lm[17:27] + 0.05 * frame.iod * frame.ey
    return poly_mask(shape, np.vstack([lm[0:17], brows[::-1]]))


def _backdrop_pixels(lab: np.ndarray, frame: FaceFrame, person: np.ndarray) -> np.ndarray:
    """The backdrop's colours (n, 3) in the photo `lab` (h, w, 3): what is not the `person` (h, w
    bool) above the mouth (the photo's top rows where the person fills the picture)."""
    pix = lab[~person & (_face_y(frame, person.shape) < 1.0)]
    if len(pix) < 20:
        pix = lab[: max(2, int(0.05 * lab.shape[0]))].reshape(-1, 3)
    return pix


def _backdrop(lab: np.ndarray, frame: FaceFrame, person: np.ndarray) -> np.ndarray:
    """The backdrop's median colour (`_backdrop_pixels`)."""
    return np.median(_backdrop_pixels(lab, frame, person), axis=0)


def _face_y(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """Each pixel's height in the face frame (inter-ocular distances below the eyes)."""
    return face_xy(frame, shape)[..., 1]


def _ray_radii(not_bg: np.ndarray, frame: FaceFrame, prior: np.ndarray) -> np.ndarray:
    """Per angle, where the head ends: the first radius past 60% of the prior's beyond which
    0.15 iods run mostly over backdrop (NaN where no such place is found)."""
    h, w = not_bg.shape
    r = np.arange(0.4, 3.2, 0.02)
    pts = to_photo(frame, CENTRE + r[None, :, None] * np.stack(
        [np.cos(ANGLES), -np.sin(ANGLES)], axis=1)[:, None, :])
    x, y = np.round(pts[..., 0]).astype(int), np.round(pts[..., 1]).astype(int)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    head = np.where(inside, not_bg[np.clip(y, 0, h - 1), np.clip(x, 0, w - 1)], False)
    k = 8  # 0.16 iod
    ahead = np.stack([np.convolve(row.astype(float), np.ones(k) / k, "full")[k - 1:]
                      for row in head])  # share of head in the next k samples
    out = np.full(len(ANGLES), np.nan)
    for i in range(len(ANGLES)):
        ok = np.flatnonzero((r > 0.6 * prior[i]) & (ahead[i] < 0.2))
        if len(ok):
            out[i] = r[ok[0]]
    return out


def segment(rgb: np.ndarray, landmarks: np.ndarray, model: "HairModel | None" = None,
            both: bool = True) -> Segmentation:
    """Head and hair masks of the photo `rgb` (H, W, 3) with face `landmarks` (68, 2).

    The person comes from the segmentation model (`person.py`); the head is that person above the
    jaw's middle, its back contour the radii where it ends (gaps bridged by the shape `model`); hair
    is the person outside the face whose colour is nearer the crown band's than the skin's (and,
    below the jaw, than the clothes'), however far down it hangs; a hat found in it
    (`headwear.find`) is taken out of it into `headwear`, and the hair showing below the hat is
    found as round a bald crown. `both` False: the person from the model's first framing
    alone (`person.segment_person`)."""
    from .person import framings, head_box, joint

    model = model or HairModel.untrained()
    frame = FaceFrame.of(landmarks)
    h, w = rgb.shape[:2]
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.float64)
    face = _face_region(frame, (h, w))
    padded, cut = framings(rgb, head_box(landmarks), both)
    person = _open(joint(padded, cut) >= 0.5, frame) | face
    person = fill_holes(_keep_component(person, frame))
    loose = person if cut is None else _loose_person(cut, person, frame)
    upper = person & (_face_y(frame, (h, w)) < jaw_cut(frame))
    measured = _ray_radii(upper, frame, model.mean)
    fitted = fit_back(model, measured)
    # where the person reaches far past the model's head (a raised hand, someone beside),
    # the model's outline stands in for the measured one
    radii = np.where(np.abs(np.nan_to_num(measured, nan=np.inf) - fitted) < SKULL, measured, fitted)
    back = radii_to_points(np.maximum(radii, 0.3))
    skull = poly_mask((h, w), to_photo(frame, np.vstack([
        radii_to_points(np.maximum(radii + 0.1, 0.3)), [[-2.0, 3.0], [2.0, 3.0]]])))
    backdrop = _backdrop(lab, frame, person)
    hair, bald = _hair_in_head(lab, frame, person, upper & skull, radii, backdrop, loose)
    hat = None
    if not bald:  # a hat is told from the hair it was taken for; the hair keeps the rest
        hat = find_headwear(lab, frame, hair, person, _band(frame, upper & skull, radii, 40, 140),
                   face_xy(frame, (h, w)), upper & skull)
        hat = hat if hat.any() else None
    if hat is not None:  # the hair was the hat's colour: the hair showing below it is found
        skin_s = skin_sample(frame, (h, w)) & upper & skull  # as round a bald crown
        if skin_s.sum() >= 10:
            hair |= _side_hair(lab, frame, upper & skull & ~hat, radii, skin_s,
                               np.median(lab[skin_s], axis=0), backdrop)
        hair &= ~hat
    head = (upper & skull) | hair | (False if hat is None else hat)
    return Segmentation(head, hair, back, bald, person, hat)


def _loose_person(cut: np.ndarray, person: np.ndarray, frame: FaceFrame) -> np.ndarray:
    """The `person` (h, w bool) widened by the model's framing cut to the photo (`cut`, (h, w)
    probability: `person.framings`) within `LOOSE` iods of it: hair hanging beside the neck that
    the black-padded framing left out, where only hair continuing the crown's is taken from it
    (`_beside_neck`)."""
    reach = cv2.dilate(person.astype(np.uint8), strands.disc(LOOSE * frame.iod)).astype(bool)
    return person | (_open(cut >= 0.5, frame) & reach)


def jaw_cut(frame: FaceFrame) -> float:
    """Face-frame height of the jaw's middle: the head is outlined down to it (below come
    neck and clothes), the hair as far as it hangs."""
    return float(to_face(frame, frame.lm[[4, 12]].mean(axis=0))[1])


def contrast(a: np.ndarray, b: np.ndarray) -> float:
    """How different two CIE Lab colours (OpenCV's 8-bit scale) look as materials: the
    distance in hue and chroma, lightness counting only 1/`SHADE` (shading changes it)."""
    d = np.asarray(a, np.float64) - np.asarray(b, np.float64)
    return float(np.hypot(d[0] / SHADE, np.hypot(d[1], d[2])))


def _contrasts(lab: np.ndarray, colour: np.ndarray) -> np.ndarray:
    """`contrast` (h, w) of each pixel of the photo `lab` (h, w, 3) from the Lab `colour` (3,)."""
    d = lab - np.asarray(colour, np.float64)
    return np.hypot(d[..., 0] / SHADE, np.hypot(d[..., 1], d[..., 2]))


def _band(frame: FaceFrame, head: np.ndarray, radii: np.ndarray, lo: float, hi: float
          ) -> np.ndarray:
    """The head's pixels just inside its back contour between two angles (degrees)."""
    up = (ANGLES > np.deg2rad(lo)) & (ANGLES < np.deg2rad(hi))
    outer = to_photo(frame, radii_to_points(np.maximum(radii - 0.06, 0.3)))
    inner = to_photo(frame, radii_to_points(np.maximum(radii - 0.3, 0.2)))
    return poly_mask(head.shape, np.vstack([outer[up], inner[up][::-1]])) & head


def _is_hair(lab: np.ndarray, band: np.ndarray, skin: np.ndarray, backdrop: np.ndarray | None,
             grain: float = 0.0) -> bool:
    """Whether a band (h, w bool) of the photo `lab` (h, w, 3) reads as hair: its median colour
    differs from the `skin`'s (3,) and (unless None) the `backdrop`'s (3,); or, in a colourless
    photo (`colourless`), it is `grain` (its fine texture in units of the cheeks') at least
    `CROWN_GRAIN` and differs from the backdrop."""
    if band.sum() < 10:
        return False
    mid = np.median(lab[band], axis=0)
    others = [skin] if backdrop is None else [skin, backdrop]
    if min(contrast(mid, c) for c in others) >= HAIR_CONTRAST:
        return True
    return colourless(skin) and grain >= CROWN_GRAIN and (
        backdrop is None or contrast(mid, backdrop) >= HAIR_CONTRAST)


def colourless(skin: np.ndarray) -> bool:
    """Whether the skin's median Lab colour `skin` (3,) has no chroma to speak of (under
    `GREY_CHROMA`): a greyscale photo, where grey or white hair differs from the skin only in
    lightness and texture."""
    return bool(np.hypot(skin[1] - 128.0, skin[2] - 128.0) < GREY_CHROMA)


def _grain(lab: np.ndarray, frame: FaceFrame, band: np.ndarray, cheeks: np.ndarray) -> float:
    """The fine texture (`masks.fine_texture` at `headwear.GRAIN`) of `band` (h, w bool) in units of
    the `cheeks`' (h, w bool) in the photo `lab` (h, w, 3): above 1 grainier than the skin."""
    if band.sum() < 10 or cheeks.sum() < 10:
        return 0.0
    skin = fine_texture(lab[..., 0], cheeks, frame.iod, GRAIN)
    return fine_texture(lab[..., 0], band, frame.iod, GRAIN) / max(skin, 1e-6)


def _hair_in_head(lab: np.ndarray, frame: FaceFrame, person: np.ndarray, head: np.ndarray,
                  radii: np.ndarray, backdrop: np.ndarray, loose: np.ndarray | None = None
                  ) -> tuple[np.ndarray, bool]:
    """Hair pixels of the person: nearer the crown band's colour than the skin's (below the
    jaw's middle also than the clothes' — the chest's and, where they differ from the crown's,
    the shoulders' — and never in front of the neck), the piece joined to the hair above the
    brows.

    The head is bald when the band's median colour is hardly different from the skin's (a
    bald crown, its rim shaded darker): medians in fixed units, not the skin's own spread,
    which glasses, a fringe over the forehead or deep wrinkles widen so far that blond, white
    and even dark hair fell inside it. The backdrop no longer counts for the crown: the band
    lies inside the person mask, and dark hair on a dark backdrop read as bald. A bald crown
    keeps the hair round its sides (`_side_hair`) where both side bands read as hair (and
    differ from the backdrop too). Hair hanging beside the neck joins it through the band
    beside the cheeks (`_beside_neck`, from the `loose` person, default `person`)."""
    shape = head.shape
    band = _band(frame, head, radii, 40, 140)
    skin_s = skin_sample(frame, shape) & head
    if band.sum() < 10 or skin_s.sum() < 10:
        return np.zeros_like(head), True
    skin = np.median(lab[skin_s], axis=0)
    grain = _grain(lab, frame, band, cheek_sample(frame, shape) & head) if colourless(skin) else 0.0
    if not _is_hair(lab, band, skin, None, grain):
        return _side_hair(lab, frame, head, radii, skin_s, skin, backdrop), True
    hair_ll = Gauss(lab[band]).loglik(lab)
    near = hair_ll > Gauss(lab[_skin_sample(lab, frame, head, band)]).loglik(lab)
    f = face_xy(frame, shape)
    low = f[..., 1] >= jaw_cut(frame)
    chin = to_face(frame, frame.lm[8])[1]
    front, ends = _clothes(lab, frame, person, f, np.median(lab[band], axis=0))
    if front is not None:
        near &= ~low | (hair_ll > Gauss(lab[front]).loglik(lab))
    if ends is not None:  # a jacket below the chin; a dark one from the jaw's middle down,
        # where it sits beside a bearded jaw (A000014): hair beside the jaw lighter than the
        # jacket (a lock over a light blouse, B001228) stays
        dark = np.median(lab[ends][:, 0]) < np.median(lab[band][:, 0])
        near &= (f[..., 1] <= (jaw_cut(frame) if dark else chin)) | (
            hair_ll > Gauss(lab[ends]).loglik(lab))
    jaw = to_face(frame, frame.lm[[5, 11]])[:, 0]
    neck = low & (f[..., 0] > jaw[0] + 0.1) & (f[..., 0] < jaw[1] - 0.1)
    face = _face_region(frame, shape)
    skinlike = _attached(_open((person & ~near) | face, frame, 0.06), face)
    hair = person & ~face & ~neck & (near | (head & ~skinlike)) & (head | low)
    hair = _hanging(_open(hair, frame, 0.06), int(np.ceil(frame.lm[8, 1])))
    main = _keep_component(hair, frame)
    joined = _pieces_near(hair & ~main, main, frame)
    if joined.any():  # bridged to the hair by the person's pixels beside the face, one piece
        hair = main | joined | (_close(main | joined, frame, NEAR) & person & ~face)
        main = _keep_component(hair, frame)
    strands_ok = _grainy(lab[..., 0], frame, cheek_sample(frame, shape) & head)
    rim = cv2.dilate(face.astype(np.uint8), strands.disc(MARGIN * frame.iod)).astype(bool)
    beside = (person if loose is None else loose) & ~rim & ~neck & near & strands_ok & (
        _backdrop_model(lab, frame, person).loglik(lab) < hair_ll) & (
        _contrasts(lab, np.median(lab[band], axis=0)) < _contrasts(lab, skin)) & (
        not colourless(skin))  # without colour a collar or the backdrop passes for a lock
    hair = fill_holes(_beside_neck(main, beside, frame, f,
                                   (person if loose is None else loose) & ~rim & ~neck))
    if hair.sum() < (0.25 * frame.iod) ** 2:
        return np.zeros_like(head), True
    return hair, False


def _grainy(grey: np.ndarray, frame: FaceFrame, skin: np.ndarray) -> np.ndarray:
    """(h, w bool) where the photo `grey` (h, w; Lab's L) is no smoother nearby (within about
    `BRIDGE` iods) than the `skin` sample (h, w bool) at the strands' scale (`headwear.GRAIN`,
    `SIDE_GRAIN`): hair hanging in strands, not shaded skin of the neck or smooth cloth."""
    hp = grey - cv2.GaussianBlur(grey, (0, 0), max(0.7, GRAIN * frame.iod))
    local = np.sqrt(cv2.GaussianBlur(hp ** 2, (0, 0), max(1.0, 2 * GRAIN * frame.iod)))
    if skin.sum() < 10:
        return np.ones(grey.shape, bool)
    return local >= SIDE_GRAIN * float(np.sqrt(np.median(hp[skin] ** 2)))


def _backdrop_model(lab: np.ndarray, frame: FaceFrame, person: np.ndarray) -> Gauss:
    """A colour model (`Gauss`) of the backdrop round the head (`_backdrop_pixels`, every
    pixel up to 20000 of them)."""
    pix = _backdrop_pixels(lab, frame, person)
    return Gauss(pix[:: max(1, len(pix) // 20000)])


def _beside_neck(main: np.ndarray, beside: np.ndarray, frame: FaceFrame, f: np.ndarray,
                 within: np.ndarray | None = None) -> np.ndarray:
    """The hair `main` (h, w bool) with the hair hanging from it beside the neck: the pixels of
    `beside` (h, w bool: the person's, hair-coloured, strand-textured, outside the face and the
    neck) at the sides of the face (outside `SIDE` iods of its midline, from the ears' tops down,
    within `SHOULDERS` of it), whose gaps down the photo (hair falls plumb) up to `BRIDGE` iods
    are bridged (a lock over an earring, strands over the jaw), the piece joined to `main` and
    hanging from it (`_hanging`: no wider spread over the shoulders). `f` (h, w, 2) is each
    pixel's face-frame place. A short crop ends above the ears, so clothes of its colour below
    the jaw are never joined to it; long hair continues down through the cheeks' band. The lock
    joined is closed over its strands' gaps (`NEAR`) within `within` (h, w bool; None: not), and
    hangs from the hair there, on each side only where it hangs `HANG` past the chin."""
    x, y = np.abs(f[..., 0]), f[..., 1]
    room = (x > SIDE) & (x < SHOULDERS) & (y > EARS)
    side = beside & room
    if not side.any():
        return main
    line = np.ones((max(3, int(round(BRIDGE * frame.iod))), 1), np.uint8)  # hair falls plumb
    grown = cv2.morphologyEx((side | main).astype(np.uint8), cv2.MORPH_CLOSE, line,
                             borderType=cv2.BORDER_CONSTANT, borderValue=0).astype(bool)
    grown = (grown | side | main) & (room | main)  # (past the border is no hair: the closing
    # there also ate the lock's own last rows, so a lock to the photo's bottom stopped short)
    top = int(np.ceil(frame.lm[8, 1]))
    anchor = main if within is None else main & within
    lock = _attached(_hanging(grown, top), anchor) & ~main
    if within is not None and lock.any():  # the strands' gaps closed: the lock as a whole
        lock = _hanging(main | (_close(lock, frame, NEAR) & within & room), top)
        lock = _attached(lock, anchor) & ~main
    chin = to_face(frame, frame.lm[8])[1]
    for side in (f[..., 0] < 0, f[..., 0] >= 0):  # what hangs no lower is no lock (a collar)
        if not (lock & side & (y > chin + HANG)).any():
            lock &= ~side
    return main | lock


def _skin_sample(lab: np.ndarray, frame: FaceFrame, head: np.ndarray, band: np.ndarray
                 ) -> np.ndarray:
    """The skin sample (`masks.skin_sample`) within `head`, less its forehead strip where that
    strip reads as a fringe: its median colour nearer the crown `band`'s than the cheeks', and
    no smoother than the cheeks (`SIDE_GRAIN`: a bare forehead under grey hair is nearer the
    grey than the ruddier cheeks, but as smooth as they are). A fringe taken for skin made
    the skin's colour model span the hair, and the fringe was then skin. Only that model
    leaves it out: whether the crown is bald is judged on the whole sample, as calibrated."""
    cheeks = cheek_sample(frame, head.shape) & head
    fore = forehead_sample(frame, head.shape) & head
    if band.sum() < 10 or cheeks.sum() < 10 or fore.sum() < 10:
        return cheeks | fore
    mid = np.median(lab[fore], axis=0)
    nearer = np.linalg.norm(mid - np.median(lab[band], axis=0)) < np.linalg.norm(
        mid - np.median(lab[cheeks], axis=0))
    grain = [fine_texture(lab[..., 0], m, frame.iod, GRAIN) for m in (fore, cheeks)]
    return cheeks if nearer and grain[0] >= SIDE_GRAIN * grain[1] else cheeks | fore


def _clothes(lab: np.ndarray, frame: FaceFrame, person: np.ndarray, f: np.ndarray,
             hair: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Samples (h, w bool masks) of the clothes below the chin of the photo `lab` (h, w, 3), whose
    face-frame places are `f` (h, w, 2): the front (a shirt, a blouse) and, where they differ
    from the crown's colour `hair` (3,) by `CLOTHES` in Lab, the shoulders' outer ends (a
    jacket, which the front's shirt does not stand for); None for one with under 20 pixels."""
    chin = to_face(frame, frame.lm[8])[1]
    below = person & (f[..., 1] > chin + 0.5)
    front = below & (f[..., 1] > chin + 0.8) & (np.abs(f[..., 0]) < 1.0)
    ends = below & (np.abs(f[..., 0]) > SHOULDERS)
    jacket = ends.sum() >= 20 and np.linalg.norm(np.median(lab[ends], axis=0) - hair) >= CLOTHES
    return front if front.sum() >= 20 else None, ends if jacket else None


def _side_hair(lab: np.ndarray, frame: FaceFrame, head: np.ndarray, radii: np.ndarray,
               skin_s: np.ndarray, skin: np.ndarray, backdrop: np.ndarray) -> np.ndarray:
    """Hair round a bald crown: a patch at each side, each the pixels nearer its side band's
    colour than the skin's on that side of the head (within 20 degrees of straight up; the
    piece touching the band). None unless both bands read as hair: one dark band alone is
    the shaded rim of a bald head, and side hair grows on both sides; nor where either band is
    smoother than the skin (`SIDE_GRAIN`): a rim shaded on both sides (H000324's reddish
    patches up the crown, S001184's temples under a cap)."""
    shape = head.shape
    candidates = head & ~_face_region(frame, shape)
    bands = [_band(frame, candidates, radii, lo, hi) for lo, hi in SIDES]
    out = np.zeros(shape, bool)
    grains = [_grain(lab, frame, b, skin_s) for b in bands]
    if not all(_is_hair(lab, b, skin, backdrop) for b in bands):
        return out
    if min(grains) < SIDE_GRAIN:
        return out  # a shaded rim, as smooth as the skin
    skin_g = Gauss(lab[skin_s])
    ys, xs = np.mgrid[:shape[0], :shape[1]]
    ang = np.degrees(angles_of(to_face(frame, np.stack([xs, ys], axis=-1))))
    for band, side in zip(bands, (ang < 70, ang > 110)):
        near = Gauss(lab[band]).loglik(lab) > skin_g.loglik(lab)
        patch = _open(candidates & side & near, frame)
        n, lab_cc = cv2.connectedComponents(patch.astype(np.uint8), connectivity=8)
        touching = np.bincount(lab_cc[band & patch], minlength=n)
        touching[0] = 0
        if touching.max() > 0:
            out |= fill_holes(lab_cc == int(np.argmax(touching)))
    return out if out.sum() >= (0.25 * frame.iod) ** 2 else np.zeros(shape, bool)


# -- masks' morphology and pieces ------------------------------------------------------------
def _open(mask: np.ndarray, frame: FaceFrame, size: float = 0.04) -> np.ndarray:
    """Morphological opening by a disc of radius `size` iods: specks and hair-thin spurs
    (or bridges) go before the outline is traced."""
    return cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN,
                            strands.disc(size * frame.iod)).astype(bool)


def _close(mask: np.ndarray, frame: FaceFrame, size: float) -> np.ndarray:
    """Morphological closing by a disc of radius `size` iods: gaps narrower than it bridged."""
    return cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE,
                            strands.disc(size * frame.iod)).astype(bool)


def _keep_component(mask: np.ndarray, frame: FaceFrame) -> np.ndarray:
    """The largest connected piece that reaches above the brows."""
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    brow_y = frame.lm[17:27, 1].min()
    best, size = 0, 0
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_TOP] < brow_y and stats[i, cv2.CC_STAT_AREA] > size:
            best, size = i, stats[i, cv2.CC_STAT_AREA]
    return lab == best if best else np.zeros_like(mask, dtype=bool)


def _pieces_near(pieces: np.ndarray, main: np.ndarray, frame: FaceFrame) -> np.ndarray:
    """The pieces of `pieces` (not tiny) within `NEAR` iods of `main`: a lock hanging beside
    the jaw that the face's outline and the opening cut from the hair above by a few pixels
    (the jaw landmarks move that much with the face's box) is still the same hair."""
    reach = cv2.dilate(main.astype(np.uint8), strands.disc(NEAR * frame.iod)).astype(bool)
    n, cc, stats, _ = cv2.connectedComponentsWithStats(pieces.astype(np.uint8), connectivity=8)
    near = np.zeros(n, bool)
    near[np.unique(cc[reach & pieces])] = True
    near &= stats[:, cv2.CC_STAT_AREA] >= (0.1 * frame.iod) ** 2
    near[0] = False
    return near[cc]


def _hanging(mask: np.ndarray, top: int) -> np.ndarray:
    """Below row `top`, the mask kept where it hangs from the row above, spreading at most
    one pixel sideways per row (45 degrees): hair falls, and where it meets clothes of its
    colour the clothes' wider spread over the shoulders is cut off."""
    out = mask.copy()
    k = np.ones((1, 3), np.uint8)
    for y in range(max(top, 1), mask.shape[0]):
        out[y] &= cv2.dilate(out[y - 1:y].astype(np.uint8), k)[0].astype(bool)
    return out


def _attached(mask: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """The pieces of `mask` that touch `seed`: skin joined to the face (forehead, temples,
    ears), not a highlight in the hair that merely looks like skin."""
    n, cc = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    keep = np.unique(cc[seed & mask])
    return np.isin(cc, keep[keep > 0])
