"""Expression and exaggeration templates (the paper's editor, step 4 and 5).

A template says what to do to one or more parts, in *part-normalised* coordinates (each part's
`ops.part_frame`: the mouth's canonical lip frame, or the part's box centre and size in the
face's tilt), so the same template fits every face:

- **change** mode keeps the change from a neutral part — per line, the neutral control points
  and how far each moved; for the mouth, how far each of the 20 lip points moved — and applies
  it times a **saliency** s: 0 is no change, 1 the template's change, above 1 exaggerates, and
  the points move linearly in s.
- **replace** mode keeps the template's own part and puts it in place of the target's, fitted
  to its frame. With s between 0 and 1 the lip and the lines both parts share morph from the
  target's shape to the template's; lines only one side has swap at s = 0.5.

- **caricature** mode (the predefined `caricature`) keeps no change at all: it moves every
  part away from the style's mean face, saliency × the face's own deviation from it
  (`caricature.py`, Brennan's caricature generator); its file carries the default style's mean
  face, for cartoons that do not record their own (`meta.mean_face`).

Change and replace templates may add lines (they grow out of the chord between their ends as
s rises, so a tongue slides out) and switch lines off, on, or remove them once s reaches a
threshold. Lines are matched by name, and else by shape, so a template made on one drawing
style works on a cartoon whose lines are named differently; a line that matches nothing (a
crease, an ear) moves with the lines near it.

A template is a small JSON file (`*.json`, schema `pictoon.template`); the predefined ones live
in `data/templates/` and are made by `tools/build_templates.py`. `template_from_edit` saves any edit as one.
"""

from __future__ import annotations

import json
import logging
import math
import os
import re
from dataclasses import dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from pictoon.protocol.atomic import write_atomic
from pictoon.protocol.cartoon import Cartoon, Line, Part, line_from_dict, line_to_dict, mean_face_of
from pictoon.protocol.errors import CartoonError, PictoonError
from pictoon.protocol.geometry import along, arc_params

from .caricature import caricature
from .ops import Frame, face_angle, part_frame, with_part

SCHEMA = "pictoon.template"
VERSION = 1
EDIT_MODES = ("change", "replace")  # what an edit can be saved as
MODES = (*EDIT_MODES, "caricature")
SWAP_AT = 0.5  # saliency at which lines only one side has appear, vanish or swap
MAX_SALIENCY = 3.0
MATCH_DISTANCE = 0.25  # part units: how far apart two lines may be and still match by shape
FIELD_SOFT = 0.04  # part units: the displacement field's smoothing distance
FIELD_REACH = 0.2  # part units: how far from the moved lines the field fades out
_DIGITS = 5
_NUM = r"(-?\d+(?:\.\d+)?(?:e-?\d+)?)"
_PAIR = re.compile(r"\[\s*" + _NUM + r",\s*" + _NUM + r"\s*\]")


class TemplateError(PictoonError):
    """A template file or name that cannot be used; says which and why."""


@dataclass
class Move:
    """How one existing line moves (change mode): its neutral points and their shift."""

    source: np.ndarray  # (n, 2) neutral control points, part-normalised
    delta: np.ndarray  # (n, 2) their displacement, part-normalised
    closed: bool = False


@dataclass
class PartSpec:
    """What a template does to one part.

    `lip`: change mode, the 20 lip points' shift in the mouth frame; replace mode, the lip
    itself. `moves` (change) and `lines` (replace: the whole part) are normalised; `add`
    lines appear; `off`/`on`/`remove` map a line name to the saliency where it happens.
    """

    lip: np.ndarray | None = None
    moves: dict[str, Move] = field(default_factory=dict)
    lines: list[Line] = field(default_factory=list)
    add: list[Line] = field(default_factory=list)
    off: dict[str, float] = field(default_factory=dict)
    on: dict[str, float] = field(default_factory=dict)
    remove: dict[str, float] = field(default_factory=dict)

    @cached_property
    def shapes(self) -> dict[str, tuple[np.ndarray, bool]]:
        """The lines targets are matched against, evenly resampled (made once: matching is
        most of the cost of applying a template)."""
        lines = ({k: (m.source, m.closed) for k, m in self.moves.items()} if self.moves else
                 {ln.name: (ln.points, ln.closed) for ln in self.lines})
        return {k: (_even(p, c), c) for k, (p, c) in lines.items() if len(p) >= 2}


@dataclass
class Template:
    name: str
    mode: str
    parts: dict[str, PartSpec]
    description: str = ""
    path: Path | None = None
    mean_face: np.ndarray | None = None  # caricature: the default style's mean face (68, 2)
    sheet: tuple[float, ...] = ()  # the saliencies `pictoon templates --sheet` shows, if its own

    def apply(self, cartoon: Cartoon, saliency: float = 1.0) -> Cartoon:
        """This template applied to `cartoon` with the given saliency (a new cartoon)."""
        s = check_saliency(saliency)
        if s == 0:
            return cartoon
        if self.mode == "caricature":
            own = mean_face_of(cartoon)
            return caricature(cartoon, self.mean_face if own is None else own, s)
        angle = face_angle(cartoon)
        out = cartoon
        for name, spec in self.parts.items():
            part = cartoon.parts.get(name)
            if part is None:
                continue
            frame = part_frame(cartoon, name, angle)
            fit = _apply_change if self.mode == "change" else _apply_replace
            out = with_part(out, fit(part, spec, frame, s))
        return out

    def summary(self) -> str:
        """One line for `pictoon templates`: name, mode, parts (left/right pairs joined)."""
        parts = list(self.parts)
        for pair, short in ((("eye_left", "eye_right"), "eyes"), (("brow_left", "brow_right"),
                                                                    "brows")):
            if all(p in parts for p in pair):
                parts[parts.index(pair[0])] = short
                parts.remove(pair[1])
        where = ", ".join(parts) or "every part"
        return f"{self.name:<10} {self.mode:<10} {where:<28} {self.description}"

    # -- files --------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = {"schema": SCHEMA, "version": VERSION, "name": self.name, "mode": self.mode,
             "description": self.description}
        if self.sheet:
            d["sheet"] = list(self.sheet)
        if self.mode == "caricature":
            return {**d, "mean_face": _r(self.mean_face)}
        return {**d, "parts": {k: _spec_to_dict(v, self.mode) for k, v in self.parts.items()}}

    def dumps(self) -> str:
        """JSON with one [x, y] pair per line, so template files stay readable."""
        text = json.dumps(self.to_dict(), indent=1)
        return _PAIR.sub(lambda m: f"[{m.group(1)}, {m.group(2)}]", text) + "\n"

    def save(self, path: str | os.PathLike) -> Path:
        p = Path(path)
        write_atomic(p, self.dumps())
        return p


def check_saliency(s: float) -> float:
    s = float(s)
    if not (math.isfinite(s) and 0.0 <= s <= MAX_SALIENCY):
        raise TemplateError(f"saliency must be in [0, {MAX_SALIENCY:g}], got {s:g}")
    return s


# -- applying ---------------------------------------------------------------------------------
def _vec(frame: Frame, d: np.ndarray) -> np.ndarray:
    """A normalised displacement in the cartoon's pixels."""
    return d * frame.width @ frame.rotation().T


def _interp(src_t: np.ndarray, values: np.ndarray, t: np.ndarray, closed: bool) -> np.ndarray:
    """Per-point values (at arc parameters `src_t`) read at parameters `t`, linearly; a closed
    line wraps round."""
    period = 1.0 if closed else None
    return np.stack([np.interp(t, src_t, values[:, k], period=period) for k in range(2)], axis=1)


def _compare(a: np.ndarray, b: np.ndarray, closed: bool) -> tuple[float, bool]:
    """Mean distance between two lines sampled alike, and whether `b` runs the other way."""
    fwd = float(np.linalg.norm(a - b, axis=1).mean())
    if closed:  # a loop's way round is the sign of its area
        return fwd, bool(np.sign(_area(a)) != np.sign(_area(b)))
    back = float(np.linalg.norm(a - b[::-1], axis=1).mean())
    return min(fwd, back), back < fwd


def _area(p: np.ndarray) -> float:
    return float(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))


def _even(pts: np.ndarray, closed: bool) -> np.ndarray:
    """16 points evenly spaced along a line, for comparing shapes."""
    return along(pts, np.linspace(0.0, 1.0, 16, endpoint=not closed), closed)


def _matched(spec: PartSpec, free: list[int], targets: list[tuple[str, np.ndarray, bool]]
             ) -> dict[int, tuple[str, bool]]:
    """`_match` of a part's free lines, remembered by the spec for the part's shape: life
    raises the same brows and shuts the same eyes by a new amount every frame, and the
    pairing, most of the cost, depends on the shapes alone."""
    key = tuple((name, closed, pts.tobytes()) for name, pts, closed in (targets[i] for i in free))
    memo = spec.__dict__.setdefault("_matches", {})
    keys = memo.get(key)
    if keys is None:
        matched = _match([targets[i] for i in free], spec.shapes)
        keys = {free[j]: v for j, v in matched.items()}
        if len(memo) >= 64:
            memo.clear()
        memo[key] = keys
    return keys


def _match(targets: list[tuple[str, np.ndarray, bool]],
           shapes: dict[str, tuple[np.ndarray, bool]]) -> dict[int, tuple[str, bool]]:
    """Pair target lines with template lines (`PartSpec.shapes`): by name, then by nearest
    shape.

    Returns target index -> (template line name, reversed): `reversed` when the two run
    opposite ways (a style may draw a lid from the nose out).
    """
    seen = {i: _even(pts, closed) for i, (_, pts, closed) in enumerate(targets) if len(pts) >= 2}
    out: dict[int, tuple[str, bool]] = {}
    for i, (name, _, closed) in enumerate(targets):
        if name in shapes and i in seen:
            out[i] = (name, _compare(seen[i], shapes[name][0], closed)[1])
    free = {k: v for k, v in shapes.items() if k not in {n for n, _ in out.values()}}
    pairs = []
    for i, a in seen.items():
        if i in out:
            continue
        for name, (b, cclosed) in free.items():
            if cclosed == targets[i][2]:
                pairs.append((*_compare(a, b, cclosed), i, name))
    for dist, rev, i, name in sorted(pairs):
        if dist <= MATCH_DISTANCE and i not in out and name in free:
            out[i] = (name, rev)
            del free[name]
    return out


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
    if key in spec.remove and s >= spec.remove[key]:
        return None
    if key in spec.off and s >= spec.off[key]:
        line.on = False
    if key in spec.on and s >= spec.on[key]:
        line.on = True
    return line


def _targets(part: Part, frame: Frame) -> list[tuple[str, np.ndarray, bool]]:
    return [(ln.name, frame.to_canonical(ln.points), ln.closed) for ln in part.lines]


def _apply_change(part: Part, spec: PartSpec, frame: Frame, s: float) -> Part:
    lip = part.lip
    if spec.lip is not None and lip is not None:
        lip = lip + s * _vec(frame, spec.lip)
    free = [i for i, ln in enumerate(part.lines) if ln.lip_indices is None]
    targets = _targets(part, frame)
    keys = _matched(spec, free, targets)
    lines = []
    for i, ln in enumerate(part.lines):
        new = ln.copy()
        key, rev = keys.get(i, (ln.name, False))
        move = spec.moves.get(key) if i in keys else None
        if move is not None:
            t = arc_params(ln.points, ln.closed)
            if rev:
                t = (1.0 - t) % 1.0 if move.closed else 1.0 - t
            delta = _interp(arc_params(move.source, move.closed), move.delta, t, move.closed)
            new.points = ln.points + s * _vec(frame, delta)
        elif ln.lip_indices is None and spec.moves:
            new.points = ln.points + s * _vec(frame, _field(spec, targets[i][1]))
        new = _switch(new, key, spec, s)
        if new is not None:
            lines.append(new)
    lines += [g for a in spec.add if (g := _grown(a, frame, s, lip)) is not None]
    return Part(part.name, lines, lip, part.fill)


def _field(spec: PartSpec, pts: np.ndarray) -> np.ndarray:
    """The part's displacement at `pts` (normalised) for a line no move matched: the moves'
    shifts, weighted by inverse squared distance to their neutral points, fading out beyond
    FIELD_REACH. So a style's extra lines (a crease over the lid, an ear on the contour)
    travel with the lines beside them."""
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
    matched = _match(_targets(part, frame), spec.shapes)
    swap = s >= SWAP_AT
    lines, used = [], set()
    for i, ln in enumerate(part.lines):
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
    lines += [g for a in spec.lines if a.name not in used
              and (g := _grown(a, frame, s, lip)) is not None]
    return Part(part.name, lines, lip, part.fill)


# -- making templates from edits --------------------------------------------------------------
def _same_line(a: Line, b: Line) -> bool:
    return (a.on == b.on and a.lip_indices == b.lip_indices and a.points.shape == b.points.shape
            and np.allclose(a.points, b.points, atol=1e-9))


def changed_parts(neutral: Cartoon, edited: Cartoon) -> list[str]:
    """The parts an edit changed (added parts included)."""
    out = []
    for name, part in edited.parts.items():
        old = neutral.parts.get(name)
        if old is None or len(old.lines) != len(part.lines) or not all(
                _same_line(a, b) for a, b in zip(old.lines, part.lines)) or (
                part.lip is not None and not np.allclose(part.lip, old.lip, atol=1e-9)):
            out.append(name)
    return out


def _normalised(line: Line, frame: Frame) -> Line:
    return replace(line, points=frame.to_canonical(line.points), width=line.width / frame.width)


def template_from_edit(neutral: Cartoon, edited: Cartoon, name: str, mode: str = "change",
                       parts: list[str] | None = None, description: str = "") -> Template:
    """Save an edit as a template: what `edited` did to `parts` of `neutral`.

    `parts` defaults to every part the edit changed. Applying the result to `neutral` at
    saliency 1 gives back `edited` on those parts.
    """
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


# -- JSON -------------------------------------------------------------------------------------
def _r(a: np.ndarray) -> list:
    return np.round(np.asarray(a, dtype=np.float64), _DIGITS).tolist()


def _line_doc(line: Line) -> dict[str, Any]:
    """A line as the cartoon format writes it, with part-unit numbers kept finer."""
    d = line_to_dict(line)
    if "points" in d:
        d["points"] = _r(line.points)
    d["width"] = round(line.width, _DIGITS)
    return d


def _spec_to_dict(spec: PartSpec, mode: str) -> dict[str, Any]:
    d: dict[str, Any] = {}
    if spec.lip is not None:
        d["lip"] = _r(spec.lip)
    if mode == "replace":
        d["lines"] = [_line_doc(ln) for ln in spec.lines]
    else:
        d["moves"] = {k: {"from": _r(m.source), "by": _r(m.delta), "closed": m.closed}
                      for k, m in spec.moves.items()}
    if spec.add:
        d["add"] = [_line_doc(ln) for ln in spec.add]
    for key in ("off", "on", "remove"):
        if getattr(spec, key):
            d[key] = dict(getattr(spec, key))
    return d


def _array(value: Any, where: str, rows: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TemplateError(f"{where}: expected a list of [x, y] pairs") from None
    if a.ndim != 2 or a.shape[1] != 2 or not np.isfinite(a).all() or (rows and len(a) != rows):
        raise TemplateError(f"{where}: expected {rows or 'a list of'} [x, y] pairs of numbers")
    return a


def _thresholds(value: Any, where: str) -> dict[str, float]:
    if not isinstance(value, dict) or not all(
            isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool)
            for k, v in value.items()):
        raise TemplateError(f"{where}: expected an object of line name -> saliency")
    return {k: float(v) for k, v in value.items()}


def _lines(value: Any, where: str, lip: np.ndarray | None) -> list[Line]:
    if not isinstance(value, list):
        raise TemplateError(f"{where}: expected a list of lines")
    try:
        return [line_from_dict(d, f"{where}[{i}]", lip) for i, d in enumerate(value)]
    except CartoonError as exc:
        raise TemplateError(str(exc)) from None


def _spec_from_dict(d: Any, mode: str, where: str) -> PartSpec:
    if not isinstance(d, dict):
        raise TemplateError(f"{where}: expected an object")
    spec = PartSpec()
    if d.get("lip") is not None:
        spec.lip = _array(d["lip"], f"{where}.lip", 20)
    lip_for_lines = spec.lip if spec.lip is not None else np.zeros((20, 2))
    if mode == "replace":
        spec.lines = _lines(d.get("lines", []), f"{where}.lines", lip_for_lines)
    else:
        moves = d.get("moves", {})
        if not isinstance(moves, dict):
            raise TemplateError(f"{where}.moves: expected an object")
        for k, m in moves.items():
            w = f"{where}.moves.{k}"
            if not isinstance(m, dict):
                raise TemplateError(f"{w}: expected an object")
            src, by = _array(m.get("from"), f"{w}.from"), _array(m.get("by"), f"{w}.by")
            if len(src) != len(by) or len(src) < 2:
                raise TemplateError(f"{w}: 'from' and 'by' need the same number (>= 2) of points")
            spec.moves[k] = Move(src, by, bool(m.get("closed", False)))
    spec.add = _lines(d.get("add", []), f"{where}.add", lip_for_lines)
    for key in ("off", "on", "remove"):
        setattr(spec, key, _thresholds(d.get(key, {}), f"{where}.{key}"))
    return spec


def template_from_dict(doc: Any, where: str = "template") -> Template:
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
        raise TemplateError(f"{where}: not a pictoon template (schema {SCHEMA!r} expected)")
    if doc.get("version") != VERSION:
        raise TemplateError(f"{where}: unknown template version {doc.get('version')!r}")
    name, mode = doc.get("name"), doc.get("mode")
    if not isinstance(name, str) or not name:
        raise TemplateError(f"{where}: 'name' must be a non-empty string")
    if mode not in MODES:
        raise TemplateError(f"{where}: 'mode' must be one of {', '.join(MODES)}, got {mode!r}")
    sheet = doc.get("sheet", [])
    if not isinstance(sheet, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in sheet):
        raise TemplateError(f"{where}: 'sheet' must be a list of saliencies")
    sheet = tuple(check_saliency(v) for v in sheet)
    description = str(doc.get("description", ""))
    if mode == "caricature":
        mean = _array(doc.get("mean_face"), f"{where}: mean_face", 68)
        return Template(name, mode, {}, description, mean_face=mean, sheet=sheet)
    parts = doc.get("parts")
    if not isinstance(parts, dict) or not parts:
        raise TemplateError(f"{where}: 'parts' must be an object naming at least one part")
    specs = {k: _spec_from_dict(v, mode, f"{where}: parts.{k}") for k, v in parts.items()}
    return Template(name, mode, specs, description, sheet=sheet)


def load_template(path: str | os.PathLike) -> Template:
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TemplateError(f"{p}: no such template file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise TemplateError(f"{p}: cannot read a template ({exc})") from None
    t = template_from_dict(doc, str(p))
    t.path = p
    return t


# -- the library ------------------------------------------------------------------------------
def builtin_dir() -> Path:
    return Path(str(resources.files("pictoon.editor").joinpath("data/templates")))


def user_dir() -> Path:
    """Where `pictoon edit` saves new templates: $XDG_CONFIG_HOME/pictoon/templates."""
    base = os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config"
    return Path(base) / "pictoon" / "templates"


def template_dirs() -> list[Path]:
    """Searched in order, the first template of a name winning: $PICTOON_TEMPLATES (a path
    list), the user's folder, the predefined ones."""
    extra = [Path(p) for p in os.environ.get("PICTOON_TEMPLATES", "").split(os.pathsep) if p]
    return [*extra, user_dir(), builtin_dir()]


def library() -> dict[str, Template]:
    """Every template found, by name (sorted: predefined and user ones together; caricatures
    after the expressions, so the palette's number keys 1–9 keep picking expressions). A
    broken file is skipped with a warning, so one bad user template does not stop the editor."""
    found: dict[str, Template] = {}
    for folder in template_dirs():
        if folder.is_dir():
            for f in sorted(folder.glob("*.json")):
                try:
                    t = load_template(f)
                except TemplateError as exc:
                    logging.getLogger("pictoon.editor").warning("skipped a template: %s", exc)
                    continue
                found.setdefault(t.name, t)
    return dict(sorted(found.items(), key=lambda kv: (kv[1].mode == "caricature", kv[0])))


def find_template(name: str, lib: dict[str, Template] | None = None) -> Template:
    """A template by name (or unique name prefix), or from a template file's path."""
    if name.endswith(".json") or os.sep in name:
        return load_template(name)
    lib = library() if lib is None else lib
    if name in lib:
        return lib[name]
    hits = [k for k in lib if k.startswith(name)]
    if len(hits) == 1:
        return lib[hits[0]]
    raise TemplateError(f"unknown template {name!r} (templates: {', '.join(lib)})")


def parse_use(text: str, lib: dict[str, Template] | None = None) -> tuple[Template, float]:
    """`NAME[:SALIENCY]` (saliency 1 when left out) -> the template and its saliency."""
    name, _, value = text.rpartition(":") if ":" in text else (text, "", "1")
    try:
        s = float(value)
    except ValueError:
        raise TemplateError(f"{text!r}: saliency {value!r} is not a number") from None
    return find_template(name, lib), check_saliency(s)


def apply_all(cartoon: Cartoon, uses: list[tuple[Template, float]]) -> Cartoon:
    """Apply several templates in turn (they combine; on different parts they commute)."""
    for template, s in uses:
        cartoon = template.apply(cartoon, s)
    return cartoon
