"""The mouth figure of docs/generator.md (public domain: Congress portraits).

    .venv/bin/python bench/teeth_sheet.py docs/img/generator-teeth.jpg

One row a portrait, mouths only (levelled on the corners, 1.8 mouth widths across, drawn at 3x):
the photo | the still cartoon in `pencil` strokes on the `paper` theme | in the `colour` theme |
talking (a lip frame opening the mouth by 0.15 mouth widths) | in silence (the neutral lip
frame: the rest mouth lip sync speaks from). Smiles with teeth, a narrow opening, the faint
teeth it misses, and closed mouths; held-out test portraits first, then calibration ones.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from sheets import write  # noqa: E402  (bench/, beside this script)

PORTRAITS = ("A000361", "C001067", "H000324", "D000619", "B001289", "G000445", "B001239",
             "C001073", "B000911", "C000380", "B001264")
"""In order; the first eight are held out (`tests/test_gen_teeth.py`), the rest calibration."""
K = 3  # drawn at three times the photo's size
W, H = 240, 130  # a cell


def _crop(img: np.ndarray, lip: np.ndarray) -> np.ndarray:
    """The mouth of `img` (h, w, 3), `lip` (20, 2) in its pixels, levelled in a W x H cell."""
    import cv2

    from pictoon.protocol.mouth import MouthFrame

    frame = MouthFrame.of(lip)
    centre = lip.mean(axis=0)
    move = cv2.getRotationMatrix2D((float(centre[0]), float(centre[1])), np.degrees(frame.angle),
                                   W / (1.8 * frame.width))
    move[:, 2] += [W / 2 - centre[0], H / 2 - centre[1]]
    return cv2.warpAffine(img, move, (W, H), flags=cv2.INTER_AREA, borderMode=cv2.BORDER_REPLICATE)


def main() -> int:
    import cv2

    from gen_b_fixtures import photo
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.mouth import LOWER_LIP, NEUTRAL_LIP
    from pictoon.render.gl import Renderer
    from pictoon.render.pose import Pose

    if len(sys.argv) != 2:
        print("usage: teeth_sheet.py OUT.jpg", file=sys.stderr)
        return 2
    talking = NEUTRAL_LIP.copy()
    talking[list(LOWER_LIP), 1] += 0.15
    cartoonize = Cartoonizer(resolve_style(None))
    rows = []
    for pid in PORTRAITS:
        rgb = photo(pid)
        big = cv2.resize(rgb, None, fx=K, fy=K, interpolation=cv2.INTER_CUBIC)
        cartoon = cartoonize(rgb).cartoon.mapped(lambda q: (q + 0.5) * K - 0.5)
        cartoon.width, cartoon.height = big.shape[1], big.shape[0]
        assert cartoon.mouth is not None and cartoon.mouth.lip is not None
        lip, pose, size = cartoon.mouth.lip, Pose(cartoon), (cartoon.width, cartoon.height)
        cells = [_crop(big, lip)]
        with Renderer(size, "pencil", "paper") as r:
            cells.append(_crop(r.render(cartoon)[..., :3], lip))
        with Renderer(size, "ink", "colour") as r:
            cells += [_crop(r.render(c)[..., :3], lip) for c in
                      (cartoon, pose.pose(0.0, talking), pose.pose(0.0, NEUTRAL_LIP.copy()))]
        row = np.hstack(cells)
        cv2.putText(row, pid, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 2,
                    cv2.LINE_AA)
        cv2.putText(row, pid, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (30, 30, 30), 1,
                    cv2.LINE_AA)
        rows.append(row)
    write(sys.argv[1], np.vstack(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
