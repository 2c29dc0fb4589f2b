"""A style's set-up tables kept on disk between commands (issue #12, item 6).

Every `pictoon cartoonize` used to rebuild, from the style file, the aligner's warp tables
(which triangle and barycentric weights for each aligned pixel) and the sampler's layout
(the normalised training photos stacked for the box filters, every 3 x 3 drawing patch a
row): a tenth of a second of CPU a command, the same every time for one style file. They
are kept instead in the cache folder (`predictor.cache_dir`, ~/.cache/pictoon) as plain
`.npy` files, memory-mapped on load, in a folder named by a SHA-256 of the style file and
`FORMAT`: a changed style gets its own, and a new layout (`FORMAT` bumped) too. A folder is
written aside and renamed into place (a reader never sees half of one); a cache that cannot
be written (a read-only home) only costs the rebuild.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Callable, TypeVar

import numpy as np

from .predictor import cache_dir, write_folder

T = TypeVar("T")

FORMAT = 1
"""Version of the kept tables' layout: bump it when `Aligner.tables` or `Sampler.layout`
change what they hold."""


def style_key(path: str | os.PathLike) -> str:
    """What names the set-up of the style file at `path`: a SHA-256 of its bytes and
    `FORMAT` (16 hex digits; 2 MB hash in a few milliseconds)."""
    digest = hashlib.sha256(f"pictoon.setup/{FORMAT}".encode())
    digest.update(Path(path).read_bytes())
    return digest.hexdigest()[:16]


def _folder(key: str, what: str) -> Path:
    return cache_dir() / f"style-{key}-{what}"


def load(key: str, what: str) -> dict[str, np.ndarray] | None:
    """The tables `what` ('aligner', 'sampler') kept for the style `key` (arrays memory-mapped,
    read-only), or None when there are none whole."""
    folder = _folder(key, what)
    try:
        names = json.loads((folder / "arrays.json").read_text())
        return {n: np.load(folder / f"{n}.npy", mmap_mode="r") for n in names}
    except (OSError, ValueError):
        return None


def save(key: str, what: str, arrays: dict[str, np.ndarray]) -> None:
    """Keep `arrays` (name -> array) as the tables `what` of the style `key`: written to a
    folder aside, then renamed into place (`predictor.write_folder`); where the cache cannot be
    written, nothing is."""
    try:
        write_folder(_folder(key, what), arrays, ("arrays.json", json.dumps(sorted(arrays))),
                     lambda _: load(key, what) is not None)
    except OSError:
        pass


def kept(key: str | None, what: str, build: Callable[[], T],
         tables: Callable[[T], dict[str, np.ndarray]],
         restore: Callable[[dict[str, np.ndarray]], T]) -> T:
    """The object `what` of the style `key` made by `restore` from its kept tables, or else
    made by `build` and its `tables(obj)` kept for next time; a style not read from a file
    (`key` None) is built, and kept tables that do not fit (`restore` raising ValueError or
    KeyError) are built again and replaced."""
    if key is None:
        return build()
    arrays = load(key, what)
    if arrays is not None:
        try:
            return restore(arrays)
        except (ValueError, KeyError):
            shutil.rmtree(_folder(key, what), ignore_errors=True)
    obj = build()
    save(key, what, tables(obj))
    return obj
