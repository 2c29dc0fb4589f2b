"""Hair strands: a few tapered strokes inside the hair mass that run the way the hair runs.

An artist draws hair as strokes inside its mass, not as an outline alone (issue #12, item 4):
on FS2K's drawings two thirds of the artists' lines outside the face's features were never
drawn by a cartoon whose hair is only its outline. Strokes of any density inside the hair
raise the plain line-agreement score (horizontal stripes did), so strands must follow the
hair's flow to be worth drawing.

The flow is the photo's own: the structure tensor of its grey image, gradients taken only
between hair pixels (the hair's silhouette against the backdrop or the skin is not its
texture) and smoothed by normalised convolution inside the hair, so its dominant orientation
is the strands' direction and its coherence says how sure it is. Seeds are where that
texture is strong and coherent; from each, a streamline is traced both ways along the flow
until it leaves the hair (shrunk by a margin), the coherence falls, it turns sharply, or it
comes near a strand already drawn. Lengths, spacing and margins are in inter-ocular
distances (IOD), so a strand is as long on a passport photo as on a phone's. The longest
strands are kept first: fewer, longer strokes read as a cartoonist's hair, many short ones
as noise. Each strand is a line of its own part, `hair_strands` (no fill), with its own
on/off switch, so the editor can switch any or all of them off; a bald head or hair too
small to hold strands gets no part at all. The parameters (`StrandParams`) are the style's
(`Style.strand_params`): `train-style` fits them to an artist's drawings (`strand_fit.py`);
`DEFAULT` holds the hand-set ones.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any, Mapping

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from .line_template import FaceFrame
from .masks import poly_mask

PART = "hair_strands"
"""The strands' part name in the cartoon document (lines `strand_1`, `strand_2`, ...)."""


@dataclass(frozen=True)
class StrandParams:
    """How strands are found and drawn; lengths in inter-ocular distances (IOD).

    `min_area`: least hair area (IOD²) that gets strands (the default's on/off rule);
    `derivative` and `window`: the structure tensor's gradient and integration scales;
    `margin`: how far inside the hair's outline strands stay; `spacing`: the seed grid and
    the least distance between strands; `step`: the tracing step; `min_length`/`max_length`:
    a strand's length bounds; `coherence`: where the flow is less sure than this a strand
    stops; `max_turn`: the sharpest turn (degrees) per `step`; `count`: at most this many;
    `width`: stroke width (IOD); `taper`: thinning fraction at each end; `point_step`: the
    control points' spacing along a strand (Catmull-Rom through them)."""

    min_area: float = 1.0
    derivative: float = 0.015
    window: float = 0.16
    margin: float = 0.08
    spacing: float = 0.14
    step: float = 0.02
    min_length: float = 0.45
    max_length: float = 2.5
    coherence: float = 0.25
    max_turn: float = 12.0
    count: int = 32
    width: float = 0.03
    taper: float = 0.45
    point_step: float = 0.15

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON object (the style file's `strands`)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "StrandParams":
        """Parameters from the JSON object `d`; a name it lacks keeps its default (a style
        written before that parameter existed), one this pictoon does not know, or a value
        that is not a positive number, raises ValueError naming it."""
        known = {f.name: f for f in fields(cls)}
        out: dict[str, Any] = {}
        for key, value in d.items():
            if key not in known:
                raise ValueError(f"unknown strand parameter {key!r}")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ValueError(f"strand parameter {key!r}: expected a positive number")
            out[key] = int(value) if key == "count" else float(value)
        return cls(**out)


DEFAULT = StrandParams()


@dataclass
class Flow:
    """The hair's orientation field on the photo's pixel grid (h, w): `direction` (h, w, 2) unit
    vectors along the strands (sign arbitrary), `coherence` (h, w) in [0, 1] (1: one clear
    orientation), `energy` (h, w) the texture's gradient energy, `inside` (h, w) bool where
    strands may run."""

    direction: np.ndarray
    coherence: np.ndarray
    energy: np.ndarray
    inside: np.ndarray


def disc(radius: float) -> np.ndarray:
    """A disc-shaped morphology kernel of `radius` pixels (at least 1), for OpenCV."""
    r = max(1, int(round(radius)))
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def _blur(a: np.ndarray, sigma: float) -> np.ndarray:
    """`a` (h, w, float32) Gaussian-blurred by `sigma` pixels; a wide blur is done at a quarter
    of the pixels and scaled back (the same field within a fraction of a pixel, a quarter
    of the time)."""
    if sigma < 6:
        return cv2.GaussianBlur(a, (0, 0), sigma)
    h, w = a.shape
    small = cv2.resize(a, ((w + 1) // 2, (h + 1) // 2), interpolation=cv2.INTER_AREA)
    return cv2.resize(cv2.GaussianBlur(small, (0, 0), sigma / 2), (w, h),
                      interpolation=cv2.INTER_LINEAR)


def hair_flow(grey: np.ndarray, hair: np.ndarray, iod: float,
              params: StrandParams = DEFAULT) -> Flow:
    """The orientation field of the grey image `grey` (h, w, float) inside the mask `hair` (h, w)
    for a face `iod` pixels between the eyes: gradients at `params.derivative` IOD kept only
    where the derivative stencil lies in the hair, their tensor averaged over
    `params.window` IOD by normalised convolution inside the hair (so the silhouette's edge
    does not set the direction), its major axis turned a quarter: along the texture."""
    m = hair.astype(np.float32)
    g = cv2.GaussianBlur(grey.astype(np.float32), (0, 0), max(0.5, params.derivative * iod))
    gx, gy = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3)
    core = cv2.erode(m, disc(max(1.0, 2 * params.derivative * iod)))
    gx, gy = gx * core, gy * core
    s = max(1.0, params.window * iod)
    norm = np.maximum(_blur(core, s), 1e-6)
    jxx, jxy, jyy = (_blur(a, s) / norm for a in (gx * gx, gx * gy, gy * gy))
    trace = jxx + jyy
    diff = np.sqrt((jxx - jyy) ** 2 + 4 * jxy ** 2)
    coherence = np.where(trace > 1e-9, diff / np.maximum(trace, 1e-9), 0.0)
    across = 0.5 * np.arctan2(2 * jxy, jxx - jyy)  # the gradient's (major) axis
    along = across + np.pi / 2
    direction = np.stack([np.cos(along), np.sin(along)], axis=-1)
    inside = cv2.erode(hair.astype(np.uint8), disc(params.margin * iod)) > 0
    return Flow(direction, coherence.astype(np.float64), trace.astype(np.float64), inside)


def _trace_half(direction: np.ndarray, free: np.ndarray, start: tuple[float, float],
                heading: tuple[float, float], step: float, max_steps: int, cos_turn: float
                ) -> list[tuple[float, float]]:
    """Points from `start` (x, y) along the field `direction` (h, w, 2), first `heading`, each
    `step` pixels on (midpoint rule, the field's sign turned to the heading each time), while
    they land on `free` (h, w bool: inside the hair, coherent, not near a strand already
    drawn) and turn by less than arccos(`cos_turn`) a step; at most `max_steps`. (Plain floats:
    this loop is most of the strands' time.)"""
    h, w = free.shape
    pts: list[tuple[float, float]] = []
    (x, y), (dx, dy) = start, heading
    for _ in range(max_steps):
        vx, vy = direction[min(max(int(y + 0.5), 0), h - 1), min(max(int(x + 0.5), 0), w - 1)]
        if vx * dx + vy * dy < 0:
            vx, vy = -vx, -vy
        mx, my = x + 0.5 * step * vx, y + 0.5 * step * vy
        ux, uy = direction[min(max(int(my + 0.5), 0), h - 1), min(max(int(mx + 0.5), 0), w - 1)]
        if ux * vx + uy * vy < 0:
            ux, uy = -ux, -uy
        qx, qy = x + step * ux, y + step * uy
        if (not (0 <= qx < w - 0.5 and 0 <= qy < h - 0.5) or ux * dx + uy * dy < cos_turn
                or not free[int(qy + 0.5), int(qx + 0.5)]):
            break
        pts.append((qx, qy))
        x, y, dx, dy = qx, qy, float(ux), float(uy)
    return pts


def trace(flow: Flow, seed: np.ndarray, taken: np.ndarray, iod: float,
          params: StrandParams = DEFAULT) -> np.ndarray:
    """The streamline (n, 2) through the point `seed` (x, y), traced both ways along `flow` until
    it leaves `flow.inside`, meets `taken` (h, w, nonzero near a strand already drawn), the
    coherence falls under `params.coherence`, it turns more than `params.max_turn` degrees in
    a step of `params.step` IOD, or it is `params.max_length` IOD long in all."""
    return _trace(flow.direction, _free(flow, taken, params), seed, iod, params)


def _free(flow: Flow, taken: np.ndarray, params: StrandParams) -> np.ndarray:
    """Where a strand may run: inside the hair, coherent, not near one already drawn."""
    return flow.inside & (flow.coherence >= params.coherence) & ~taken.astype(bool)


def _trace(direction: np.ndarray, free: np.ndarray, seed: np.ndarray, iod: float,
           params: StrandParams) -> np.ndarray:
    step = max(0.5, params.step * iod)
    half = int(np.ceil(params.max_length * iod / step / 2))
    cos_turn = float(np.cos(np.deg2rad(params.max_turn)))
    x, y = float(seed[0]), float(seed[1])
    h, w = free.shape
    dx, dy = (float(v) for v in direction[min(int(y + 0.5), h - 1), min(int(x + 0.5), w - 1)])
    fwd = _trace_half(direction, free, (x, y), (dx, dy), step, half, cos_turn)
    back = _trace_half(direction, free, (x, y), (-dx, -dy), step, half, cos_turn)
    return np.array(back[::-1] + [(x, y)] + fwd, np.float64)


def _length(pts: np.ndarray) -> float:
    return float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0


def _resample(pts: np.ndarray, spacing: float) -> np.ndarray:
    """`pts` (n, 2) resampled to points `spacing` pixels apart along it (both ends kept)."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    n = max(2, int(round(s[-1] / spacing)) + 1)
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])], axis=1)


def _seeds(flow: Flow, iod: float, params: StrandParams) -> np.ndarray:
    """Candidate seeds (k, 2): a grid `params.spacing` IOD apart over the hair, strongest
    oriented texture first (coherence times the root of the gradient energy)."""
    g = max(2, int(round(params.spacing * iod)))
    ys, xs = np.mgrid[g // 2:flow.inside.shape[0]:g, g // 2:flow.inside.shape[1]:g]
    ok = flow.inside[ys, xs] & (flow.coherence[ys, xs] >= 1.5 * params.coherence)
    xs, ys = xs[ok], ys[ok]
    strength = flow.coherence[ys, xs] * np.sqrt(flow.energy[ys, xs])
    order = np.argsort(-strength, kind="stable")
    return np.stack([xs[order], ys[order]], axis=1).astype(np.float64)


@dataclass
class HairField:
    """What strands are traced in, computed once per photo and reused for any tracing
    parameters (`train-style` tries many): the `flow` over the hair's bounding box (padded by
    the tensor's reach, its `inside` already off the face), the box's top-left `offset` (x, y)
    in the photo, and the face's `iod` in pixels."""

    flow: Flow
    offset: tuple[int, int]
    iod: float


def hair_field(grey: np.ndarray, hair: np.ndarray, keep_out: np.ndarray, iod: float,
               params: StrandParams = DEFAULT) -> HairField | None:
    """The flow of the grey photo `grey` (h, w) in the hair mask `hair` (h, w), off `keep_out`
    (h, w bool: the face), for a face `iod` pixels between the eyes, at `params`' flow scales
    (`derivative`, `window`, `margin`); None when the hair is under `params.min_area` IOD²."""
    if hair.sum() < params.min_area * iod * iod:
        return None
    # the hair's bounding box, padded by the tensor's reach: the filters' work is the hair's
    ys, xs = np.nonzero(hair)
    pad = int(np.ceil(3 * params.window * iod)) + 2
    y0, x0 = max(0, ys.min() - pad), max(0, xs.min() - pad)
    box = np.s_[y0:ys.max() + pad + 1, x0:xs.max() + pad + 1]
    flow = hair_flow(grey[box], hair[box], iod, params)
    flow.inside &= ~keep_out[box]
    return HairField(flow, (int(x0), int(y0)), iod)


def follow(field: HairField, params: StrandParams = DEFAULT) -> list[np.ndarray]:
    """Strand centre lines (each (n, 2), photo pixels) traced in `field`: streamlines from the
    strongest seeds, each at least `params.spacing` / 2 IOD from every other, the longest
    `params.count` of those at least `params.min_length` long."""
    flow, iod = field.flow, field.iod
    taken = np.zeros(flow.inside.shape, np.uint8)  # 1 within spacing / 2 of a strand
    gap = 2 * max(1, int(round(0.5 * params.spacing * iod))) - 1  # OpenCV draws 2 px wider
    found: list[np.ndarray] = []
    free = _free(flow, taken, params)
    for seed in _seeds(flow, iod, params)[: 8 * params.count]:
        if not free[int(seed[1]), int(seed[0])]:
            continue
        pts = _trace(flow.direction, free, seed, iod, params)
        if _length(pts) < params.min_length * iod:
            continue
        found.append(pts + field.offset)
        cv2.polylines(taken, [np.round(pts).astype(np.int32)], False, 1, gap)
        free &= taken == 0
    found.sort(key=_length, reverse=True)
    return found[: params.count]


def find_strands(grey: np.ndarray, hair: np.ndarray, keep_out: np.ndarray, iod: float,
                 params: StrandParams = DEFAULT) -> list[np.ndarray]:
    """Strand centre lines (each (n, 2), photo pixels) in the hair mask `hair` (h, w) of the grey
    photo `grey` (h, w), none within `keep_out` (h, w bool: the face), for a face `iod` pixels
    between the eyes: `follow` in its `hair_field`. None when the hair is under
    `params.min_area` IOD²."""
    field = hair_field(grey, hair, keep_out, iod, params)
    return [] if field is None else follow(field, params)


def photo_field(photo: np.ndarray, hair: np.ndarray, landmarks: np.ndarray,
                params: StrandParams = DEFAULT) -> HairField | None:
    """The `hair_field` of the RGB `photo` (H, W, 3) with hair mask `hair` (H, W) and face
    `landmarks` (68, 2), kept off the face below the brows."""
    frame = FaceFrame.of(landmarks)
    grey = cv2.cvtColor(np.ascontiguousarray(photo), cv2.COLOR_RGB2GRAY).astype(np.float32) / 255
    keep_out = face_mask(frame, hair.shape, params.margin)
    return hair_field(grey, hair.astype(bool), keep_out, frame.iod, params)


def strand_lines(field: HairField | None, params: StrandParams = DEFAULT) -> list[Line]:
    """The strands `follow` finds in `field` as tapered lines `strand_1`, ... (Catmull-Rom
    control points every `params.point_step` IOD, width `params.width` IOD)."""
    if field is None:
        return []
    return [Line(f"strand_{i + 1}", _resample(pts, params.point_step * field.iod),
                 width=params.width * field.iod, taper=(params.taper, params.taper))
            for i, pts in enumerate(follow(field, params))]


def strand_part(photo: np.ndarray, hair: np.ndarray, landmarks: np.ndarray,
                params: StrandParams = DEFAULT) -> Part | None:
    """The `hair_strands` part for the RGB `photo` (H, W, 3) whose hair mask is `hair` (H, W) and
    face `landmarks` (68, 2): one tapered line a strand (`strand_lines`), each switchable on
    its own; None without strands (a bald head, short hair, no oriented texture)."""
    lines = strand_lines(photo_field(photo, hair, landmarks, params), params)
    return Part(PART, lines) if lines else None


def face_mask(frame: FaceFrame, shape: tuple[int, int], margin: float) -> np.ndarray:
    """(h, w) = `shape` bool: the face of `frame` below the brows (jaw and brows, landmarks
    0-26) widened by `margin` IOD: no strand crosses it."""
    lm = frame.lm
    brows = lm[17:27] - 0.05 * frame.iod * frame.ey
    mask = poly_mask(shape, np.vstack([lm[0:17], brows[::-1]])).astype(np.uint8)
    return cv2.dilate(mask, disc(margin * frame.iod)) > 0
