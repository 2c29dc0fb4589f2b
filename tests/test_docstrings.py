"""Every public function, class and method of the shipped packages says what it is for: a
docstring of its own, or one it inherits from the method it overrides (as `help()` shows it).
Each package's `__init__` names its entry points."""

from __future__ import annotations

import importlib
import inspect
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = {"protocol": "pictoon.protocol", "generator": "pictoon.generator",
            "daemon": "pictoon.daemon", "render": "pictoon.render", "editor": "pictoon.editor",
            "cli": "pictoon"}
NOT_YET: set[str] = set()  # modules still to document: take one off once it passes


def module_names(folder: str) -> list[str]:
    out = []
    for f in sorted((ROOT / folder).rglob("*.py")):
        parts = list(f.relative_to(ROOT / folder).with_suffix("").parts)
        if parts[-1] == "__main__":  # running it is its whole job
            continue
        if parts[-1] == "__init__":
            parts = parts[:-1]
        top = PACKAGES[folder]
        if folder == "cli" and parts[:1] == ["commands"]:
            top = "pictoon"
        out.append(".".join([top, *parts]))
    return out


def undocumented(module) -> list[str]:
    """The public names defined in `module` (and their public methods) without a docstring."""
    out = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj) and not inspect.getdoc(obj):
            out.append(name)
        elif inspect.isclass(obj):
            doc = obj.__doc__ or ""
            if not doc or doc.startswith(f"{obj.__name__}("):  # a dataclass's made-up one
                out.append(name)
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, property):
                    if not member.__doc__:
                        out.append(f"{name}.{attr}")
                elif inspect.isfunction(inspect.unwrap(getattr(member, "__func__", member))):
                    if not inspect.getdoc(getattr(obj, attr)):
                        out.append(f"{name}.{attr}")
    return out


@pytest.mark.parametrize("folder", sorted(PACKAGES))
def test_public_names_have_docstrings(folder):
    missing = [f"{m}.{n}" for m in module_names(folder) if m not in NOT_YET
               for n in undocumented(importlib.import_module(m))]
    assert not missing, "no docstring:\n" + "\n".join(missing)


@pytest.mark.parametrize("folder", sorted(PACKAGES))
def test_each_package_names_its_entry_points(folder):
    doc = inspect.getdoc(importlib.import_module(PACKAGES[folder])) or ""
    assert "entry points" in doc.lower() and doc.count("`") >= 8, doc  # names a few, quoted


def test_the_check_sees_a_missing_docstring(tmp_path, monkeypatch):
    (tmp_path / "nodoc_probe.py").write_text(
        "class Sink:\n    def write(self):\n        '''Take a frame.'''\n"
        "class Png(Sink):\n    '''PNGs.'''\n    def write(self):\n        pass\n"
        "    def close(self):\n        pass\n"
        "def f(x):\n    return x\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    probe = importlib.import_module("nodoc_probe")
    assert undocumented(probe) == ["Sink", "Png.close", "f"]  # Png.write inherits its doc
