"""Everyday light made on a good photo: under- and over-exposure, colour casts, gamma, noise.

The colours' benchmark (`bench/bench_colours.py`) and tests (`tests/test_gen_colours.py`) build
these at run time from the portraits, so nothing derived is stored. Each operation works on
linear light (sRGB decoded, changed, encoded again and clipped) the way a camera's exposure and
white balance do; a variant's strength is drawn by a seeded generator, so the calibration set
(one seed) and the test set (another) are built the same way but are not the same photos.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CASTS = {
    "tungsten": (1.0, 0.72, 0.42),     # ~2900 K light under a daylight white balance
    "shade": (0.80, 0.92, 1.0),        # blue skylight in the shade
    "fluorescent": (0.86, 1.0, 0.80),  # a green cast
}
"""Linear RGB gains of each colour cast at full strength."""


@dataclass(frozen=True)
class Light:
    """One everyday light: linear `gain` (exposure), per-channel `cast` gains, the encoded
    values raised to `gamma`, then Gaussian sensor `noise` (levels, seeded by `seed`)."""

    name: str
    gain: float = 1.0
    cast: tuple[float, float, float] = (1.0, 1.0, 1.0)
    gamma: float = 1.0
    noise: float = 0.0
    seed: int = 0

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """The uint8 RGB photo `rgb` (h, w, 3) as seen under this light."""
        lin = (rgb / 255.0) ** 2.2 * self.gain * np.asarray(self.cast)
        enc = np.clip(lin, 0, 1) ** (1 / 2.2)
        out = 255.0 * enc ** self.gamma
        if self.noise:
            out = out + np.random.default_rng(self.seed).normal(0.0, self.noise, out.shape)
        return np.clip(np.round(out), 0, 255).astype(np.uint8)


def _mix(cast: tuple[float, float, float], k: float) -> tuple[float, float, float]:
    """`cast` at strength `k` (0: none, 1: full), normalised so its brightest channel is 1."""
    g = np.asarray(cast) ** k
    return tuple(float(x) for x in g / g.max())  # type: ignore[return-value]


def variants(seed: int) -> list[Light]:
    """The everyday lights of one set: dark, very dark and noisy, bright, very bright, each cast,
    two gammas and a dim tungsten room, strengths drawn by `seed`."""
    r = np.random.default_rng(seed)
    u = lambda lo, hi: float(r.uniform(lo, hi))  # noqa: E731
    out = [Light("dark", gain=u(0.3, 0.5)),
           Light("very-dark", gain=u(0.15, 0.25), noise=u(2.0, 5.0), seed=seed),
           Light("bright", gain=u(1.4, 1.8)),
           Light("very-bright", gain=u(2.0, 2.5))]
    out += [Light(name, cast=_mix(c, u(0.6, 1.0))) for name, c in CASTS.items()]
    out += [Light("gamma-low", gamma=u(0.7, 0.85)), Light("gamma-high", gamma=u(1.2, 1.4)),
            Light("dim-tungsten", gain=u(0.3, 0.5), cast=_mix(CASTS["tungsten"], u(0.6, 1.0)),
                  noise=u(1.0, 3.0), seed=seed + 1)]
    return out
