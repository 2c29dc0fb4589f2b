"""Beard and moustache: found from the photo and the 68 landmarks, drawn as parts of their own.

Artists draw facial hair; a cartoon without it misses what most tells some men apart (issue
#12, item 4), but a false beard on a clean-shaven face is worse than none, so the rule is
strict. Facial hair is told from skin by two things at once, both against this face's own skin
(the upper cheeks beside the nose, above where any beard grows): its colour (darker, or for
grey and white hair, less red) and its texture (hair is fine, high-frequency grain; shaven
skin, a shadow under the lip or the jaw's shading is smooth). A pixel is hair-like when both
hold, or when it is far darker than the skin (a black moustache's inside) or far lighter and
less red (white hair's smooth strands); a zone where facial hair grows (under the nose above
the lip; round the mouth, the chin and along the jaw) holds facial hair only where a large
share of it is hair-like. A cartoonist then draws a beard as one smooth region and a moustache
as one shape, not the hair's blobs: a beard's hair is judged on its zone as a whole (a white
beard's smooth strands are its colour, not hair's grain), its dense part closed, filled and
smoothed, the main mass alone kept.

What lies in the beard's zone is the `beard`, what lies between nose and lip the `moustache`
(a full beard gets both, cut where the zones meet, so the lips show between them). Each part
is its regions' simplified outlines (closed lines) and a few tapered strokes inside that
follow the hair's flow (`strands.find_strands`, the hair strands' tracing at the beard's
scale), each line with its own on/off switch; the part's fill kind `beard` paints the
regions in the beard's own colour (`beard_colour`).
Lengths are in inter-ocular distances (IOD), measured in the face's own frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part
from pictoon.protocol.geometry import along, arc_lengths

from . import light, strands
from .colours import lab_hex
from .hair_model import to_face
from .line_template import FaceFrame
from .masks import Gauss, fill_holes, poly_mask, simplify

BEARD, MOUSTACHE = "beard", "moustache"
"""The parts' names (lines `outline`, `strand_1`, `strand_2`, ...)."""
FILL = "beard"
"""The parts' fill kind (`protocol.look`): the region in the beard's colour."""
LIGHT_TOP = 0.1
"""The share of a light beard's pixels, its lightest, whose median is its colour: the tops of
its strands, least mixed with the skin between them."""
LIGHT_CHROMA = 0.5
"""What a light beard's colour keeps of its lightest strands' chroma (picked by eye on the
calibration portraits A000014 and B001279: grey and white hair has little colour of its own)."""


@dataclass(frozen=True)
class FacialHairParams:
    """How facial hair is found and drawn; lengths in inter-ocular distances (IOD).

    `grain`: the texture measure's scale (`texture`); `texture`: least texture (L levels) of a
    hair-like pixel; `dark`: least share of the skin's lightness a hair-like pixel is darker
    by, `pale`: or least loss of redness (a*) for grey and white hair (then not brighter than
    three `dark`s); `black`: darker than this share of the skin's lightness, a pixel is
    hair-like however smooth; `white`/`white_pale`: lighter than the skin by this share of its
    lightness and less red by `white_pale` a*, a pixel is white hair, hair-like however smooth
    (a white goatee's strands); `chin_share`/`moustache_share`: least share of hair-like pixels
    under the lower lip / between nose and lip for the zone to hold a beard / moustache (on the
    calibration portraits beards 0.41-0.89 against at most 0.33 clean-shaven, a woman of
    FS2K's training pairs 0.38; moustaches 0.54-1.0 against at most 0.37); `goatee_share`: or
    the share of white hair under the lower lip between the mouth's corners (B001279's white
    goatee and A000014's beard 0.25, the clean-shaven calibration portraits at most 0.035);
    `beard_moustache`: the moustache's least share beside a beard found (a full beard's
    moustache: L000553's 0.38; the calibration portraits with a beard all have one);
    `spread`/`density`: a gated zone's hair is where the local share of its hair pixels (a
    blur at `spread` IOD, within the zone) reaches `density`; `close`/`smooth`: that mass's
    closing and smoothing radii (one region a cartoonist would draw, not the hair's blobs);
    `margin`: how far the beard keeps off the lower lip (which caricatures move);
    `moustache_close`/`moustache_open`/`moustache_smooth`: the moustache's radii (`_shape`);
    `min_area`: the least region (IOD²); `width`: the outline's stroke width; `strands`: the
    strokes inside (the hair strands' tracing at a beard's scale)."""

    grain: float = 0.03
    texture: float = 8.0
    dark: float = 0.15
    pale: float = 8.0
    black: float = 0.45
    white: float = 0.15
    white_pale: float = 12.0
    chin_share: float = 0.39
    moustache_share: float = 0.5
    goatee_share: float = 0.15
    beard_moustache: float = 0.3
    spread: float = 0.06
    density: float = 0.35
    close: float = 0.1
    smooth: float = 0.06
    margin: float = 0.06
    moustache_close: float = 0.07
    moustache_open: float = 0.04
    moustache_smooth: float = 0.04
    min_area: float = 0.04
    width: float = 0.035
    strands: strands.StrandParams = strands.StrandParams(
        min_area=0.05, derivative=0.01, window=0.07, margin=0.03, spacing=0.09, step=0.015,
        min_length=0.16, max_length=0.6, coherence=0.3, max_turn=15.0, count=10, width=0.02,
        taper=0.5, point_step=0.08)


DEFAULT = FacialHairParams()


@dataclass
class FacialHair:
    """What was found in a photo (all masks (h, w) bool in the photo's pixels): the beard and
    the moustache regions (either may be empty), the hair-like pixels they came from, and each
    zone's share of hair-like pixels (`shares`: name -> share in [0, 1])."""

    beard: np.ndarray
    moustache: np.ndarray
    hairlike: np.ndarray
    shares: dict[str, float]


def _lips(frame: FaceFrame, shape: tuple[int, int]) -> np.ndarray:
    """The lower lip and the mouth's opening, widened a little (h, w): never facial hair (a
    moustache may cover the upper lip)."""
    lips = poly_mask(shape, frame.lm[[48, 60, 61, 62, 63, 64, 54, 55, 56, 57, 58, 59]])
    return cv2.dilate(lips.astype(np.uint8), strands.disc(0.04 * frame.iod)) > 0


def zones(frame: FaceFrame, shape: tuple[int, int]) -> dict[str, np.ndarray]:
    """Where facial hair grows and where the skin is sampled, masks (h, w) by name: `moustache`
    (under the nose to the upper lip, a little past the mouth's corners), `beard` (the face
    below the nose less the moustache's zone: round the mouth, the chin and along the jaw, a
    little past the jaw line), `chin` (the beard's zone under the lower lip), `goatee` (the
    chin's between the mouth's corners), `lips` (the lower lip and the open mouth: never hair) and
    `skin` (the upper cheeks beside the nose, under the eyes)."""
    lm, ey, ex, iod = frame.lm, frame.ey, frame.ex, frame.iod
    lips = _lips(frame, shape)
    out = 0.12 * iod * ex
    nose = lm[31:36] + 0.04 * iod * ey
    # down to midway between the upper lip's outer and inner lines: over the lip, off the
    # lip line (the mouth's own line, which a caricature moves as a whole)
    lip = (lm[[54, 53, 52, 51, 50, 49, 48]] + lm[[54, 64, 63, 62, 61, 60, 48]]) / 2
    upper = np.vstack([lm[54] + out + 0.04 * iod * ey, lip, lm[48] - out + 0.04 * iod * ey])
    moustache = poly_mask(shape, np.vstack([lm[31] - 0.08 * iod * ex, nose, lm[35] + 0.08 * iod * ex,
                                        upper])) & ~lips
    ys, xs = np.mgrid[:shape[0], :shape[1]]
    xy = to_face(frame, np.stack([xs, ys], axis=-1))
    below_nose = xy[..., 1] > to_face(frame, lm[33])[1]
    beard = poly_mask(shape, lm[0:17]) & below_nose & ~moustache & ~lips
    chin = beard & (xy[..., 1] > to_face(frame, lm[57])[1] + 0.05)
    corners = to_face(frame, lm[[48, 54]])[:, 0]
    goatee = chin & (xy[..., 0] > corners.min()) & (xy[..., 0] < corners.max())
    skin = np.zeros(shape, bool)
    for idx in ([1, 2, 31, 40, 41], [15, 14, 35, 47, 46]):
        skin |= poly_mask(shape, lm[idx] + 0.06 * iod * ey * np.array([[0], [0], [0], [1], [1]]))
    return {"moustache": moustache, "beard": beard, "chin": chin, "goatee": goatee, "lips": lips,
            "skin": skin & ~beard}


def texture(lightness: np.ndarray, iod: float, grain: float = 0.03) -> np.ndarray:
    """The fine texture (h, w) of the lightness `lightness` (h, w, float, OpenCV's 8-bit L):
    the root mean square of L minus its blur at `grain` IOD, averaged over 1.3 times that.
    Hair's grain is strong (a moustache 10-20 levels), shaven skin and soft shading weak
    (3-6); in L's own units, as the skin's own texture is no steady yardstick (glasses, pores
    and JPEG blocks change it more than they change hair)."""
    s = max(0.7, grain * iod)
    band = lightness - cv2.GaussianBlur(lightness, (0, 0), s)
    return np.sqrt(cv2.GaussianBlur(band * band, (0, 0), 1.3 * s))


def find(photo: np.ndarray, landmarks: np.ndarray, params: FacialHairParams = DEFAULT
         ) -> FacialHair:
    """The beard and moustache regions of the RGB `photo` (h, w, 3) with face `landmarks`
    (68, 2): hair-like pixels (textured like hair and darker or less red than the skin sample)
    closed into regions, in the zones whose share of hair-like pixels is a beard's or a
    moustache's. The work is done on the lower face's box alone (a third of a portrait)."""
    frame = FaceFrame.of(landmarks)
    lm, pad = frame.lm, 0.3 * frame.iod
    h, w = photo.shape[:2]
    x0, y0 = (max(0, int(v)) for v in np.floor([lm[:, 0].min() - pad, lm[36:48, 1].min()]))
    x1, y1 = min(w, int(np.ceil(lm[:, 0].max() + pad))), min(h, int(np.ceil(lm[:, 1].max() + pad)))
    box = np.s_[y0:y1, x0:x1]
    found = _find(np.ascontiguousarray(photo[box]), lm - [x0, y0], params)
    def whole(a: np.ndarray) -> np.ndarray:
        out = np.zeros((h, w), bool)
        out[box] = a
        return out

    return FacialHair(whole(found.beard), whole(found.moustache), whole(found.hairlike),
                      found.shares)


def _find(photo: np.ndarray, landmarks: np.ndarray, params: FacialHairParams) -> FacialHair:
    """`find` in the frame of `photo` (h, w, 3) as it is."""
    frame = FaceFrame.of(landmarks)
    shape = photo.shape[:2]
    z = zones(frame, shape)
    empty = np.zeros(shape, bool)
    if z["skin"].sum() < 20:
        return FacialHair(empty, empty.copy(), empty.copy(), {})
    lab = cv2.cvtColor(np.ascontiguousarray(photo), cv2.COLOR_RGB2LAB).astype(np.float32)
    tex = texture(lab[..., 0], frame.iod, params.grain)
    skin_l, skin_a = np.median(lab[z["skin"]][:, :2], axis=0)
    darker = (skin_l - lab[..., 0]) / max(float(skin_l), 1.0)
    coloured = (darker >= params.dark) | ((skin_a - lab[..., 1] >= params.pale)
                                           & (darker > -3 * params.dark))
    # hair far darker than the skin is hair however smooth (a black moustache's inside), and
    # so is white hair, far lighter and less red (a white goatee's smooth strands)
    white = (-darker >= params.white) & (skin_a - lab[..., 1] >= params.white_pale)
    hairlike = ((coloured & (tex >= params.texture)) | (darker >= params.black) | white) & ~z["lips"]
    shares = {k: float(hairlike[z[k]].mean()) if z[k].any() else 0.0
              for k in ("beard", "chin", "moustache")}
    shares["white_goatee"] = float(white[z["goatee"]].mean()) if z["goatee"].any() else 0.0
    skin = Gauss(lab[z["skin"]])
    # the beard keeps off the lower lip, which a caricature moves (widens, lowers)
    off = cv2.dilate(z["lips"].astype(np.uint8), strands.disc(params.margin * frame.iod)) > 0
    zone = z["beard"] & ~off
    bearded = shares["chin"] >= params.chin_share or shares["white_goatee"] >= params.goatee_share
    beard = _mass(_zone_hair(lab, hairlike, zone, skin), zone, frame.iod, params) if bearded else empty
    moustache = (_shape(hairlike & z["moustache"], z["moustache"], frame.iod, params)
                 if shares["moustache"] >= params.moustache_share else empty)
    if not moustache.any() and beard.any() and shares["moustache"] >= params.beard_moustache:
        # a full beard's moustache, patchier than one alone: judged as the beard is, and kept
        # only where it grows on both sides of the lip's middle (not a shadow on one side)
        moustache = _mass(_zone_hair(lab, hairlike, z["moustache"], skin), z["moustache"],
                          frame.iod, params)
        if not _both_sides(moustache, frame):
            moustache = empty
    return FacialHair(beard, moustache, hairlike, shares)


def _shape(hair: np.ndarray, zone: np.ndarray, iod: float, params: FacialHairParams
           ) -> np.ndarray:
    """The moustache's one shape (h, w bool) from its `hair` (h, w bool) in its `zone` (h, w
    bool): closed, opened (its ends rounded, off the nose's wings), holes filled, smoothed,
    the largest piece; empty when under `min_area`. (A moustache is hair-like nearly
    throughout: the beard's density and colour steps would only square it to its zone.)"""
    mask = cv2.morphologyEx(hair.astype(np.uint8), cv2.MORPH_CLOSE,
                            strands.disc(params.moustache_close * iod))
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, strands.disc(params.moustache_open * iod))
    soft = cv2.GaussianBlur(fill_holes(mask > 0).astype(np.float32), (0, 0),
                            params.moustache_smooth * iod)
    mask = _largest((soft >= 0.5) & zone)
    return mask if mask.sum() >= params.min_area * iod ** 2 else np.zeros_like(mask)


def _zone_hair(lab: np.ndarray, hairlike: np.ndarray, zone: np.ndarray, skin: Gauss
               ) -> np.ndarray:
    """The hair (h, w bool) of a `zone` (h, w bool) that holds facial hair, judged on the zone
    as a whole: its hair-like pixels (`hairlike`, h, w) and every pixel of the Lab image `lab`
    (h, w, 3) whose colour is nearer the zone's hair (a Gaussian of its hair-like pixels) than
    the `skin`'s. A white or grey beard's smooth, bright strands lack hair's grain and are
    lighter than the skin, yet are its colour: without this they are the beard's holes."""
    own = hairlike & zone
    if own.sum() < 10:
        return own
    pix = lab[zone]
    out = own.copy()
    out[zone] |= Gauss(lab[own]).loglik(pix) > skin.loglik(pix)
    return out


def _mass(hair: np.ndarray, zone: np.ndarray, iod: float, params: FacialHairParams
          ) -> np.ndarray:
    """The one region (h, w bool) a cartoonist draws for the `hair` (h, w bool) of a `zone`
    (h, w bool): where the local share of hair pixels within the zone reaches `density`,
    closed and its holes filled, only the largest piece (the beard's main mass: no islands),
    its outline smoothed (a blur's half level) and kept in the zone; empty when under
    `min_area`."""
    z = zone.astype(np.float32)
    s = params.spread * iod
    local = cv2.GaussianBlur(hair * z, (0, 0), s) / np.maximum(cv2.GaussianBlur(z, (0, 0), s), 1e-3)
    mass = cv2.morphologyEx(((local >= params.density) & zone).astype(np.uint8), cv2.MORPH_CLOSE,
                            strands.disc(params.close * iod))
    mass = _largest(fill_holes(_largest(mass > 0)))
    soft = cv2.GaussianBlur(mass.astype(np.float32), (0, 0), params.smooth * iod)
    mass = _largest((soft >= 0.5) & zone)
    return mass if mass.sum() >= params.min_area * iod ** 2 else np.zeros_like(mass)


def _both_sides(mask: np.ndarray, frame: FaceFrame, least: float = 0.3) -> bool:
    """Whether at least `least` of the region `mask` (h, w bool) lies on each side of the
    face's midline (`frame`'s nose line: the face frame's x = 0)."""
    ys, xs = np.nonzero(mask)
    if not len(xs):
        return False
    left = float((to_face(frame, np.stack([xs, ys], axis=1))[:, 0] < 0).mean())
    return min(left, 1.0 - left) >= least


def _largest(mask: np.ndarray) -> np.ndarray:
    """The largest 8-connected piece of `mask` (h, w bool); all False when it is empty."""
    n, cc, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return np.zeros(mask.shape, bool)
    return cc == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))


def beard_colour(photo: np.ndarray, found: FacialHair, landmarks: np.ndarray,
                 correction: light.Correction | None = None) -> str | None:
    """The facial hair's colour `#rrggbb` from the RGB `photo` (h, w, 3), the regions `found` and
    the face's `landmarks` (68, 2), sampled under `correction` (default: the one that undoes the
    photo's own light, `light.measure`, as the hair's is: a dim or tungsten photo's beard would
    be another colour than its hair); None without facial hair. A dark beard's is the median of
    its regions' hair-like pixels. A light one (most of its regions lighter than the skin: grey
    or white) is not: its hair-like pixels are the shadows between its strands, and their
    median painted a white beard greyish-brown. Its colour is its lightest strands' (the
    median of the lightest `LIGHT_TOP` of its regions), their chroma cut to `LIGHT_CHROMA`,
    as what colour they show there is mostly the skin between them."""
    regions = found.beard | found.moustache
    where = regions & found.hairlike
    if where.sum() < 10:
        return None
    lab = (correction or light.measure(photo, landmarks)).lab(photo)
    skin = zones(FaceFrame.of(landmarks), photo.shape[:2])["skin"]
    pix = lab[regions]
    if skin.sum() >= 20 and (pix[:, 0] > np.median(lab[skin][:, 0])).mean() >= 0.5:
        top = pix[pix[:, 0] >= np.quantile(pix[:, 0], 1.0 - LIGHT_TOP)]
        return lab_hex(np.median(top, axis=0) * [1.0, LIGHT_CHROMA, LIGHT_CHROMA])
    return lab_hex(np.median(lab[where], axis=0))


def _outlines(mask: np.ndarray, iod: float) -> list[np.ndarray]:
    """Each region's outer contour (n, 2), simplified as the hair's is, largest first."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = [simplify(c.reshape(-1, 2).astype(np.float64), iod)
           for c in sorted(contours, key=cv2.contourArea, reverse=True)]
    return [pts for pts in out if len(pts) >= 4]


def _resample(pts: np.ndarray, spacing: float) -> np.ndarray:
    """`pts` (n, 2) as points about `spacing` pixels apart along it, both ends kept."""
    n = max(2, int(round(arc_lengths(pts)[-1] / spacing)) + 1)
    return along(pts, np.linspace(0.0, 1.0, n))


def part_of(name: str, photo: np.ndarray, mask: np.ndarray, keep_out: np.ndarray,
            frame: FaceFrame, params: FacialHairParams = DEFAULT) -> Part | None:
    """The part `name` for the regions `mask` (h, w) of the RGB `photo` (h, w, 3): their outlines
    (closed lines `outline`, `outline_2`, ...) and strokes inside along their flow
    (`strand_k`), none within `keep_out` (h, w bool: the lips, the jaw's line); None for an
    empty mask."""
    outlines = _outlines(mask, frame.iod) if mask.any() else []
    if not outlines:
        return None
    lines = [Line("outline" if i == 0 else f"outline_{i + 1}", pts, width=params.width * frame.iod,
                  taper=(0.0, 0.0), closed=True) for i, pts in enumerate(outlines)]
    grey = cv2.cvtColor(np.ascontiguousarray(photo), cv2.COLOR_RGB2GRAY).astype(np.float32) / 255
    sp = params.strands
    for i, pts in enumerate(strands.find_strands(grey, mask, keep_out, frame.iod, sp)):
        lines.append(Line(f"strand_{i + 1}", _resample(pts, sp.point_step * frame.iod),
                          width=sp.width * frame.iod, taper=(sp.taper, sp.taper)))
    return Part(name, lines, fill=FILL)


def facial_hair_parts(photo: np.ndarray, landmarks: np.ndarray, params: FacialHairParams = DEFAULT,
                      correction: light.Correction | None = None
                      ) -> tuple[dict[str, Part], str | None]:
    """The cartoon's facial hair for the RGB `photo` (h, w, 3) with face `landmarks` (68, 2): the
    parts by name (`beard`, `moustache`; none for a clean-shaven face) and the beard's colour
    (None without one) under the light `correction` (`beard_colour`)."""
    found = find(photo, landmarks, params)
    frame = FaceFrame.of(landmarks)
    # strands keep off the lips and the jaw's line (the face's contour lies along it)
    jaw = np.zeros(photo.shape[:2], np.uint8)
    cv2.polylines(jaw, [np.round(landmarks[:17]).astype(np.int32)], False, 1,
                  max(1, int(round(0.12 * frame.iod))))
    keep_out = _lips(frame, photo.shape[:2]) | (jaw > 0)
    parts = {}
    for name, mask in ((BEARD, found.beard), (MOUSTACHE, found.moustache)):
        part = part_of(name, photo, mask, keep_out, frame, params)
        if part is not None:
            parts[name] = part
    return parts, beard_colour(photo, found, landmarks, correction) if parts else None
