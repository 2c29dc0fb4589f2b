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


FOLDERS = {**{room: name for name, room in ROOMS.items()}, "cli": "pictoon"}


def module_of(path: Path) -> str:
    """The import name of a shipped file (`cli/commands/x.py` is `pictoon.commands.x`)."""
    folder, *parts = path.relative_to(ROOT).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join([FOLDERS[folder], *parts])


def imported_modules(path: Path, module: str) -> set[str]:
    """Every module (and `from m import name` as `m.name`) a file imports, anywhere in it,
    relative imports resolved against `module`."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([base] if base else []))
            out |= {base} | {f"{base}.{a.name}" for a in node.names}
    return out


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of `graph` (module -> the modules it imports), or None."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                return path[path.index(d):] + [d]
            if d not in state and (found := visit(d)):
                return found
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_module_imports_itself_round_a_cycle():
    """Within a room too, data flows one way: no chain of imports (lazy ones included)
    leads back to where it started."""
    files = {module_of(f): f for folder in FOLDERS for f in (ROOT / folder).rglob("*.py")}
    graph = {m: {d for d in imported_modules(f, m) if d in files and d != m}
             for m, f in files.items()}
    assert len(graph) > 100
    found = cycle(graph)
    assert found is None, " -> ".join(found or [])


def test_the_cycle_check_sees_a_cycle(tmp_path):
    a = tmp_path / "x.py"
    a.write_text("from .y import f\nfrom . import z\n")
    assert imported_modules(a, "pictoon.editor.x") >= {"pictoon.editor.y", "pictoon.editor.z"}
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set()}) is None
