"""Automatic caricature: the face moved away from its style's mean face (Brennan, 1985).

Brennan's caricature generator compares a face's feature points with those of the average
face and multiplies the difference. Here the feature points are the cartoon's 68 source
landmarks and the average face is the style's mean shape (`meta.mean_face`, recorded by
`cartoonize`; older documents fall back to the default style's, which the template carries):

1. the mean shape (made exactly left-right symmetric) is brought onto the landmarks by the
   least-squares similarity, so position, size and tilt are not "distinctive";
2. the landmarks' deviations from it keep only their left-right symmetric part (each landmark's
   and its mirror partner's, mirrored, averaged): a photo's head is rarely quite frontal, and
   doubling a turn would squeeze the near side until the contour crosses the eye;
3. those deviations define a smooth displacement field over the whole picture: a thin-plate
   spline through them at landmarks 0–59 (the inner lips are left out: the cartoon's lip rests
   closed whatever the photo's mouth did);
4. the face's lines (contour, ears, folds — whatever the style drew) and the hair move point
   by point by saliency × the field, the landmarks too; the inner parts (mouth, nose, eyes,
   brows) each move by the field's best affine map over their points (`RIGID`);
5. an inner part that would now cut through a line it neither crossed nor touched before (a
   brow's tip beside the temple, pushed out with the contour) is pulled back: its shift
   halved, quartered, or dropped (`_keep_apart`).

So at saliency s each landmark's deviation from the mean face is (1 + s) times what it was
(s = 1 doubles it), every point moves linearly in s (but a part pulled back in step 5), and
neighbouring lines move alike, so they keep their order. The deviations are orthogonal to
every similarity of the symmetric mean, so the mean face fitted to a caricature is the one
fitted to the face.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.geometry import catmull_rom, polylines_cross

from .ops import EditError

FEATURES = slice(0, 60)
"""The landmarks that define the field: all but the inner lips (60–67)."""
MIRROR = np.array([*range(16, -1, -1), *range(26, 16, -1), 27, 28, 29, 30,
                   *range(35, 30, -1), 45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40,
                   *range(54, 47, -1), *range(59, 54, -1), 64, 63, 62, 61, 60, 67, 66, 65])
"""Each iBUG landmark's left-right partner (itself on the midline)."""


def _eye_axes(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The eye midpoint and the unit vector from the left eye's centre to the right's."""
    left, right = pts[36:42].mean(axis=0), pts[42:48].mean(axis=0)
    u = right - left
    return (left + right) / 2, u / max(float(np.linalg.norm(u)), 1e-12)


def _symmetric(vectors: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The left-right symmetric part of per-landmark vectors (68, 2), mirrored across the axis
    perpendicular to `u`."""
    n = np.array([-u[1], u[0]])
    along, across = vectors @ u, vectors @ n
    along = (along - along[MIRROR]) / 2
    across = (across + across[MIRROR]) / 2
    return along[:, None] * u + across[:, None] * n


def symmetric_mean(mean: np.ndarray) -> np.ndarray:
    """The mean face made exactly symmetric about its own eye midpoint's perpendicular."""
    pts = np.asarray(mean, np.float64)
    centre, u = _eye_axes(pts)
    return centre + _symmetric(pts - centre, u)


def aligned_mean(landmarks: np.ndarray, mean: np.ndarray) -> np.ndarray:
    """The (symmetric) mean face (68, 2) moved onto `landmarks` by the least-squares
    similarity (rotation, uniform scale, shift) of the feature landmarks."""
    src, dst = symmetric_mean(mean), np.asarray(landmarks, np.float64)
    a, b = src[FEATURES], dst[FEATURES]
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    za = (a - ca) @ [1.0, 1j]
    zb = (b - cb) @ [1.0, 1j]
    k = np.vdot(za, zb) / np.vdot(za, za).real  # scale × rotation as one complex number
    z = k * ((src - ca) @ [1.0, 1j])
    return np.column_stack((z.real, z.imag)) + cb


def deviation(landmarks: np.ndarray, mean: np.ndarray) -> np.ndarray:
    """What makes the face distinctive: the symmetric part of its landmarks' deviation from
    the aligned mean face (68, 2), pixels."""
    fitted = aligned_mean(landmarks, mean)
    return _symmetric(np.asarray(landmarks, np.float64) - fitted, _eye_axes(fitted)[1])


def _kernel(d2: np.ndarray) -> np.ndarray:
    """The thin-plate spline's r² log r, from squared distances."""
    return 0.5 * d2 * np.log(np.where(d2 > 0, d2, 1.0))


@dataclass(frozen=True)
class Deviation:
    """The face's deviation from the mean face as a field: a thin-plate spline through the
    feature landmarks' deviations (exact there), affine far from them."""

    anchors: np.ndarray  # (n, 2) feature landmarks, normalised
    weights: np.ndarray  # (n, 2) spline weights
    affine: np.ndarray  # (3, 2) the field's affine part
    centre: np.ndarray
    unit: float

    @classmethod
    def of(cls, landmarks: np.ndarray, mean: np.ndarray) -> "Deviation":
        """The deviation field of a face with 68 `landmarks` (68, 2) from the `mean` face
        (68, 2): a thin-plate spline through the feature landmarks, in inter-ocular units."""
        lm = np.asarray(landmarks, np.float64)
        dev = deviation(lm, mean)[FEATURES]
        pts = lm[FEATURES]
        centre = pts.mean(axis=0)
        unit = float(np.linalg.norm(lm[42:48].mean(axis=0) - lm[36:42].mean(axis=0))) or 1.0
        x = (pts - centre) / unit
        n = len(x)
        system = np.zeros((n + 3, n + 3))
        system[:n, :n] = _kernel(((x[:, None] - x[None]) ** 2).sum(axis=-1))
        system[:n, n] = system[n, :n] = 1.0
        system[:n, n + 1:] = x
        system[n + 1:, :n] = x.T
        rhs = np.zeros((n + 3, 2))
        rhs[:n] = dev / unit
        try:
            sol = np.linalg.solve(system, rhs)
        except np.linalg.LinAlgError:  # landmarks on one line, or repeated: the nearest fit
            sol = np.linalg.lstsq(system, rhs, rcond=None)[0]
        return cls(x, sol[:n], sol[n:], centre, unit)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The displacement (N, 2), pixels, at `points` (N, 2) that doubles the deviation."""
        p = (np.asarray(points, np.float64).reshape(-1, 2) - self.centre) / self.unit
        k = _kernel(((p[:, None] - self.anchors[None]) ** 2).sum(axis=-1))
        return (k @ self.weights + self.affine[0] + p @ self.affine[1:]) * self.unit


RIGID = ("mouth", "nose", "eye_left", "eye_right", "brow_left", "brow_right")
"""Parts that move as wholes: by the field's least-squares affine map over their points, so a
part keeps its drawing (a lid never crosses its iris, a thin lip never turns inside out) while
it moves, grows and stretches away from the mean. The face's lines and the hair follow the
field point by point."""


def _affine(pts: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """The shifts (N, 2) of a part's points replaced by their best affine map."""
    design = np.column_stack((pts, np.ones(len(pts))))
    return design @ np.linalg.lstsq(design, shift, rcond=None)[0]


def _moved(part: Part, shift: np.ndarray) -> Part:
    """`part` with its own points (its lines', then its lip's) moved by `shift` (N, 2)."""
    lines, k = [], 0
    for ln in part.lines:
        if ln.lip_indices is None:
            ln = replace(ln, points=ln.points + shift[k:k + len(ln.points)])
            k += len(ln.points)
        lines.append(ln.copy())
    lip = None if part.lip is None else part.lip + shift[k:]
    return Part(part.name, lines, lip, part.fill)


def _curves(part: Part) -> list[tuple[np.ndarray, float]]:
    """The drawn lines of `part` as polylines (6 samples a segment) with their widths."""
    return [(catmull_rom(ln.points, ln.closed, 6), ln.width) for ln in part.lines
            if ln.on and len(ln.points) >= 2]


def _crossed(mine: list[tuple[np.ndarray, float]], others: list[tuple[np.ndarray, float]],
             which=None) -> set[int]:
    """Which of `others` (or of their indices `which`) a line of `mine` crosses: only those
    whose boxes overlap are looked at closely."""
    if not others:
        return set()
    lo = np.array([b.min(0) for b, _ in others])
    hi = np.array([b.max(0) for b, _ in others])
    keep = np.zeros(len(others), bool)
    keep[list(range(len(others)) if which is None else which)] = True
    out = set()
    for a, _ in mine:
        near = keep & (a.max(0) >= lo).all(1) & (hi >= a.min(0)).all(1)
        out |= {i for i in np.flatnonzero(near).tolist() if polylines_cross(a, others[i][0])}
    return out


def _touched(mine: list[tuple[np.ndarray, float]], others: list[tuple[np.ndarray, float]],
             which: set[int]) -> set[int]:
    """Which of `others` at indices `which` a line of `mine` crosses or comes within the sum
    of their widths of (drawn as joined: an ear on the contour, a fringe on a brow)."""
    out = _crossed(mine, others, which)
    for a, wa in mine:
        for i in which - out:
            b, wb = others[i]
            if (np.sqrt(((a[:, None] - b[None]) ** 2).sum(-1)) < wa + wb).any():
                out.add(i)
    return out


def _keep_apart(before: dict[str, Part], after: dict[str, Part],
                shifts: dict[str, np.ndarray]) -> None:
    """Pull back, in `after`, an inner part that now crosses a line it did not cross or touch
    before: its shift halved, then quartered, then none (a brow's tip that sat beside the
    contour at the temple, both pushed outwards, must not cut through it)."""
    curves = {n: _curves(p) for n, p in after.items()}
    for name in RIGID:
        if name not in after:
            continue
        rest = [n for n in after if n != name]
        new = [c for n in rest for c in curves[n]]
        bad = _crossed(curves[name], new)
        if bad:  # the lines it crossed or touched before may go on doing so
            bad -= _touched(_curves(before[name]),
                            [c for n in rest for c in _curves(before[n])], bad)
        for factor in (0.5, 0.25, 0.0):
            if not bad:
                break
            after[name] = _moved(before[name], factor * shifts[name])
            curves[name] = _curves(after[name])
            bad = _crossed(curves[name], new, bad)


def caricature(cartoon: Cartoon, mean: np.ndarray, saliency: float) -> Cartoon:
    """`cartoon` with every part moved `saliency` times its deviation from `mean` further
    (a new cartoon; 0 leaves it as it is)."""
    if cartoon.landmarks is None:
        raise EditError("caricature needs the cartoon's 68 landmarks (a cartoon from a photo "
                        "has them)")
    if saliency == 0:
        return cartoon
    field = Deviation.of(cartoon.landmarks, mean)
    # every part's own points (lip lines take theirs from the lip), then the landmarks: the
    # field evaluated once over all of them
    owned = {name: [ln.points for ln in part.lines if ln.lip_indices is None]
             + ([] if part.lip is None else [part.lip]) for name, part in cartoon.parts.items()}
    every = np.vstack([p for pts in owned.values() for p in pts] + [cartoon.landmarks])
    shift = saliency * field(every)
    parts, shifts, at = {}, {}, 0
    for name, part in cartoon.parts.items():
        n = sum(len(p) for p in owned[name])
        mine = shift[at:at + n]
        if name in RIGID and n >= 3:
            mine = _affine(every[at:at + n], mine)
        at += n
        parts[name], shifts[name] = _moved(part, mine), mine
    _keep_apart(cartoon.parts, parts, shifts)
    return replace(cartoon, parts=parts, landmarks=cartoon.landmarks + shift[at:])
