"""The brush style's picture: one ink-brush stroke, drawn straight, that every stroke bends.

After Hsu, Lee and Wiseman's skeletal strokes (1993): a reference picture of a stroke is mapped
along each path through the ribbon's (u along, v across) coordinates, so every line carries
the same bristle streaks, ragged edges and dry tail, stretched to its length. The picture is
made procedurally (seeded), so it needs no file and looks the same on every run.
"""

from __future__ import annotations

import numpy as np


def brush_picture(length: int = 512, across: int = 24, seed: int = 7) -> np.ndarray:
    """The brush texture: (across, length) float32 ink coverage in [0, 1], row 0 one edge (v = -1);
    its grain is random from `seed`, the same every run."""
    rng = np.random.default_rng(seed)
    u = np.linspace(0.0, 1.0, length)[None, :]
    v = np.linspace(-1.0, 1.0, across)[:, None]

    def smooth(n: int, size: int, width: float) -> np.ndarray:
        x = rng.standard_normal(n)
        k = np.exp(-0.5 * (np.arange(-3 * width, 3 * width + 1) / width) ** 2)
        y = np.convolve(np.pad(x, len(k), mode="wrap"), k / k.sum(), "same")[len(k):-len(k)]
        y = (y - y.mean()) / (y.std() + 1e-9)
        return np.interp(np.linspace(0, n - 1, size), np.arange(n), y)

    # bristles: streaks across the width, each carrying a little more or less ink
    bristle = 0.86 + 0.14 * np.tanh(smooth(across, across, 0.8))[:, None]
    # each bristle runs dry somewhere near the end of the stroke
    dry_at = 0.9 + 0.09 * np.tanh(smooth(across, across, 0.6))[:, None]
    dry = np.clip((dry_at - u) / 0.06, 0.0, 1.0)
    # the edge wavers a little along the stroke; the ink pools slightly at the start
    edge = 0.94 - 0.04 * np.abs(smooth(32, length, 2.0))[None, :]
    inside = np.clip((edge - np.abs(v)) / 0.15, 0.0, 1.0)
    pool = 1.0 + 0.15 * np.exp(-u / 0.04)
    ink = bristle * dry * inside * pool
    return np.clip(ink, 0.0, 1.0).astype(np.float32)
