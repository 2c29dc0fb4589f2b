"""An experiment, not what `cartoonize` draws: the eyelids held closer to the eye's landmarks.

    .venv/bin/python bench/likeness_lids.py [--every N]

Why the eye aspect ratio's likeness falls below 0.8 on the everyday photos
(`bench/bench_likeness.py`, docs/generator.md's Likeness): the lids are matched on the expected
sketch, which flattens each eye by a share unrelated to the photo's eye. Here each cartoon's
upper and lower lids are moved a share `w` of the way to the template placed on the landmarks
(`bench_artist.template_at_means`: the same lines at their prior means), and for each `w`:
the lids' line F against the artist's drawing within 0.25 inter-ocular distances of the eyes'
landmarks (`generator.line_score`, as `bench/bench_artist.py` scores whole heads), and the eye
aspect ratio's Pearson r with the photo's landmarks. On FS2K's frontal training pairs only
(`bench/fs2k.py`'s split; research use, a development set: figures printed, nothing written),
never its 57 test pairs, the test portraits or the everyday photos.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_likeness as likeness  # noqa: E402  (bench/, beside this script)
import fs2k  # noqa: E402
from bench_artist import _disc, template_at_means  # noqa: E402

SHARES = (0.0, 0.25, 0.5, 0.75, 1.0)
LIDS = ("upper_lid", "lower_lid")


def eye_region(landmarks: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The (h, w) bool region within 0.25 inter-ocular distances of either eye's landmarks
    (`landmarks` (68, 2)), where the lids and what an artist draws round them lie."""
    import cv2

    from pictoon.protocol.face import interocular

    img = np.zeros(shape, np.uint8)
    for eye in (slice(36, 42), slice(42, 48)):
        cv2.fillConvexPoly(img, cv2.convexHull(np.round(landmarks[eye]).astype(np.int32)), 1)
    return cv2.dilate(img, _disc(0.25 * interocular(landmarks))) > 0


def held(cartoon, plain, w: float):
    """A copy of `cartoon` with each eye's lids moved the share `w` of the way to `plain`'s
    (the same cartoon with the template at its means)."""
    out = copy.deepcopy(cartoon)
    for side in ("eye_left", "eye_right"):
        for name in LIDS:
            line = out.parts[side].line(name)
            line.points = (1 - w) * line.points + w * plain.parts[side].line(name).points
    return out


def main() -> int:
    """Print, per share, the lids' F against the artist and the eye aspect ratio's r."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.drawing_ink import drawing_ink
    from pictoon.generator.line_score import TOLERANCE, artist_lines, cartoon_lines, score
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.face import interocular

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=1, help="every Nth training pair (default 1)")
    args = ap.parse_args()
    if args.every < 1:
        print("likeness_lids.py: --every must be at least 1", file=sys.stderr)
        return 2
    if not (fs2k.FS2K / "pairs.csv").is_file():
        print(f"likeness_lids.py: no FS2K pairs at {fs2k.FS2K}", file=sys.stderr)
        return 2
    style = resolve_style(None)
    cartoonize = Cartoonizer(style)
    train = [p for p in fs2k.split(fs2k.pairs())[0] if p.frontal][::args.every]
    f = {w: [] for w in SHARES}
    ear: dict[float, list[float]] = {w: [] for w in SHARES}
    photo_ear = []
    for k, pair in enumerate(train):
        print(f"\r  {k + 1}/{len(train)} training pairs", end="", file=sys.stderr, flush=True)
        photo, _ = load_photo(pair.photo)
        try:
            cartoon = cartoonize(photo).cartoon
        except PictoonError:
            continue
        lm = cartoon.landmarks
        plain = template_at_means(style, cartoon, lm)
        art = artist_lines(drawing_ink(load_photo(pair.drawing)[0]))
        tol, region = TOLERANCE * interocular(lm), eye_region(lm, photo.shape[:2])
        photo_ear.append(likeness.photo_measures(lm)[0])
        for w in SHARES:
            moved = held(cartoon, plain, w)
            f[w].append(score(cartoon_lines(moved, photo.shape[:2]), art, tol, region).f)
            ear[w].append(likeness.cartoon_measures(moved)[0])
    print(file=sys.stderr)
    x = np.array(photo_ear)
    print(f"{len(x)} FS2K frontal training pairs (every {args.every}): the lids moved a share w "
          "towards the template on the landmarks")
    for w in SHARES:
        print(f"  w {w:.2f}: eyes' line F median {np.median(f[w]):.3f}, mean {np.mean(f[w]):.3f}; "
              f"eye aspect r {likeness.pearson(x, np.array(ear[w])):.3f}")
    d = np.array(f[1.0]) - np.array(f[0.0])
    rng = np.random.default_rng(0)
    lo, hi = np.percentile([d[rng.integers(0, len(d), len(d))].mean() for _ in range(2000)],
                           [2.5, 97.5])
    print(f"  F at w 1 minus w 0, pair by pair: mean {d.mean():+.3f} (95 % {lo:+.3f} to {hi:+.3f}), "
          f"higher on {int((d > 0).sum())}, lower on {int((d < 0).sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
