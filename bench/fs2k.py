"""FS2K's photo/drawing pairs (research use only): the fixed train/test split, and a pairs
folder of links for `pictoon train-style` (what `make style-fs2k` trains on).

    .venv/bin/python bench/fs2k.py --split              # print the split's sizes and test names
    .venv/bin/python bench/fs2k.py --link build/fs2k/train

The split is deterministic and needs nothing but `pairs.csv`: the 327 pairs flagged as
turned less than 30 degrees, sorted by name, give 57 test pairs evenly spread over that list
(positions round(i * 327 / 57)); the other 300 of the 357 pairs are the training split, and
training uses its frontal-flagged ones (270) whose face the landmark detector finds. Test
pairs are never trained on. Nothing derived from FS2K may be committed or shipped
(`../shared/data/README.md`): the linked folder and the style live in git-ignored `build/`.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FS2K = ROOT.parent / "shared" / "data" / "fs2k_train"
N_TEST = 57


@dataclass(frozen=True)
class Fs2kPair:
    name: str
    photo: Path
    drawing: Path
    frontal: bool


def pairs(root: Path = FS2K) -> list[Fs2kPair]:
    """Every pair of `pairs.csv`, sorted by name."""
    with open(root / "pairs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return sorted((Fs2kPair(r["name"], root / r["photo"], root / r["drawing"],
                            r["frontal_within_30deg"] == "yes") for r in rows),
                  key=lambda p: p.name)


def split(all_pairs: list[Fs2kPair], n_test: int = N_TEST
          ) -> tuple[list[Fs2kPair], list[Fs2kPair]]:
    """(train, test): `n_test` frontal pairs evenly spread over the sorted frontal ones, and
    the rest."""
    frontal = [p for p in all_pairs if p.frontal]
    if len(frontal) < n_test:
        raise ValueError(f"only {len(frontal)} frontal pairs for {n_test} test pairs")
    picks = {round(i * len(frontal) / n_test) for i in range(n_test)}
    test = [frontal[i] for i in sorted(picks)]
    names = {p.name for p in test}
    return [p for p in all_pairs if p.name not in names], test


def link_training(out: Path, train: list[Fs2kPair]) -> tuple[int, list[str]]:
    """A train-style pairs folder of symbolic links (NAME.jpg, NAME.drawing.jpg) to the frontal
    training pairs whose face is found; returns (linked, skipped names). Rebuilt from empty."""
    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.generator.photo import load_photo
    from pictoon.protocol.errors import PictoonError

    detector = LandmarkDetector()
    tmp = out.with_name(out.name + ".part")
    if tmp.exists():
        for f in tmp.iterdir():
            f.unlink()
    tmp.mkdir(parents=True, exist_ok=True)
    linked, skipped = 0, []
    for p in train:
        if not p.frontal:
            continue
        try:
            detector.find(load_photo(p.photo)[0])
        except PictoonError:
            skipped.append(p.name)
            continue
        os.symlink(p.photo.resolve(), tmp / f"{p.name}.jpg")
        os.symlink(p.drawing.resolve(), tmp / f"{p.name}.drawing.jpg")
        linked += 1
    if out.exists():
        for f in out.iterdir():
            f.unlink()
        out.rmdir()
    tmp.rename(out)
    return linked, skipped


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--split", action="store_true", help="print the split")
    ap.add_argument("--link", type=Path, metavar="DIR",
                    help="write a train-style pairs folder of links to the training split")
    args = ap.parse_args()
    if not (FS2K / "pairs.csv").is_file():
        print(f"bench/fs2k.py: no FS2K pairs at {FS2K}", file=sys.stderr)
        return 2
    train, test = split(pairs())
    if args.split or not args.link:
        print(f"train {len(train)} ({sum(p.frontal for p in train)} frontal), test {len(test)}")
        print("test:", " ".join(p.name for p in test))
    if args.link:
        n, skipped = link_training(args.link, train)
        print(f"bench/fs2k.py: {args.link}: {n} training pairs linked"
              + (f"; no face found in {', '.join(skipped)}" if skipped else ""), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
