"""Parts that ride on others: the glasses (generator/glasses.py) sit on the eyes.

A template, a caricature or a drag in the editor (`carried`) moves the parts it names; the
glasses are no part of theirs, yet must not be torn from the eyes. So, after any such edit,
each rim goes where its eye went: the similarity (turn, scale, shift) that takes the eye's two
corners before the edit onto its corners after (a lid that shuts or opens leaves the corners,
and so the glasses, where they were; bigger eyes widen their rims); a line named `*_left` or
`*_right` (a rim, a temple) takes its own eye's map, the others (the bridge) blend the two
eyes' maps along their own length, so that each end stays on the rim it joins. The neck
(generator/neck.py) hangs from the jaw: each of its lines moves as the face's drawn contour
moved at its top, so a widened, dropped or thinned jaw keeps its neck under it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from pictoon.protocol.cartoon import NECK, Cartoon, Part, follow_lips
from pictoon.protocol.geometry import catmull_rom

RIDERS = {"glasses": ("eye_left", "eye_right")}
"""A riding part -> the two parts (image-left, image-right) it follows."""
HANGING = {NECK: ("face", "contour")}
"""A hanging part -> the part and line its lines hang from: each line moves as the line's
points nearest its top moved, so a neck stays on the jaw a template widens, drops or thins."""


CORNER_LINES = ("upper_lid", "lower_lid")
"""The lines an eye's corners are read from: where its lids meet. A crease or an iris is no
corner: the lids' follow (`generator.matching.follow_lids`) shifts a crease with its lid, so
its end can stand past the lid's corner, and a template scaling lid and crease apart would
swap which one is the eye's end (the glasses then jump)."""


def _corners(part: Part, axis: np.ndarray) -> np.ndarray:
    """A part's two ends along the unit `axis` (2,): the points of its lids (`CORNER_LINES`;
    all its lines where it has none) least and most far along it (2, 2)."""
    lids = [ln for ln in part.lines if ln.name in CORNER_LINES]
    pts = np.vstack([ln.points for ln in (lids or part.lines)])
    along = pts @ axis
    return pts[[int(along.argmin()), int(along.argmax())]]


def _similarity(src: np.ndarray, dst: np.ndarray):
    """The map (a function of points (n, 2)) turning, scaling and shifting the two points
    `src` (2, 2) onto `dst` (2, 2), as complex numbers: z -> a z + b."""
    s, d = src[:, 0] + 1j * src[:, 1], dst[:, 0] + 1j * dst[:, 1]
    a = (d[1] - d[0]) / (s[1] - s[0]) if abs(s[1] - s[0]) > 1e-9 else 1.0
    b = d[0] - a * s[0]

    def move(p: np.ndarray) -> np.ndarray:
        z = a * (p[:, 0] + 1j * p[:, 1]) + b
        return np.stack([z.real, z.imag], axis=1)

    return move


def _ride(part: Part, sides: list[tuple[Part, Part]]) -> Part | None:
    """`part` moved as the two parts `sides` (each (before, after), image-left first) moved;
    None where neither moved."""
    centres = [np.vstack([ln.points for ln in a.lines]).mean(axis=0) for a, _ in sides]
    span = centres[1] - centres[0]
    reach = max(float(np.hypot(*span)), 1e-9)
    axis = span / reach
    src = [_corners(a, axis) for a, _ in sides]
    dst = [_corners(b, axis) for _, b in sides]
    if all(np.array_equal(s, d) for s, d in zip(src, dst)):
        return None
    maps = [_similarity(s, d) for s, d in zip(src, dst)]

    def move(name: str, p: np.ndarray) -> np.ndarray:
        if name.endswith(("_left", "_right")):  # a rim, a temple: its own eye's map
            return maps[name.endswith("_right")](p)
        along = p @ axis  # the bridge: its ends take the maps of the rims they join
        w = ((along - along.min()) / max(float(np.ptp(along)), 1e-9))[:, None]
        return (1 - w) * maps[0](p) + w * maps[1](p)

    lines = [replace(ln.copy(), points=move(ln.name, ln.points)) for ln in part.lines]
    return Part(part.name, lines, part.lip, part.fill)


HANG_SAMPLES = 16
"""Samples a segment of the drawn curve a hanging line's top is found on."""
HANG_EPS = 1e-3
"""The largest step (pixels) of a control point in the curve's derivative along their move."""


def _hang(part: Part, before: Part, after: Part, line: str, edited: Part | None = None
          ) -> Part | None:
    """`part` with each line shifted as `line` of the part it hangs from moved at the line's
    first point: by the drawn curve's (Catmull-Rom) move at its point nearest that top, to first
    order in its control points' moves (`before`, `after`: that part before and after the
    edit), so a top drawn on the jaw stays on it, on the same side, however the jaw bends. An
    edit that moved the line itself (`edited`: the part after it; a caricature's field bends it
    with the strands of hair beside it) keeps that shape, shifted so its top lands there too.
    Control points' moves alone (`follow_lips`' weights) do not keep it there: the curve between
    them bends with the neighbours too, and a top within a hair of it came out across it.
    None where that line did not move or is missing."""
    try:
        a_ln, b_ln = before.line(line), after.line(line)
    except KeyError:
        return None
    a, b = a_ln.points, b_ln.points
    if a.shape != b.shape or np.array_equal(a, b):
        return None
    ca = catmull_rom(a, a_ln.closed, HANG_SAMPLES)
    if ca.shape != catmull_rom(b, a_ln.closed, HANG_SAMPLES).shape:  # not the same curve
        lines = [replace(ln.copy(), points=ln.points + follow_lips(ln.points[:1], a, b))
                 for ln in part.lines]
        return Part(part.name, lines, part.lip, part.fill)
    # the curve's move to first order in its control points' (the curve bent as before): so
    # the top moves linearly with them, as a caricature's strength does. That is the curve's
    # derivative along the control points' move, one central difference along it
    d = b - a
    t = HANG_EPS / float(np.abs(d).max())
    moves = (catmull_rom(a + t * d, a_ln.closed, HANG_SAMPLES)
             - catmull_rom(a - t * d, a_ln.closed, HANG_SAMPLES)) / (2 * t)
    lines = []
    for k, ln in enumerate(part.lines):
        i = int(((ca - ln.points[0]) ** 2).sum(axis=1).argmin())
        own = edited.lines[k] if edited is not None and len(edited.lines) == len(part.lines) \
            else ln
        if own.points.shape != ln.points.shape:
            own = ln
        lines.append(replace(own.copy(), points=own.points + moves[i]
                             - (own.points[0] - ln.points[0])))
    return Part(part.name, lines, part.lip, part.fill)


def follow(before: Cartoon, after: Cartoon) -> Cartoon:
    """`after` (an edit of `before`) with each riding part (`RIDERS`) moved as the parts it
    follows moved from `before` to `after`, and each hanging one (`HANGING`) as its line;
    unchanged where they did not move (or are missing, or the rider is): `after` itself when no
    rider moved."""
    parts = dict(after.parts)
    for rider, names in RIDERS.items():
        part = before.parts.get(rider)
        pairs = [(before.parts.get(n), after.parts.get(n)) for n in names]
        sides = [(a, b) for a, b in pairs if a is not None and b is not None and a.lines
                 and b.lines]
        if part is None or rider not in parts or len(sides) != 2:
            continue
        moved = _ride(part, sides)
        if moved is not None:
            parts[rider] = moved
    for name, (under, line) in HANGING.items():
        part, a, b = before.parts.get(name), before.parts.get(under), after.parts.get(under)
        if part is not None and name in parts and a is not None and b is not None:
            hung = _hang(part, a, b, line, parts[name])
            parts[name] = parts[name] if hung is None else hung
    same = all(parts[k] is after.parts[k] for k in parts)
    return after if same else replace(after, parts=parts)


def carried(op: Callable[..., Cartoon]) -> Callable[..., Cartoon]:
    """The edit `op(cartoon, *args)` (an `ops` operation) with the riding parts carried along
    (`follow`): the editor's drags, nudges and wheel scales of an eye take its glasses, and, one
    step each, undo and redo take them back. Not inside `ops` itself: a part moved there alone
    (framing every part in turn) would move the glasses twice."""

    def run(cartoon: Cartoon, *args, **kw) -> Cartoon:
        return follow(cartoon, op(cartoon, *args, **kw))

    run.__name__ = getattr(op, "__name__", "edit")
    return run
