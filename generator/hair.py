"""The hair's outline as the cartoon's lines: the part `hair` (and, beside it, `hair_strands`
and `headwear`) from the masks that `hair_mask.py` finds.

The masks' jagged outline is simplified so small spurs go and large corners stay (`masks.py`),
and cut into `back` (the head's silhouette against the backdrop) and `fringe` (where hair meets
the face, the neck and the clothes); round a bald crown into each side patch's hairline, and
round a hat into the hair left showing below it.
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from . import strands
from .hair_mask import EARS, Segmentation, jaw_cut, segment
from .hair_model import HairModel, face_xy, to_face
from .headwear import headwear_part, ornament
from .line_template import FaceFrame
from .masks import (
    SPUR,
    WIDTH,
    corner_splits,
    fill_holes,
    flag_runs,
    outline,
    past_border,
    simplify,
)

MIN_EXTRA = 1.0  # a line's further pieces shorter than this (iods) are dropped: notches,
                 # curls and earrings along the hairline, which would end in small loops
SIDE_HAIRLINE = EARS - 0.15
"""The hairline of the hair round a bald crown is drawn above this height: its region then
closes above the ear, where the head's outline turns out round it."""
UNDER_HAT = 0.3
"""Least length (iods) of a piece of hair's outline against the backdrop for it to be outlined
below a hat on one side of the face: hair between a brim and the ear shows there for less than
an iod. A piece across the face needs an iod, as a whole head's `back` does (a visor's shadow
over the brows is no fringe)."""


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
    runs = sorted(flag_runs(_smooth_flags(flags, max(2, int(0.08 * frame.iod)))),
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
    runs = [r for r in flag_runs(_smooth_flags(outer, max(2, int(0.15 * frame.iod))))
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
    cut = jaw_cut(frame) - 1.5 / frame.iod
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
