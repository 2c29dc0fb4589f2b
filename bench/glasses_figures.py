"""Glasses found and false on the labelled portraits (`generator/training/glasses/labels.json`),
the everyday photos and FS2K's photos: each photo's bridge peak and rim share, the counts per
set, and the search's time per face.

    .venv/bin/python bench/glasses_figures.py [--set calibration|test|everyday|fs2k]
        [--labels FILE] [--frames FILE] [--quiet]

`fs2k` (development, research use: `../shared/data/fs2k_train/photo/`) has no labels in the
repository (nothing derived from FS2K is kept in git): without `--labels` it lists the photos
where glasses are found, to be looked at; `--labels FILE` (a JSON {photo stem: wears glasses}
kept outside git, e.g. under /tmp) counts them as the other sets are counted. The time is the
median of `glasses.find` over the set's faces (landmarks found before the clock starts).

For every pair found it prints how the frame is drawn (`glasses.frame_look`: thick, thin or
rimless, the dips' depth and width, the frame's colour and shade, a dark lens), and a table of
the drawn kind against the kind the eye sees (labels.json's `frames`; for FS2K `--frames FILE`,
a JSON {photo stem: thick|thin|rimless} kept outside git), and of the frame's colour drawn
against the one seen on the calibration portraits (labels.json's `shades`).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
LABELS = ROOT / "generator" / "training" / "glasses" / "labels.json"
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"
FS2K = ROOT.parent / "shared" / "data" / "fs2k_train" / "photo"
EVERYDAY_GLASSES = ("hopper", "grid-lbax4n")
"""The everyday photos whose people wear glasses (by eye; the variants of them too)."""


def _read(path: Path) -> np.ndarray:
    """The photo at `path` as RGB (h, w, 3) uint8."""
    return cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)


def photos(which: str, labels: dict[str, bool] | None = None
           ) -> list[tuple[str, np.ndarray, bool | None]]:
    """(name, RGB photo (h, w, 3), wears glasses or None where unlabelled) of the set `which`;
    `labels` ({name: wears}) label the `fs2k` set."""
    if which == "everyday":
        sys.path.insert(0, str(ROOT / "tests"))
        import everyday

        out: list[tuple[str, np.ndarray, bool | None]] = []
        for name in everyday.names():
            s = everyday.sample(name)
            base = next((v["of"] for v in everyday.manifest()["variants"] if v["name"] == name),
                        name)
            out.append((name, s.rgb, base in EVERYDAY_GLASSES))
        return out
    if which == "fs2k":
        return [(p.stem, _read(p), None if labels is None else bool(labels.get(p.stem)))
                for p in sorted(FS2K.glob("*.jpg"))]
    named = json.loads(LABELS.read_text())[which]
    return [(n, _read(PORTRAITS / f"{n}.jpg"), g) for n, g in named.items()]


def main() -> None:
    """Print each photo's figures, the set's found/false counts and the time per face."""
    from pictoon.generator.errors import FaceError
    from pictoon.generator.glasses import find, frame_look
    from pictoon.generator.glasses_look import KINDS
    from pictoon.generator.landmarks import default_detector

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", default="calibration",
                    choices=("calibration", "test", "everyday", "fs2k"))
    ap.add_argument("--labels", type=Path, help="fs2k only: a JSON {photo stem: wears glasses}")
    ap.add_argument("--frames", type=Path,
                    help="fs2k only: a JSON {photo stem: thick|thin|rimless}")
    ap.add_argument("--quiet", action="store_true", help="only the counts")
    args = ap.parse_args()
    labels = json.loads(args.labels.read_text()) if args.labels else None
    seen = json.loads(args.frames.read_text()) if args.frames else \
        json.loads(LABELS.read_text())["frames"]
    shades = json.loads(LABELS.read_text())["shades"]
    table: dict[tuple[str, str], int] = {}
    tones: dict[tuple[str, str], int] = {}
    det = default_detector()
    found = false = n_glasses = n_bare = 0
    hits, times = [], []
    for name, rgb, wears in photos(args.set, labels):
        try:
            points = det.find(rgb).points
        except FaceError:
            print(f"{name:<14} no face found")
            continue
        t0 = time.perf_counter()
        f = find(rgb, points)
        times.append(time.perf_counter() - t0)
        hits += [name] if f.glasses else []
        if wears is not None:
            n_glasses += wears
            n_bare += not wears
            found += wears and f.glasses
            false += (not wears) and f.glasses
        look = frame_look(rgb, points) if f.glasses else None
        if look is not None and name in seen:
            table[seen[name], look.kind] = table.get((seen[name], look.kind), 0) + 1
        if look is not None and name in shades:
            tones[shades[name], look.shade] = tones.get((shades[name], look.shade), 0) + 1
        if not args.quiet:
            label = "?" if wears is None else int(wears)
            drawn = "" if look is None else (
                f" | {look.kind} (seen {seen.get(name, '?')}) depth {look.depth:.2f} width "
                f"{look.width:.3f} {look.colour} {look.shade}" + (f" lens {look.lens}"
                                                                  if look.lens else ""))
            print(f"{name:<14} {label} {int(f.glasses)} bridge {f.bridge:.3f} ring {f.ring:.2f}"
                  f" loop {f.loop:.2f}{drawn}")
    if args.set == "fs2k" and labels is None:
        print(f"fs2k: glasses found on {len(hits)}/{len(times)}: {' '.join(hits)}")
    else:
        print(f"{args.set}: glasses found {found}/{n_glasses}, false glasses {false}/{n_bare}")
    if table:
        print("seen \\ drawn " + " ".join(f"{k:>8}" for k in KINDS))
        for k in KINDS:
            print(f"{k:<12} " + " ".join(f"{table.get((k, d), 0):>8}" for d in KINDS))
    if tones:
        names = ("dark", "light metal", "coloured")
        print("colour seen \\ drawn " + " ".join(f"{k:>11}" for k in names))
        for k in names:
            print(f"{k:<19} " + " ".join(f"{tones.get((k, d), 0):>11}" for d in names))
    print(f"glasses.find: median {1000 * float(np.median(times)):.1f} ms a face "
          f"({len(times)} faces)")


if __name__ == "__main__":
    main()
