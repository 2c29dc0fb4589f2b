"""Template files: a `Template` to and from its JSON document (schema `pictoon.template`),
checked field by field so a bad file says where it is wrong (`TemplateError`)."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from pictoon.protocol.atomic import write_atomic
from pictoon.protocol.cartoon import Line, line_from_dict, line_to_dict
from pictoon.protocol.errors import CartoonError

from .model import Template
from .spec import MODES, Move, PartSpec, TemplateError, check_saliency

SCHEMA = "pictoon.template"
VERSION = 1
_DIGITS = 5  # part units are ~1: five decimals are far below a pixel
_NUM = r"(-?\d+(?:\.\d+)?(?:e-?\d+)?)"
_PAIR = re.compile(r"\[\s*" + _NUM + r",\s*" + _NUM + r"\s*\]")


# -- writing ----------------------------------------------------------------------------------
def template_to_dict(t: Template) -> dict[str, Any]:
    """The JSON document of template `t` (numbers rounded to _DIGITS decimals)."""
    d: dict[str, Any] = {"schema": SCHEMA, "version": VERSION, "name": t.name, "mode": t.mode,
                         "description": t.description}
    if t.sheet:
        d["sheet"] = list(t.sheet)
    if t.mode == "caricature":
        if t.mean_face is None:
            raise TemplateError(f"template {t.name!r}: a caricature needs a mean face")
        return {**d, "mean_face": _r(t.mean_face)}
    return {**d, "parts": {k: _spec_to_dict(v, t.mode) for k, v in t.parts.items()}}


def dumps_template(t: Template) -> str:
    """`t` as JSON text with one [x, y] pair per line, so template files stay readable."""
    text = json.dumps(template_to_dict(t), indent=1)
    return _PAIR.sub(lambda m: f"[{m.group(1)}, {m.group(2)}]", text) + "\n"


def save_template(t: Template, path: str | os.PathLike) -> Path:
    """Write `t` to `path` atomically (never half a file); returns the path."""
    p = Path(path)
    write_atomic(p, dumps_template(t))
    return p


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


# -- reading ----------------------------------------------------------------------------------
def load_template(path: str | os.PathLike) -> Template:
    """The template in the file `path` (its `path` set), or a `TemplateError` naming the file
    and what is wrong."""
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


def template_from_dict(doc: Any, where: str = "template") -> Template:
    """The template a parsed JSON document describes; `where` (a file name) starts every
    error message."""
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
    if not isinstance(sheet, list) or not all(_is_number(v) for v in sheet):
        raise TemplateError(f"{where}: 'sheet' must be a list of saliencies")
    saliencies = tuple(check_saliency(v) for v in sheet)
    description = str(doc.get("description", ""))
    if mode == "caricature":
        mean = _array(doc.get("mean_face"), f"{where}: mean_face", 68)
        return Template(name, mode, {}, description, mean_face=mean, sheet=saliencies)
    parts = doc.get("parts")
    if not isinstance(parts, dict) or not parts:
        raise TemplateError(f"{where}: 'parts' must be an object naming at least one part")
    specs = {k: _spec_from_dict(v, mode, f"{where}: parts.{k}") for k, v in parts.items()}
    return Template(name, mode, specs, description, sheet=saliencies)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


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
            isinstance(k, str) and _is_number(v) for k, v in value.items()):
        raise TemplateError(f"{where}: expected an object of line name -> saliency")
    return {k: float(v) for k, v in value.items()}


def _lines(value: Any, where: str, lip: np.ndarray) -> list[Line]:
    if not isinstance(value, list):
        raise TemplateError(f"{where}: expected a list of lines")
    try:
        return [line_from_dict(d, f"{where}[{i}]", lip) for i, d in enumerate(value)]
    except CartoonError as exc:
        raise TemplateError(str(exc)) from None


def _moves(value: Any, where: str) -> dict[str, Move]:
    if not isinstance(value, dict):
        raise TemplateError(f"{where}: expected an object")
    out = {}
    for k, m in value.items():
        w = f"{where}.{k}"
        if not isinstance(m, dict):
            raise TemplateError(f"{w}: expected an object")
        src, by = _array(m.get("from"), f"{w}.from"), _array(m.get("by"), f"{w}.by")
        if len(src) != len(by) or len(src) < 2:
            raise TemplateError(f"{w}: 'from' and 'by' need the same number (>= 2) of points")
        out[k] = Move(src, by, bool(m.get("closed", False)))
    return out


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
        spec.moves = _moves(d.get("moves", {}), f"{where}.moves")
    spec.add = _lines(d.get("add", []), f"{where}.add", lip_for_lines)
    for key in ("off", "on", "remove"):
        setattr(spec, key, _thresholds(d.get(key, {}), f"{where}.{key}"))
    return spec
