"""The hair-strands figure of docs/generator.md (public domain: held-out Congress portraits).

    .venv/bin/python bench/strands_sheet.py docs/img/generator-strands.jpg

One column a portrait: the photo, its cartoon with the `hair_strands` part switched off
(`pictoon edit --off hair_strands`), and the cartoon as `cartoonize` draws it (`ink` on
`paper`); each cell scaled to the photo's height, the whole by 3/4.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from sheets import grid, write  # noqa: E402  (bench/, beside this script)

PORTRAITS = ("C001035", "B000711", "D000388", "C001067", "B000461")
"""Held-out test portraits (`generator/training/default/portraits.json`'s `test`): short grey
hair, light-brown, white, dark and grey heads."""


def cell(img: np.ndarray, height: int) -> np.ndarray:
    """`img` (h, w, 3) uint8 scaled to `height` rows, its aspect kept."""
    import cv2

    return cv2.resize(img, (round(img.shape[1] * height / img.shape[0]), height),
                      interpolation=cv2.INTER_AREA)


def main() -> int:
    """Write the figure to the path in `sys.argv[1]`; exit 2 without exactly one."""
    from gen_b_fixtures import photo
    from pictoon.editor import ops
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.render import render_image

    if len(sys.argv) != 2:
        print("usage: strands_sheet.py OUT.jpg", file=sys.stderr)
        return 2
    cartoonize = Cartoonizer(resolve_style(None))
    rows: list[list[np.ndarray]] = [[], [], []]
    for pid in PORTRAITS:
        rgb = photo(pid)
        cartoon = cartoonize(rgb).cartoon
        off = ops.set_part_on(cartoon, "hair_strands", False) if "hair_strands" in cartoon.parts \
            else cartoon
        for row, img in zip(rows, (rgb, *(render_image(c, None, "ink", "paper")[..., :3]
                                          for c in (off, cartoon)))):
            row.append(cell(np.ascontiguousarray(img), rgb.shape[0]))
    write(sys.argv[1], grid([c for row in rows for c in row], len(PORTRAITS)), scale=0.75)
    print(f"wrote {sys.argv[1]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
