"""The renderer's figures of docs/render.md and the README, on the bundled sample cartoon.

    .venv/bin/python bench/render_sheet.py docs/img/render-styles.png docs/img/render-mouth.png

The first: the four stroke looks (`ink`, `pen`, `pencil`, `brush`) across, the `paper`,
`colour` and `night` themes down, each cell labelled `look / theme` in its theme's muted ink.
The second: the mouth in the `colour` theme opening in four steps (the neutral lip frame, its
lower lip lowered by 0, 0.1, 0.2 and 0.3 mouth widths: `Pose.pose` as lip sync drives it),
cropped to the mouth. Both are written atomically (`bench/sheets.py`).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
from sheets import grid, write  # noqa: E402  (bench/, beside this script)

LOOKS = ("ink", "pen", "pencil", "brush")
THEMES = ("paper", "colour", "night")
CELL = 240  # pixels, a styles cell's width
OPENINGS = (0.0, 0.1, 0.2, 0.3)
"""How far the mouth figure lowers the neutral lip frame's lower lip, in mouth widths."""


def styles(cartoon) -> np.ndarray:
    """The styles figure of `cartoon`, framed to what it draws: (3 * h, 4 * CELL, 3) uint8, h the
    cell's height."""
    from PIL import Image, ImageDraw

    from pictoon.editor.picture import face_box, font, framed
    from pictoon.protocol import look
    from pictoon.render import render_image

    cartoon = framed(cartoon, face_box(cartoon, 0.1))
    cells = []
    for theme in THEMES:
        for stroke in LOOKS:
            img = Image.fromarray(np.ascontiguousarray(render_image(cartoon, CELL, stroke, theme)[..., :3]))
            ink = tuple(int(round(255 * (0.5 * a + 0.5 * b))) for a, b in
                        zip(look.rgb(look.theme(theme).ink), look.rgb(look.theme(theme).paper)))
            ImageDraw.Draw(img).text((6, img.height - 16), f"{stroke} / {theme}", fill=ink, font=font(11))
            cells.append(np.asarray(img))
    return grid(cells, len(LOOKS))


def mouths(cartoon) -> np.ndarray:
    """The mouth figure of `cartoon`: the mouth opening `OPENINGS`, side by side, (h, w, 3)."""
    from pictoon.protocol.mouth import LOWER_LIP, NEUTRAL_LIP
    from pictoon.render.gl import Renderer
    from pictoon.render.pose import Pose

    assert cartoon.mouth is not None and cartoon.mouth.lip is not None
    k = 560 / max(cartoon.width, cartoon.height)  # drawn large, the mouth cropped
    big = cartoon.mapped(lambda q: q * k)
    big.width, big.height = round(cartoon.width * k), round(cartoon.height * k)
    lip = big.mouth.lip
    lo, hi = lip.min(axis=0), lip.max(axis=0)
    width = hi[0] - lo[0]
    x0, x1 = int(lo[0] - 0.25 * width), int(hi[0] + 0.25 * width)
    y0, y1 = int(lo[1] - 0.3 * width), int(hi[1] + 0.45 * width)
    pose = Pose(big)
    cells = []
    with Renderer((big.width, big.height), "ink", "colour") as r:
        for opening in OPENINGS:
            frame = NEUTRAL_LIP.copy()
            frame[list(LOWER_LIP), 1] += opening
            cells.append(r.render(pose.pose(0.0, frame))[y0:y1, x0:x1, :3])
    return np.hstack(cells)


def main() -> int:
    """Write the two figures to the paths in `sys.argv[1:3]`; exit 2 without exactly two."""
    from pictoon.protocol.sample import sample_cartoon

    if len(sys.argv) != 3:
        print("usage: render_sheet.py STYLES.png MOUTH.png", file=sys.stderr)
        return 2
    cartoon = sample_cartoon()
    write(sys.argv[1], styles(cartoon))
    write(sys.argv[2], mouths(cartoon))
    print(f"wrote {sys.argv[1]}, {sys.argv[2]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
