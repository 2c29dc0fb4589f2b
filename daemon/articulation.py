"""Phoneme timings → lip tracks: articulatory targets, coarticulation, real lip shapes.

Only the training corpus uses this (the model itself never sees phonemes). Each espeak
phoneme gets a target mouth opening and width; diphthongs glide between two targets. Targets
blend by dominance functions (Cohen & Massaro): each segment dominates its own span and its
influence decays exponentially, with time constant `tau`, into its neighbours, strongly for
lip closures (p, b, m), weakly for tongue consonants whose jaw follows the vowels around them.
The blended (opening, width) path is turned into full 20-point lips by averaging the real
tracked mouths nearest to it (`ShapeBank`), so every training lip is a real mouth shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .lipspace import lip_measures

# (opening in neutral mouth widths, width relative to neutral, dominance of opening, of width,
#  reach: how far the influence spreads, times `tau`)
REST = (0.0, 1.0, 2.0, 1.0, 1.0)
VOWELS = {
    "a": (0.30, 1.03), "A": (0.30, 1.00), "&": (0.27, 1.06), "V": (0.24, 1.00),
    "e": (0.17, 1.07), "E": (0.21, 1.06), "i": (0.09, 1.10), "I": (0.11, 1.08),
    "@": (0.14, 1.00), "3": (0.15, 1.00), "o": (0.17, 0.88), "O": (0.23, 0.90),
    "0": (0.24, 0.92), "u": (0.07, 0.82), "U": (0.10, 0.86), "y": (0.07, 0.85),
    "Y": (0.12, 0.87), "W": (0.16, 0.88), "2": (0.14, 0.87), "9": (0.19, 0.89),
    "6": (0.22, 1.00), "8": (0.13, 0.90), "7": (0.15, 1.00),
}
ROUNDED = set("oOu0UyYW298")
CONSONANTS = {  # class: (opening, width, dominance of opening, of width, reach)
    "bilabial": (0.00, 0.98, 9.0, 1.0, 0.5),  # the lips must meet, quickly and briefly
    "labiodental": (0.03, 0.98, 5.0, 1.0, 0.5),
    "labial_glide": (0.05, 0.82, 2.0, 5.0, 1.0),
    "postalveolar": (0.07, 0.90, 1.5, 3.0, 1.0),
    "sibilant": (0.05, 1.05, 1.5, 1.5, 1.0),
    "other": (0.09, 1.00, 0.3, 0.3, 1.0),
}


def classify(mnemonic: str) -> list[tuple[float, ...]]:
    """An espeak phoneme mnemonic → one target per articulatory step (two for a diphthong)."""
    if not mnemonic or mnemonic.startswith("_"):
        return [REST]
    letters = [c for c in mnemonic if c.isalnum() or c in "&@"]
    if letters and all(c in VOWELS for c in letters):
        out: list[tuple[float, ...]] = []
        for c in letters[:3]:
            o, w = VOWELS[c]
            out.append((o, w, 1.0, 3.0 if c in ROUNDED else 1.0, 1.0))
        return out
    m = mnemonic
    if m[0] in "pbmP" or m.startswith("B"):
        kind = "bilabial"
    elif m[0] in "fv" or m.startswith("F"):
        kind = "labiodental"
    elif m[0] in "wW" or m.startswith("hw"):
        kind = "labial_glide"
    elif "S" in m or "Z" in m:
        kind = "postalveolar"
    elif m[0] in "sz" or m.startswith("ts") or m.startswith("dz"):
        kind = "sibilant"
    else:
        kind = "other"
    return [CONSONANTS[kind]]


@dataclass
class Articulator:
    """Coarticulation parameters; `effort` scales the opening (hypo- or hyper-articulation)
    and `spread` scales width changes, both drawn per utterance to widen the lip space."""

    tau: float = 0.05  # seconds
    effort: float = 1.0
    spread: float = 1.0

    def track(self, phonemes: list[tuple[str, float]], end: float,
              times: np.ndarray) -> np.ndarray:
        """`phonemes` (mnemonic, start second) ending at `end` seconds → (opening, width) at each of
        `times` (n,): (n, 2)."""
        segs = []
        starts = [t for _, t in phonemes] + [end]
        for (name, t0), t1 in zip(phonemes, starts[1:]):
            if t1 <= t0:
                continue
            steps = classify(name)
            edges = np.linspace(t0, t1, len(steps) + 1)
            segs += [(a, b, *s) for a, b, s in zip(edges[:-1], edges[1:], steps)]
        if not segs:
            segs = [(0.0, end, *REST)]
        seg = np.array(segs)  # start, end, opening, width, dom_open, dom_width, reach
        t = np.asarray(times)[:, None]
        mid, half = (seg[:, 0] + seg[:, 1]) / 2, (seg[:, 1] - seg[:, 0]) / 2
        outside = np.maximum(np.abs(t - mid) - half, 0.0)
        d = np.exp(-outside / (self.tau * seg[:, 6]))
        opening = (d * seg[:, 4]) @ seg[:, 2] / ((d * seg[:, 4]).sum(axis=1))
        width = (d * seg[:, 5]) @ seg[:, 3] / ((d * seg[:, 5]).sum(axis=1))
        return np.stack((opening * self.effort, 1.0 + (width - 1.0) * self.spread), axis=1)


class ShapeBank:
    """Real canonical lips indexed by (opening, width): a query returns the mean of the `k`
    nearest real mouths, so synthetic tracks stay inside the space of real lip shapes."""

    def __init__(self, lips: np.ndarray, k: int = 8):
        self.lips = np.asarray(lips, dtype=np.float64)
        keys = self.keys(self.lips)
        self.scale = keys.std(axis=0)
        self.tree = cKDTree(keys / self.scale)
        self.k = k

    @staticmethod
    def keys(lips: np.ndarray) -> np.ndarray:
        """The (opening, width) key (n, 2) of each canonical lip in `lips` (n, 20, 2)."""
        m = lip_measures(lips)
        return np.stack((m["open"], m["width"]), axis=1)

    def shapes(self, targets: np.ndarray) -> np.ndarray:
        """For each (opening, width) target in `targets` (n, 2), the mean lip (20, 2) of the `k`
        nearest real mouths: (n, 20, 2)."""
        _, idx = self.tree.query(np.asarray(targets) / self.scale, k=self.k)
        return self.lips[idx].mean(axis=1)
