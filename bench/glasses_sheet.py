"""The glasses figure of docs/generator.md (public domain: Congress portraits, Grace Hopper).

    .venv/bin/python bench/glasses_sheet.py docs/img/generator-glasses.jpg

Rows of photo | cartoon in the `pencil` stroke look on paper | in the `colour` theme, two to a
row: held-out portraits with glasses (`generator/training/glasses/labels.json`'s test set, never
used to choose a threshold) and matplotlib's Grace Hopper, each cell cropped to the head and the
whole scaled by 3/4.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from sheets import grid, write  # noqa: E402  (bench/, beside this script)

PORTRAITS = ("H001034", "I000023", "K000220", "L000491", "M000388", "S000018", "W000215",
             "K000008", "M000725", "N000185")
"""Held-out test portraits with glasses, in reading order (the last three thin frames, found
by their rims' loop: every held-out portrait it adds); then Hopper."""
ROWS = slice(15, 250)
"""The rows of a 225 x 275 portrait each cell keeps: the head."""


def _hopper() -> np.ndarray:
    """Grace Hopper's photo cut round her head as a portrait frames one (the face half
    the width, the eyes 45 % down) and scaled to 225 x 275."""
    import cv2

    import everyday

    s = everyday.sample("hopper")
    lm = s.landmarks
    cx, w = lm[:, 0].mean(), 2.0 * np.ptp(lm[:, 0])
    top = lm[36:48, 1].mean() - 0.45 * w * 275 / 225
    x0, y0 = max(0, round(cx - w / 2)), max(0, round(top))
    crop = s.rgb[y0:y0 + round(w * 275 / 225), x0:x0 + round(w)]
    return cv2.resize(np.ascontiguousarray(crop), (225, 275), interpolation=cv2.INTER_AREA)


def main() -> int:
    from gen_b_fixtures import photo
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.render import render_image

    if len(sys.argv) != 2:
        print("usage: glasses_sheet.py OUT.jpg", file=sys.stderr)
        return 2
    cartoonize = Cartoonizer(resolve_style(None))
    cells = []
    for rgb in [photo(pid) for pid in PORTRAITS] + [_hopper()]:
        cartoon = cartoonize(rgb).cartoon
        size = rgb.shape[1::-1]
        drawn = [render_image(cartoon, size, theme="paper", strokes="pencil")[..., :3],
                 render_image(cartoon, size, theme="colour")[..., :3]]
        cells.append(np.hstack([rgb, *drawn])[ROWS])
    write(sys.argv[1], grid(cells, 2), scale=0.75)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
