"""What every contact-sheet script of bench/ does alike: lay cells out, write the picture.

The scripts draw different things (beards, glasses, teeth, hats, everyday photos); how their
cells become one picture on disk is the same, and lives here once.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def grid(cells: list[np.ndarray], columns: int) -> np.ndarray:
    """`cells` (each (h, w_i, 3) uint8, one height) laid out `columns` to a row, each padded
    white to the widest and the last row filled with white cells: (rows * h, columns * w, 3)."""
    w = max(c.shape[1] for c in cells)
    cells = [np.pad(c, ((0, 0), (0, w - c.shape[1]), (0, 0)), constant_values=255) for c in cells]
    while len(cells) % columns:
        cells.append(np.full_like(cells[0], 255))
    return np.vstack([np.hstack(cells[i:i + columns]) for i in range(0, len(cells), columns)])


def write(path: str | Path, rgb: np.ndarray, quality: int = 85, scale: float = 1.0) -> None:
    """`rgb` (h, w, 3) uint8 scaled by `scale` and saved to `path` (JPEG of `quality` or PNG, by
    its suffix), atomically: a failed run leaves the old picture whole."""
    import cv2

    from pictoon.protocol.atomic import atomic_path

    if scale != 1.0:
        rgb = cv2.resize(rgb, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    path = Path(path)
    jpeg = path.suffix.lower() in (".jpg", ".jpeg")
    with atomic_path(path, path.suffix) as tmp:
        cv2.imwrite(str(tmp), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                    [cv2.IMWRITE_JPEG_QUALITY, quality] if jpeg else [])
