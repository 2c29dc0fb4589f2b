"""The layers of docs/architecture.md, checked: every import of the shipped packages follows an
arrow the page allows (protocol imports no other room; generator, daemon and render import only
protocol; editor imports protocol and render; only the command line composes them)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROOMS = {"pictoon.protocol": "protocol", "pictoon.generator": "generator",
         "pictoon.daemon": "daemon", "pictoon.render": "render", "pictoon.editor": "editor"}
MAY_IMPORT = {"protocol": set(), "generator": {"protocol"}, "daemon": {"protocol"},
              "render": {"protocol"}, "editor": {"protocol", "render"},
              "cli": {"protocol", "generator", "daemon", "render", "editor"}}


def room_of(module: str) -> str | None:
    """The room an absolute module name lives in (`pictoon.x…` outside the five is the CLI)."""
    if module != "pictoon" and not module.startswith("pictoon."):
        return None
    return ROOMS.get(".".join(module.split(".")[:2]), "cli")


def imports(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module) of every import in a file; relative ones stay in their room."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.lineno, node.module))
    return out


@pytest.mark.parametrize("room", sorted(MAY_IMPORT))
def test_every_import_follows_the_architecture(room):
    files = sorted((ROOT / room).rglob("*.py"))
    assert files
    wrong = [f"{f.relative_to(ROOT)}:{line} imports {module}"
             for f in files for line, module in imports(f)
             if (other := room_of(module)) not in (None, room) and other not in MAY_IMPORT[room]]
    assert not wrong, "\n".join(wrong)


def test_the_checker_sees_a_forbidden_arrow(tmp_path):
    bad = tmp_path / "x.py"
    bad.write_text("from pictoon.daemon.model import LipModel\nimport numpy\nfrom . import y\n")
    found = [room_of(m) for _, m in imports(bad)]
    assert found == ["daemon", None]
    assert "daemon" not in MAY_IMPORT["render"]


def test_developer_tools_are_not_in_the_shipped_packages():
    """Programs that remake shipped data live in tools/ (not installed); only the two commands
    the wheel installs have a `__main__` guard (cli/__main__.py is `python -m pictoon`)."""
    mains = sorted(str(f.relative_to(ROOT)) for room in MAY_IMPORT
                   for f in (ROOT / room).rglob("*.py")
                   if f.name != "__main__.py" and "__name__ == \"__main__\"" in f.read_text())
    assert mains == ["cli/main.py", "daemon/lipsyncd.py"]
