"""The head-wear figure of docs/generator.md (public domain: held-out Congress portraits).

    .venv/bin/python bench/headwear_sheet.py docs/img/generator-headwear.png

Two held-out portraits with a hat painted over the crown (`tests/test_gen_headwear.py`'s
`painted_hat`, the tests' own case): photo | cartoon in the `colour` theme | the same with the
`headwear` part switched off (`pictoon edit --off headwear`).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


def main() -> int:
    import cv2
    from pictoon.editor import ops
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.atomic import atomic_path
    from pictoon.render import render_image
    from test_gen_headwear import RED, WHITE, painted_hat

    cartoonize = Cartoonizer(resolve_style(None))
    rows = []
    for pid, colour in (("B001239", RED), ("C001035", WHITE)):
        rgb, _, _ = painted_hat(pid, colour)
        cartoon = cartoonize(rgb).cartoon
        size = rgb.shape[1::-1]
        drawn = [cv2.resize(render_image(c, None, "ink", "colour")[..., :3], size)
                 for c in (cartoon, ops.set_part_on(cartoon, "headwear", False))]
        rows.append(np.hstack([rgb, *drawn]))
    with atomic_path(sys.argv[1], ".png") as tmp:
        cv2.imwrite(str(tmp), cv2.cvtColor(np.vstack(rows), cv2.COLOR_RGB2BGR))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
