"""The cartoon document: the one format every module reads and writes (`*.toon.json`).

A cartoon lives in the pixel frame of its source photo (x right, y down). It is a set of parts,
each a set of named lines; a line is an on/off switch, control points and stroke attributes.
The mouth keeps the canonical 20 lip control points (iBUG 48-67) and its lines index into
them, so a lip frame from the daemon moves every mouth line at once.
"""

from __future__ import annotations

import functools
import json
import math
import os
from copy import copy as shallow
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .atomic import write_atomic
from .errors import CartoonError

SCHEMA = "pictoon.cartoon"
SCHEMA_VERSION = 1
CORE_PARTS = ("face", "mouth", "nose", "eye_left", "eye_right", "brow_left", "brow_right")
"""The paper's seven parts; `hair` and any extra part a style draws may join them."""
LIP_COUNT = 20


@dataclass
class Line:
    """One line of a part: drawn when `on`, a Catmull-Rom curve through `points`.

    `splits` are control-point indices where the line is cut into separate strokes (each
    tapers on its own); `taper` is the fraction of a stroke's length that thins at its start
    and end. A mouth line sets `lip_indices`, and its points then come from the mouth's lip.
    """

    name: str
    points: np.ndarray
    on: bool = True
    width: float = 3.0
    taper: tuple[float, float] = (0.3, 0.3)
    closed: bool = False
    splits: tuple[int, ...] = ()
    lip_indices: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=np.float64).reshape(-1, 2)
        self.taper = (float(self.taper[0]), float(self.taper[1]))
        self.splits = tuple(int(i) for i in self.splits)
        if self.lip_indices is not None:
            self.lip_indices = tuple(int(i) for i in self.lip_indices)

    def copy(self) -> "Line":
        """A copy whose points can change without changing this line's (its other fields are
        immutable and already normalised, so they are shared: a lip frame copies lines)."""
        out = shallow(self)
        out.points = self.points.copy()
        return out

    def __copy__(self) -> "Line":
        """A shallow copy, made directly (`copy.copy`'s generic way, through `__reduce_ex__`,
        cost four times as much, and every lip frame copies the mouth's lines)."""
        out = object.__new__(type(self))
        out.__dict__.update(self.__dict__)
        return out


UPPER_LIP_POINTS = (0, 1, 2, 3, 4, 5, 6, 12, 13, 14, 15, 16)
"""The lip points of the upper lip, corners included (landmarks 48-54 and 60-64)."""
TEETH = "teeth"
"""A mouth line of this name (points of its own) is the upper teeth's lower edge: it rides the
upper lip alone, the opening above it is the `teeth` fill, and only its stretch inside the
opening is drawn (`mouth.teeth_shape`)."""

NECK = "neck"
"""The part of this name (fill `skin`, lines `left` and `right`: the neck's sides from under
the jaw down) is filled between its two lines and a sag across their lower ends
(`regions.neck_fill`); older documents have none."""


def is_teeth(part: "Part", line: "Line") -> bool:
    """Whether `line` is the mouth `part`'s own teeth line (`TEETH`): points of its own in a part
    with lips, riding the upper lip."""
    return line.name == TEETH and line.lip_indices is None and part.lip is not None


def follow_lips(points: np.ndarray, lip: np.ndarray, moved: np.ndarray,
                of: tuple[int, ...] | None = None) -> np.ndarray:
    """Displacements (N, 2) for `points` when the lip control points go from `lip` to `moved`
    (20, 2 each): each lip point's displacement (only those in `of`, when given), weighted by
    inverse distance to the fourth power, so a point moves with the lip it lies against (a
    tongue over the lower lip; the upper teeth, `of` the upper lip, however wide it opens)."""
    if of is not None:
        lip, moved = lip[list(of)], moved[list(of)]
    size = max(float(np.ptp(lip[:, 0])), 1e-9)
    d2 = ((points[:, None, :] - lip[None]) ** 2).sum(axis=-1) + (0.02 * size) ** 2
    w = 1.0 / d2 ** 2
    return (w @ (moved - lip)) / w.sum(axis=1, keepdims=True)


@functools.lru_cache(maxsize=256)
def _lip_index(indices: tuple[int, ...]) -> np.ndarray:
    """`indices` as an index array, made once (every lip frame takes each lip line's points by
    them; a list is converted to an array on each indexing)."""
    out = np.array(indices, dtype=np.intp)
    out.flags.writeable = False
    return out


@dataclass
class Part:
    """A named group of lines; `lip` (20 x 2) is set on the mouth alone."""

    name: str
    lines: list[Line] = field(default_factory=list)
    lip: np.ndarray | None = None
    fill: str | None = None

    def __post_init__(self) -> None:
        if self.lip is not None:
            self.lip = np.asarray(self.lip, dtype=np.float64).reshape(LIP_COUNT, 2)
            self._sync_lip_lines()

    def _sync_lip_lines(self) -> None:
        assert self.lip is not None
        for line in self.lines:
            if line.lip_indices is not None:  # (indexing makes a new array)
                line.points = self.lip[_lip_index(line.lip_indices)]

    def with_lip(self, lip: np.ndarray) -> "Part":
        """A copy of this mouth with new lip control points, its lines following them: lip
        lines take the points, and the mouth's other lines (a template's teeth or tongue) move
        with the lips nearest them, so they open and close with the speaking mouth."""
        lip = np.asarray(lip, dtype=np.float64).reshape(LIP_COUNT, 2)
        # a lip line takes new points from the new lip (`_sync_lip_lines`): none to copy
        lines = [ln.copy() if ln.lip_indices is None else shallow(ln) for ln in self.lines]
        if self.lip is not None:
            for line in lines:
                if line.lip_indices is None and len(line.points):
                    of = UPPER_LIP_POINTS if is_teeth(self, line) else None
                    line.points = line.points + follow_lips(line.points, self.lip, lip, of)
        return Part(self.name, lines, lip, self.fill)

    def line(self, name: str) -> Line:
        """The line called `name` (a `KeyError` if the part has none)."""
        for ln in self.lines:
            if ln.name == name:
                return ln
        raise KeyError(f"part {self.name!r} has no line {name!r}")

    def control_points(self) -> np.ndarray:
        """Every control point of the part's drawn lines, stacked (for centres and sizes)."""
        pts = [ln.points for ln in self.lines if ln.on and len(ln.points)]
        return np.vstack(pts) if pts else np.zeros((0, 2))

    def copy(self) -> "Part":
        """A copy of the part (its lines and lip copied), to edit without touching this one."""
        return Part(self.name, [ln.copy() for ln in self.lines],
                    None if self.lip is None else self.lip.copy(), self.fill)


@dataclass
class Cartoon:
    """A vector cartoon: canvas size, parts, and the 68 source landmarks when from a photo."""

    width: int
    height: int
    parts: dict[str, Part]
    landmarks: np.ndarray | None = None
    style: str = "default"
    generator: str = ""
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.landmarks is not None:
            self.landmarks = np.asarray(self.landmarks, dtype=np.float64).reshape(68, 2)

    @property
    def mouth(self) -> Part | None:
        """The mouth part (its 20 lip points drive lip sync), None for a cartoon without one."""
        return self.parts.get("mouth")

    def with_lip(self, lip: np.ndarray) -> "Cartoon":
        """A copy whose mouth takes the given 20 lip control points (cartoon frame)."""
        parts = dict(self.parts)
        parts["mouth"] = self.parts["mouth"].with_lip(lip)
        return replace(self, parts=parts)

    def copy(self) -> "Cartoon":
        """A deep copy (parts, landmarks and meta), to edit without touching this one."""
        return replace(self, parts={k: p.copy() for k, p in self.parts.items()},
                       landmarks=None if self.landmarks is None else self.landmarks.copy(),
                       meta=json.loads(json.dumps(self.meta)))

    def mapped(self, move: Callable[[np.ndarray], np.ndarray]) -> "Cartoon":
        """A copy with every point (lines, lip, landmarks) sent through `move`, an (N, 2) ->
        (N, 2) map: one transform of the whole drawing."""
        out = self.copy()
        for part in out.parts.values():
            if part.lip is not None:
                part.lip = move(part.lip)
            for line in part.lines:
                line.points = move(line.points)
        if out.landmarks is not None:
            out.landmarks = move(out.landmarks)
        return out

    def translated(self, dx: float, dy: float, width: int | None = None,
                   height: int | None = None) -> "Cartoon":
        """A copy moved by (`dx`, `dy`) pixels onto a canvas `width` × `height` (default: the same
        size), landmarks and lips included."""
        shift = np.array([dx, dy], dtype=np.float64)
        out = self.mapped(lambda p: p + shift)
        out.width = self.width if width is None else int(width)
        out.height = self.height if height is None else int(height)
        return out

    def framed(self, margin: float = 0.08) -> "Cartoon":
        """A copy on a canvas cropped to its drawn lines plus `margin` of their size on every
        side: a photo's cartoon leaves the shoulders undrawn, a sticker or video wants the head.
        `meta["offset"]` records the shift, so points map back to the photo."""
        pts = [ln.points for _, ln in self.lines() if ln.on and len(ln.points)]
        if not pts:
            return self.copy()
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        pad = margin * float(max(hi - lo))
        lo, hi = np.floor(lo - pad), np.ceil(hi + pad)
        out = self.translated(-lo[0], -lo[1], int(hi[0] - lo[0]), int(hi[1] - lo[1]))
        old = np.array(self.meta.get("offset", [0.0, 0.0]), dtype=np.float64)
        out.meta["offset"] = (old - lo).tolist()
        return out

    def lines(self):
        """Yield (part, line) for every line, drawn or not, in drawing order."""
        for part in self.parts.values():
            for line in part.lines:
                yield part, line

    # -- JSON -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The cartoon as its JSON document (schema `pictoon.cartoon`, see protocol/README.md)."""
        return {
            "schema": SCHEMA,
            "version": SCHEMA_VERSION,
            "canvas": {"width": self.width, "height": self.height},
            "style": self.style,
            "generator": self.generator,
            "landmarks": None if self.landmarks is None else _round(self.landmarks),
            "parts": [_part_to_dict(p) for p in self.parts.values()],
            "meta": self.meta,
        }

    @classmethod
    def from_dict(cls, doc: Any) -> "Cartoon":
        """The cartoon a parsed JSON document `doc` describes, checked field by field
        (`CartoonError` names the field)."""
        return _cartoon_from_dict(doc)

    def dumps(self) -> str:
        """The cartoon as JSON text (what `save` writes)."""
        return json.dumps(self.to_dict(), indent=1)

    def save(self, path: str | os.PathLike) -> None:
        """Write the cartoon to `path` atomically as JSON (never half a file)."""
        write_atomic(path, self.dumps() + "\n")


def load(path: str | os.PathLike) -> Cartoon:
    """Read and validate the `*.toon.json` at `path`; a bad file raises `CartoonError` naming the
    field."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CartoonError("", f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CartoonError("", f"{p}: cannot read ({exc})") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CartoonError("", f"{p}: not JSON ({exc.msg} at line {exc.lineno})") from None
    try:
        return _cartoon_from_dict(doc)
    except CartoonError as exc:
        raise CartoonError(exc.field, exc.message, source=str(p)) from None


def loads(text: str) -> Cartoon:
    """The cartoon in JSON `text`; a `CartoonError` for text that is not JSON or not a cartoon."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CartoonError("", f"not JSON ({exc.msg} at line {exc.lineno})") from None
    return _cartoon_from_dict(doc)


# -- serialisation helpers -----------------------------------------------------------------
def _round(a: np.ndarray) -> list:
    return np.round(np.asarray(a, dtype=np.float64), 3).tolist()


def _part_to_dict(part: Part) -> dict[str, Any]:
    d: dict[str, Any] = {"name": part.name}
    if part.fill is not None:
        d["fill"] = part.fill
    if part.lip is not None:
        d["lip"] = _round(part.lip)
    d["lines"] = [line_to_dict(ln) for ln in part.lines]
    return d


def line_to_dict(line: Line) -> dict[str, Any]:
    """The JSON object of one `line` (a mouth line keeps its lip indices, not points)."""
    d: dict[str, Any] = {"name": line.name, "on": line.on}
    if line.lip_indices is not None:
        d["lip_indices"] = list(line.lip_indices)
    else:
        d["points"] = _round(line.points)
    d.update(width=round(line.width, 3), taper=list(line.taper), closed=line.closed,
             splits=list(line.splits))
    return d


def _req(d: dict, key: str, where: str, kinds: type | tuple[type, ...]) -> Any:
    if key not in d:
        raise CartoonError(f"{where}.{key}" if where else key, "missing")
    value = d[key]
    if isinstance(value, bool) and bool not in (kinds if isinstance(kinds, tuple) else (kinds,)):
        raise CartoonError(f"{where}.{key}" if where else key, f"expected {_kind(kinds)}, got a boolean")
    if not isinstance(value, kinds):
        raise CartoonError(f"{where}.{key}" if where else key,
                           f"expected {_kind(kinds)}, got {type(value).__name__}")
    return value


def _kind(kinds) -> str:
    kinds = kinds if isinstance(kinds, tuple) else (kinds,)
    names = {int: "a number", float: "a number", str: "a string", bool: "true or false",
             list: "a list", dict: "an object", type(None): "null"}
    return " or ".join(dict.fromkeys(names.get(k, k.__name__) for k in kinds))


def _points(value: Any, where: str, count: int | None = None) -> np.ndarray:
    if not isinstance(value, list):
        raise CartoonError(where, "expected a list of [x, y] pairs")
    for i, pt in enumerate(value):
        if (not isinstance(pt, list) or len(pt) != 2
                or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in pt)
                or not all(math.isfinite(c) for c in pt)):
            raise CartoonError(f"{where}[{i}]", "expected an [x, y] pair of finite numbers")
    if count is not None and len(value) != count:
        raise CartoonError(where, f"expected {count} points, got {len(value)}")
    return np.array(value, dtype=np.float64).reshape(-1, 2)


def _number(d: dict, key: str, where: str, default: float, lo: float, hi: float) -> float:
    if key not in d:
        return default
    v = _req(d, key, where, (int, float))
    if not (math.isfinite(v) and lo <= v <= hi):
        raise CartoonError(f"{where}.{key}", f"expected a number in [{lo}, {hi}], got {v}")
    return float(v)


def line_from_dict(d: Any, where: str, lip: np.ndarray | None) -> Line:
    """The line a JSON object `d` describes; `where` names it in errors, and `lip` (20, 2) gives the
    points of a line that indexes the lip."""
    if not isinstance(d, dict):
        raise CartoonError(where, "expected an object")
    name = _req(d, "name", where, str)
    lip_indices = None
    if "lip_indices" in d:
        if lip is None:
            raise CartoonError(f"{where}.lip_indices", "only a part with a 'lip' may index it")
        idx = _req(d, "lip_indices", where, list)
        if len(idx) < 2 or not all(isinstance(i, int) and not isinstance(i, bool)
                                   and 0 <= i < LIP_COUNT for i in idx):
            raise CartoonError(f"{where}.lip_indices",
                               f"expected at least two indices in 0..{LIP_COUNT - 1}")
        lip_indices = tuple(idx)
        points = lip[list(idx)]
    else:
        points = _points(_req(d, "points", where, list), f"{where}.points")
    taper = d.get("taper", [0.3, 0.3])
    if (not isinstance(taper, list) or len(taper) != 2
            or not all(isinstance(t, (int, float)) and not isinstance(t, bool) and 0 <= t <= 1
                       for t in taper)):
        raise CartoonError(f"{where}.taper", "expected two numbers in [0, 1]")
    splits = d.get("splits", [])
    if not isinstance(splits, list) or not all(
            isinstance(i, int) and not isinstance(i, bool) and 0 <= i < len(points) for i in splits):
        raise CartoonError(f"{where}.splits", f"expected control-point indices in 0..{len(points) - 1}")
    on = d.get("on", True)
    if not isinstance(on, bool):
        raise CartoonError(f"{where}.on", "expected true or false")
    closed = d.get("closed", False)
    if not isinstance(closed, bool):
        raise CartoonError(f"{where}.closed", "expected true or false")
    return Line(name=name, points=points, on=on, width=_number(d, "width", where, 3.0, 0.0, 1e4),
                taper=(taper[0], taper[1]), closed=closed, splits=tuple(splits),
                lip_indices=lip_indices)


def _part_from_dict(d: Any, where: str) -> Part:
    if not isinstance(d, dict):
        raise CartoonError(where, "expected an object")
    name = _req(d, "name", where, str)
    if not name:
        raise CartoonError(f"{where}.name", "must not be empty")
    lip = _points(d["lip"], f"{where}.lip", LIP_COUNT) if d.get("lip") is not None else None
    fill = d.get("fill")
    if fill is not None and not isinstance(fill, str):
        raise CartoonError(f"{where}.fill", "expected a string or null")
    lines = _req(d, "lines", where, list)
    return Part(name, [line_from_dict(ln, f"{where}.lines[{i}]", lip) for i, ln in enumerate(lines)],
                lip, fill)


def _cartoon_from_dict(doc: Any) -> Cartoon:
    if not isinstance(doc, dict):
        raise CartoonError("", "expected a JSON object")
    if doc.get("schema") != SCHEMA:
        raise CartoonError("schema", f"expected {SCHEMA!r}, got {doc.get('schema')!r}")
    version = _req(doc, "version", "", int)
    if version != SCHEMA_VERSION:
        raise CartoonError("version", f"unknown version {version} (this pictoon reads {SCHEMA_VERSION})")
    canvas = _req(doc, "canvas", "", dict)
    width = _req(canvas, "width", "canvas", int)
    height = _req(canvas, "height", "canvas", int)
    for key, v in (("width", width), ("height", height)):
        if not 1 <= v <= 16384:
            raise CartoonError(f"canvas.{key}", f"expected 1..16384, got {v}")
    landmarks = doc.get("landmarks")
    if landmarks is not None:
        landmarks = _points(landmarks, "landmarks", 68)
    parts_list = _req(doc, "parts", "", list)
    parts: dict[str, Part] = {}
    for i, pd in enumerate(parts_list):
        part = _part_from_dict(pd, f"parts[{i}]")
        if part.name in parts:
            raise CartoonError(f"parts[{i}].name", f"duplicate part {part.name!r}")
        parts[part.name] = part
    if "mouth" in parts and parts["mouth"].lip is None:
        raise CartoonError("parts.mouth.lip", "the mouth must keep its 20 lip control points")
    meta = doc.get("meta", {})
    if not isinstance(meta, dict):
        raise CartoonError("meta", "expected an object")
    style = doc.get("style", "default")
    generator = doc.get("generator", "")
    if not isinstance(style, str):
        raise CartoonError("style", "expected a string")
    if not isinstance(generator, str):
        raise CartoonError("generator", "expected a string")
    return Cartoon(width, height, parts, landmarks, style, generator, meta)


# -- the style's mean face -------------------------------------------------------------------
MEAN_FACE = "mean_face"
"""`meta.mean_face`: the mean 68-point face of the style that drew the cartoon,
`{"style": name, "points": [[x, y], ... 68 pairs]}` in a frame of the style's own (only its
shape counts: a similarity brings it onto a face). `cartoonize` records it; a caricature
exaggerates the cartoon's landmarks away from it."""


def mean_face_meta(style: str, points: np.ndarray) -> dict[str, Any]:
    """The `meta.mean_face` entry for the mean shape `points` (68, 2) of the style called `style`.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(68, 2)
    return {"style": style, "points": np.round(pts, 4).tolist()}


def mean_face_of(cartoon: Cartoon) -> np.ndarray | None:
    """The cartoon's recorded mean face (68, 2), or None when it has none (a document from
    before it was recorded, or not made from a photo)."""
    entry = cartoon.meta.get(MEAN_FACE)
    if entry is None:
        return None
    where = f"meta.{MEAN_FACE}.points"
    pts = entry.get("points") if isinstance(entry, dict) else None
    try:
        a = np.asarray(pts, dtype=np.float64)
    except (TypeError, ValueError):
        raise CartoonError(where, "expected 68 [x, y] pairs") from None
    if a.shape != (68, 2) or not np.isfinite(a).all():
        raise CartoonError(where, "expected 68 [x, y] pairs of finite numbers")
    return a
