"""Do we draw an ear where an artist does? Ears from the photo against ears from the sketch.

    .venv/bin/python bench/bench_ears.py [--on train|test] [--limit N]

On FS2K's pairs (`bench/fs2k.py`; research use only: figures printed, nothing written), each
photo is cartoonized once with the default style; in the same run its cartoon is scored twice,
once as drawn (the ears `generator/ears.py` reads from the photo) and once with the ear lines
as matched on the expected sketch (the aligned frame's fit warped onto the photo, as cartoonize
drew them before): everything else is the same cartoon.

- **the artist's ear** (a proxy, chosen by looking at drawings, nothing of ours fitted to it):
  the artist's thinned lines (`line_score.artist_lines`) beside the jaw at ear height (from
  `ears.ABOVE` above the jaw's top landmark to its fourth), in the band `BAND` out from the
  jaw but not on rows where ink runs on further out (`BEYOND`: hair drawn beside the face),
  over at least `MIN_ROWS` of those rows. A hair stroke curling close beside the jaw still
  reads as an ear, and an ear's faint pencil may be missed;
- **agreement**: the share of ears (two a photo) whose switch equals the artist's ear;
- **F**: the artist benchmark's score (`bench/bench_artist.py`: line pixels within 0.06
  inter-ocular distances, inside the head above the chin), median and mean over the pairs.

`--on train` is the development set (the 270 frontal training pairs), `--on test` the 57 held-out
pairs (report only: nothing is chosen on them).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fs2k  # noqa: E402
from bench_artist import head_region  # noqa: E402

from pictoon.generator.drawing_ink import drawing_ink  # noqa: E402
from pictoon.generator.line_score import TOLERANCE, artist_lines, cartoon_lines, score  # noqa: E402

BAND = (0.06, 0.3)
"""Where beside the jaw (inter-ocular distances out from it) an artist's ear line is looked for:
past the face's own outline, within an ear's reach."""
BEYOND = (0.32, 0.55)
"""Further out: a row with the artist's ink here too is hair drawn beside the face (its strokes
run on past an ear's reach), not an ear."""
MIN_ROWS = 0.2
"""The least height (inter-ocular distances) of the rows holding the artist's ink in `BAND` and
none in `BEYOND`."""


def artist_ear(art: np.ndarray, landmarks: np.ndarray, side: int) -> bool:
    """Whether the artist's thinned lines `art` (h, w) bool show an ear on `side` (-1, 1) of the
    face with `landmarks` (68, 2)."""
    import cv2

    from pictoon.generator import ears

    ink = cv2.dilate(art.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    _, near = ears.beside(ink, landmarks, side, np.arange(BAND[0], BAND[1], ears.STEP))
    _, far = ears.beside(ink, landmarks, side, np.arange(BEYOND[0], BEYOND[1], ears.STEP))
    return bool((near.any(axis=1) & ~far.any(axis=1)).sum() * ears.STEP >= MIN_ROWS)


def matched_ears(cartoon, result, style):
    """The cartoon with its ear lines as matched on the expected sketch (the aligned frame's fit
    warped onto the photo): the ears cartoonize drew before `generator/ears.py`."""
    from pictoon.generator import align, ears, line_template
    from pictoon.protocol.face import interocular

    lm = cartoon.landmarks
    warped = line_template.warp_parts({"face": result.aligned_parts["face"]},
                                      lambda q: style.aligner.points_to_photo(q, lm),
                                      interocular(lm) / align.IOD)["face"]
    old = {ln.name: ln for ln in warped.lines if ln.name in ears.SIDES}
    face = cartoon.parts["face"]
    face = replace(face, lines=[old.get(ln.name, ln) for ln in face.lines])
    return replace(cartoon, parts={**cartoon.parts, "face": face})


def switches(cartoon) -> dict[str, bool]:
    """The ear lines' switches of `cartoon`, by name."""
    from pictoon.generator import ears

    return {ln.name: ln.on for ln in cartoon.parts["face"].lines if ln.name in ears.SIDES}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--on", choices=("test", "train"), default="train",
                    help="the pairs: the frontal training pairs (development) or the held-out ones")
    ap.add_argument("--limit", type=int, help="only the first N pairs (a quick look)")
    args = ap.parse_args()

    from pictoon.generator import ears
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.face import interocular

    train, test = fs2k.split(fs2k.pairs())
    pairs = test if args.on == "test" else [p for p in train if p.frontal]
    pairs = pairs[:args.limit] if args.limit else pairs
    style = resolve_style(None)
    make = Cartoonizer(style, LandmarkDetector())
    agree = {"sketch": [], "photo": []}
    table = {"sketch": np.zeros((2, 2), int), "photo": np.zeros((2, 2), int)}  # [artist, ours]
    f = {"sketch": [], "photo": []}
    failed, t0 = 0, time.perf_counter()
    for k, pair in enumerate(pairs):
        photo, _ = load_photo(pair.photo)
        drawing, _ = load_photo(pair.drawing)
        art = artist_lines(drawing_ink(drawing))
        try:
            result = make(photo)
        except PictoonError:
            failed += 1
            continue
        cartoon = result.cartoon
        lm = cartoon.landmarks
        tol = TOLERANCE * interocular(lm)
        region = head_region(photo, lm, tol)
        drawn = {name: artist_ear(art, lm, side) for name, side in ears.SIDES.items()}
        for key, c in (("sketch", matched_ears(cartoon, result, style)), ("photo", cartoon)):
            on = switches(c)
            for name in ears.SIDES:
                agree[key].append(on[name] == drawn[name])
                table[key][int(drawn[name]), int(on[name])] += 1
            f[key].append(score(cartoon_lines(c, photo.shape[:2]), art, tol, region).f)
        print(f"\r  {k + 1}/{len(pairs)} pairs, {time.perf_counter() - t0:.0f} s", end="",
              file=sys.stderr, flush=True)
    print(file=sys.stderr)
    print(f"FS2K {args.on} pairs: {len(pairs)} ({failed} without a cartoon, left out); "
          f"ears drawn by the artist: {int(table['photo'][1].sum())} of {int(table['photo'].sum())}")
    print("  ears from       agreement   artist on/ours on  artist on/ours off  artist off/ours on"
          "  F median  F mean")
    for key in ("sketch", "photo"):
        t = table[key]
        print(f"  the {key:10s}   {np.mean(agree[key]):9.3f}   {t[1, 1]:17d}  {t[1, 0]:18d}  "
              f"{t[0, 1]:18d}  {np.median(f[key]):8.4f}  {np.mean(f[key]):6.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
