"""Finding templates: the predefined ones, the user's, and folders on $PICTOON_TEMPLATES, by
name or unique prefix (`find_template`, `parse_use` for `NAME[:SALIENCY]`)."""

from __future__ import annotations

import logging
import os
from importlib import resources
from pathlib import Path

from .files import load_template
from .model import Template
from .spec import TemplateError, check_saliency

log = logging.getLogger("pictoon.editor")


def builtin_dir() -> Path:
    """The predefined templates' folder inside the installed package (made by
    `tools/build_templates.py`)."""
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
                    log.warning("skipped a template: %s", exc)
                    continue
                found.setdefault(t.name, t)
    return dict(sorted(found.items(), key=lambda kv: (kv[1].mode == "caricature", kv[0])))


def find_template(name: str, lib: dict[str, Template] | None = None) -> Template:
    """A template by `name` (or unique name prefix) in `lib` (default: `library()`), or from
    a template file's path (a name ending in .json or holding a path separator)."""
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
    """`text` as `NAME[:SALIENCY]` (saliency 1 when left out) -> the template (found in `lib`,
    default the library) and its saliency."""
    name, _, value = text.rpartition(":") if ":" in text else (text, "", "1")
    try:
        s = float(value)
    except ValueError:
        raise TemplateError(f"{text!r}: saliency {value!r} is not a number") from None
    return find_template(name, lib), check_saliency(s)
