"""Part operations: the paper's per-part edits, as pure functions Cartoon -> Cartoon.

Each returns a new cartoon and leaves its input untouched (only the changed part is copied),
so a history of cartoons is an undo stack for free (`history.Document`). The mouth's lines
follow its 20 lip control points: moving a mouth point moves the lip point it indexes, and
scaling or turning the mouth turns the lip with it, so the mouth stays lip-syncable.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Line, Part
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.face import eye_centres
from pictoon.protocol.mouth import MouthFrame

Frame = MouthFrame
"""A similarity frame (centre, unit width, angle); the mouth's canonical frame is one."""


class EditError(PictoonError):
    """An edit that names a part, line or point the cartoon does not have."""


# -- lookups ----------------------------------------------------------------------------------
def get_part(cartoon: Cartoon, name: str) -> Part:
    """The part `name` of `cartoon`; an `EditError` naming the parts if there is none."""
    try:
        return cartoon.parts[name]
    except KeyError:
        raise EditError(f"no part {name!r} (parts: {', '.join(cartoon.parts)})") from None


def line_index(part: Part, name: str) -> int:
    """The index of line `name` in `part`; an `EditError` naming its lines if there is none."""
    for i, ln in enumerate(part.lines):
        if ln.name == name:
            return i
    raise EditError(f"part {part.name!r} has no line {name!r} "
                    f"(lines: {', '.join(ln.name for ln in part.lines)})")


def part_points(part: Part) -> np.ndarray:
    """The points that place a part: its lip if it has one, else its drawn control points."""
    if part.lip is not None:
        return part.lip
    pts = part.control_points()
    if len(pts) == 0:  # every line off: still place the part by what it would draw
        pts = np.vstack([ln.points for ln in part.lines]) if part.lines else np.zeros((0, 2))
    return pts


def part_centre(part: Part) -> np.ndarray:
    """The centre parts scale and turn about: the middle of the part's bounding box."""
    pts = part_points(part)
    if len(pts) == 0:
        return np.zeros(2)
    return (pts.min(axis=0) + pts.max(axis=0)) / 2


def face_angle(cartoon: Cartoon) -> float:
    """The tilt of the eye line (radians), so part frames turn with a tilted head.

    From the source landmarks when the cartoon has them (edits never move those, so an
    expression on the eyes does not turn the frame of the next template); else from the eye
    parts' centroids (centroids turn with the face, bounding boxes do not).
    """
    if cartoon.landmarks is not None:
        left, right = eye_centres(cartoon.landmarks)
        v = right - left
    else:
        le, re = cartoon.parts.get("eye_left"), cartoon.parts.get("eye_right")
        if le is None or re is None or not len(part_points(le)) or not len(part_points(re)):
            return 0.0
        v = part_points(re).mean(axis=0) - part_points(le).mean(axis=0)
    return float(np.arctan2(v[1], v[0]))


def part_frame(cartoon: Cartoon, name: str, angle: float | None = None) -> Frame:
    """The part-normalised frame templates work in, of part `name` of `cartoon`.

    The mouth's is its canonical lip frame (corner midpoint, corner distance, corner angle), the
    frame lip frames use too. Any other part: its bounding-box centre in the face's tilt (`angle`,
    default `face_angle`), unit = the larger side of that box."""
    part = get_part(cartoon, name)
    if part.lip is not None:
        return Frame.of(part.lip)
    angle = face_angle(cartoon) if angle is None else angle
    pts = part_points(part)
    if len(pts) == 0:
        return Frame(np.zeros(2), 1.0, angle)
    upright = Frame(np.zeros(2), 1.0, angle).to_canonical(pts)
    lo, hi = upright.min(axis=0), upright.max(axis=0)
    centre = Frame(np.zeros(2), 1.0, angle).from_canonical((lo + hi) / 2)
    return Frame(centre, max(float((hi - lo).max()), 1e-6), angle)


def with_part(cartoon: Cartoon, part: Part) -> Cartoon:
    """A copy of `cartoon` with `part` put in (added at the end if new)."""
    parts = dict(cartoon.parts)
    parts[part.name] = part
    return replace(cartoon, parts=parts)


def _unique_name(part: Part, name: str) -> str:
    taken = {ln.name for ln in part.lines}
    if name not in taken:
        return name
    k = 2
    while f"{name}_{k}" in taken:
        k += 1
    return f"{name}_{k}"


# -- the operations ---------------------------------------------------------------------------
def delete_line(cartoon: Cartoon, part: str, line: str) -> Cartoon:
    """`cartoon` without line `line` of part `part` (a new cartoon)."""
    p = get_part(cartoon, part).copy()
    del p.lines[line_index(p, line)]
    return with_part(cartoon, p)


def add_line(cartoon: Cartoon, part: str, line: Line) -> Cartoon:
    """`cartoon` with `line` added to `part` (a new part if `part` is new); a clashing name gets a
    `_2` suffix."""
    if len(line.points) < 2:
        raise EditError("a line needs at least two control points")
    p = cartoon.parts[part].copy() if part in cartoon.parts else Part(part)
    new = line.copy()
    new.name = _unique_name(p, line.name)
    if new.lip_indices is not None:
        if p.lip is None:
            raise EditError(f"part {part!r} has no lip for the line to index")
        new.points = p.lip[list(new.lip_indices)].copy()
    p.lines.append(new)
    return with_part(cartoon, p)


def set_line_on(cartoon: Cartoon, part: str, line: str, on: bool) -> Cartoon:
    """`cartoon` with `line` of `part` drawn or not (`on`): the paper's on/off switch c_i; the line
    stays in the cartoon."""
    p = get_part(cartoon, part).copy()
    p.lines[line_index(p, line)].on = bool(on)
    return with_part(cartoon, p)


def set_part_on(cartoon: Cartoon, part: str, on: bool) -> Cartoon:
    """`cartoon` with every line of `part` drawn or not (`on`): one switch for a line set such
    as `hair_strands`, whose lines are many and alike; the lines stay in the cartoon, each
    with its own switch."""
    p = get_part(cartoon, part).copy()
    for ln in p.lines:
        ln.on = bool(on)
    return with_part(cartoon, p)


def transform_part(cartoon: Cartoon, part: str, matrix: np.ndarray,
                   about: np.ndarray | None = None,
                   shift: np.ndarray | None = None) -> Cartoon:
    """`cartoon` with x -> M (x - about) + about + shift applied to every point of `part` (lip
    included): `matrix` M (2, 2), `about` (2,) (default: the part's centre), `shift` (2,)."""
    src = get_part(cartoon, part)
    c = part_centre(src) if about is None else np.asarray(about, dtype=np.float64)
    m = np.asarray(matrix, dtype=np.float64)
    t = np.zeros(2) if shift is None else np.asarray(shift, dtype=np.float64)

    def move(pts: np.ndarray) -> np.ndarray:
        return (pts - c) @ m.T + c + t

    lines = [replace(ln, points=move(ln.points)) for ln in src.lines]
    lip = None if src.lip is None else move(src.lip)
    return with_part(cartoon, Part(src.name, lines, lip, src.fill))


def scale_part(cartoon: Cartoon, part: str, sx: float, sy: float | None = None,
               about: np.ndarray | None = None) -> Cartoon:
    """`cartoon` with `part` scaled by `sx` across and `sy` (default `sx`) down, about its centre
    (or `about` (2,))."""
    sy = sx if sy is None else sy
    if not (np.isfinite(sx) and np.isfinite(sy)) or sx <= 0 or sy <= 0:
        raise EditError(f"scale factors must be positive, got {sx}, {sy}")
    return transform_part(cartoon, part, np.diag([sx, sy]), about)


def rotate_part(cartoon: Cartoon, part: str, angle: float,
                about: np.ndarray | None = None) -> Cartoon:
    """`cartoon` with `part` turned by `angle` radians (clockwise on screen, as y points down) about
    its centre (or `about` (2,))."""
    c, s = np.cos(angle), np.sin(angle)
    return transform_part(cartoon, part, np.array([[c, -s], [s, c]]), about)


def translate_part(cartoon: Cartoon, part: str, offset: np.ndarray) -> Cartoon:
    """`cartoon` with every point of part `part` (lip included) moved by `offset` (2,) pixels."""
    return transform_part(cartoon, part, np.eye(2), shift=offset)


def move_point(cartoon: Cartoon, part: str, line: str, index: int, xy) -> Cartoon:
    """`cartoon` with control point `index` of `line` of `part` dragged to `xy` (2,); a mouth line
    moves the lip point it indexes."""
    src = get_part(cartoon, part)
    ln = src.lines[line_index(src, line)]
    if not -len(ln.points) <= index < len(ln.points):
        raise EditError(f"line {line!r} has {len(ln.points)} control points, not {index + 1}")
    xy = np.asarray(xy, dtype=np.float64).reshape(2)
    if ln.lip_indices is not None and src.lip is not None:
        lip = src.lip.copy()
        lip[ln.lip_indices[index]] = xy
        return with_part(cartoon, src.with_lip(lip))
    p = src.copy()
    p.lines[line_index(p, line)].points[index] = xy
    return with_part(cartoon, p)
