"""Glasses: found from the photo and drawn as the cartoon's own lines, a part of their own.

Glasses are one of the strongest cues of who someone is, and the paper's training faces had
none. A frame is a thin dark ridge of the grey image (the ridge filter `age_lines.ridges`), so
glasses are told by two things a bare face lacks: a ridge across the nose's bridge between the
eyes, and ridges ringing each eye beyond its lids (below the lower lid, beside the corners),
not on the brows. Each eye is searched along rays from its centre over an ellipse's ring
(`RING`); the strongest ridge on each ray is the rim there. A face has glasses when the
bridge's peak and the share of rays that meet a rim both pass their thresholds, or, for thin
and rimless frames whose bridge is faint, where a fainter bridge comes with a closed *loop*: the
rays' ridges lie on the smoothed rim, beyond the lids, all round the eye below the brows
(`_loop`). The thresholds were chosen on the calibration portraits of
`training/glasses/labels.json` and FS2K's development photos only (docs/generator.md,
"Glasses"); the faintest frames may still be missed.

Drawn: each rim as a smooth closed Catmull-Rom outline (the rays' radii smoothed by a few
Fourier terms, so a missed ray follows its neighbours), the bridge across the nose, and the
temples' stubs towards the ears where a ridge runs there, as heavy as the frame the photo
shows (`glasses_look`: thick, thin, or rimless, whose rims are a faint open lens edge), its
colour and a dark lens's stored with the cartoon's colours; lengths in inter-ocular distances
(IOD), in the face's own frame (`line_template.FaceFrame`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from .age_lines import bridge_box, ridges
from .glasses_look import KINDS, LOOK, FrameLook, LookParams, Profiles, measure, to_lab
from .hair_model import to_face, to_photo
from .line_template import FaceFrame
from .masks import FaceCrop, face_crop, poly_mask
from .strands import disc

PART = "glasses"
"""The part's name; its lines `rim_left`, `rim_right`, `bridge`, `temple_left`, `temple_right`."""

FILL = "lens"
"""The part's fill kind: each rim's inside, the skin faintly tinted where a theme fills
(`protocol.look.tint`)."""

RING = (0.42, 0.3)
"""The half-axes (IOD) of the ellipse about each eye's centre that the rays are scaled to: a
lens is about 0.8 IOD wide and 0.6 high."""

RAYS = 48
"""Rays per eye."""


@dataclass(frozen=True)
class GlassesParams:
    """How glasses are found and drawn; lengths in IOD.

    `work_iod`: the IOD the face is resampled to first (the filter's scale is then fixed
    pixels); `sigma`: the ridge filter's scale (pixels at `work_iod`); `near`, `far`: the rays
    run from `near` to `far` times the `RING` ellipse; `lid`, `brow`: how far round the eye's
    and the brows' landmark outlines the rays see nothing (a lid or a brow is no rim);
    `rim`: a ray meets the rim where its peak passes this; `bridge`: the bridge's score
    (`_bridge`) that says glasses; `ring`: the share of both eyes' rays that must meet a rim
    as well; `temple`: the share of a temple's path that must pass `rim`; `harmonics`: Fourier
    terms of the rim's radii, `stray`: how far off their first fit a ray is left out (in
    `RING` multiples).
    `bridge` and `ring` were chosen on the calibration portraits of `training/glasses/
    labels.json` only: bridge scores 0.003-0.026 on the 42 bare faces, 0.037-0.109 on 30 of
    the 33 with glasses (three thin frames 0.022-0.029); `ring` just under the least of the
    glasses' (0.17), a guard against a lone horizontal crease.
    The thin frames' route: `loop_fit`, `loop_near`: a ray's ridge counts for the loop where it
    passes `rim` within `loop_fit` (`RING` multiples) of the smoothed rim, at `loop_near` or
    more (the folds and the socket just outside the lids hug `near`); `thin_bridge`,
    `thin_loop`: a bridge of `thin_bridge` or more with a loop (`_loop`) of `thin_loop` or more
    says glasses too. Chosen on the 75 calibration portraits and FS2K's 356 photos (labelled by
    eye outside git): bare faces whose bridge reaches 0.019 loop at most 0.23, bare faces whose
    loop reaches 0.24 have bridges of at most 0.017; four of the six frames the first rule
    missed loop at 0.30-0.38 over bridges of 0.022-0.029."""

    work_iod: float = 64.0
    sigma: float = 1.2
    near: float = 0.55
    far: float = 1.35
    lid: float = 0.05
    brow: float = 0.06
    rim: float = 0.03
    bridge: float = 0.031
    ring: float = 0.15
    temple: float = 0.6
    harmonics: int = 3
    stray: float = 0.12
    loop_fit: float = 0.08
    loop_near: float = 0.8
    thin_bridge: float = 0.019
    thin_loop: float = 0.26


DEFAULT = GlassesParams()


@dataclass(frozen=True)
class Found:
    """What the search saw, in the face frame (IOD): `bridge` the bridge region's peak ridge
    response and `bridge_at` (2,) where; `ring` the share of rays (both eyes) meeting a rim;
    `rims` per eye ("left", "right") the rays' radii (RAYS,) as multiples of `RING` and their
    peaks (RAYS,), and `outlines` per eye its rim's smoothed outline (RAYS, 2); `loop` how
    closed the rims' ridges run round the eyes (`_loop`); `temples` per side the share of the
    temple's path past `params.rim`, and its path's ends (2, 2); `glasses` the verdict."""

    bridge: float
    bridge_at: np.ndarray
    ring: float
    loop: float
    rims: dict[str, tuple[np.ndarray, np.ndarray]]
    outlines: dict[str, np.ndarray]
    temples: dict[str, tuple[float, np.ndarray]]
    glasses: bool


@dataclass(frozen=True)
class _Crop:
    """The face's eye band resampled to `work_iod` (`face`, `masks.FaceCrop`): its grey ridge
    response `resp` (h, w) and its response to ridges along the eye line only `across`
    (h, w)."""

    face: FaceCrop
    resp: np.ndarray
    across: np.ndarray

    @property
    def frame(self) -> FaceFrame:
        """The landmarks' face frame in the crop's pixels."""
        return self.face.frame

    def to_photo(self, pts: np.ndarray) -> np.ndarray:
        """Face-frame points (..., 2) of the crop in the photo's pixels."""
        return self.face.to_photo(to_photo(self.frame, pts))


def _crop(photo: np.ndarray, landmarks: np.ndarray, params: GlassesParams) -> _Crop:
    """The eye band of the RGB `photo` (h, w, 3) (the face's width, the brows to the nose's
    tip) at `params.work_iod` pixels between the eyes, and its ridge response."""
    face = face_crop(photo, landmarks, 0.3, 0.4, params.work_iod)
    return _Crop(face, ridges(face.grey, params.sigma),
                 _across(face.grey, face.frame, params.sigma))


def _across(grey: np.ndarray, frame: FaceFrame, sigma: float) -> np.ndarray:
    """The response (h, w) of the grey image `grey` (h, w) to dark ridges running along the
    face's eye line: its second derivative across that line (Gaussian, scale `sigma` pixels),
    clipped at 0, times sigma squared (as `ridges` scales). A frame's bridge runs so; the
    creases between the brows and the nose's sides run up and down."""
    from .gauss import gaussian_filter  # SciPy's filter by OpenCV: no 0.4 s SciPy import

    g = functools.partial(gaussian_filter, grey, sigma)
    ey = frame.ey  # the second derivative along the unit ey, from the Hessian's terms
    h_rr, h_rc, h_cc = g(order=(2, 0)), g(order=(1, 1)), g(order=(0, 2))
    return sigma ** 2 * np.maximum(ey[1] ** 2 * h_rr + 2 * ey[0] * ey[1] * h_rc
                                   + ey[0] ** 2 * h_cc, 0)


def _blind(frame: FaceFrame, shape: tuple[int, int], params: GlassesParams) -> np.ndarray:
    """Where the rays see nothing (h, w) bool: the eyes' and brows' outlines, widened."""
    out = np.zeros(shape, bool)
    for idx, pad in ((range(36, 42), params.lid), (range(42, 48), params.lid),
                     (range(17, 22), params.brow), (range(22, 27), params.brow)):
        pts = frame.lm[list(idx)]
        hull = cv2.convexHull(pts.astype(np.float32)).reshape(-1, 2)
        out |= cv2.dilate(poly_mask(shape, hull).astype(np.uint8),
                          disc(pad * frame.iod)) > 0
    return out


def _sample(resp: np.ndarray, frame: FaceFrame, pts: np.ndarray) -> np.ndarray:
    """The response `resp` (h, w) at face-frame points `pts` (..., 2), bilinearly (0 outside)."""
    xy = to_photo(frame, pts).astype(np.float32)
    flat = xy.reshape(-1, 1, 2)
    out = cv2.remap(resp.astype(np.float32), flat[..., 0], flat[..., 1], cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    return out.reshape(pts.shape[:-1])


def _directions() -> np.ndarray:
    """The rays' unit directions (RAYS, 2) scaled to the `RING` ellipse, from image-right
    counter-clockwise (y down)."""
    a = 2 * np.pi * np.arange(RAYS) / RAYS
    return np.stack([RING[0] * np.cos(a), -RING[1] * np.sin(a)], axis=1)


def _eye_centre(frame: FaceFrame, side: str) -> np.ndarray:
    """An eye's centre (2,) in the face frame (its six landmarks' mean)."""
    idx = slice(36, 42) if side == "left" else slice(42, 48)
    return to_face(frame, frame.lm[idx].mean(axis=0))


def _rays(resp: np.ndarray, frame: FaceFrame, side: str, params: GlassesParams
          ) -> tuple[np.ndarray, np.ndarray]:
    """One eye's rays: the radius (RAYS,) of each ray's strongest ridge, in multiples of
    the `RING` ellipse, and its peak (RAYS,); a ray stops at the face's midline."""
    rho = np.linspace(params.near, params.far, 24)
    centre = _eye_centre(frame, side)
    pts = centre + rho[None, :, None] * _directions()[:, None, :]  # (RAYS, 24, 2)
    vals = _sample(resp, frame, pts)
    s = -1.0 if side == "left" else 1.0
    vals[s * pts[..., 0] < 0.04] = 0.0  # past the midline: the other lens, the bridge
    best = vals.argmax(axis=1)
    return rho[best], vals[np.arange(RAYS), best]


def _bridge(across: np.ndarray, frame: FaceFrame) -> tuple[float, np.ndarray]:
    """How the bridge region (between the inner eye corners, from a quarter IOD above them to
    a twentieth below) holds a ridge along the eye line all the way across: each column's
    peak of `across` (h, w), their fifth-lowest of 13 (a crease or a spot spans a few
    columns, a bridge all); and where the bridge runs (2,), face frame."""
    c, lo, hi = bridge_box(frame)
    xs, ys = np.linspace(lo[0], hi[0], 13), np.linspace(lo[1], hi[1], 16)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1)  # (16, 13, 2): rows of y, columns of x
    vals = _sample(across, frame, grid)
    peaks = vals.max(axis=0)
    y = float(np.median(ys[vals.argmax(axis=0)]))
    return float(np.sort(peaks)[4]), np.array([c[0], y])


def _temple(resp: np.ndarray, frame: FaceFrame, side: str, start: np.ndarray,
            params: GlassesParams) -> tuple[float, np.ndarray]:
    """A temple's path from the rim's outer point `start` (2,) to the face's outline at that
    height (landmark 0 or 16 side): the share of its points whose strongest ridge within a
    tenth of an IOD up or down passes `params.rim`, and its ends (2, 2)."""
    edge = to_face(frame, frame.lm[0 if side == "left" else 16])
    end = np.array([edge[0], start[1]])
    if abs(end[0]) <= abs(start[0]) + 0.05:
        return 0.0, np.stack([start, end])
    t = np.linspace(0.15, 0.9, 12)
    path = start + t[:, None] * (end - start)
    near = path[:, None, :] + np.stack([np.zeros(9), np.linspace(-0.1, 0.1, 9)], axis=1)[None]
    vals = _sample(resp, frame, near).max(axis=1)
    return float((vals >= params.rim).mean()), np.stack([start, end])


def _rim_radii(radius: np.ndarray, peak: np.ndarray, params: GlassesParams) -> np.ndarray:
    """The rim's radii (RAYS,) smoothed by the first `params.harmonics` Fourier terms, fitted
    weighted by each ray's peak (a ray that met no rim counts little), then again without the
    rays more than `params.stray` off the first fit (a brow's edge, a crease: a bump)."""
    a = 2 * np.pi * np.arange(RAYS) / RAYS
    cols = [np.ones(RAYS)] + [f(k * a) for k in range(1, params.harmonics + 1)
                              for f in (np.cos, np.sin)]
    basis = np.stack(cols, axis=1)
    w = np.sqrt(np.clip(peak / params.rim, 0.05, 1.0))
    fit = basis @ np.linalg.lstsq(basis * w[:, None], radius * w, rcond=None)[0]
    w = np.where(np.abs(radius - fit) > params.stray, 0.05 * w, w)
    fit = basis @ np.linalg.lstsq(basis * w[:, None], radius * w, rcond=None)[0]
    return np.clip(fit, params.near, params.far)


def find(photo: np.ndarray, landmarks: np.ndarray, params: GlassesParams = DEFAULT) -> Found:
    """Search the RGB `photo` (h, w, 3) with face `landmarks` (68, 2) for glasses."""
    return _find(_crop(photo, landmarks, params), params)


def _find(crop: _Crop, params: GlassesParams) -> Found:
    """`find` on the eye band `crop`."""
    resp = np.where(_blind(crop.frame, crop.resp.shape, params), 0.0, crop.resp)
    rims = {side: _rays(resp, crop.frame, side, params) for side in ("left", "right")}
    bridge, bridge_at = _bridge(crop.across, crop.frame)
    ring = float(np.mean([(peak >= params.rim).mean() for _, peak in rims.values()]))
    temples, outlines, smooth = {}, {}, {}
    for side, (radius, peak) in rims.items():
        smooth[side] = _rim_radii(radius, peak, params)
        outline = outlines[side] = _eye_centre(crop.frame, side) + smooth[side][:, None] * \
            _directions()
        upper = outline[outline[:, 1] <= _eye_centre(crop.frame, side)[1]]
        start = upper[np.argmax(np.abs(upper[:, 0]))]
        temples[side] = _temple(resp, crop.frame, side, start, params)
    loop = _loop(rims, smooth, params)
    glasses = (bridge >= params.bridge and ring >= params.ring) or \
        (bridge >= params.thin_bridge and loop >= params.thin_loop)
    return Found(bridge, bridge_at, ring, loop, rims, outlines, temples, glasses)


def _sectors(side: str) -> list[np.ndarray]:
    """The rays (RAYS,) bool of one eye's outer side (towards its ear), its lower side and its
    inner side (towards the nose): 80 degrees each, round image-right, down and image-left."""
    deg = np.degrees(2 * np.pi * np.arange(RAYS) / RAYS)
    right, down, left = (deg < 40) | (deg > 320), (deg > 230) & (deg < 310), \
        (deg > 140) & (deg < 220)
    return [right, down, left] if side == "right" else [left, down, right]


def _loop(rims: dict[str, tuple[np.ndarray, np.ndarray]], smooth: dict[str, np.ndarray],
          params: GlassesParams) -> float:
    """How closed a rim runs round the eyes: per eye ("left", "right") and per sector beside
    and below it (`_sectors`; above, the brows blind the rays) the share of rays whose ridge
    (`rims`: radii and peaks (RAYS,)) passes `params.rim` within `params.loop_fit` of the
    smoothed rim `smooth` (RAYS,), at `params.loop_near` or beyond; their mean. A frame's
    lens edge rings the eye at one distance, however thin; a bare face's creases gather in
    one sector (crow's feet, bags) or scatter off any one smooth ring."""
    shares = []
    for side, (radius, peak) in rims.items():
        on = (peak >= params.rim) & (np.abs(radius - smooth[side]) <= params.loop_fit) & \
            (radius >= params.loop_near)
        shares += [float(on[m].mean()) for m in _sectors(side)]
    return float(np.mean(shares))


def glasses_part(photo: np.ndarray, landmarks: np.ndarray, lid_width: float,
                 params: GlassesParams = DEFAULT, look: LookParams = LOOK
                 ) -> tuple[Part, FrameLook] | None:
    """The `glasses` part of the RGB `photo` (h, w, 3) with face `landmarks` (68, 2) and how
    its frame looks (`glasses_look.measure`), or None where no glasses are found: two rims
    (closed where framed, a faint open lens edge where rimless), the bridge, the temples'
    stubs where they show, each a switchable line its kind's weight (`look.weights`) times
    `lid_width` (px) wide; its fill kind `lens` tints the rims' insides where a theme fills."""
    crop, found, frame = _search(photo, landmarks, params, look)
    if frame is None:
        return None
    width = look.weights[KINDS.index(frame.kind)] * lid_width
    return Part(PART, _lines(crop, found, width, frame.kind == "rimless", params),
                fill=FILL), frame


def frame_look(photo: np.ndarray, landmarks: np.ndarray, params: GlassesParams = DEFAULT,
               look: LookParams = LOOK) -> FrameLook | None:
    """How the glasses on the RGB `photo` (h, w, 3) with face `landmarks` (68, 2) look
    (`glasses_look.measure`), None where none are found (for the figures)."""
    return _search(photo, landmarks, params, look)[2]


def _search(photo: np.ndarray, landmarks: np.ndarray, params: GlassesParams, look: LookParams
            ) -> tuple[_Crop, Found, FrameLook | None]:
    """The eye band of the RGB `photo` (h, w, 3) with face `landmarks` (68, 2), what the search
    found there and, where it found glasses, how they look."""
    crop = _crop(photo, landmarks, params)
    found = _find(crop, params)
    frame = measure(_profiles(photo, crop, found, params), found.loop, look) \
        if found.glasses else None
    return crop, found, frame


def colours(frame: FrameLook) -> dict[str, str]:
    """The cartoon's own colours (`meta["colours"]`) for the glasses' `frame`: the frame's
    (`frame`, what the colour themes paint its lines in) and a dark lens's (`lens`)."""
    return {"frame": frame.colour} | ({} if frame.lens is None else {"lens": frame.lens})


def _profiles(photo: np.ndarray, crop: _Crop, found: Found, params: GlassesParams) -> Profiles:
    """The grey and colour profiles across the rims `found` in the eye band `crop` of the RGB
    `photo` (h, w, 3), on the rays that met the rim on its smoothed outline, and the greys
    inside and outside the lenses below the eyes (`glasses_look.Profiles`)."""
    dirs = _directions()
    lower = np.abs(np.degrees(2 * np.pi * np.arange(RAYS) / RAYS) - 270) < 45
    grey, step, pts, inside, outside = [], [], [], [], []
    for side, (radius, peak) in found.rims.items():
        c = _eye_centre(crop.frame, side)
        smooth = np.linalg.norm(found.outlines[side] - c, axis=1) / np.linalg.norm(dirs, axis=1)
        on = (peak >= params.rim) & (np.abs(radius - smooth) <= params.loop_fit)
        rho = smooth[on, None] + np.linspace(-0.3, 0.3, 61)[None, :]
        across = c + rho[..., None] * dirs[on, None, :]  # (n, 61, 2)
        grey.append(_sample(crop.face.grey, crop.frame, across))
        step.append(0.01 * np.linalg.norm(dirs[on], axis=1))
        pts.append(across)
        t = np.linspace(0, 1, 5)[None, :, None]
        d, r = dirs[lower, None, :], smooth[lower, None, None]
        inside.append(c + (0.65 + t * (r - 0.77)) * d)
        outside.append(c + (r + 0.12 + t * 0.18) * d)
    ins = np.concatenate([p.reshape(-1, 2) for p in inside])
    outs = np.concatenate([p.reshape(-1, 2) for p in outside])
    across = np.concatenate(pts)
    return Profiles(np.concatenate(grey), np.concatenate(step),
                    to_lab(_photo_at(photo, crop.to_photo(across))),
                    _sample(crop.face.grey, crop.frame, ins),
                    _sample(crop.face.grey, crop.frame, outs),
                    to_lab(_photo_at(photo, crop.to_photo(ins))))


def _photo_at(photo: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """The RGB `photo` (h, w, 3) at pixel points `xy` (..., 2), bilinearly, edges repeated."""
    flat = xy.reshape(-1, 1, 2).astype(np.float32)
    out = cv2.remap(np.ascontiguousarray(photo), flat[..., 0], flat[..., 1], cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(*xy.shape[:-1], 3)


def _lines(crop: _Crop, found: Found, width: float, rimless: bool, params: GlassesParams
           ) -> list[Line]:
    """The lines (photo pixels, `width` px wide) of the glasses `found` in the eye band
    `crop`: the rims (12 control points each, closed; for `rimless` lenses an open lens edge
    without its top quarter, under the brow, thinning at both ends), the bridge (3 points), and
    a temple's stub (3 points) where its path showed."""
    lines, rims = [], found.outlines
    for side, outline in rims.items():
        pts = outline[:: RAYS // 12]
        if rimless:  # 12 points from image-right, 30 degrees apart: 150 round the bottom to 30
            pts = np.roll(pts, -5, axis=0)[:9]
        lines.append(Line(f"rim_{side}", crop.to_photo(pts), width=width,
                          taper=(0.3, 0.3) if rimless else (0.0, 0.0), closed=not rimless))
    y = found.bridge_at[1]
    ends = [rims[side][np.argmin(np.abs(rims[side][:, 1] - y) + 3 * np.abs(rims[side][:, 0]))]
            for side in ("left", "right")]
    mid = np.array([(ends[0][0] + ends[1][0]) / 2, y])
    lines.append(Line("bridge", crop.to_photo(np.stack([ends[0], mid, ends[1]])), width=width,
                      taper=(0.0, 0.0)))
    for side, (share, path) in found.temples.items():
        if share >= params.temple:
            pts = np.stack([path[0], path[0] + 0.5 * (path[1] - path[0]), path[1]])
            lines.append(Line(f"temple_{side}", crop.to_photo(pts), width=width,
                              taper=(0.0, 0.5)))
    return lines
