"""The glasses figure of docs/generator.md (Congress portraits, Grace Hopper: public domain;
a GRID video frame: CC BY 4.0, NOTICE.md).

    .venv/bin/python bench/glasses_sheet.py docs/img/generator-glasses.jpg

Every pair of glasses on the held-out portraits (`generator/training/glasses/labels.json`'s
test set, never used to choose a cut) and on Grace Hopper (matplotlib's photo, an everyday test
photo) and the other everyday photos with glasses (a GRID speaker's video frame, a variant of
each; cartoonized whole, then cut round the head), each as photo | cartoon in the `pencil`
stroke look on paper | in the `colour` theme, three pairs to a row, grouped by the frame as
drawn: thick, thin, rimless, then the pairs not found; each photo captioned with the frame the
eye sees (labels.json's `frames`) and the one drawn. The first row is three calibration
portraits (where the cuts were chosen), one of each kind side by side. Each cell is cropped to
the face and the whole scaled by 3/4.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from sheets import grid, write  # noqa: E402  (bench/, beside this script)

LABELS = ROOT / "generator" / "training" / "glasses" / "labels.json"
ROWS = slice(40, 215)
"""The rows of a 225 x 275 portrait each cell keeps: the face, brows to chin."""
ORDER = ("thick", "thin", "rimless", "not found")
EVERYDAY = ("hopper", "hopper-rolled", "grid-lbax4n", "lbax4n-small")
"""The everyday test photos with glasses (tests/data/everyday: Hopper, a GRID speaker, and a
variant of each)."""
CALIBRATION = ("F000455", "B000410", "B001234")
"""Calibration portraits with a thick, a thin and a rimless pair: the first row."""


def _everyday(cartoonize, name: str) -> tuple[np.ndarray, list[np.ndarray], str]:
    """An everyday photo with glasses cartoonized whole, then it and its two drawings cut round
    the head as a portrait frames one (the face half the width, the eyes 45 % down) and
    scaled to 225 x 275: (photo, drawings, the frame as drawn)."""
    import cv2

    import everyday
    from pictoon.render import render_image

    s = everyday.sample(name)
    result = cartoonize(s.rgb)
    size = s.rgb.shape[1::-1]
    drawn = [render_image(result.cartoon, size, theme="paper", strokes="pencil")[..., :3],
             render_image(result.cartoon, size, theme="colour")[..., :3]]
    lm = result.face.points
    cx, w = lm[:, 0].mean(), 2.0 * np.ptp(lm[:, 0])
    top = lm[36:48, 1].mean() - 0.45 * w * 275 / 225
    x0, y0 = max(0, round(cx - w / 2)), max(0, round(top))

    def cut(img: np.ndarray) -> np.ndarray:
        crop = np.ascontiguousarray(img[y0:y0 + round(w * 275 / 225), x0:x0 + round(w)])
        return cv2.resize(crop, (225, 275), interpolation=cv2.INTER_AREA)

    return cut(s.rgb), [cut(d) for d in drawn], _drawn(s.rgb, result)


def _drawn(rgb: np.ndarray, result) -> str:
    """The frame as drawn on the cartoonizer's `result` of the RGB photo `rgb`."""
    from pictoon.generator.glasses import PART, frame_look

    look = frame_look(rgb, result.face.points) if PART in result.cartoon.parts else None
    return "not found" if look is None else look.kind


def _caption(rgb: np.ndarray, text: str) -> np.ndarray:
    """`rgb` with `text` on a dark strip along its bottom."""
    import cv2

    out = rgb.copy()
    out[-16:] = (out[-16:] * 0.35).astype(np.uint8)
    cv2.putText(out, text, (3, out.shape[0] - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.38,
                (255, 255, 255), 1, cv2.LINE_AA)
    return out


def main() -> int:
    from gen_b_fixtures import photo
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.render import render_image

    if len(sys.argv) != 2:
        print("usage: glasses_sheet.py OUT.jpg", file=sys.stderr)
        return 2
    labels = json.loads(LABELS.read_text())
    seen = labels["frames"]
    faces = [(pid, photo(pid)) for pid, wears in labels["test"].items() if wears]
    cartoonize = Cartoonizer(resolve_style(None))
    rows: list[tuple[int, np.ndarray]] = []
    first = [(f"{pid} (cal.)", photo(pid)) for pid in CALIBRATION]
    for pid, rgb in first + faces + [(name, None) for name in EVERYDAY]:
        if rgb is None:
            rgb, drawings, drawn = _everyday(cartoonize, pid)
        else:
            result = cartoonize(rgb)
            size = rgb.shape[1::-1]
            drawings = [render_image(result.cartoon, size, theme="paper",
                                     strokes="pencil")[..., :3],
                        render_image(result.cartoon, size, theme="colour")[..., :3]]
            drawn = _drawn(rgb, result)
        name = pid.split()[0]
        cells = [_caption(rgb[ROWS], f"{pid}: {seen.get(name, '?')} -> {drawn}"),
                 *(d[ROWS] for d in drawings)]
        rows.append((-1 if name != pid else ORDER.index(drawn), np.hstack(cells)))
    rows.sort(key=lambda r: r[0])  # stable: the labels' order within a kind
    write(sys.argv[1], grid([cell for _, cell in rows], 3), scale=0.75)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
