"""The facial-hair figure of docs/generator.md (public domain: Congress portraits).

    .venv/bin/python bench/facial_hair_sheet.py docs/img/generator-facial-hair.jpg

Two columns of photo | cartoon in the `paper` theme | in the `colour` theme: the three held-out
portraits with facial hair (H000324, C001049, C001061) and five calibration portraits (white,
grey and dark beards, moustaches), each row cropped to the head (rows 0-250 of 275: the crown
reaches the photo's top) and the whole scaled by 3/4.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from sheets import grid, write  # noqa: E402  (bench/, beside this script)

PORTRAITS = ("H000324", "C001049", "C001061", "F000043", "L000553", "A000014", "E000179", "O000007")
"""In reading order; the first three are held out (`tests/test_gen_facial_hair.py`)."""
ROWS = slice(0, 250)
"""The rows of a 225 x 275 portrait each cell keeps: the head and the beard."""


def main() -> int:
    from gen_b_fixtures import photo
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.render import render_image

    if len(sys.argv) != 2:
        print("usage: facial_hair_sheet.py OUT.jpg", file=sys.stderr)
        return 2
    cartoonize = Cartoonizer(resolve_style(None))
    cells = []
    for pid in PORTRAITS:
        rgb = photo(pid)
        cartoon = cartoonize(rgb).cartoon
        size = rgb.shape[1::-1]
        drawn = [render_image(cartoon, size, theme=theme)[..., :3] for theme in ("paper", "colour")]
        cells.append(np.hstack([rgb, *drawn])[ROWS])
    write(sys.argv[1], grid(cells, 2), scale=0.75)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
