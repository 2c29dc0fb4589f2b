"""The head-wear figure of docs/generator.md (public domain: held-out Congress portraits), and the
development measurement on photos with hats.

    .venv/bin/python bench/headwear_sheet.py docs/img/generator-headwear.png
    .venv/bin/python bench/headwear_sheet.py --dev LIST [--sheet /tmp/hats.png]

The figure: three held-out portraits with a hat painted over the crown (`tests/test_gen_headwear.py`'s
`painted_hat`, the tests' own cases: a red cap, a white one, a grey felt one) and a calibration
portrait with the tests' flower crown (`painted_crown`, H000067: an ornament, drawn over the hair
kept whole) - photo | cartoon in the `colour` theme | the same with the `headwear` part switched
off (`pictoon edit --off headwear`).

`--dev`: for each photo named in LIST (a text file, one photo path a line; FS2K's hat photos are
named by eye and their list stays outside git, as FS2K's labels do), which cue finds a hat,
whether the cartoon draws a `headwear` part, how many hair strands it draws, and the filled head
(skin, hair and hat fills) against the person mask above the chin (`bench_generator.py`'s
reference); `--sheet` writes photo | cartoon | headwear off | masks (hair orange, hat blue) per
photo, for looking at every one (under /tmp: FS2K pictures never go into the repository).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))


def figure(path: str) -> None:
    """The docs' figure at `path`: the painted hats' rows and the flower crown's."""
    import cv2

    from pictoon.editor import ops
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol import look
    from pictoon.protocol.atomic import atomic_path
    from pictoon.render import render_image
    from test_gen_headwear import GREY, RED, WHITE, painted_crown, painted_hat

    cartoonize = Cartoonizer(resolve_style(None))
    photos = [painted_hat(pid, colour)[0]
              for pid, colour in (("B001239", RED), ("C001035", WHITE), ("B001228", GREY))]
    photos.append(painted_crown("H000067", cartoonize.style.hair_model)[0])
    rows = []
    for rgb in photos:
        cartoon = cartoonize(rgb).cartoon
        top = _overshoot(cartoon)
        drawn = [render_image(c.translated(0, top, cartoon.width, cartoon.height + top), None,
                              "ink", "colour")[..., :3]
                 for c in (cartoon, ops.set_part_on(cartoon, "headwear", False))]
        paper = np.array(look.rgb(look.theme("colour").paper)) * 255
        above = np.broadcast_to(paper.astype(np.uint8), (top, rgb.shape[1], 3))
        rows.append(np.hstack([np.vstack([above, rgb]), *drawn]))
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0)), constant_values=255) for r in rows]
    with atomic_path(path, ".png") as tmp:
        cv2.imwrite(str(tmp), cv2.cvtColor(np.vstack(rows), cv2.COLOR_RGB2BGR))


def _overshoot(cartoon) -> int:
    """How many pixels (>= 0) the drawn lines of `cartoon` reach above its canvas, and a margin
    of 0.1 inter-ocular distances: a hat or a crown at the photo's top is outlined past it
    (`masks.past_border`), and the figure's canvas holds it whole, the photo's top padded to
    match."""
    from pictoon.protocol.face import interocular

    top = min(float(ln.points[:, 1].min()) for _, ln in cartoon.lines() if ln.on and len(ln.points))
    if top >= 0:
        return 0
    return int(np.ceil(-top + 0.1 * interocular(cartoon.landmarks)))


def measure(photos: list[Path], sheet: str | None) -> None:
    """Print what happens on each of `photos` (found by which cue, drawn, strands, head IoU) and
    the summary; the contact sheet at `sheet` (None: none)."""
    import cv2
    from bench_generator import person_reference

    from gen_b_fixtures import above_chin, filled, iou
    from pictoon.editor import ops
    from pictoon.generator import hair_mask, headwear
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError
    from pictoon.render import render_image

    cues: list[str | None] = []
    original = hair_mask.find_headwear

    def spy(*args):  # the cue that find() judged (its arguments as `hair_mask.segment` passes them)
        lab, frame, hair_mask, person, band, f = args[:6]
        cues.append(headwear.cue(lab, band & hair_mask, person, frame, f, hair_mask))
        return original(*args)

    hair_mask.find_headwear = spy
    cartoonize = Cartoonizer(resolve_style(None))
    model = cartoonize.style.hair_model
    rows, cells = [], []
    for path in photos:
        rgb = load_photo(path)[0]
        try:
            r = cartoonize(rgb)
        except PictoonError as e:
            print(f"{path.stem}: refused ({e})")
            continue
        cues.clear()
        seg = hair_mask.segment(rgb, r.face.points, model)
        c = r.cartoon
        keep = above_chin(rgb.shape[:2], r.face.points)
        v = iou(filled(c) & keep, person_reference(rgb) & keep)
        strands = len(c.parts["hair_strands"].lines) if "hair_strands" in c.parts else 0
        found = seg.headwear is not None
        rows.append((found, "headwear" in c.parts, v))
        print(f"{path.stem}: cue {cues[0] if cues and found else None}, drawn "
              f"{'headwear' in c.parts}, {strands} strands, head IoU {v:.3f}")
        if sheet:
            masks = rgb.copy()
            masks[seg.hair] = masks[seg.hair] // 2 + np.array([110, 60, 0], np.uint8)
            if seg.headwear is not None:
                masks[seg.headwear] = masks[seg.headwear] // 2 + np.array([0, 70, 120], np.uint8)
            size = (220, round(220 * rgb.shape[0] / rgb.shape[1]))
            off = ops.set_part_on(c, "headwear", False) if "headwear" in c.parts else c
            cell = np.hstack([cv2.resize(a, size) for a in (
                rgb, render_image(c, None, "ink", "colour")[..., :3],
                render_image(off, None, "ink", "colour")[..., :3], masks)])
            cv2.putText(cell, f"{path.stem} {v:.2f}", (3, 14), 0, 0.45, (255, 0, 0), 1)
            cells.append(cv2.resize(cell, (880, 220)))
    hair_mask.find_headwear = original
    if rows:
        v = np.array([x[2] for x in rows])
        print(f"{len(rows)} cartoons: hat found {sum(x[0] for x in rows)}, drawn "
              f"{sum(x[1] for x in rows)}; head IoU median {np.median(v):.3f}, "
              f"p10 {np.percentile(v, 10):.3f}")
    if sheet and cells:
        from pictoon.protocol.atomic import atomic_path
        with atomic_path(sheet, ".png") as tmp:
            cv2.imwrite(str(tmp), cv2.cvtColor(np.vstack(cells), cv2.COLOR_RGB2BGR))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("figure", nargs="?", help="where to write the docs' figure (PNG)")
    ap.add_argument("--dev", type=Path, help="a text file naming photos with hats, one a line")
    ap.add_argument("--sheet", help="with --dev: the contact sheet (PNG)")
    a = ap.parse_args()
    if a.dev is None and a.figure is None:
        ap.error("name the figure's path or --dev LIST")
    if a.figure:
        figure(a.figure)
    if a.dev is not None:
        if not a.dev.is_file():
            print(f"error: {a.dev}: no such list", file=sys.stderr)
            return 2
        measure([Path(s.strip()) for s in a.dev.read_text().splitlines() if s.strip()], a.sheet)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
