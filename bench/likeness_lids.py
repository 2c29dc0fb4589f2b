"""How far should the matched eyelids follow the photo's eye? The evidence for `lid_follow`.

    .venv/bin/python bench/likeness_lids.py [--set portraits fs2k] [--every N]

The lids are matched on the expected sketch in the aligned frame, where every eye is warped
onto the mean eye, which flattens each eye by a share unrelated to the photo's eye
(docs/generator.md, Likeness). `TemplatePriors.lid_follow` (`generator/line_template.py`)
moves the matched lids a share w of the way to their prior means, the template the warp
lays on the photo's eye landmarks (`matching.follow_lids`). Here each photo is matched once
with w 0 and its eyes redrawn at every w in `SHARES` (the same aligned-frame step
`cartoonize` takes, warped back the same way), and per w:

- `portraits`: the default style's 41 training portraits (development): the eye aspect
  ratio's Pearson r with the photo's landmarks (`bench_likeness`' measures), and how far the
  lids lie from the committed training drawings' lids (mean distance between the curves,
  inter-ocular distances). Those drawings are in the style's sampler, so the expected sketch
  of a training photo has its own drawing in it: the matched lids (w 0) are favoured.
- `fs2k`: FS2K's frontal training pairs (`bench/fs2k.py`'s split; research use, a
  development set: figures printed, nothing written): the line F against the artist's drawing
  (`generator.line_score`, as `bench/bench_artist.py` scores) within 0.25 inter-ocular
  distances of the eyes' landmarks and over the whole head above the chin, and the eye
  aspect's r.

Never the test portraits, the everyday photos or FS2K's 57 test pairs.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_likeness as likeness  # noqa: E402  (bench/, beside this script)
import fs2k  # noqa: E402
from bench_artist import _disc, head_region  # noqa: E402

SHARES = (0.0, 0.25, 0.5, 0.75, 1.0)
SETS = ("portraits", "fs2k")
TRAINING = likeness.ROOT / "generator" / "training" / "default"


def eye_region(landmarks: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The (h, w) bool region within 0.25 inter-ocular distances of either eye's landmarks
    (`landmarks` (68, 2)), where the lids and what an artist draws round them lie."""
    import cv2

    from pictoon.protocol.face import interocular

    img = np.zeros(shape, np.uint8)
    for eye in (slice(36, 42), slice(42, 48)):
        cv2.fillConvexPoly(img, cv2.convexHull(np.round(landmarks[eye]).astype(np.int32)), 1)
    return cv2.dilate(img, _disc(0.25 * interocular(landmarks))) > 0


def held(style, result, share: float):
    """`result`'s cartoon (matched with `lid_follow` 0) with its eyes redrawn as `cartoonize`
    draws them at `lid_follow` = `share`: the aligned-frame lids moved, warped onto the photo."""
    from pictoon.generator import align, line_template
    from pictoon.generator.matching import EYES, follow_lids
    from pictoon.protocol.face import interocular

    lm = result.face.points
    moved = follow_lids({e: result.aligned_parts[e] for e in EYES}, style.template_priors, share)
    eyes = line_template.warp_parts(moved, lambda q: style.aligner.points_to_photo(q, lm),
                                    interocular(lm) / align.IOD)
    return replace(result.cartoon, parts={**result.cartoon.parts, **eyes})


def lid_distance(cartoon, drawing) -> float:
    """Mean distance (inter-ocular distances) between `cartoon`'s and `drawing`'s upper and
    lower lids, each curve sampled densely, both ways, both eyes."""
    from pictoon.generator.matching import EYES, LIDS
    from pictoon.protocol.face import interocular
    from pictoon.protocol.geometry import catmull_rom

    d = []
    for side in EYES:
        for name in LIDS:
            a, b = (catmull_rom(c.parts[side].line(name).points, False, 16)
                    for c in (cartoon, drawing))
            gap = np.hypot(*(a[:, None] - b[None]).transpose(2, 0, 1))
            d += [gap.min(axis=1).mean(), gap.min(axis=0).mean()]
    return float(np.mean(d)) / interocular(cartoon.landmarks)


def ratio_r(photo: list[float], drawn: dict[float, list[float]]) -> str:
    """The eye aspect's r per share, as printed."""
    x = np.array(photo)
    return ", ".join(f"w {w:.2f} {likeness.pearson(x, np.array(drawn[w])):.3f}" for w in SHARES)


def portraits(cz, style) -> None:
    """Print, per share, the 41 training portraits' eye aspect r and lid distance."""
    from pictoon.generator.photo import load_photo
    from pictoon.protocol.cartoon import load

    photo_ear: list[float] = []
    ear: dict[float, list[float]] = {w: [] for w in SHARES}
    dist: dict[float, list[float]] = {w: [] for w in SHARES}
    for name in likeness.SPLIT["train"]:
        res = cz(*load_photo(likeness.PORTRAITS / f"{name}.jpg"))
        drawing = load(TRAINING / f"{name}.toon.json")
        photo_ear.append(likeness.photo_measures(res.cartoon.landmarks)[0])
        for w in SHARES:
            moved = held(style, res, w)
            ear[w].append(likeness.cartoon_measures(moved)[0])
            dist[w].append(lid_distance(moved, drawing))
    print(f"{len(photo_ear)} training portraits: eye aspect r: {ratio_r(photo_ear, ear)}")
    print("  lids to the training drawings' lids, mean IOD: "
          + ", ".join(f"w {w:.2f} {np.mean(dist[w]):.4f}" for w in SHARES))


def pairs(cz, style, every: int) -> None:
    """Print, per share, FS2K's training pairs' eye and head F against the artist, and the eye
    aspect r, with a pair-by-pair bootstrap of w 1 against w 0."""
    from pictoon.generator.drawing_ink import drawing_ink
    from pictoon.generator.line_score import TOLERANCE, artist_lines, cartoon_lines, score
    from pictoon.generator.photo import load_photo
    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.face import interocular

    train = [p for p in fs2k.split(fs2k.pairs())[0] if p.frontal][::every]
    f: dict[str, dict[float, list[float]]] = {a: {w: [] for w in SHARES} for a in ("eyes", "head")}
    ear: dict[float, list[float]] = {w: [] for w in SHARES}
    photo_ear = []
    for k, pair in enumerate(train):
        print(f"\r  {k + 1}/{len(train)} training pairs", end="", file=sys.stderr, flush=True)
        photo, _ = load_photo(pair.photo)
        try:
            res = cz(photo)
        except PictoonError:
            continue
        lm, shape = res.cartoon.landmarks, photo.shape[:2]
        art = artist_lines(drawing_ink(load_photo(pair.drawing)[0]))
        tol = TOLERANCE * interocular(lm)
        regions = {"eyes": eye_region(lm, shape), "head": head_region(photo, lm, tol)}
        photo_ear.append(likeness.photo_measures(lm)[0])
        for w in SHARES:
            moved = held(style, res, w)
            ours = cartoon_lines(moved, shape)
            for area, region in regions.items():
                f[area][w].append(score(ours, art, tol, region).f)
            ear[w].append(likeness.cartoon_measures(moved)[0])
    print(file=sys.stderr)
    print(f"{len(photo_ear)} FS2K frontal training pairs (every {every}): eye aspect r: "
          f"{ratio_r(photo_ear, ear)}")
    rng = np.random.default_rng(0)
    for area in ("eyes", "head"):
        print(f"  {area} F median / mean: " + ", ".join(
            f"w {w:.2f} {np.median(f[area][w]):.3f} / {np.mean(f[area][w]):.4f}" for w in SHARES))
        d = np.array(f[area][1.0]) - np.array(f[area][0.0])
        lo, hi = np.percentile([d[rng.integers(0, len(d), len(d))].mean() for _ in range(2000)],
                               [2.5, 97.5])
        print(f"  {area} F at w 1 minus w 0, pair by pair: mean {d.mean():+.4f} "
              f"(95 % {lo:+.4f} to {hi:+.4f}), higher on {int((d > 0).sum())}, "
              f"lower on {int((d < 0).sum())}")


def main() -> int:
    """Match each photo of the chosen development sets at w 0 and print the figures per w."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", nargs="+", choices=SETS, default=list(SETS), dest="sets",
                    help="the development sets (default: both)")
    ap.add_argument("--every", type=int, default=1, help="every Nth FS2K training pair (default 1)")
    args = ap.parse_args()
    if args.every < 1:
        print("likeness_lids.py: --every must be at least 1", file=sys.stderr)
        return 2
    if "fs2k" in args.sets and not (fs2k.FS2K / "pairs.csv").is_file():
        print(f"likeness_lids.py: no FS2K pairs at {fs2k.FS2K}", file=sys.stderr)
        return 2
    style = resolve_style(None)
    style.template_priors.lid_follow = 0.0  # matched as before; each share is applied after
    cz = Cartoonizer(style)
    if "portraits" in args.sets:
        portraits(cz, style)
    if "fs2k" in args.sets:
        pairs(cz, style, args.every)
    return 0


if __name__ == "__main__":
    sys.exit(main())
