"""Hair: the person's segmentation, a shape model of the head's back contour, colour
classification, and a simplified outline (`masks.py`); a hat is told from it (`headwear.py`).

Hair varies too much for the example-based sketch, so it has its own algorithm (paper,
section 1). A trained segmentation model (`person.py`) gives the person; the head's back
contour is where the person ends round the face (a trained shape model stands in where the
person reaches past any head). A band just inside the crown gives a hair colour sample and
the face (from the landmarks) a skin sample; unless the band's colour hardly differs from
the skin's in hue and chroma (a bald crown, which may keep hair at both sides), the hair is
the person outside the face nearer the band's colour than skin joined to the face, however
far it hangs; a lock beside the neck that the face's outline cut from it over the cheeks is
joined back where it continues down the band beside them (`_beside_neck`). Its jagged
outline is simplified so small spurs go and large corners stay, and cut into `back` and
`fringe`.

Contours live in the *face frame*: origin at the eye midpoint, x along the eyes, y down, unit
one inter-ocular distance; the back contour is a radius per fixed angle around `CENTRE`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from . import strands
from .headwear import GRAIN, headwear_part, ornament
from .headwear import find as find_headwear
from .line_template import FaceFrame
from .masks import (
    SPUR,
    WIDTH,
    Gauss,
    cheek_sample,
    corner_splits,
    fill_holes,
    fine_texture,
    forehead_sample,
    outline,
    past_border,
    poly_mask,
    simplify,
    skin_sample,
)

ANGLES = np.deg2rad(np.linspace(-25, 205, 47))
"""Directions of the back contour's radii, image right (0) over the crown (90) to the left."""
CENTRE = np.array([0.0, 0.35])
"""The radii's origin in the face frame: a little below the eyes, near the head's middle."""
DEFAULT_RADII = (1.4, 2.3)  # untrained model: an ellipse, half-width and height
NEAR = 0.15  # hair pieces this close (iods) to the hair joined to the crown are the same hair
MIN_EXTRA = 1.0  # a line's further pieces shorter than this (iods) are dropped: notches,
                 # curls and earrings along the hairline, which would end in small loops
EARS = -0.15
"""Face-frame height of the ears' tops: a bald head's outline is drawn above it."""
SKULL = 0.5
"""A measured head radius farther than this (iods) from the shape model's fit is not the
head's (a hand, a shoulder, someone beside): the fit stands in for it."""
SIDE_HAIRLINE = EARS - 0.15
"""The hairline of the hair round a bald crown is drawn above this height: its region then
closes above the ear, where the head's outline turns out round it."""
UNDER_HAT = 0.3
"""Least length (iods) of a piece of hair's outline against the backdrop for it to be outlined
below a hat on one side of the face: hair between a brim and the ear shows there for less than
an iod. A piece across the face needs an iod, as a whole head's `back` does (a visor's shadow
over the brows is no fringe)."""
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


# -- frames ----------------------------------------------------------------------------------
def to_face(frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    """Photo points `pts` (..., 2) in the face `frame`: centred between the eyes, along and across
    the eye line, in inter-ocular distances."""
    d = np.asarray(pts, np.float64) - frame.mid
    return np.stack([d @ frame.ex, d @ frame.ey], axis=-1) / frame.iod


def to_photo(frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    """Face-frame points `pts` (..., 2) back in the photo's pixels (the inverse of `to_face`)."""
    p = np.asarray(pts, np.float64)
    return frame.mid + frame.iod * (p[..., :1] * frame.ex + p[..., 1:] * frame.ey)


def radii_to_points(radii: np.ndarray) -> np.ndarray:
    """Face-frame points of a back contour given as radii along `ANGLES`."""
    return CENTRE + radii[:, None] * np.stack([np.cos(ANGLES), -np.sin(ANGLES)], axis=1)


def angles_of(pts: np.ndarray) -> np.ndarray:
    """Angles (radians) of face-frame points `pts` (n, 2) round `CENTRE`, as `ANGLES` counts them:
    from straight down on the image's right (-90°) over the crown (90°) to straight down again."""
    d = np.asarray(pts, np.float64) - CENTRE
    ang = np.arctan2(-d[..., 1], d[..., 0])
    return np.where(ang < np.deg2rad(-90), ang + 2 * np.pi, ang)


def points_to_radii(pts: np.ndarray, missing: float | None = None) -> np.ndarray:
    """Radii along `ANGLES` of the face-frame outline `pts` (n, 2), `missing` (e.g. NaN) where a ray
    passes beyond its ends (None: the end radius is kept)."""
    d = np.asarray(pts, np.float64) - CENTRE
    ang = angles_of(pts)
    r = np.hypot(d[:, 0], d[:, 1])
    order = np.argsort(ang)
    ang, r = ang[order], r[order]
    return np.interp(ANGLES, ang, r, left=missing, right=missing)


# -- the shape model -------------------------------------------------------------------------
@dataclass
class HairModel:
    """PCA of back-contour radii (face frame): mean, modes (k, n), their variances."""

    mean: np.ndarray
    modes: np.ndarray
    variances: np.ndarray
    n_train: int = 0

    @classmethod
    def untrained(cls) -> "HairModel":
        """The model before training: an ellipse of DEFAULT_RADII and no modes."""
        a, b = DEFAULT_RADII
        r = a * b / np.hypot(b * np.cos(ANGLES), a * np.sin(ANGLES))
        return cls(r, np.zeros((0, len(ANGLES))), np.zeros(0))

    def contour(self, coeffs: np.ndarray | None = None) -> np.ndarray:
        """The hair outline (face frame) for mode coefficients `coeffs` (k,); the mean outline
        without them."""
        r = self.mean if coeffs is None or not len(coeffs) else self.mean + coeffs @ self.modes
        return radii_to_points(np.maximum(r, 0.3))

    def to_dict(self) -> dict[str, Any]:
        """The model as JSON (stored in a style's header)."""
        return {"mean": self.mean.tolist(), "modes": self.modes.tolist(),
                "variances": self.variances.tolist(), "n_train": self.n_train}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "HairModel":
        """The model stored in a style's header `d`."""
        return cls(np.array(d["mean"], float), np.array(d["modes"], float).reshape(-1, len(ANGLES)),
                   np.array(d["variances"], float), int(d.get("n_train", 0)))


def fit_hair_model(landmarks_list: Sequence[np.ndarray], hair_parts: Sequence[Part | None],
                   modes: int = 4) -> HairModel:
    """PCA (`modes` modes) over the training drawings' hair outlines `hair_parts` (their outer
    `back` strokes), each in the face frame of its `landmarks_list` entry (68, 2). Drawings
    without hair do not count; too few leave the untrained ellipse. The outline alone is the
    model: colours are sampled from each photo when it is cartoonized."""
    rows = []
    for lm, part in zip(landmarks_list, hair_parts):
        if part is None:
            continue
        pts = [ln.points for ln in part.lines if ln.name.startswith("back") and ln.on]
        if not pts:
            continue
        r = points_to_radii(to_face(FaceFrame.of(lm), np.vstack(pts)), np.nan)
        if np.isfinite(r).mean() > 0.5:
            ok = np.isfinite(r)
            rows.append(np.interp(np.arange(len(r)), np.flatnonzero(ok), r[ok]))
    if len(rows) < 3:
        return HairModel.untrained()
    x = np.array(rows)
    mean = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    k = min(modes, len(s))
    return HairModel(mean, vt[:k], s[:k] ** 2 / max(len(x) - 1, 1), len(x))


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


def face_xy(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """Each pixel's place in the face frame (h, w, 2): cuts along the face's own axes, so a
    rolled head is cut as an upright one."""
    ys, xs = np.mgrid[:shape[0], :shape[1]]
    return to_face(frame, np.stack([xs, ys], axis=-1))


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


def fit_back(model: "HairModel", radii: np.ndarray, iod_tol: float = 0.25) -> np.ndarray:
    """The model's back contour nearest the measured radii (the ASM step): ridge-regularised
    mode coefficients, refitted twice without the rays that disagree by more than
    `iod_tol`."""
    ok = np.isfinite(radii)
    if ok.sum() < 5:
        return model.mean.copy()
    if not len(model.modes):  # untrained: the measurement itself, gaps and outliers bridged
        r = np.where(ok, radii, model.mean)
        from scipy.ndimage import median_filter
        return median_filter(r, size=5, mode="nearest")
    b = np.zeros(len(model.modes))
    for _ in range(3):
        a = model.modes[:, ok].T
        rhs = radii[ok] - model.mean[ok]
        reg = np.diag(0.05 ** 2 / np.maximum(model.variances, 1e-6))
        b = np.linalg.solve(a.T @ a + reg, a.T @ rhs)
        lim = 2.5 * np.sqrt(model.variances)
        b = np.clip(b, -lim, lim)
        fit = model.mean + b @ model.modes
        ok = np.isfinite(radii) & (np.abs(np.nan_to_num(radii) - fit) < iod_tol)
        if ok.sum() < 5:
            break
    return model.mean + b @ model.modes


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
    upper = person & (_face_y(frame, (h, w)) < _cut(frame))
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


def _cut(frame: FaceFrame) -> float:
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
    low = f[..., 1] >= _cut(frame)
    chin = to_face(frame, frame.lm[8])[1]
    front, ends = _clothes(lab, frame, person, f, np.median(lab[band], axis=0))
    if front is not None:
        near &= ~low | (hair_ll > Gauss(lab[front]).loglik(lab))
    if ends is not None:  # a jacket below the chin; a dark one from the jaw's middle down,
        # where it sits beside a bearded jaw (A000014): hair beside the jaw lighter than the
        # jacket (a lock over a light blouse, B001228) stays
        dark = np.median(lab[ends][:, 0]) < np.median(lab[band][:, 0])
        near &= (f[..., 1] <= (_cut(frame) if dark else chin)) | (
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


# -- the hair part ---------------------------------------------------------------------------
def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs of True runs of a cyclic flag array, end exclusive (may
    exceed len for a run wrapping round)."""
    n = len(flags)
    if flags.all():
        return [(0, n)]
    start = int(np.argmin(flags))  # a False: runs do not wrap past it
    rolled = np.roll(flags, -start)
    out, i = [], 0
    while i < n:
        if rolled[i]:
            j = i
            while j < n and rolled[j]:
                j += 1
            out.append((start + i, start + j))
            i = j
        else:
            i += 1
    return out


def _normals(c: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Unit normals of a mask's outline points, pointing out of the mask."""
    t = np.roll(c, -2, axis=0) - np.roll(c, 2, axis=0)
    n = np.stack([t[:, 1], -t[:, 0]], axis=1)
    n /= np.maximum(np.hypot(*n.T), 1e-9)[:, None]
    h, w = mask.shape
    test = np.round(c + 2 * n).astype(int)
    inside = (test >= 0).all(axis=1) & (test[:, 0] < w) & (test[:, 1] < h)
    test = np.clip(test, 0, [w - 1, h - 1])  # past the photo's border is outside any mask
    return np.where((inside & mask[test[:, 1], test[:, 0]])[:, None], -n, n)


def _probe(c: np.ndarray, mask: np.ndarray, dist: float) -> np.ndarray:
    """Integer pixels `dist` outside each outline point of `mask` along its outward normal
    (inside for a negative `dist`)."""
    h, w = mask.shape
    return np.clip(np.round(c + dist * _normals(c, mask)).astype(int), 0, [w - 1, h - 1])


def _inward(frame: FaceFrame, c: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Outline points of `mask` facing the face's midline or down: below the jaw, the inner
    side and the ends of hair hanging beside the neck (its hairline, not its silhouette)."""
    n = _normals(c, mask) @ np.stack([frame.ex, frame.ey], axis=1)
    x = to_face(frame, c)[:, 0]
    return (n[:, 0] * np.sign(x) < -0.3) | (n[:, 1] > 0.7)


def _smooth_flags(flags: np.ndarray, k: int) -> np.ndarray:
    """Cyclic majority filter: a few stray pixels do not cut a stroke."""
    idx = (np.arange(len(flags))[:, None] + np.arange(-k, k + 1)[None, :]) % len(flags)
    return flags[idx].mean(axis=1) > 0.5


def _strokes(c: np.ndarray, flags: np.ndarray, name: str, frame: FaceFrame, width: float
             ) -> list[Line]:
    """Lines along the flagged runs of a closed outline, simplified and split at corners:
    the longest, and any other as long as `MIN_EXTRA`."""
    out: list[Line] = []
    runs = sorted(_runs(_smooth_flags(flags, max(2, int(0.08 * frame.iod)))),
                  key=lambda r: r[0] - r[1])
    for a, b in runs:
        if b - a < 0.5 * frame.iod:
            continue
        if out and b - a < MIN_EXTRA * frame.iod:
            continue
        pts = simplify(c[np.arange(a, b) % len(c)], frame.iod)
        if len(pts) >= 2:
            out.append(Line(name if not out else f"{name}_{len(out) + 1}", pts,
                            width=width * frame.iod, taper=(0.25, 0.25),
                            splits=corner_splits(pts, SPUR * frame.iod)))
    return out


def _line(name: str, pts: np.ndarray, frame: FaceFrame, width: float, split: bool = True
          ) -> Line:
    pts = simplify(pts, frame.iod)
    return Line(name, pts, width=width * frame.iod, taper=(0.25, 0.25),
                splits=corner_splits(pts, SPUR * frame.iod) if split else ())


def _hair_arcs(seg: Segmentation, frame: FaceFrame, least: float = 1.0) -> list[Line]:
    """A head of hair as its own outline cut in two: `back`, the longest stretch above the
    chin against the backdrop (or past the photo's top and sides), and `fringe`, the rest —
    where it meets the forehead, the cheeks, the neck and the clothes, and what hangs below
    the chin. Two arcs of one outline: however long the hair, its fill is exactly the hair
    (empty when the outline has no such stretch `least` iods long)."""
    c = outline(seg.hair)
    person = seg.head if seg.person is None else seg.person
    if c is None or len(c) < 8:
        return []
    h, w = person.shape
    probe = _probe(c, seg.hair, max(2.0, 0.06 * frame.iod))
    edge = (c[:, 0] <= 0.5) | (c[:, 0] >= w - 1.5) | (c[:, 1] <= 0.5)
    bottom = c[:, 1] >= h - 1.5
    # the back stops at the chin's height: below it the outer side belongs to the fringe, so
    # the back's two ends sit level at both sides of the face (the skin fill closes over it)
    chin = to_face(frame, frame.lm[8])[1]
    outer = ~bottom & (edge | ~person[probe[:, 1], probe[:, 0]]) & (to_face(frame, c)[:, 1] < chin)
    runs = [r for r in _runs(_smooth_flags(outer, max(2, int(0.15 * frame.iod))))
            if r[1] - r[0] < len(c)]
    if not runs:
        return []
    a, b = max(runs, key=lambda r: r[1] - r[0])
    if b - a < least * frame.iod or len(c) - (b - a) < 0.5 * frame.iod:
        return []
    shape = (h, w)
    back = past_border(c[np.arange(a, b + 1) % len(c)], shape, frame.iod)
    fringe = past_border(c[np.arange(b, a + len(c) + 1) % len(c)], shape, frame.iod)
    # the fringe winds down and back up round hanging hair: one stroke, so the fill's ring
    # (which orders strokes by their angle round the head) takes it whole
    return [_line("back", back, frame, WIDTH),
            _line("fringe", fringe, frame, 0.8 * WIDTH, split=False)]


def outline_part(seg: Segmentation, landmarks: np.ndarray) -> Part | None:
    """The hair part from the segmentation `seg` of the face with `landmarks` (68, 2): `back` (the
    head's silhouette over the crown, and down the sides where hair frames the face) and `fringe`
    (where hair meets the forehead and temples), or round a bald crown `side_left` and
    `side_right` (where each side's patch meets the face)."""
    frame = FaceFrame.of(landmarks)
    if seg.headwear is not None:
        if not ornament(seg.headwear, face_xy(frame, seg.head.shape)):
            return _under_hat(seg, frame)
        worn = cv2.morphologyEx((seg.hair | seg.headwear).astype(np.uint8), cv2.MORPH_CLOSE,
                                strands.disc(0.15 * frame.iod)).astype(bool)
        seg = replace(seg, hair=fill_holes(worn), headwear=None)  # the hair whole under it
    if not seg.bald and seg.person is not None:
        arcs = _hair_arcs(seg, frame)
        if arcs and (_spans_crown(arcs[0].points, frame) or not _one_sided(seg, frame)):
            return Part("hair", arcs, fill="hair")
        if arcs:  # hair down one side of a bare crown: drawn as a bald head's side hair
            seg = replace(seg, bald=True)
    lines: list[Line] = []
    h, w = seg.head.shape
    cut = _cut(frame) - 1.5 / frame.iod
    sil = outline(seg.head)
    if sil is not None:
        probe_in = _probe(sil, seg.head, -max(2.0, 0.06 * frame.iod))
        hair_inside = seg.hair[probe_in[:, 1], probe_in[:, 0]] & ~seg.bald
        yf = to_face(frame, sil)[:, 1]
        low = (yf >= cut) & hair_inside
        drawn = ((yf < EARS) | hair_inside) & ((yf < cut) | low & ~_inward(frame, sil, seg.head))
        lines += _strokes(past_border(sil, (h, w), frame.iod), drawn, "back", frame, WIDTH)
    for name, patch in _patches(seg, frame):
        hl = outline(patch)
        if hl is None:  # pragma: no cover - a patch is a non-empty mask, so it has an outline
            continue
        probe = _probe(hl, patch, max(2.0, 0.06 * frame.iod))
        skin = seg.head[probe[:, 1], probe[:, 0]] & ~seg.hair[probe[:, 1], probe[:, 0]]
        yf = to_face(frame, hl)[:, 1]
        # above the jaw, where hair meets skin; from a little above it down, its inner side
        # and its ends
        skin = np.where(yf < cut, skin, False) | (_inward(frame, hl, patch) & (yf > cut - 0.3))
        hl = past_border(hl, (h, w), frame.iod)
        if name.startswith("side"):  # not round the ears: the face's own lines draw them
            skin &= to_face(frame, hl)[:, 1] < SIDE_HAIRLINE
        lines += _strokes(hl, skin, name, frame, 0.8 * WIDTH)
    return Part("hair", lines, fill="hair") if lines else None


def _under_hat(seg: Segmentation, frame: FaceFrame) -> Part | None:
    """The hair left round a hat: each piece (not tiny, and its `back` at least `UNDER_HAT` long
    beside the face, an iod across it) outlined as a head of hair is, its `back` against the
    backdrop and its inner line where it meets the face, the clothes and the hat, named
    `side_left*`/`side_right*` (the image's) for a piece on one side (so each fills its own
    region) or `fringe` for one across the face. None without such hair: the
    hat and the face alone, no bald head drawn under the hat."""
    n, cc, stats, _ = cv2.connectedComponentsWithStats(seg.hair.astype(np.uint8), connectivity=8)
    lines: list[Line] = []
    backs = 0
    for i in np.argsort(-stats[:, cv2.CC_STAT_AREA]):
        if i == 0 or stats[i, cv2.CC_STAT_AREA] < (0.25 * frame.iod) ** 2:
            continue
        piece = cc == i
        x = to_face(frame, np.stack(np.nonzero(piece)[::-1], axis=1))[:, 0]
        inner = "fringe" if x.min() < -0.5 and x.max() > 0.5 else (
            "side_left" if x.mean() < 0 else "side_right")
        arcs = _hair_arcs(replace(seg, hair=piece), frame, 1.0 if inner == "fringe" else UNDER_HAT)
        if not arcs:
            continue
        taken = sum(ln.name.startswith(inner) for ln in lines)
        backs += 1
        lines += [replace(arcs[0], name="back" if backs == 1 else f"back_{backs}"),
                  replace(arcs[1], name=inner if not taken else f"{inner}_{taken + 1}")]
    return Part("hair", lines, fill="hair") if lines else None


def _spans_crown(back: np.ndarray, frame: FaceFrame) -> bool:
    """Whether a hair outline's `back` reaches over the crown from one eye's side to the
    other's. Hair on one side of a bald crown does not: its outline would leave the crown
    undrawn (and the skin closed by a chord), so that head is outlined whole instead."""
    x = to_face(frame, back)[:, 0]
    return bool(x.min() < -0.5 and x.max() > 0.5)


def _one_sided(seg: Segmentation, frame: FaceFrame, bare: float = 0.3) -> bool:
    """Whether hair lines the inside of the head's silhouette on one upper side (30-70 or
    110-150 degrees round the face) and hardly at all (< `bare`) on the other."""
    sil = outline(seg.head)
    if sil is None:
        return False
    xf = to_face(frame, sil)
    ang = np.degrees(np.arctan2(-xf[:, 1], xf[:, 0]))
    probe = _probe(sil, seg.head, -max(2.0, 0.1 * frame.iod))
    inside = seg.hair[probe[:, 1], probe[:, 0]]
    cover = []
    for lo in (30, 110):
        band = (ang > lo) & (ang < lo + 40)
        cover.append(float(inside[band].mean()) if band.any() else 0.0)
    return min(cover) < bare <= max(cover)


def _patches(seg: Segmentation, frame: FaceFrame) -> list[tuple[str, np.ndarray]]:
    """The hair's pieces with the name of their hairline: `fringe` for hair over the crown,
    `side_left` and `side_right` (the image's) for the patches round a bald one."""
    if not seg.hair.any():
        return []
    if not seg.bald:
        return [("fringe", seg.hair)]
    n, cc = cv2.connectedComponents(seg.hair.astype(np.uint8), connectivity=8)
    return [("side_left" if np.nonzero(cc == i)[1].mean() < frame.mid[0] else "side_right",
             cc == i)
            for i in range(1, n)]


def hair_part(photo_rgb: np.ndarray, landmarks: np.ndarray, hair_model: HairModel | None
              ) -> Part | None:
    """The cartoon's hair (photo frame) for the photo `photo_rgb` (H, W, 3) with `landmarks` (68,
    2): `hair_model`'s back contour placed from the face, segmentation, outline; None when
    nothing is found."""
    return outline_part(segment(photo_rgb, landmarks, hair_model), landmarks)


def hair_parts(photo_rgb: np.ndarray, seg: Segmentation, landmarks: np.ndarray,
               strand_params: strands.StrandParams = strands.DEFAULT) -> dict[str, Part]:
    """The cartoon's hair parts by name for the photo `photo_rgb` (H, W, 3) segmented as `seg`
    with face `landmarks` (68, 2): `hair` (its outline, `outline_part`) and, where the head
    has hair big enough to hold them, `hair_strands` (`strands.strand_part` with the style's
    `strand_params`: strokes inside the mass along its flow), and `headwear`
    (`headwear.headwear_part`) where a hat was told from the hair. Empty when neither hair nor
    a hat is found."""
    part = outline_part(seg, landmarks)
    out = {} if part is None else {"hair": part}
    lines = None if seg.bald or part is None else strands.strand_part(
        photo_rgb, seg.hair, landmarks, strand_params)
    if lines is not None:
        out[strands.PART] = lines
    hat = None if seg.headwear is None else headwear_part(
        seg.headwear, landmarks,
        ornament(seg.headwear, face_xy(FaceFrame.of(landmarks), seg.headwear.shape)))
    if hat is not None:
        out[hat.name] = hat
    return out
