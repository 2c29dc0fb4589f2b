"""Head-wear: a hat, cap or headscarf told from the hair it sits on, drawn as a part of its own.

The hair step (`hair_mask.py`) takes the person above and around the face minus skin for hair, so a
hat was hair: hair fill, hair strands, hair outline. Here the crown band (just inside the
head's top contour, where a hat is surest) and the hair's lower edge are judged by seven cues,
each a property hair does not have:

- *not a hair colour*: its chroma is beyond any natural hair's (a red, blue or green cap);
- *a white, smooth material*: near-white with hardly any fine texture (white hair shows its
  strands; a white cap or cowboy hat is smooth cloth or felt);
- *a brim*: the person's silhouette sticks out past the head at both sides above the eyes and
  draws back in below (a hat's brim; hair falls, it is widest at or below the ears);
- *a band's edge*: the lower edge over the forehead is a straight line and the temples below it
  are bare (a cap or beanie hides the hair there; hair arches, recedes or comes down as
  sideburns);
- *cloth*: smooth as no lit hair is, in any colour but near-black (a felt hat, a uniform cap);
  texture is judged on the pixels the photo did not clip to white (clipped white hair is flat);
- *a rim*: the lower edge sits low over the brows, straight and clean-cut, with no hair hanging
  beside the face below it (a beanie, a flat cap; a fringe cut straight shows wisps and long
  hair);
- *a cap*: such a rim across the brows alone, the wearer's hair showing below it at the temples
  in another colour than the cloth above it (a dark uniform cap over grey hair; a fringe comes
  down the temples in its own colour).

Where one holds, the head-wear is the person's hair-mask pixels above the eyes whose colour is
near that of the band's pixels the cue vouches for (beyond hair's chroma, or white; the whole
band for the other cues) and nearer it than the hair's below the ears, where there is such hair,
with the person's pixels above the brows past the head's outline (a brim the shape model cut
off); the piece joined to the band, its gaps closed, with the small pieces of the hair left mostly
inside the hat's convex hull and above the eyes (a band, a badge, a visor of another colour).
The hair keeps the rest: hair under the hat stays hair, and a hat never leaves a bald patch.
Colourful head-wear that fills under half its convex hull (`ornament`: a flower crown, a wreath,
a headband, worn on the hair that shows between its pieces) is kept alone, with no hull filled
in; `ornament.py` finds the hair under it again and it is drawn over that hair (fill kind
`ornament`, one outline per piece).
The part is `headwear`, one closed outline line with a fill of kind `headwear` (the photo's
own colour in the `colour` theme), switchable off like any part (`pictoon edit --off headwear`).

Colours are OpenCV's 8-bit CIE Lab; lengths in inter-ocular distances (iods), the face frame of
`line_template.FaceFrame` (x along the eyes, y down, origin between the eyes).
"""

from __future__ import annotations

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from . import strands
from .line_template import FaceFrame
from .masks import TOLERANCE, WIDTH, Gauss, fill_holes, fine_texture, outline, past_border, skin_sample

PART = "headwear"
"""The head-wear's part name and a hat's fill kind."""
ORNAMENT = "ornament"
"""An ornament's fill kind (`protocol/look.py` paints it over the hair, in the head-wear's
colour, and runs the skin up to the hair, not to it)."""
HAT_CHROMA = 40.0
"""Least chroma (Lab a, b distance from grey) of a crown that is not hair: on the 81 Congress
portraits (train and test) the most colourful hair measured 32 (red-blond); a saturated red,
blue or green cloth is far above it (the tests' painted red: 75)."""
WHITE = 200.0
"""Least lightness of a white crown (8-bit L): white hair lit from the front measures 200-230."""
SMOOTH = 3.0
"""Most fine texture (RMS grey levels of the photo less its blur at `GRAIN` iods) of a white
crown that is cloth, not hair: white hair shows its strands (5.0 on the one white-crowned
portrait of the 81, D000388)."""
CLOTH = 2.0
"""Most fine texture (as `SMOOTH`) of a crown of any colour that is cloth or felt, not hair, where
it is not near-black (`DIM`): on FS2K (development) and the 75 calibration portraits the
smoothest such crown without a hat measured 2.4 (a bald one), a black felt hat and a police
cap 1.75-1.8."""
DIM = 30.0
"""Least lightness (8-bit L) of a crown whose smoothness (`CLOTH`) says cloth: black hair reads as
smooth too, its strands lost where the photo clips it to black."""
CLIP = 254.0
"""Least lightness (8-bit L) of a pixel the photo clipped to white: its texture is lost, so it says
nothing of strands or cloth (an over-exposed copy of the white-haired D000388 clipped 70% of its
crown flat and passed for a white hat; its unclipped 30% show strands at 9 or more)."""
GRAIN = 0.05
"""The texture's scale (iods): about a strand's width on a face 60-120 pixels between the eyes."""
BRIM = 0.4
"""Least overhang (iods) of the silhouette above the eyes over its width at the eyes, at both
sides, that is a brim: hair measured at most 0.35 (big hair over the temples)."""
STRAIGHT = 0.2
"""Most departure (iods) of the crown's lower edge over the forehead (0.9 iods each side of the
middle) from a straight line, for a hat's edge: a hairline arches, recedes at the temples or
dips to a widow's peak; a cap's or beanie's band runs straight across."""
BARE = 0.1
"""Most share of the person below that edge and beside the temples (up to the ears' middle)
that is hair, for a hat: a hat hides the hair there, while every one of the 81 Congress
portraits (train and test) with hair on its crown shows 40% or more (sideburns, hair over
the temples)."""
PAST = -0.3
"""Lowest face-frame height (iods; the brows are at about -0.35) of the person's pixels past the
head's outline that may be the hat's: a brim or a crown reaching past the shape model's head;
lower down, past the cheeks, are the neck, a collar, a hand."""
LOW = -0.75
"""Highest mean face-frame height (iods; the brows are at about -0.35) of a hat's rim over the
forehead: a beanie or cap sits on the brows, a receding hairline and a high forehead lie
above it."""
LEVEL = 0.3
"""Most departure (iods) of a hat's rim from a straight line, measured as `STRAIGHT` is."""
CLEAN = 0.04
"""Most fine wobble (iods RMS, every 0.03 iods about a parabola) of a hat's rim: on FS2K
(development) the caps' and beanies' rims measured 0.010-0.039, low straight fringes 0.053 and
more except one blunt fringe (0.023) over long hair."""
CAP_SPAN = 0.7
"""Half-width (iods) of the forehead's middle over which a cap's rim is judged (`cap` cue) where
the wearer's hair shows below it at the temples (`_hair_below`): there the hair mask's lower
edge drops at +-0.9, and the straight rim holds only across the brows."""
TWO_TONE = 25.0
"""Least Lab distance between the medians of the cloth just above a cap's rim and the hair below
it at the temples (`_hair_below`): a dark cap over grey or blond hair."""
HANG = 0.4
"""Most share of the person beside the face below the eyes that is hair, under a hat's rim: the
FS2K caps and beanies measured 0.00-0.33 (a beanie's ear flaps), the low straight fringes 0.46
and more (long hair hanging)."""
SOLID = 0.5
"""Most share of its convex hull above the eyes that an ornament's colourful pixels fill
(`ornament`), halfway between the development sets' crowns and hats: wreaths and flower crowns
painted on calibration portraits filled 0.23-0.41, FS2K's red cap 0.62 (the one hat there the
`colour` cue finds; the other cues' hats, filled whole, 0.65-0.98), red caps painted on the
same calibration portraits 0.70-0.99."""
VIVID = 0.5
"""Least share of the crown band that is colourful (`vivid_pixels`) for its colourful pixels to be
weighed as an ornament whatever cue found them: flat-painted flowers of many colours pass
`cloth` with their medians' chroma under `HAT_CHROMA` (a half crown on a calibration portrait,
development: 0.9); FS2K's hats found by the other cues show at most 0.04."""
UNLIKE = 30.0
"""Least Lab distance from the skin's median of an ornament's colourful pixels (`vivid_pixels`)."""
REACH = 3.0
"""A pixel is near the crown's colour within REACH standard deviations on each of the three
Lab axes together (Mahalanobis distance squared below 3 REACH²)."""


def _overhang(person: np.ndarray, f: np.ndarray) -> float:
    """How far (iods) the silhouette `person` (h, w) above the eyes sticks out past its width at
    the eyes, the smaller of the two sides; `f` (h, w, 2) is each pixel's face-frame place."""
    x, y = f[..., 0], f[..., 1]
    out = []
    for side in (-1, 1):
        def half(lo: float, hi: float, side: int = side) -> float:
            m = person & (y >= lo) & (y < hi) & (np.sign(x) == side)
            return float(np.abs(x[m]).max()) if m.any() else 0.0
        top = max(half(v, v + 0.1) for v in np.arange(-1.6, -0.5, 0.1))
        eye = min(half(v, v + 0.1) for v in np.arange(-0.3, 0.4, 0.1))
        out.append(top - eye)
    return min(out)


def cue(lab: np.ndarray, band: np.ndarray, person: np.ndarray, frame: FaceFrame,
        f: np.ndarray, hair: np.ndarray | None = None) -> str | None:
    """Which cue (`colour`, `white`, `cloth`, `brim`, `edge`, `rim`, `cap`) says the crown `band` (h, w
    bool) of the photo `lab` (h, w, 3, 8-bit Lab) is head-wear, None when none does. `person`
    (h, w bool) is the person's silhouette, `f` (h, w, 2) each pixel's face-frame place, `hair`
    (h, w bool; None: no `edge`, `rim` or `cap` cue) the hair mask the hat was taken into."""
    if band.sum() < 10:
        return None
    mid = np.median(lab[band], axis=0)
    if np.hypot(mid[1] - 128.0, mid[2] - 128.0) >= HAT_CHROMA:
        return "colour"
    grain = _grain(lab[..., 0], band, frame.iod)
    if grain is not None and mid[0] >= WHITE and grain < SMOOTH:
        return "white"
    if grain is not None and mid[0] >= DIM and grain < CLOTH:
        return "cloth"
    if _overhang(person, f) >= BRIM:
        return "brim"
    if hair is not None and _edge(hair, person, f) == (True, True):
        return "edge"
    if hair is not None and _rim(hair, person, f):
        return "rim"
    if hair is not None and _rim(hair, person, f, CAP_SPAN) and _hair_below(lab, hair, f):
        return "cap"
    return None


def _grain(grey: np.ndarray, band: np.ndarray, iod: float) -> float | None:
    """The fine texture (`masks.fine_texture` at `GRAIN`) of the crown `band` (h, w bool) in the
    lightness `grey` (h, w), judged on its pixels below `CLIP` only (an over-exposed photo clips
    white hair flat, smooth as cloth); None where hardly any are left."""
    seen = band & (grey < CLIP)
    if seen.sum() < 10:
        return None
    return fine_texture(grey, seen, iod, GRAIN)


def _lower_edge(hair: np.ndarray, f: np.ndarray, step: float, span: float = 0.9
                ) -> tuple[np.ndarray, np.ndarray]:
    """The hair mask `hair` (h, w bool)'s lower edge over the forehead, above the eyes: columns
    (n,) every `step` iods from -`span` to `span` and the edge's height (n,) in each (NaN: no
    hair there); `f` (h, w, 2) is each pixel's face-frame place."""
    x, y = f[..., 0], f[..., 1]
    cols = np.arange(-span, span + step / 2, step)
    low = np.full(len(cols), np.nan)
    for i, c in enumerate(cols):
        m = hair & (np.abs(x - c) < step / 2) & (y < 0.0)
        if m.any():
            low[i] = y[m].max()
    return cols, low


def _departure(cols: np.ndarray, low: np.ndarray, degree: int) -> np.ndarray | None:
    """How far (iods) each measured height of the edge `low` (n,) at `cols` (n,) lies from the
    polynomial of `degree` through them; None where under 70% of the columns hold hair."""
    ok = np.isfinite(low)
    if ok.mean() < 0.7:
        return None
    return low[ok] - np.polyval(np.polyfit(cols[ok], low[ok], degree), cols[ok])


def _edge(hair: np.ndarray, person: np.ndarray, f: np.ndarray) -> tuple[bool, bool]:
    """Whether the hair mask's lower edge over the forehead is straight (within `STRAIGHT` of a
    line) and whether the temples below it are bare (hair at most `BARE` of the person there),
    for the masks `hair`, `person` (h, w bool) and each pixel's face-frame place `f` (h, w, 2)."""
    x, y = f[..., 0], f[..., 1]
    cols, low = _lower_edge(hair, f, 0.1)
    off = _departure(cols, low, 1)
    if off is None:
        return False, False
    win = (np.abs(x) > 0.95) & (np.abs(x) < 1.5) & (y > np.nanmean(low) + 0.25) & (y < 0.2) & person
    bare = (hair & win).sum() <= BARE * max(win.sum(), 1)
    return bool(np.abs(off).max() <= STRAIGHT), bool(bare)


def _rim(hair: np.ndarray, person: np.ndarray, f: np.ndarray, span: float = 0.9) -> bool:
    """Whether the hair mask `hair` (h, w bool) ends over the forehead (`span` iods each side of
    the middle) in a hat's rim: low (on average below `LOW`), straight (within `LEVEL` of a
    line) and clean-cut (its fine wobble, every 0.03 iods about a parabola, at most `CLEAN` RMS:
    a cap's visor arches, but smoothly), with hardly any hair hanging beside the face below the
    eyes (at most `HANG` of the person there, `person` (h, w bool)); `f` (h, w, 2) is each
    pixel's face-frame place. A fringe cut straight across shows wisps at its ends and long
    hair below; a beanie or cap hides both."""
    x, y = f[..., 0], f[..., 1]
    cols, low = _lower_edge(hair, f, 0.1, span)
    off = _departure(cols, low, 1)
    if off is None or np.nanmean(low) < LOW or np.abs(off).max() > LEVEL:
        return False
    fine = _departure(*_lower_edge(hair, f, 0.03, span), 2)
    if fine is None or np.sqrt(np.mean(fine ** 2)) > CLEAN:
        return False
    win = person & (np.abs(x) > 0.9) & (np.abs(x) < 1.8) & (y > 0.2) & (y < 1.2)
    return bool((hair & win).sum() <= HANG * max(win.sum(), 1))


def _hair_below(lab: np.ndarray, hair: np.ndarray, f: np.ndarray) -> bool:
    """Whether the hair mask `hair` (h, w bool) of the photo `lab` (h, w, 3, 8-bit Lab) holds, at
    the temples below its lower edge over the forehead's middle (`CAP_SPAN`), hair of a colour
    unlike the cloth just above that edge (Lab distance over `TWO_TONE` between their medians):
    a cap's rim with the wearer's own hair showing below it at the sides; `f` (h, w, 2) is each
    pixel's face-frame place. Hair whose fringe ends in a straight line comes down the temples
    in its own colour."""
    x, y = f[..., 0], f[..., 1]
    cols, low = _lower_edge(hair, f, 0.1, CAP_SPAN)
    line = np.polyval(np.polyfit(cols[np.isfinite(low)], low[np.isfinite(low)], 1), x)
    cloth = hair & (np.abs(x) < CAP_SPAN) & (y <= line) & (y > line - 0.3)
    below = hair & (np.abs(x) > CAP_SPAN) & (np.abs(x) < 1.2) & (y > line + 0.1) & (y < 0.2)
    if cloth.sum() < 10 or below.sum() < 10:
        return False
    return bool(np.linalg.norm(np.median(lab[cloth], axis=0) - np.median(lab[below], axis=0))
                > TWO_TONE)


def _hat_pixels(pix: np.ndarray, kind: str) -> np.ndarray:
    """The crown band's colours `pix` (n, 3, Lab) that are the hat by the cue `kind` that found it:
    beyond hair's chroma (`colour`) or white (`white`); all of them for a shape cue (`brim`,
    `edge`), which says nothing of colour. The band runs over the hair beside a hat too (a third
    of it on a brown-haired head under a white hat): one Gaussian of it all spans white to brown
    and takes that hair into the hat."""
    if kind == "colour":
        keep = np.hypot(pix[:, 1] - 128.0, pix[:, 2] - 128.0) >= HAT_CHROMA
    elif kind == "white":
        keep = pix[:, 0] >= WHITE
    else:  # cloth, brim, edge, rim, cap
        return pix
    return pix[keep] if keep.sum() >= 10 else pix


def find(lab: np.ndarray, frame: FaceFrame, hair: np.ndarray, person: np.ndarray,
         band: np.ndarray, f: np.ndarray, head: np.ndarray | None = None) -> np.ndarray:
    """The head-wear mask (h, w bool; empty when there is none) within the hair mask `hair` of the
    photo `lab` (h, w, 3, 8-bit Lab): `band` (h, w bool) is the crown band, `person` the
    person's silhouette, `f` (h, w, 2) each pixel's face-frame place, `head` (h, w bool; None:
    the hat stays within the hair) the head inside its outline, past which the person's pixels
    above the brows may be the hat's too (a brim, a tall crown: the head's outline follows the
    shape model there, and cut them off; see the module's docstring for the rule)."""
    empty = np.zeros(hair.shape, bool)
    band = band & hair
    kind = cue(lab, band, person, frame, f, hair)
    if kind is None:
        return empty
    crown = Gauss(_hat_pixels(lab[band], kind))
    y = f[..., 1]
    below = hair & (y > -0.15) & ~band  # hair beside and below the ears: the hair's own colour
    near = crown.maha2(lab) < REACH ** 2 * 3
    if below.sum() >= (0.2 * frame.iod) ** 2:
        near &= crown.loglik(lab) > Gauss(lab[below]).loglik(lab)
    room = hair if head is None else hair | (person & ~head & (y < PAST))
    vivid = vivid_pixels(lab, frame, person & (y < 0.0))
    if kind == "colour" or (vivid & band).sum() >= VIVID * band.sum():
        # flowers, a wreath, a headband: the colourful pixels alone, where worn on the hair
        vivid = cv2.morphologyEx(vivid.astype(np.uint8), cv2.MORPH_OPEN,
                                 strands.disc(0.03 * frame.iod)).astype(bool)
        if vivid.sum() >= (0.5 * frame.iod) ** 2 and ornament(vivid, f):
            return vivid
    cand = room & near & (y < 0.0)
    cand = cv2.morphologyEx(cand.astype(np.uint8), cv2.MORPH_CLOSE,
                            strands.disc(0.1 * frame.iod)) & room.astype(np.uint8)
    cand = cv2.morphologyEx(cand, cv2.MORPH_OPEN, strands.disc(0.05 * frame.iod)).astype(bool)
    n, cc = cv2.connectedComponents(cand.astype(np.uint8), connectivity=8)
    keep = np.unique(cc[cand & band])
    mask = np.isin(cc, keep[keep > 0])
    if mask.sum() < (0.5 * frame.iod) ** 2:
        return empty
    hull = _hull(mask)
    # what is left of the hair mostly inside the hat's convex hull is its band, badge or brim in
    # another colour: hair under a hat shows below its edge and beside it
    n, cc = cv2.connectedComponents((hair & ~mask).astype(np.uint8), connectivity=8)
    size = np.bincount(cc.ravel(), minlength=n)
    inside = (np.bincount(cc[hull > 0], minlength=n) > 0.5 * size) & (size < 0.25 * mask.sum())
    inside[np.unique(cc[y >= 0.0])] = False  # hanging past the eyes: hair
    return fill_holes(mask | inside[cc]) & room


def vivid_pixels(lab: np.ndarray, frame: FaceFrame, where: np.ndarray) -> np.ndarray:
    """The pixels of `where` (h, w bool) in the photo `lab` (h, w, 3, 8-bit Lab) beyond hair's
    chroma (`HAT_CHROMA`) and unlike the face's skin (Lab distance over `UNLIKE` from its
    median: a ruddy forehead is as colourful as a flower)."""
    out = where & (np.hypot(lab[..., 1] - 128.0, lab[..., 2] - 128.0) >= HAT_CHROMA)
    skin = skin_sample(frame, where.shape) & ~out
    if skin.sum() >= 10:
        out &= np.linalg.norm(lab - np.median(lab[skin], axis=0), axis=-1) > UNLIKE
    return out


def _hull(mask: np.ndarray) -> np.ndarray:
    """The convex hull (h, w bool) of the non-empty mask `mask` (h, w bool)."""
    hull = np.zeros(mask.shape, np.uint8)
    cv2.fillPoly(hull, [cv2.convexHull(np.argwhere(mask)[:, ::-1].astype(np.int32))], 1)
    return hull > 0


def ornament(wear: np.ndarray, f: np.ndarray) -> bool:
    """Whether the head-wear `wear` (h, w bool) is an ornament worn on the hair - a flower
    crown, a headband, a tiara - rather than a hat over the crown: it fills under `SOLID` of its
    convex hull above the eyes (the hair shows between its pieces, or round its arc); a cap or
    a hat is one solid piece. `f` (h, w, 2) is each pixel's face-frame place."""
    above = f[..., 1] < 0.0
    hull = _hull(wear) & above
    return bool((wear & above).sum() < SOLID * max(hull.sum(), 1))


def headwear_part(mask: np.ndarray, landmarks: np.ndarray, worn: bool = False) -> Part | None:
    """The `headwear` part for the head-wear `mask` (h, w bool) of the face with `landmarks`
    (68, 2): a hat's outline as one closed line (one stroke), filled with kind `headwear`; an
    ornament's (`worn`: a flower crown, a headband) one closed line per piece (`outline`,
    `outline_2`, ...; pieces under 0.1 iods across left out), filled with kind `ornament` over
    the hair. Each is simplified within the hair's tolerance as a closed polygon, its spikes
    kept (a brim's tips are the hat's, not noise), moved past the photo's border where the
    photo cuts it (not outlined there); None for an empty mask."""
    frame = FaceFrame.of(landmarks)
    pieces = [mask]
    if worn:
        n, cc, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
        pieces = [cc == i for i in np.argsort(-stats[:, cv2.CC_STAT_AREA])
                  if i > 0 and stats[i, cv2.CC_STAT_AREA] >= (0.1 * frame.iod) ** 2]
    lines: list[Line] = []
    for piece in pieces:
        pts = _closed_outline(piece, frame)
        if pts is not None:
            name = "outline" if not lines else f"outline_{len(lines) + 1}"
            lines.append(Line(name, pts, width=WIDTH * frame.iod, taper=(0.0, 0.0), closed=True))
    return Part(PART, lines, fill=ORNAMENT if worn else PART) if lines else None


def _closed_outline(mask: np.ndarray, frame: FaceFrame) -> np.ndarray | None:
    """The outline (n, 2) of the largest piece of `mask` (h, w bool), simplified and moved past
    the photo's border as `headwear_part` says; None where it is too small to draw."""
    c = outline(mask)
    if c is None or len(c) < 8:
        return None
    tol = float(TOLERANCE * frame.iod)
    pts = cv2.approxPolyDP(c.reshape(-1, 1, 2).astype(np.float32), tol, True).reshape(-1, 2)
    pts = past_border(pts.astype(np.float64), mask.shape, frame.iod)
    return pts if len(pts) >= 3 else None
