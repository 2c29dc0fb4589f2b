"""The neck: two lines from under the jaw downwards, filled with the skin (a part of its own).

A cartoon without a neck is a head floating over the collar, and the person's silhouette above
the chin holds the neck beside the jaw. The neck's width and lean are read from the person
mask less the hair hanging beside it: per row across the face's own axes, from the jaw's
corners to below the chin, the run of person pixels under the chin, and each side's innermost
edge over those rows (on a portrait the shoulders start at the chin, so the neck shows beside
the jaw, above it). Where the mask is unsure (hair or a collar all round, the far side of a
turned head, a waist narrower than a neck) the width is held within priors from the jaw's
width (`WIDTH`), the centre near the jaw's middle (`CENTRE`) and the lean within `LEAN`. The
lines start on the jaw's outline below its corners, run down a little past the chin (or to the
canvas's bottom), flare a little at their ends, as a drawn neck turns into the shoulders, and
fade out (`TAPER`); a beard covers their stretch inside its outline, as it covers the jaw's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pictoon.protocol.cartoon import NECK, Line, Part

from .hair_model import to_face, to_photo
from .line_template import FaceFrame

NAME = NECK
WIDTH = (0.55, 0.95)
"""The neck's width held within these fractions of the jaw's (landmarks 4 to 12, across the
face): where the mask says less (a notch, hair over the neck) or more (a collar, the far side of
a turned head, hair all round), the nearer bound. Chosen on the training portraits and 80 FS2K
photos (development): the silhouette's waist is at a median 1.07 (portraits) and 0.98 (FS2K)
jaw widths; head IoU above the chin, median, upper bound 0.85 / 0.95 / 1.05: 0.922 / 0.930 / -
(portraits), 0.928 / 0.936 / 0.936 (FS2K); wider than 0.95 reads as a pillar, not a neck."""
PRIOR = 0.75
"""The neck's width, as a fraction of the jaw's, where the mask shows no neck at all."""
LEAN = 0.15
"""The most the neck's centre line leans (sideways per unit down, in the face's own axes)."""
CENTRE = 0.1
"""How far (in jaw widths) the mask may move the neck's centre off the jaw's middle (landmarks 4
and 12): hair on one side or a turned head's far side move the silhouette's middle more."""
INSET = 0.03
"""How far inside the jaw's corners (in jaw widths) the neck's sides start at the most."""
SPAN = 0.4
"""The least height (inter-ocular distances) of the waist's rows a lean is fitted over."""
ROWS = (0.8, 0.05)
"""The rows read: from the jaw's corners' height (landmarks 4 and 12) down to this far below the
chin, this far apart, in inter-ocular distances. On a portrait the shoulders start at the chin,
so the neck shows in the silhouette beside the jaw, above it."""
NEAR = 1.15
"""Rows whose width is within this factor of the narrowest are the neck's waist, whose centres
give its lean (the shoulders below lean as the body turns, not as the neck does)."""
LENGTH = 0.75
"""How far below the chin the neck lines end (inter-ocular distances), or the canvas's bottom."""
FLARE = 0.12
"""How far each line turns out at its end, as a fraction of the neck's width."""
SHORTEST = 0.15
"""A neck line dropping less than this (inter-ocular distances) in the canvas is not drawn: the
photo ends at the jaw."""
TAPER = (0.08, 0.55)
"""A neck line's taper: sharp at the jaw, fading out at its end."""


@dataclass(frozen=True)
class NeckFit:
    """The neck in the face frame (inter-ocular distances): its `width`, its centre's `x` at
    the chin's height and its `lean` (sideways per unit down); `sure` when the person mask gave
    the width within the priors (else it was held to them, or the prior taken)."""

    width: float
    x: float
    lean: float
    sure: bool


def measure(person: np.ndarray, landmarks: np.ndarray) -> NeckFit:
    """The neck's fit from the `person` mask (h, w bool; the hair beside the neck left out) of a
    face with `landmarks` (68, 2): the person's waist beside and under the jaw (each side's
    innermost edge), held within `WIDTH` of the jaw's width and `CENTRE` of its middle, and the
    lean of the waist rows' centres within `LEAN`."""
    frame = FaceFrame.of(landmarks)
    f = to_face(frame, frame.lm)
    jaw = float(f[12, 0] - f[4, 0])
    chin_x, chin_y = f[8]
    lo, hi = WIDTH[0] * jaw, WIDTH[1] * jaw
    xs = np.arange(-3.0, 3.0 + 1e-9, 0.02)
    rows = []
    for t in np.arange((f[4, 1] + f[12, 1]) / 2, chin_y + ROWS[0] + 1e-9, ROWS[1]):
        run = _run(person, frame, xs, float(t), chin_x)
        if run is not None:
            rows.append((float(t), *run))
    if not rows:
        return NeckFit(PRIOR * jaw, float(f[4, 0] + f[12, 0]) / 2, 0.0, False)
    r = np.array(rows)
    left, right = float(r[:, 1].max()), float(r[:, 2].min())  # each side's innermost edge
    narrow = right - left
    width_fit = float(np.clip(narrow, lo, hi))
    middle = float(f[4, 0] + f[12, 0]) / 2  # under the jaw's middle (a turned chin is off it)
    x0 = float(np.clip((left + right) / 2, middle - CENTRE * jaw, middle + CENTRE * jaw))
    # both sides start on the jaw below its corners: a side beyond them hung from the ear
    room = 2 * min(x0 - f[4, 0], f[12, 0] - x0) - 2 * INSET * jaw
    width_fit = float(max(min(width_fit, room), lo))
    centres = (r[:, 1] + r[:, 2]) / 2
    width = r[:, 2] - r[:, 1]
    near = width <= NEAR * max(narrow, lo)  # the rows at the neck's waist, not the shoulders'
    lean = 0.0
    if near.sum() >= 3 and np.ptp(r[near, 0]) >= SPAN:  # (over fewer a slope is noise)
        lean = float(np.polyfit(r[near, 0] - chin_y, centres[near], 1)[0])
    return NeckFit(width_fit, x0, float(np.clip(lean, -LEAN, LEAN)), lo <= narrow <= hi)


def _run(person: np.ndarray, frame: FaceFrame, xs: np.ndarray, t: float, x0: float
         ) -> tuple[float, float] | None:
    """The (left, right) face-frame ends of the run of `person` (h, w bool) pixels across the
    row `t` (sampled at `xs`) that holds, or lies nearest, `x0`; None where the row leaves the
    photo, holds no person near `x0`, or the run reaches the sampled row's ends (no edge seen)."""
    h, w = person.shape
    p = np.round(to_photo(frame, np.stack([xs, np.full_like(xs, t)], axis=-1))).astype(int)
    inside = (p[:, 0] >= 0) & (p[:, 0] < w) & (p[:, 1] >= 0) & (p[:, 1] < h)
    i0 = int(np.argmin(np.abs(xs - x0)))
    if not inside[i0]:
        return None
    on = np.zeros(len(xs), bool)
    on[inside] = person[p[inside, 1], p[inside, 0]]
    near = np.flatnonzero(on & (np.abs(xs - x0) <= 0.3))
    if not len(near):
        return None
    i = int(near[np.argmin(np.abs(near - i0))])
    a, b = i, i
    while a > 0 and on[a - 1]:
        a -= 1
    while b < len(xs) - 1 and on[b + 1]:
        b += 1
    if a == 0 or b == len(xs) - 1 or not inside[a - 1] or not inside[b + 1]:
        return None  # the run meets the photo's border or the row's end: no edge seen
    return float(xs[a]), float(xs[b])


def neck_part(fit: NeckFit, landmarks: np.ndarray, shape: tuple[int, int], width: float
              ) -> Part | None:
    """The `neck` part (lines `left`, `right`, stroked `width` pixels, fill `skin`) of the face
    with `landmarks` (68, 2) in a photo of `shape` (h, w), as `fit` says; None where the photo
    ends about where the neck starts (no neck to draw)."""
    frame = FaceFrame.of(landmarks)
    f = to_face(frame, frame.lm)
    chin_y = float(f[8, 1])
    lines = []
    for side, name in ((-1, "left"), (1, "right")):
        kept = _in_canvas(to_photo(frame, _side(fit, f, side, chin_y)), shape, SHORTEST * frame.iod)
        if kept is None:
            return None
        lines.append(Line(name, kept, width=width, taper=TAPER))
    return Part(NAME, lines, fill="skin")


def _side(fit: NeckFit, f: np.ndarray, side: int, chin_y: float) -> np.ndarray:
    """One neck line's points (n, 2) in the face frame (`f`: the landmarks there): from the jaw's
    outline at the neck's edge down `LENGTH` past the chin, flaring at its end."""
    jaw = f[3:9] if side < 0 else f[8:14]
    order = np.argsort(jaw[:, 0])
    edge0 = fit.x + side * fit.width / 2
    top = float(np.interp(edge0, jaw[order, 0], jaw[order, 1]))
    top = min(top, chin_y)
    t = np.linspace(top, chin_y + LENGTH, 7)
    down = (t - chin_y) / LENGTH
    flare = FLARE * fit.width * np.clip(down, 0.0, None) ** 2
    x = fit.x + fit.lean * (t - chin_y) + side * (fit.width / 2 + flare)
    x[0] = edge0  # on the jaw itself
    return np.stack([x, t], axis=-1)


def _in_canvas(pts: np.ndarray, shape: tuple[int, int], least: float) -> np.ndarray | None:
    """`pts` (n, 2) down to where they leave the canvas of `shape` (h, w) at its bottom (the last
    point on the border); None where what is left drops less than `least` pixels."""
    h = shape[0]
    out = [pts[0]]
    for a, b in zip(pts, pts[1:]):
        if b[1] > h - 1:
            if a[1] < h - 1:
                out.append(a + (b - a) * (h - 1 - a[1]) / (b[1] - a[1]))
            break
        out.append(b)
    return np.array(out) if len(out) >= 2 and out[-1][1] - out[0][1] >= least else None


def under_beard(neck: Part, beard: Part | None) -> Part:
    """`neck` with each line's stretch inside the `beard`'s closed outlines cut off (the beard
    covers the neck as it covers the jaw); a line wholly inside is switched off."""
    if beard is None:
        return neck
    import cv2

    outlines = [np.asarray(ln.points, np.float32) for ln in beard.lines if ln.closed and ln.on]
    if not outlines:
        return neck
    lines = []
    for ln in neck.lines:
        dense = _densify(ln.points)
        inside = np.array([any(cv2.pointPolygonTest(o, (float(x), float(y)), False) >= 0
                               for o in outlines) for x, y in dense])
        keep = np.flatnonzero(~inside)
        if len(keep) < 2:
            lines.append(Line(ln.name, ln.points, on=False, width=ln.width, taper=ln.taper))
            continue
        first = int(keep[0])  # from the first point below the beard on
        pts = dense[first:][::4] if len(dense[first:]) > 8 else dense[first:]
        pts = np.vstack([pts, dense[-1:]]) if not np.allclose(pts[-1], dense[-1]) else pts
        lines.append(Line(ln.name, pts, on=ln.on, width=ln.width, taper=ln.taper))
    return Part(neck.name, lines, fill=neck.fill)


def _densify(pts: np.ndarray, k: int = 4) -> np.ndarray:
    """`pts` (n, 2) with `k - 1` points added evenly inside each segment ((n - 1) k + 1, 2)."""
    s = np.linspace(0.0, 1.0, k, endpoint=False)[:, None]
    seg = [a + s * (b - a) for a, b in zip(pts, pts[1:])]
    return np.vstack(seg + [pts[-1:]])
