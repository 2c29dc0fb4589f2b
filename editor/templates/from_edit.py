"""Saving an edit as a template: what an edited cartoon did to some parts of its neutral one,
kept in part-normalised units so it fits every face (`template_from_edit`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Line, Part

from ..ops import Frame, face_angle, part_frame
from .model import Template
from .spec import EDIT_MODES, SWAP_AT, Move, PartSpec, TemplateError


def changed_parts(neutral: Cartoon, edited: Cartoon) -> list[str]:
    """The names of the parts `edited` changed from `neutral` (added parts included)."""
    out = []
    for name, part in edited.parts.items():
        old = neutral.parts.get(name)
        if old is None or len(old.lines) != len(part.lines) or not all(
                _same_line(a, b) for a, b in zip(old.lines, part.lines)) or (
                not _same_lip(old.lip, part.lip)):
            out.append(name)
    return out


def template_from_edit(neutral: Cartoon, edited: Cartoon, name: str, mode: str = "change",
                       parts: list[str] | None = None, description: str = "") -> Template:
    """An edit as a template called `name`: what `edited` did to `parts` of `neutral`, in `mode`
    "change" (the shift from neutral) or "replace" (the edited parts themselves), with
    `description` for the listing.

    `parts` defaults to every part the edit changed. Applying the result to `neutral` at saliency 1
    gives back `edited` on those parts."""
    if mode not in EDIT_MODES:
        raise TemplateError(f"mode must be one of {', '.join(EDIT_MODES)}, got {mode!r}")
    if not name or not all(ch.isalnum() or ch in "_-" for ch in name):
        raise TemplateError(f"template name must be letters, digits, '_' or '-', got {name!r}")
    parts = changed_parts(neutral, edited) if parts is None else list(parts)
    if not parts:
        raise TemplateError("the edit changed no part: nothing to save")
    angle = face_angle(neutral)
    specs = {}
    for pname in parts:
        if pname not in edited.parts:
            raise TemplateError(f"no part {pname!r} in the edited cartoon")
        new = edited.parts[pname]
        if pname not in neutral.parts:
            frame = part_frame(edited, pname, angle)
            specs[pname] = (PartSpec(lines=[_normalised(ln, frame) for ln in new.lines])
                            if mode == "replace" else
                            PartSpec(add=[_normalised(ln, frame) for ln in new.lines]))
            continue
        frame = part_frame(neutral, pname, angle)
        make = _change_spec if mode == "change" else _replace_spec
        specs[pname] = make(neutral.parts[pname], new, frame)
    return Template(name, mode, specs, description)


def _same_line(a: Line, b: Line) -> bool:
    return (a.on == b.on and a.lip_indices == b.lip_indices and a.points.shape == b.points.shape
            and np.allclose(a.points, b.points, atol=1e-9))


def _same_lip(old: np.ndarray | None, new: np.ndarray | None) -> bool:
    if old is None or new is None:
        return new is None
    return bool(np.allclose(new, old, atol=1e-9))


def _normalised(line: Line, frame: Frame) -> Line:
    return replace(line, points=frame.to_canonical(line.points), width=line.width / frame.width)


def _replace_spec(old: Part, new: Part, frame: Frame) -> PartSpec:
    lip = None if new.lip is None else frame.to_canonical(new.lip)
    return PartSpec(lip=lip, lines=[_normalised(ln, frame) for ln in new.lines])


def _change_spec(old: Part, new: Part, frame: Frame) -> PartSpec:
    spec = PartSpec()
    if old.lip is not None and new.lip is not None:
        spec.lip = frame.to_canonical(new.lip) - frame.to_canonical(old.lip)
    before = {ln.name: ln for ln in old.lines}
    for ln in new.lines:
        prev = before.pop(ln.name, None)
        if prev is None or len(prev.points) != len(ln.points) or (
                (prev.lip_indices is None) != (ln.lip_indices is None)):
            if prev is not None:
                spec.remove[prev.name] = SWAP_AT
            spec.add.append(_normalised(ln, frame))
            continue
        if prev.on != ln.on:
            (spec.on if ln.on else spec.off)[ln.name] = SWAP_AT
        if ln.lip_indices is None:  # kept even when still, so the line is known, not swept
            src = frame.to_canonical(prev.points)  # along by the lines that did move
            spec.moves[ln.name] = Move(src, frame.to_canonical(ln.points) - src, prev.closed)
    for gone in before:
        spec.remove[gone] = SWAP_AT
    return spec
