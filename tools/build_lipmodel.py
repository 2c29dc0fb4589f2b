"""Rebuild the shipped default lip model from real paired speech: `make lipmodel`.

Trains on GRID speaker s1 (`../shared/data/grid_s1`, 998 sentences, CC BY 4.0) with the
`pictoon.daemon.learn` recipe and writes `daemon/data/default.lipmodel.npz`. The four GRID
clips of other speakers in `../shared/data/grid` are the speaker-independent test set and are
never read here. Fixed seeds: the same data and library versions give the same file.
A developer tool: not installed with the package.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pictoon.daemon.learn import PairsRecipe, train_pairs
from pictoon.daemon.model import DEFAULT_FILE
from pictoon.daemon.pairs import read_pairs_folder
from pictoon.progress import tqdm_progress
from pictoon.protocol.errors import PictoonError

REPO = Path(__file__).resolve().parent.parent
PAIRS = REPO.parent / "shared" / "data" / "grid_s1"
OUT = REPO / "daemon" / "data" / DEFAULT_FILE


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="tools/build_lipmodel.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--pairs", type=Path, default=PAIRS, help=f"pairs folder (default {PAIRS})")
    p.add_argument("-o", "--out", type=Path, default=OUT, help=f"model file (default {OUT})")
    args = p.parse_args(argv)
    try:
        recordings = read_pairs_folder(args.pairs, progress=tqdm_progress)
        model = train_pairs(recordings, PairsRecipe(), name="pictoon-default",
                            progress=tqdm_progress, log=lambda s: print(s, file=sys.stderr))
    except PictoonError as exc:
        print(f"build_lipmodel: error: {exc}", file=sys.stderr)
        return 2
    model.save(args.out)
    print(f"{args.out}: {model.model_id}, {model.n_classes} basic lip shapes, "
          f"{args.out.stat().st_size // 1024} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
