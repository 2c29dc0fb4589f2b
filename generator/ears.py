"""The ears: seen in the photo or not, and drawn as an artist draws a visible ear.

The ear lines matched on the expected sketch knew neither: the sketch of a mean face has an
ear's ghost beside every jaw, so a hidden ear was often drawn, and a visible one came out as a
flat stroke along the jaw (the matcher's prior lies on the face's outline). Here the photo
decides. Beside the face's outline at ear height (jaw landmarks 0-3 and 13-16, and up to the
temple), per row across the face's own axes, the run of skin outward from the jaw: the person
(`Segmentation.person`, else the head) less the hair and any hat. An ear shows where that run
is wide over enough rows (`visible`); then its line is the run's outer edge, a C from where the
ear leaves the head (the temple, or the hair's edge over it) to the lobe, and, from the lobe,
a short inner curl (the concha's rim) as the line's second stroke (`splits`), so one switch,
`face.ear_left` / `face.ear_right`, still shows or hides the whole ear. A hidden ear (hair,
backdrop or shadow beside the jaw) is switched off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pictoon.protocol.cartoon import Part

from .hair_mask import Segmentation
from .hair_model import to_face, to_photo
from .line_template import FaceFrame
from .masks import flag_runs

SIDES = {"ear_left": -1, "ear_right": 1}
"""The ear lines by name and their side: -1 the image-left (jaw landmarks 0-3), 1 the right."""
JAW = {-1: (0, 1, 2, 3), 1: (16, 15, 14, 13)}
ABOVE = 0.3
"""How far above the jaw's top landmark (inter-ocular distances) an ear may start: the helix
reaches the brows' height."""
REACH = 0.4
"""The widest run of skin read beside the jaw (inter-ocular distances)."""
STEP = 0.01
"""Sample spacing across and down (inter-ocular distances)."""
MIN_RUN = 0.05
"""A row is an ear's where skin runs at least this far out from the jaw (inter-ocular
distances); an ear stands 0.1-0.25 out on a frontal face, a cheek's curve past the jaw's
landmarks a few hundredths."""
MIN_SPAN = 0.25
"""The least height (inter-ocular distances) of the rows that are an ear's, one unbroken
stretch: a lock of hair's gap or a collar's corner are shorter."""
MAX_RUN = 0.32
"""The most an ear's rim stands out (inter-ocular distances): a backdrop the segmentation
took for skin runs further, and is cut here."""
RIM = (0.0, 0.22, 0.5, 0.78, 1.0)
"""Where down the ear's rows (0 top, 1 lobe) the rim's control points lie."""
CURL = ((0.74, 0.3), (0.55, 0.55), (0.35, 0.55), (0.22, 0.4))
"""The inner curl's control points after the lobe: (height down the ear, share of the rim's
width out from the jaw), a short hook up from the lobe inside the rim."""


@dataclass(frozen=True)
class EarFit:
    """One ear as the photo shows it: its line's control points (7, 2) in the photo's pixels,
    the rim (5 points, top to lobe) then the curl (the line's second stroke from the lobe), and
    the rows measured (`top`, `lobe`: face-frame heights, inter-ocular distances)."""

    points: np.ndarray
    top: float
    lobe: float


def beside(mask: np.ndarray, landmarks: np.ndarray, side: int, out: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    """What `mask` (h, w) bool holds beside the jaw on `side` (-1, 1) of a face with `landmarks`
    (68, 2): per row from `ABOVE` over the jaw's top landmark down to its fourth, `STEP` apart,
    the face-frame height (k,), and the mask at each distance `out` (m,) from the jaw (inter-ocular
    distances), (k, m); off the photo is False."""
    frame = FaceFrame.of(landmarks)
    jaw = to_face(frame, landmarks[list(JAW[side])])
    ys = np.arange(jaw[0, 1] - ABOVE, jaw[-1, 1] + 1e-9, STEP)
    xs = jaw_x(jaw, ys)
    pts = np.stack([xs[:, None] + side * out[None], np.broadcast_to(ys[:, None], (len(ys), len(out)))],
                   axis=-1)
    px = np.round(to_photo(frame, pts)).astype(int)
    h, w = mask.shape
    inside = (px[..., 0] >= 0) & (px[..., 0] < w) & (px[..., 1] >= 0) & (px[..., 1] < h)
    hit = np.zeros(inside.shape, bool)
    hit[inside] = mask[px[inside][:, 1], px[inside][:, 0]]
    return ys, hit


def runs(skin: np.ndarray, landmarks: np.ndarray, side: int) -> tuple[np.ndarray, np.ndarray]:
    """Per row beside the jaw on `side` (-1, 1) of a face with `landmarks` (68, 2) (`beside`): the
    face-frame height (k,) and how far skin runs out from the jaw (k,), inter-ocular distances, in
    the mask `skin` (h, w) bool; a row whose first sample outside the jaw is not skin runs 0."""
    ys, hit = beside(skin, landmarks, side, np.arange(STEP, REACH + 1e-9, STEP))
    run = np.argmin(np.concatenate([hit, np.zeros((len(ys), 1), bool)], axis=1), axis=1)
    return ys, run * STEP


def jaw_x(jaw: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """The jaw's face-frame x (k,) at heights `ys` (k,), from its points `jaw` (4, 2) top first;
    straight up from the top one above it."""
    order = np.argsort(jaw[:, 1])
    return np.interp(ys, jaw[order, 1], jaw[order, 0])


def visible(ys: np.ndarray, run: np.ndarray) -> tuple[int, int] | None:
    """The rows (first, last index into `ys` (k,)) of the longest unbroken stretch whose skin
    `run` (k,) reaches `MIN_RUN`, if it spans `MIN_SPAN`; else None (the ear does not show)."""
    rows = [(a - 1, b - 2) for a, b in flag_runs(np.r_[False, run >= MIN_RUN])]  # (first, last)
    best = max(rows, key=lambda r: r[1] - r[0], default=None)  # (the first of the longest)
    if best is None or ys[best[1]] - ys[best[0]] < MIN_SPAN:
        return None
    return best


def fit(skin: np.ndarray, landmarks: np.ndarray, side: int) -> EarFit | None:
    """The ear on `side` (-1, 1) of a face with `landmarks` (68, 2) read from the mask `skin`
    (h, w) bool, or None where it does not show."""
    ys, run = runs(skin, landmarks, side)
    rows = visible(ys, run)
    if rows is None:
        return None
    a, b = rows
    y, r = ys[a:b + 1], np.minimum(run[a:b + 1], MAX_RUN)
    r = np.convolve(np.pad(r, 2, mode="edge"), np.ones(5) / 5, mode="valid")  # a drawn rim
    frame = FaceFrame.of(landmarks)
    jaw = to_face(frame, landmarks[list(JAW[side])])
    height = y[-1] - y[0]

    def at(t: float, share: float) -> np.ndarray:
        yy = y[0] + t * height
        return np.array([jaw_x(jaw, np.array([yy]))[0] + side * share * np.interp(yy, y, r), yy])

    rim = [at(t, 1.0) for t in RIM]
    rim[-1] = at(1.0, 0.2)  # the lobe joins the jaw
    curl = [at(t, s) for t, s in CURL]
    return EarFit(to_photo(frame, np.array(rim + curl)), float(y[0]), float(y[-1]))


def skin_beside(seg: Segmentation) -> np.ndarray:
    """The pixels (h, w) bool that may be an ear's: the person (else the head) less the hair
    and any hat."""
    body = seg.person if seg.person is not None else seg.head
    out = body & ~seg.hair
    return out if seg.headwear is None else out & ~seg.headwear


def fits(seg: Segmentation, landmarks: np.ndarray) -> dict[str, EarFit | None]:
    """Each ear line's fit (by name, `SIDES`) in the segmentation `seg` of a face with
    `landmarks` (68, 2), None where the ear does not show."""
    skin = skin_beside(seg)
    return {name: fit(skin, landmarks, side) for name, side in SIDES.items()}


def scaled(found: dict[str, EarFit | None], fn) -> dict[str, EarFit | None]:
    """`found` with every ear's points mapped by `fn` ((n, 2) -> (n, 2)): from the frame the hair
    was measured in to the photo's."""
    return {k: None if f is None else replace(f, points=fn(f.points.copy()))
            for k, f in found.items()}


def apply(face: Part, found: dict[str, EarFit | None]) -> Part:
    """A copy of the `face` part whose ear lines are the photo's (`found`, by line name): a
    visible ear's line its rim and curl (split at the lobe), switched on; a hidden ear's
    switched off, its points kept (the editor may switch it back on)."""
    lines = []
    for ln in face.lines:
        ear = found.get(ln.name)
        if ln.name not in found:
            lines.append(ln)
        elif ear is None:
            lines.append(replace(ln, on=False))
        else:
            lines.append(replace(ln, points=ear.points, on=True, splits=(len(RIM) - 1,)))
    return replace(face, lines=lines)
