"""Refit the shipped shape model (`generator/data/shape_model.json`): `make shape-model`.

Fits the point-distribution model on dlib's 68 landmarks of the portraits given (by default
the 75 public-domain portraits in `../shared/data/portraits` that the shipped file lists in its
`about`) and lists them in the new file's `about`.
A developer tool: not installed with the package.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from pictoon.generator.landmarks import LandmarkDetector
from pictoon.generator.photo import load_photo
from pictoon.generator.shape_model import ShapeModel
from pictoon.protocol.atomic import write_atomic
from pictoon.protocol.errors import PictoonError

REPO = Path(__file__).resolve().parent.parent
PORTRAITS = REPO.parent / "shared" / "data" / "portraits"
OUT = REPO / "generator" / "data" / "shape_model.json"


def default_photos() -> list[Path]:
    """The portraits the shipped model was fitted on, as its `about` lists them."""
    ids = json.loads(OUT.read_text())["about"].split(": ", 1)[1].split(", ")
    return [PORTRAITS / f"{pid}.jpg" for pid in ids]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tools/fit_shape_model.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("photos", nargs="*", type=Path, help="portraits (default: see above)")
    ap.add_argument("-o", "--output", type=Path, default=OUT, help=f"model file (default {OUT})")
    args = ap.parse_args(argv)
    photos = args.photos or default_photos()
    try:
        det = LandmarkDetector(light=False)  # HOG boxes, as the committed model was fitted
        shapes = [det.find(load_photo(p)[0]).points for p in photos]
    except PictoonError as exc:
        print(f"fit_shape_model: error: {exc}", file=sys.stderr)
        return 2
    model = ShapeModel.fit(np.stack(shapes))
    doc = model.to_dict()
    doc["about"] = (f"Point-distribution model of {len(shapes)} frontal portraits "
                    "(dlib 68-point landmarks): " + ", ".join(sorted(p.stem for p in photos)))
    write_atomic(args.output, json.dumps(doc) + "\n")
    print(f"{args.output}: {len(model.sigma)} modes, max training distance {model.max_distance:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
