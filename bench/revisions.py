"""Another revision of pictoon, installed beside this tree, for same-run comparisons in the
benchmarks (`bench_daemon.py --against`, `bench_lipsync.py --against`): timings on this shared
machine move by tens of percent from hour to hour, so "unchanged" or "faster" is measured by
alternating runs of both trees in one run, not against figures from another day."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def export(rev: str | None, dest: Path) -> str:
    """The tree of `rev` (or, for None, this working tree's tracked and unignored files, edits
    included) installed under dest/site the way pip installs pictoon (pyproject's package-dir
    mapping), without dependencies: the venv's NumPy, SciPy, ZeroMQ serve both. Returns what
    was exported, as a short description."""
    src = dest / "src"
    src.mkdir(parents=True)
    if rev is None:
        names = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                               check=True, capture_output=True).stdout.decode().split("\0")
        for name in filter(None, names):
            if (ROOT / name).is_file():
                (src / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / name, src / name)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=ROOT, capture_output=True, text=True).stdout.strip()
        what = _describe("HEAD") + (" + uncommitted edits" if dirty else "")
    else:
        archive = subprocess.run(["git", "archive", rev], cwd=ROOT, check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
        what = _describe(rev)
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-index",
                    "--no-build-isolation", "--target", str(dest / "site"), str(src)],
                   check=True, capture_output=True)
    return what


def _describe(rev: str) -> str:
    return subprocess.run(["git", "log", "-1", "--format=%h %s", rev], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout.strip()[:72]
