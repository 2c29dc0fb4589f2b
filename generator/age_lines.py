"""The lines of age: forehead lines, crow's feet and under-eye lines, drawn as a part of their own.

An artist draws the wrinkles that carry a face's age (issue #12, item 4); the line template
already has the nasolabial folds (`face.fold_left/right`), so this adds the rest. A wrinkle
is a valley of the skin: a thin dark ridge of the grey image, found by a Hessian ridge filter
(scikit-image's `sato`, black ridges) at a wrinkle's width. Only where artists draw them
(priors in the face's own frame, from the landmarks): the forehead between the brows and the
hairline, running across the face; beside each eye's outer corner (crow's feet); under the
lower lids, along them. Only strong and long ones: a smooth young face gets none, and a face
behind glasses none round the eyes (the frames are ridges too; a strong ridge across the
nose's bridge says glasses). Each line is a quadratic fitted along its ridge, a tapered stroke
with its own on/off switch, of the part `age_lines`. Lengths in inter-ocular distances (IOD).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from pictoon.protocol.cartoon import Line, Part

from .gauss import gaussian_filter
from .hair_model import to_face, to_photo
from .line_template import FaceFrame
from .masks import face_crop, poly_mask
from .strands import disc

PART = "age_lines"
"""The part's name (lines `forehead_1`, `crow_left_1`, `under_eye_right_1`, ...)."""


@dataclass(frozen=True)
class AgeParams:
    """How age lines are found and drawn; lengths in IOD.

    `work_iod`: the IOD the face is resampled to first (the filters' scales are then fixed
    pixels); `sigma`, `strong`, `weak`: round the eyes, the ridge filter's scale and its
    response's hysteresis thresholds (a line's peak past `strong`, its pixels past `weak`);
    `forehead_*`: the same on the forehead (its lines are wider and softer); `frame`: round the
    eyes a peak past this is a glasses rim or a lid's crease, not a wrinkle; `margin`: how far
    from the hair lines stay; `forehead`, `crow`, `under_eye`: least lengths there (round the
    eyes at most 2.5 times that: longer is a frame); `max_tilt`: the most a forehead or
    under-eye line slopes (degrees off the eye line); `glasses`: the bridge's ridge peak that
    says glasses (`_glasses`); `width`, `taper`: the strokes."""

    work_iod: float = 64.0
    sigma: float = 1.2
    strong: float = 0.07
    weak: float = 0.035
    forehead_sigma: float = 2.2
    forehead_strong: float = 0.035
    forehead_weak: float = 0.02
    frame: float = 0.1
    margin: float = 0.12
    forehead: float = 0.45
    crow: float = 0.14
    under_eye: float = 0.22
    max_tilt: float = 20.0
    glasses: float = 0.075
    width: float = 0.022
    taper: float = 0.6


DEFAULT = AgeParams()


def _region(frame: FaceFrame, shape: tuple[int, int], corners: np.ndarray) -> np.ndarray:
    """The mask (h, w) of the quadrilateral with face-frame `corners` (4, 2)."""
    return poly_mask(shape, to_photo(frame, corners))


def regions(frame: FaceFrame, shape: tuple[int, int]) -> dict[str, np.ndarray]:
    """Where age lines are drawn, masks (h, w) by name (face-frame priors from the landmarks):
    `forehead` (above the brows, within their span), `crow_left`/`crow_right` (beside the eyes'
    outer corners), `under_eye_left`/`under_eye_right` (under the lower lids)."""
    f = lambda i: to_face(frame, frame.lm[i])  # noqa: E731
    outline = poly_mask(shape, np.vstack([frame.lm[:17], frame.lm[17:27][::-1]]))
    face = cv2.erode(outline.astype(np.uint8), disc(0.06 * frame.iod)) > 0  # not on the outline
    brow_top = min(f(i)[1] for i in range(17, 27))
    bx0, bx1 = f(17)[0], f(26)[0]
    out = {"forehead": _region(frame, shape, np.array(
        [[bx0 + 0.1, brow_top - 0.12], [bx1 - 0.1, brow_top - 0.12],
         [bx1 - 0.2, brow_top - 0.75], [bx0 + 0.2, brow_top - 0.75]]))}
    for side, corner, lid in (("left", 36, (40, 41)), ("right", 45, (46, 47))):
        c, s = f(corner), -1.0 if side == "left" else 1.0
        out[f"crow_{side}"] = _region(frame, shape, np.array(
            [[c[0] + s * 0.08, c[1] - 0.12], [c[0] + s * 0.3, c[1] - 0.2],
             [c[0] + s * 0.3, c[1] + 0.2], [c[0] + s * 0.08, c[1] + 0.12]])) & face
        lo = max(f(i)[1] for i in lid)
        x0, x1 = sorted((f(corner)[0], f(39 if side == "left" else 42)[0]))
        out[f"under_eye_{side}"] = _region(frame, shape, np.array(
            [[x0, lo + 0.12], [x1, lo + 0.12], [x1, lo + 0.35], [x0, lo + 0.35]]))
    return out


def ridges(grey: np.ndarray, sigma: float) -> np.ndarray:
    """The dark-ridge response (h, w) of the grey image `grey` (h, w, float in [0, 1]) at the
    scale `sigma` pixels: Sato's tubeness of black ridges at one scale, as scikit-image's
    `filters.sato` computes it (the Hessian from Gaussian first derivatives at sigma / sqrt 2
    taken twice; its larger eigenvalue clipped at 0, times sigma squared). Written out because
    importing scikit-image costs a command 0.6-1 s, with SciPy's Gaussian derivatives done by
    OpenCV (`gauss`: importing SciPy costs 0.35-0.45 s); the tests hold it equal to `sato`."""
    image = np.asarray(grey, np.float64)
    gauss = functools.partial(gaussian_filter, sigma=sigma / math.sqrt(2),
                              truncate=8 if sigma > 1 else 100)
    d_row, d_col = gauss(image, order=(1, 0)), gauss(image, order=(0, 1))
    h_rr, h_rc, h_cc = gauss(d_row, order=(1, 0)), gauss(d_row, order=(0, 1)), \
        gauss(d_col, order=(0, 1))
    larger = (h_rr + h_cc) / 2 + np.sqrt(((h_rr - h_cc) / 2) ** 2 + h_rc ** 2)
    return sigma ** 2 * np.maximum(larger, 0)


def _fit(xy: np.ndarray, frame: FaceFrame) -> tuple[np.ndarray, float, float]:
    """A quadratic through face-frame pixels `xy` (n, 2) along their main axis: its points
    (photo frame, 7 of them), its length (IOD) and tilt (degrees off the eye line)."""
    mean = xy.mean(axis=0)
    _, _, vt = np.linalg.svd(xy - mean, full_matrices=False)
    u = (xy - mean) @ vt[0]
    v = (xy - mean) @ vt[1]
    coef = np.polyfit(u, v, 2) if np.ptp(u) > 1e-6 else np.zeros(3)
    t = np.linspace(u.min(), u.max(), 7)
    pts = mean + t[:, None] * vt[0] + np.polyval(coef, t)[:, None] * vt[1]
    tilt = float(np.degrees(np.arctan2(abs(vt[0][1]), abs(vt[0][0]))))
    return to_photo(frame, pts), float(np.hypot(*np.diff(pts, axis=0).T).sum()), tilt


def find_lines(photo: np.ndarray, landmarks: np.ndarray, keep_out: np.ndarray | None = None,
               params: AgeParams = DEFAULT) -> dict[str, list[np.ndarray]]:
    """Age lines of the RGB `photo` (h, w, 3) with face `landmarks` (68, 2), each (7, 2) photo
    points, by region name (`regions`); none within `params.margin` of `keep_out` (h, w bool,
    the hair: its edge is a ridge too).
    Ridges past `params.weak` joined to ones past `params.strong`, long enough for their
    region; round the eyes none behind glasses."""
    crop = face_crop(photo, landmarks, 0.2, 1.0, params.work_iod)  # a forehead up
    grey, local = crop.grey, crop.frame
    out = None if keep_out is None else cv2.dilate(  # widened: the hairline
        crop.cut(keep_out), disc(params.margin * params.work_iod)) > 0
    zones = regions(local, grey.shape)
    eyes = ridges(grey, params.sigma)
    glasses = _glasses(local, eyes, params)
    found: dict[str, list[np.ndarray]] = {}
    for name, zone in zones.items():
        forehead = name == "forehead"
        if glasses and not forehead:
            continue
        resp = ridges(grey, params.forehead_sigma) if forehead else eyes
        strong, weak = ((params.forehead_strong, params.forehead_weak) if forehead
                        else (params.strong, params.weak))
        least = {"forehead": params.forehead, "crow": params.crow}.get(
            name.split("_")[0], params.under_eye)
        mask = (resp >= weak) & zone & (True if out is None else ~out)
        n, cc = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
        for i in range(1, n):
            piece = cc == i
            top = resp[piece].max()
            if top < strong or (not forehead and top >= params.frame) or piece.sum() < 5:
                continue
            ys, xs = np.nonzero(piece)
            pts, length, tilt = _fit(to_face(local, np.stack([xs, ys], axis=1)), local)
            if (length < least or (not forehead and length > 2.5 * least)  # a frame
                    or (not name.startswith("crow") and tilt > params.max_tilt)):
                continue
            found.setdefault(name, []).append(crop.to_photo(pts))
    return found


def bridge_box(frame: FaceFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nose's bridge, where a glasses frame crosses it: from the inner eye corners'
    midpoint `c` (2,) 0.12 IOD either side, from a quarter IOD above it to a twentieth below;
    `c` and the box's corners `lo`, `hi` (2,), in the face `frame` (IOD). The age lines' glasses
    test and the glasses' bridge (`glasses._bridge`) look there."""
    c = to_face(frame, frame.lm[[39, 42]].mean(axis=0))
    return c, np.array([c[0] - 0.12, c[1] - 0.25]), np.array([c[0] + 0.12, c[1] + 0.05])


def _glasses(frame: FaceFrame, resp: np.ndarray, params: AgeParams) -> bool:
    """Whether the ridge response `resp` (h, w) is a glasses frame's across the nose's bridge
    (`bridge_box`): past `params.glasses` (on the calibration portraits 0.08-0.12 with frames,
    at most 0.056 without; rimless ones can be missed, then `params.frame` drops their rims).
    The older test, kept as it was so the age lines stay as they were: `glasses.find` judges
    the same box by a ridge running all the way across it."""
    _, lo, hi = bridge_box(frame)
    bridge = _region(frame, resp.shape, np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]]))
    return bool(bridge.any() and resp[bridge].max() >= params.glasses)


def age_part(photo: np.ndarray, landmarks: np.ndarray, keep_out: np.ndarray | None = None,
             params: AgeParams = DEFAULT) -> Part | None:
    """The `age_lines` part of the RGB `photo` (h, w, 3) with face `landmarks` (68, 2): one
    tapered line per age line (`find_lines`; none within `keep_out`, (h, w) bool), each
    switchable; None for a smooth face."""
    iod = FaceFrame.of(landmarks).iod
    lines = [Line(f"{name}_{i + 1}", pts, width=params.width * iod,
                  taper=(params.taper, params.taper))
             for name, found in find_lines(photo, landmarks, keep_out, params).items()
             for i, pts in enumerate(found)]
    return Part(PART, lines) if lines else None
