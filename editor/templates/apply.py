"""Applying a part spec to a cartoon's part, at a saliency (change and replace modes).

- **change** moves each matched line by the template's shift times the saliency s (0: no
  change, 1: the template's, above 1: exaggerated; points move linearly in s); a line nothing
  matched (a crease, an ear) moves with the lines near it (`_field`).
- **replace** morphs the lip and the lines both sides share from the target's shape to the
  template's as s goes 0 → 1; lines only one side has swap at s = SWAP_AT.

Added lines grow out of the chord between their ends as s rises (a tongue slides out); lines
switch off, on or go once s reaches their threshold. A mouth's own teeth line (the person's
upper teeth, `cartoon.TEETH`) is no line a template moves: in both modes it rides the upper lip
as lip sync moves it (`Part.with_lip`), so an opened mouth shows the teeth under its upper lip,
not where they were; a template that adds teeth switches the mouth's own on instead of drawing
a second row.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pictoon.protocol.cartoon import TEETH, UPPER_LIP_POINTS, Line, Part, follow_lips, is_teeth
from pictoon.protocol.geometry import arc_params

from ..ops import Frame
from .match import Target, match
from .spec import SWAP_AT, PartSpec

FIELD_SOFT = 0.04  # part units: the displacement field's smoothing distance
FIELD_REACH = 0.2  # part units: how far from the moved lines the field fades out
_MEMO_SIZE = 64  # part shapes whose line pairing a spec remembers


def apply_part(part: Part, spec: PartSpec, frame: Frame, s: float, mode: str) -> Part:
    """`part` changed by `spec` at saliency `s` (`mode` "change" or "replace"), in the part's
    `frame` (`ops.part_frame` of the cartoon the part is in); a new part."""
    fit = _apply_change if mode == "change" else _apply_replace
    return fit(part, spec, frame, s)


def _vec(frame: Frame, d: np.ndarray) -> np.ndarray:
    """A normalised displacement (n, 2) in the cartoon's pixels."""
    return d * frame.width @ frame.rotation().T


def _interp(src_t: np.ndarray, values: np.ndarray, t: np.ndarray, closed: bool) -> np.ndarray:
    """Per-point values (at arc parameters `src_t`) read at parameters `t`, linearly; a closed
    line wraps round."""
    period = 1.0 if closed else None
    return np.stack([np.interp(t, src_t, values[:, k], period=period) for k in range(2)], axis=1)


def _matched(spec: PartSpec, free: list[int], targets: list[Target]
             ) -> dict[int, tuple[str, bool]]:
    """`match` of a part's free lines, remembered by the spec for the part's shape: life
    raises the same brows and shuts the same eyes by a new amount every frame, and the
    pairing, most of the cost, depends on the shapes alone."""
    key = tuple((name, closed, pts.tobytes()) for name, pts, closed in (targets[i] for i in free))
    memo = spec.__dict__.setdefault("_matches", {})
    keys = memo.get(key)
    if keys is None:
        matched = match([targets[i] for i in free], spec.shapes)
        keys = {free[j]: v for j, v in matched.items()}
        if len(memo) >= _MEMO_SIZE:
            memo.clear()
        memo[key] = keys
    return keys


def _grown(line: Line, frame: Frame, s: float, lip: np.ndarray | None) -> Line | None:
    """An added line in the cartoon's frame, grown out of its chord by saliency `s`."""
    if line.lip_indices is not None:
        if lip is None or s < SWAP_AT:
            return None
        return replace(line, points=lip[list(line.lip_indices)])
    pts = line.points
    anchor = pts.mean(axis=0) if line.closed else (pts[0] + pts[-1]) / 2
    grown = anchor + s * (pts - anchor)
    return replace(line, points=frame.from_canonical(grown), width=line.width * frame.width)


def _switch(line: Line, key: str, spec: PartSpec, s: float) -> Line | None:
    """`line` switched off, on or removed (None) as the spec's thresholds say at `s`."""
    if key in spec.remove and s >= spec.remove[key]:
        return None
    if key in spec.off and s >= spec.off[key]:
        line.on = False
    if key in spec.on and s >= spec.on[key]:
        line.on = True
    return line


def _targets(part: Part, frame: Frame) -> list[Target]:
    return [(ln.name, frame.to_canonical(ln.points), ln.closed) for ln in part.lines]


def _teeth(line: Line, part: Part, lip: np.ndarray | None) -> Line:
    """The mouth `part`'s teeth `line` moved as its upper lip moved to `lip` (20, 2), as lip sync
    moves it (`Part.with_lip`): however the template opens the mouth, the teeth hang from the
    upper lip."""
    new = line.copy()
    if lip is not None and part.lip is not None and len(new.points):
        new.points = new.points + follow_lips(new.points, part.lip, lip, UPPER_LIP_POINTS)
    return new


def _added(spec_lines: list[Line], part: Part, lines: list[Line], frame: Frame, s: float,
           lip: np.ndarray | None) -> list[Line]:
    """`lines` (the part's, changed) with the template lines `spec_lines` grown at `s` added,
    but for teeth where the mouth has its own (`_teeth`): those are switched on instead."""
    own = [ln for ln in lines if is_teeth(part, ln)]
    for a in spec_lines:
        if a.name == TEETH and own:
            for ln in own:
                ln.on = True
        elif (g := _grown(a, frame, s, lip)) is not None:
            lines.append(g)
    return lines


def _apply_change(part: Part, spec: PartSpec, frame: Frame, s: float) -> Part:
    lip = part.lip
    if spec.lip is not None and lip is not None:
        lip = lip + s * _vec(frame, spec.lip)
    free = [i for i, ln in enumerate(part.lines) if ln.lip_indices is None
            and not is_teeth(part, ln)]
    targets = _targets(part, frame)
    keys = _matched(spec, free, targets)
    lines = []
    for i, ln in enumerate(part.lines):
        teeth = is_teeth(part, ln)  # unmatched: it rides the upper lip, switched as told
        new = _teeth(ln, part, lip) if teeth else ln.copy()
        key, rev = keys.get(i, (ln.name, False))
        move = spec.moves.get(key) if i in keys else None
        if move is not None:
            t = arc_params(ln.points, ln.closed)
            if rev:
                t = (1.0 - t) % 1.0 if move.closed else 1.0 - t
            delta = _interp(arc_params(move.source, move.closed), move.delta, t, move.closed)
            new.points = ln.points + s * _vec(frame, delta)
        elif ln.lip_indices is None and spec.moves and not teeth:
            new.points = ln.points + s * _vec(frame, _field(spec, targets[i][1]))
        kept = _switch(new, key, spec, s)
        if kept is not None:
            lines.append(kept)
    return Part(part.name, _added(spec.add, part, lines, frame, s, lip), lip, part.fill)


def _field(spec: PartSpec, pts: np.ndarray) -> np.ndarray:
    """The part's displacement (n, 2) at `pts` (n, 2, normalised) for a line no move matched:
    the moves' shifts, weighted by inverse squared distance to their neutral points, fading
    out beyond FIELD_REACH. So a style's extra lines (a crease over the lid, an ear on the
    contour) travel with the lines beside them."""
    src = np.vstack([m.source for m in spec.moves.values()])
    delta = np.vstack([m.delta for m in spec.moves.values()])
    d2 = ((pts[:, None, :] - src[None, :, :]) ** 2).sum(axis=2)
    w = 1.0 / (d2 + FIELD_SOFT ** 2) ** 2
    fade = np.exp(-d2.min(axis=1) / FIELD_REACH ** 2)[:, None]
    return fade * (w @ delta) / w.sum(axis=1, keepdims=True)


def _reverse(points: np.ndarray, closed: bool) -> np.ndarray:
    """The same line run the other way (a loop keeps its first point)."""
    return np.roll(points[::-1], 1, axis=0) if closed else points[::-1]


def _apply_replace(part: Part, spec: PartSpec, frame: Frame, s: float) -> Part:
    lip = part.lip
    if spec.lip is not None and lip is not None:
        lip = lip + s * (frame.from_canonical(spec.lip) - lip)
    shapes = {ln.name: ln for ln in spec.lines}
    targets = _targets(part, frame)
    free = [i for i, ln in enumerate(part.lines) if not is_teeth(part, ln)]
    matched = {free[j]: v for j, v in match([targets[i] for i in free], spec.shapes).items()}
    swap = s >= SWAP_AT
    lines, used = [], set()
    for i, ln in enumerate(part.lines):
        if is_teeth(part, ln):
            lines.append(_teeth(ln, part, lip))
            continue
        if i not in matched:
            if not swap:
                lines.append(ln.copy())
            continue
        key, rev = matched[i]
        used.add(key)
        shape = shapes[key]
        fitted = frame.from_canonical(_reverse(shape.points, shape.closed) if rev
                                      else shape.points)
        if ln.lip_indices is None and shape.lip_indices is None and len(fitted) == len(ln.points):
            new = ln.copy()
            new.points = ln.points + s * (fitted - ln.points)
            new.on = shape.on if swap else ln.on
        elif swap:
            new = replace(shape, name=ln.name, points=fitted, width=ln.width, taper=ln.taper)
        else:
            new = ln.copy()
        lines.append(new)
    added = [a for a in spec.lines if a.name not in used]
    return Part(part.name, _added(added, part, lines, frame, s, lip), lip, part.fill)
