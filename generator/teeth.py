"""The photo's mouth as it is: open where the lips are apart, with the upper teeth where they show.

The inner-lip gap comes from the landmarks; the teeth from the photo's pixels between the inner
lips, read in the mouth's own frame: teeth are lighter than the lips around them, the mouth's
cavity darker. The cartoon's mouth is drawn open over the closed rest mouth lip sync speaks
from (`protocol.mouth.rest_lip`, which `meta.photo_mouth` tells how far to close), and its
`teeth` line (the upper teeth's lower edge; the opening above it is the `teeth` fill) rides the
upper lip, so the teeth show when the lip stream opens the mouth too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pictoon.protocol import mouth as m
from pictoon.protocol.cartoon import Line, Part
from pictoon.protocol.face import interocular

OPEN_GAP = 0.03
"""Mean inner-lip gap (mouth widths) from which the photo's mouth may be drawn open: with teeth
showing, or from `WIDE_GAP` without. On the calibration portraits labelled by eye (training,
glasses-or-hat, 30 unreviewed ones with parted lips) any value from 0.015 to 0.03 agrees
best; the higher keeps full closed lips, whose inner landmarks lie apart, closed."""
WIDE_GAP = 0.25
"""Mean inner-lip gap (mouth widths) from which a mouth without teeth is drawn open (a dark
opening). The calibration portraits have no such mouth, so it could not be calibrated; it is
set to a plainly open mouth, a quarter of its width, because closed full lips, lipstick and
lips under a beard put the landmarks' inner lips up to a fifth of the width apart (seen on
FS2K photos, a development look: at 0.10, 8 of the 11 mouths it opened were closed)."""
TEETH_LIGHTER = 0.0
"""A pixel between the inner lips is a tooth when its lightness (CIE L*) is this much above
the lips' median (the cavity is darker than the lips, teeth lighter) ..."""
TEETH_REDDER = 0.6
"""... and its redness (CIE a*) at most this share of the lips' median (a lip's highlight is
light but red, a tooth nearly grey). 0.6 to 1 agree alike on the calibration portraits (98 and
99 of 105), which hold only two closed mouths whose landmarks part the lips, too few to count
false teeth; the strictest of them is taken (at 1, lipstick and light closed lips read as
teeth on FS2K photos, a development look)."""
TEETH_SHARE = 0.05
"""An open mouth shows teeth when this share of the opening's pixels (middle 80 % of its
width) are teeth. These three were picked together on the calibration portraits (lightness
0-8 above the lips, redness 0.4-1 of theirs, shares 0.05-0.2): 98 of 105 agree with the eye,
the misses faint teeth in shade."""
REST_TEETH = 0.07
"""Height (mouth widths) of the upper teeth under the lip of a mouth the photo shows closed:
they show once lip sync opens it."""
TEETH_WIDTH = 0.014
"""The teeth line's stroke width, inter-ocular distances (thinner than the lip lines)."""
FULL_TEETH = 0.8
"""Teeth covering this share of the opening fill it (a dark sliver under them is not drawn)."""
LIP_SHADOW = 2.5
"""How far (photo pixels) below the upper inner lip's landmarks the teeth may begin and still be
the upper teeth: the lip's shadow, its blurred edge and a landmark's pixel of error lie between
(on a webcam's or a JPEG's small mouth that is two to five samples of the mouth's frame, which a
tolerance in samples, two, missed, drawing seen teeth as an empty opening). At least two
samples, on a large mouth."""
PX = 96  # samples per mouth width in the mouth's frame
_EDGE_POINTS = 7


@dataclass(frozen=True)
class MouthReading:
    """What the photo's mouth shows: `gaps` (3,) between facing inner lips in mouth widths,
    `open`, `teeth` (the share of the opening that is teeth, `share`), and `edge` (k, 2) photo
    pixels along the upper teeth's lower edge (None without teeth)."""

    gaps: np.ndarray
    open: bool
    share: float
    edge: np.ndarray | None

    @property
    def teeth(self) -> bool:
        """Whether the photo shows teeth (an open mouth with enough tooth pixels)."""
        return self.open and self.edge is not None


def _heights(c: np.ndarray, chain: tuple[int, ...], xs: np.ndarray) -> np.ndarray:
    """The canonical heights (k,) at `xs` of the polyline through canonical lip points `c`
    (20, 2) taken in `chain` order."""
    p = c[list(chain)]
    order = np.argsort(p[:, 0], kind="stable")
    return np.interp(xs, p[order, 0], p[order, 1])


def read_mouth(photo: np.ndarray, landmarks: np.ndarray) -> MouthReading:
    """Read the mouth of an RGB `photo` (h, w, 3) uint8 at its 68 `landmarks` (68, 2): the lip gap
    and, where open, which columns show upper teeth and how far down they reach."""
    lip = np.asarray(landmarks, dtype=np.float64).reshape(68, 2)[48:68]
    gaps = m.inner_gaps(lip)
    gap = float(gaps.mean())
    if gap < OPEN_GAP:
        return MouthReading(gaps, False, 0.0, None)
    share, tooth, top, low, xs = _teeth_pixels(photo, lip)
    if share < TEETH_SHARE:
        return MouthReading(gaps, gap >= WIDE_GAP, share, None)
    frame = m.MouthFrame.of(lip)
    edge = _edge(tooth, top, low, xs, max(2, int(np.ceil(LIP_SHADOW * PX / frame.width))))
    return MouthReading(gaps, True, share, frame.from_canonical(edge))


def _teeth_pixels(photo: np.ndarray, lip: np.ndarray
                  ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The photo's mouth at lip points `lip` (20, 2) sampled in its canonical frame (PX samples
    a mouth width): the teeth share of the opening, the tooth mask (rows, columns), the upper
    and lower inner lips' heights (columns,) and the columns' canonical positions (columns,)."""
    import cv2

    frame = m.MouthFrame.of(lip)
    c = frame.to_canonical(lip)
    xs = np.arange(-0.5, 0.5, 1 / PX) + 0.5 / PX
    ys = np.arange(-0.3, 0.4, 1 / PX) + 0.5 / PX
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    at = frame.from_canonical(grid).astype(np.float32).reshape(len(ys), len(xs), 2)
    rgb = cv2.remap(np.ascontiguousarray(photo), at[..., 0], at[..., 1], cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)
    lab = cv2.cvtColor(rgb.astype(np.float32) / 255.0, cv2.COLOR_RGB2Lab)
    light, red = lab[..., 0], lab[..., 1]
    top = _heights(c, m.INNER_UPPER_CHAIN, xs)
    low = np.maximum(_heights(c, m.INNER_LOWER_CHAIN, xs), top)
    outer_top, outer_low = _heights(c, m.OUTER_UPPER, xs), _heights(c, m.OUTER_LOWER, xs)
    y = ys[:, None]
    mid = np.abs(xs) < 0.4
    lips = (((y > outer_top + 0.01) & (y < top - 0.01)) | ((y > low + 0.01) & (y < outer_low - 0.01)))
    lips &= mid
    inside = (y >= top) & (y <= low) & mid
    if not lips.any() or not inside.any():
        return 0.0, np.zeros_like(inside), top, low, xs
    tooth = inside & (light >= float(np.median(light[lips])) + TEETH_LIGHTER) & (
        red <= TEETH_REDDER * max(float(np.median(red[lips])), 0.0))
    return float(tooth.sum() / inside.sum()), tooth, top, low, xs


def _edge(tooth: np.ndarray, top: np.ndarray, low: np.ndarray, xs: np.ndarray, lead: int
          ) -> np.ndarray:
    """The upper teeth's lower edge (_EDGE_POINTS, 2), canonical, from the tooth mask (rows,
    columns) between the inner lips `top` and `low` (columns,) at positions `xs`. In each column
    the teeth run down from the upper lip (beginning at most `lead` samples below it: the lip's
    shadow, `LIP_SHADOW`) over gaps of at most two samples (a tooth's shading) until the cavity
    or the lower lip; the edge keeps, from corner to corner, the median share of
    the opening they cover (all of it from FULL_TEETH) in the columns that show teeth, so it
    follows the lips' curve, is not notched by one dark gap between two teeth, and the row
    tapers into the corners instead of ending square where the teeth fall into shade."""
    ys0 = -0.3 + 0.5 / PX
    cover = np.zeros(len(xs))
    for j in np.flatnonzero(tooth.any(axis=0)):
        rows = np.flatnonzero(tooth[:, j])
        first = int(np.ceil((top[j] - ys0) * PX))
        run = rows[rows >= first]
        if not len(run) or run[0] - first > lead:
            continue
        stop = np.flatnonzero(np.diff(run) > 3)
        last = run[stop[0]] if len(stop) else run[-1]
        cover[j] = min((ys0 + (last + 1) / PX - top[j]) / max(low[j] - top[j], 1 / PX), 1.0)
    cols = np.flatnonzero(cover > 0)
    if not len(cols):
        cols = np.flatnonzero(tooth.any(axis=0))
    share = float(np.median(cover[cols]))
    knots = np.linspace(-0.5, 0.5, _EDGE_POINTS)  # corner to corner: the row tapers with the
    t, b = np.interp(knots, xs, top), np.interp(knots, xs, low)  # opening, not cut off square
    if share < FULL_TEETH:
        return np.stack([knots, t + share * (b - t)], axis=1)
    # the teeth go on behind the lower lip: at least as long as a closed mouth's, for lip sync
    return np.stack([knots, np.maximum(b, _hanging(knots, t))], axis=1)


def _hanging(knots: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Heights (k,) of the lower edge of upper teeth REST_TEETH long under an upper inner lip at
    heights `top` (k,), at canonical positions `knots` (k,), shorter towards the corners."""
    return top + REST_TEETH * np.clip(1.0 - 0.6 * (knots / 0.38) ** 2, 0.0, None)


def photo_mouth(mouth: Part, landmarks: np.ndarray, reading: MouthReading
                ) -> tuple[Part, dict]:
    """The cartoon's `mouth` (its lines index the lip) drawn as the photo shows it, given the
    photo's 68 `landmarks` (68, 2) and what `read_mouth` saw: the photo's own lips where open,
    the closed rest mouth otherwise, and a `teeth` line (off where the photo shows an open
    mouth without teeth); with the `meta.photo_mouth` entry that closes it for lip sync."""
    lm = np.asarray(landmarks, dtype=np.float64).reshape(68, 2)
    photo_lip = lm[48:68].copy()
    rest = m.closed_lip(photo_lip)
    lip = photo_lip if reading.open else rest
    if reading.edge is not None:
        edge, on = reading.edge, True
    else:  # teeth under the drawn upper lip: hidden until the mouth opens
        frame = m.MouthFrame.of(lip)
        c = frame.to_canonical(lip)
        knots = np.linspace(-0.38, 0.38, _EDGE_POINTS)
        top = _heights(c, m.INNER_UPPER_CHAIN, knots)
        edge = frame.from_canonical(np.stack([knots, _hanging(knots, top)], axis=1))
        on = not reading.open
    teeth = Line(m.TEETH, edge, on=on, width=TEETH_WIDTH * interocular(lm), taper=(0.3, 0.3))
    lines = [ln for ln in mouth.lines if ln.name != m.TEETH] + [teeth]
    gaps = m.inner_gaps(photo_lip) if reading.open else np.zeros(3)
    entry = {"gaps": [round(float(g), 6) for g in np.clip(gaps, 0.0, None)],
             "teeth": reading.teeth}
    return Part(mouth.name, lines, lip, mouth.fill), entry
