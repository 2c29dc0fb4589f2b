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
small to hold strands gets no part at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from .line_template import FaceFrame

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


def _disc(radius: float) -> np.ndarray:
    r = max(1, int(round(radius)))
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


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
    core = cv2.erode(m, _disc(max(1.0, 2 * params.derivative * iod)))
    gx, gy = gx * core, gy * core
    s = max(1.0, params.window * iod)
    norm = np.maximum(cv2.GaussianBlur(core, (0, 0), s), 1e-6)
    jxx, jxy, jyy = (cv2.GaussianBlur(a, (0, 0), s) / norm for a in (gx * gx, gx * gy, gy * gy))
    trace = jxx + jyy
    diff = np.sqrt((jxx - jyy) ** 2 + 4 * jxy ** 2)
    coherence = np.where(trace > 1e-9, diff / np.maximum(trace, 1e-9), 0.0)
    across = 0.5 * np.arctan2(2 * jxy, jxx - jyy)  # the gradient's (major) axis
    along = across + np.pi / 2
    direction = np.stack([np.cos(along), np.sin(along)], axis=-1)
    inside = cv2.erode(hair.astype(np.uint8), _disc(params.margin * iod)) > 0
    return Flow(direction, coherence.astype(np.float64), trace.astype(np.float64), inside)


def _sample(field: np.ndarray, p: np.ndarray) -> np.ndarray:
    """`field` (h, w[, c]) at the pixel nearest point `p` (x, y)."""
    h, w = field.shape[:2]
    x = min(max(int(round(p[0])), 0), w - 1)
    y = min(max(int(round(p[1])), 0), h - 1)
    return field[y, x]


def _trace_half(flow: Flow, start: np.ndarray, heading: np.ndarray, taken: np.ndarray,
                step: float, max_steps: int, params: StrandParams) -> list[np.ndarray]:
    """Points from `start` along the flow, first `heading` (2,), each `step` pixels on (midpoint
    rule, the field's sign turned to the heading), until it leaves `flow.inside`, meets `taken`
    (h, w bool: near a strand already drawn), the coherence falls under `params.coherence`, it
    turns more than `params.max_turn` degrees in a step, or `max_steps` are taken."""
    cos_turn = np.cos(np.deg2rad(params.max_turn))
    pts, p, d = [], start.astype(np.float64), heading
    h, w = taken.shape
    for _ in range(max_steps):
        v = _sample(flow.direction, p)
        v = v if v @ d >= 0 else -v
        mid = p + 0.5 * step * v
        v2 = _sample(flow.direction, mid)
        v2 = v2 if v2 @ v >= 0 else -v2
        q = p + step * v2
        if not (0 <= q[0] < w and 0 <= q[1] < h) or v2 @ d < cos_turn:
            break
        if (not _sample(flow.inside, q) or _sample(taken, q)
                or _sample(flow.coherence, q) < params.coherence):
            break
        pts.append(q)
        p, d = q, v2
    return pts


def trace(flow: Flow, seed: np.ndarray, taken: np.ndarray, iod: float,
          params: StrandParams = DEFAULT) -> np.ndarray:
    """The streamline (n, 2) through the point `seed` (x, y), traced both ways along `flow`
    (see `_trace_half`), at most `params.max_length` IOD long in all."""
    step = max(0.5, params.step * iod)
    half = int(np.ceil(params.max_length * iod / step / 2))
    d = _sample(flow.direction, seed)
    fwd = _trace_half(flow, seed, d, taken, step, half, params)
    back = _trace_half(flow, seed, -d, taken, step, half, params)
    return np.array(back[::-1] + [np.asarray(seed, np.float64)] + fwd)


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


def find_strands(grey: np.ndarray, hair: np.ndarray, keep_out: np.ndarray, iod: float,
                 params: StrandParams = DEFAULT) -> list[np.ndarray]:
    """Strand centre lines (each (n, 2), photo pixels) in the hair mask `hair` (h, w) of the grey
    photo `grey` (h, w), none within `keep_out` (h, w bool: the face), for a face `iod` pixels
    between the eyes: streamlines from the strongest seeds, each at least
    `params.spacing` / 2 IOD from every other, the longest `params.count` of those at least
    `params.min_length` long. None when the hair is under `params.min_area` IOD²."""
    if hair.sum() < params.min_area * iod * iod:
        return []
    flow = hair_flow(grey, hair, iod, params)
    flow.inside &= ~keep_out
    taken = np.zeros(hair.shape, bool)
    gap = _disc(0.5 * params.spacing * iod)
    found: list[np.ndarray] = []
    for seed in _seeds(flow, iod, params)[: 8 * params.count]:
        if taken[int(seed[1]), int(seed[0])]:
            continue
        pts = trace(flow, seed, taken, iod, params)
        if _length(pts) < params.min_length * iod:
            continue
        found.append(pts)
        line = np.zeros(hair.shape, np.uint8)
        cv2.polylines(line, [np.round(pts).astype(np.int32)], False, 1, 1)
        taken |= cv2.dilate(line, gap) > 0
    found.sort(key=_length, reverse=True)
    return found[: params.count]


def strand_part(photo: np.ndarray, hair: np.ndarray, landmarks: np.ndarray,
                params: StrandParams = DEFAULT) -> Part | None:
    """The `hair_strands` part for the RGB `photo` (H, W, 3) whose hair mask is `hair` (H, W) and
    face `landmarks` (68, 2): one tapered line a strand, Catmull-Rom control points every
    `params.point_step` IOD, each switchable on its own; None without strands (a bald head,
    short hair, no oriented texture)."""
    frame = FaceFrame.of(landmarks)
    grey = cv2.cvtColor(np.ascontiguousarray(photo), cv2.COLOR_RGB2GRAY).astype(np.float32) / 255
    keep_out = _face(frame, hair.shape, params.margin)
    found = find_strands(grey, hair.astype(bool), keep_out, frame.iod, params)
    lines = [Line(f"strand_{i + 1}", _resample(pts, params.point_step * frame.iod),
                  width=params.width * frame.iod, taper=(params.taper, params.taper))
             for i, pts in enumerate(found)]
    return Part(PART, lines) if lines else None


def _face(frame: FaceFrame, shape: tuple[int, int], margin: float) -> np.ndarray:
    """The face below the brows (jaw and brows, landmarks 0-26) widened by `margin` IOD: no
    strand crosses it."""
    lm = frame.lm
    brows = lm[17:27] - 0.05 * frame.iod * frame.ey
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(np.vstack([lm[0:17], brows[::-1]])).astype(np.int32)], 1)
    return cv2.dilate(mask, _disc(margin * frame.iod)) > 0
