"""Glasses found and false on the labelled portraits (`generator/training/glasses/labels.json`)
and the everyday photos: each photo's bridge peak and rim share, and the counts per set.

    .venv/bin/python bench/glasses_figures.py [--set calibration|test|everyday] [--csv FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
LABELS = ROOT / "generator" / "training" / "glasses" / "labels.json"
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"
EVERYDAY_GLASSES = ("hopper", "grid-lbax4n")
"""The everyday photos whose people wear glasses (by eye; the variants of them too)."""


def photos(which: str) -> list[tuple[str, np.ndarray, bool]]:
    """(name, RGB photo (h, w, 3), wears glasses) of the set `which`."""
    if which == "everyday":
        sys.path.insert(0, str(ROOT / "tests"))
        import everyday

        out = []
        for name in everyday.names():
            s = everyday.sample(name)
            base = next((v["of"] for v in everyday.manifest()["variants"] if v["name"] == name),
                        name)
            out.append((name, s.rgb, base in EVERYDAY_GLASSES))
        return out
    labels = json.loads(LABELS.read_text())[which]
    return [(n, cv2.cvtColor(cv2.imread(str(PORTRAITS / f"{n}.jpg")), cv2.COLOR_BGR2RGB), g)
            for n, g in labels.items()]


def main() -> None:
    """Print each photo's figures and the set's found/false counts."""
    from pictoon.generator.glasses import find
    from pictoon.generator.landmarks import default_detector

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", default="calibration", choices=("calibration", "test", "everyday"))
    ap.add_argument("--quiet", action="store_true", help="only the counts")
    args = ap.parse_args()
    det = default_detector()
    found = false = n_glasses = n_bare = 0
    for name, rgb, wears in photos(args.set):
        f = find(rgb, det.find(rgb).points)
        n_glasses += wears
        n_bare += not wears
        found += wears and f.glasses
        false += (not wears) and f.glasses
        if not args.quiet:
            print(f"{name:<14} {int(wears)} {int(f.glasses)} bridge {f.bridge:.3f} "
                  f"ring {f.ring:.2f}")
    print(f"{args.set}: glasses found {found}/{n_glasses}, false glasses {false}/{n_bare}")


if __name__ == "__main__":
    main()
