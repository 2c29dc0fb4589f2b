"""How close do our lines come to where a professional artist puts lines? (issue #12, item 4)

    .venv/bin/python bench/bench_artist.py [--style build/fs2k.style.npz] [--sheet /tmp/a.png]

On FS2K's 57 held-out test pairs (`bench/fs2k.py`; research use only: print figures, write
pictures only outside the repository or into git-ignored folders), each cartoon is scored
against the artist's drawing of the same photo the way edge benchmarks (BSDS) score line maps
(`generator/line_score.py`, the scoring `train-style` also fits hair strands with):

- **ours**: every drawn stroke's centre line (`protocol.look.resolve`, the sampled paths the
  renderers draw) rasterised 1 px wide at the photo's size;
- **artist's**: the pencil drawing's ink past the paper's grain (`generator.drawing_ink`),
  hysteresis-thresholded (ink > 0.12 joined to ink > 0.3, so faint strokes that continue
  firm ones count and paper grain does not), specks under 12 px dropped, holes under 16 px
  filled (pencil texture inside a hair stroke), then thinned (Zhang-Suen);
- **the region**: the head above the chin: MediaPipe's person mask (`generator.person`, the
  same for every style and baseline, independent of the lines being scored) above landmark
  8's height, widened by the tolerance so a silhouette's own line counts;
- **precision** = our line pixels within 0.06 inter-ocular distances (IOD, from the photo's
  landmarks) of an artist's line pixel, **recall** = the artist's line pixels within it of
  ours, F = their harmonic mean. Nearest-pixel matching through distance transforms, not
  BSDS's one-to-one assignment, so a line lying along a dense mesh of hair strokes is not
  penalised for the mesh's extra pixels;
- **along**: the same, but a pixel matches only a line pixel running the same way
  (structure-tensor directions, 15-degree bins, one bin either side), so that a texture of
  lines that follow nothing does not count as lines where the artist's are.

Per style: median and mean of each pair's P, R, F. Baselines in the same run: Canny edges of
the photo (OpenCV, sigma 1.5, thresholds 0.66 / 1.33 x the median grey, thinned) and the
style's line template at its prior means warped onto the landmarks (the cartoon without
looking at the photo beyond its landmarks). A photo that gives no cartoon scores 0.

Each style's cartoon is also scored with its beard, moustache and age lines switched off
(`NEW_PARTS`, the document's own switches): the same cartoons as drawn before those parts.
Also the default style's cartoon with its hair strands switched off (`generator.strands`; the
document's own switch): the hair as its outline alone, as drawn before strands, scored in
the same run. An experiment (not what cartoonize draws): that strands-off cartoon plus the
photo's fine Canny edges (sigma 0.5, chosen on 20 training pairs with `--on train`: median F 0.473 at
1.5, 0.490 at 1.0, 0.499 at 0.7, 0.506 at 0.5) inside its hair fill shrunk by the tolerance
-- what strands drawn inside the hair mass might buy; and its control: as many pixels of
horizontal stripes inside the same hair, lines that follow nothing. Where the control scores
as well as the experiment, the measure cannot tell strands from any texture of that density
(the artist's hair masses thin to a dense mesh of centre lines).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fs2k  # noqa: E402  (bench/fs2k.py: the split)

from pictoon.generator.drawing_ink import drawing_ink  # noqa: E402
from pictoon.generator.line_score import (  # noqa: E402  (the scoring, shared with train-style)
    TOLERANCE,
    Score,
    artist_lines,
    cartoon_lines,
    near,
    score,
)


def _disc(radius: float) -> np.ndarray:
    import cv2

    r = int(np.ceil(radius))
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def canny_lines(photo: np.ndarray, sigma: float = 1.5) -> np.ndarray:
    """The baseline: thinned Canny edges of the photo (thresholds from its median grey)."""
    import cv2
    from skimage.morphology import skeletonize

    g = cv2.GaussianBlur(cv2.cvtColor(photo, cv2.COLOR_RGB2GRAY), (0, 0), sigma)
    m = float(np.median(g))
    return skeletonize(cv2.Canny(g, 0.66 * m, 1.33 * m) > 0)


def hair_fill(cartoon, shape: tuple[int, int], margin: float) -> np.ndarray:
    """The cartoon's hair fill (the colour themes' region) shrunk by `margin` pixels."""
    import cv2

    from pictoon.protocol.look import resolve

    img = np.zeros(shape, np.uint8)
    for _, kind, poly in resolve(cartoon, "ink").fills:
        if kind == "hair":
            cv2.fillPoly(img, [np.round(poly * 16).astype(np.int32)], 1, cv2.LINE_8, 4)
    return cv2.erode(img, _disc(margin)) > 0


def stripes_like(lines: np.ndarray, where: np.ndarray) -> np.ndarray:
    """Horizontal rows inside `where`, spaced to give no more pixels than `lines` has there:
    the control for the experiment (lines of the same density that follow nothing)."""
    n = int((lines & where).sum())
    for spacing in range(2, where.shape[0] + 1):
        rows = np.zeros_like(where)
        rows[::spacing] = True
        if (rows & where).sum() <= n:
            return rows & where
    return np.zeros_like(where)


def head_region(photo: np.ndarray, landmarks: np.ndarray, tolerance: float) -> np.ndarray:
    """The person above the chin (landmark 8's height), widened by `tolerance` pixels."""
    import cv2

    from pictoon.generator.person import head_box, segment_person

    person = segment_person(photo, head_box(landmarks)) > 0.5
    person[int(np.ceil(landmarks[8, 1])) + 1:] = False
    return cv2.dilate(person.astype(np.uint8), _disc(tolerance)) > 0


def template_at_means(style, cartoon, landmarks: np.ndarray):
    """The cartoon with its face lines replaced by the style's template at its prior means."""
    from dataclasses import replace

    from pictoon.generator import align, line_template
    from pictoon.protocol.face import interocular

    plain = line_template.warp_parts(style.template_priors.parts(),
                                     lambda q: style.aligner.points_to_photo(q, landmarks),
                                     interocular(landmarks) / align.IOD)
    return replace(cartoon, parts={**cartoon.parts, **plain})


def face_hull(landmarks: np.ndarray, shape: tuple[int, int], margin: float) -> np.ndarray:
    """The face's features: the convex hull of landmarks 0-26 (jaw and brows) shrunk by
    `margin` pixels, so the jaw's own line falls outside; to tell where lines are lost, the
    features' or the hair's and the silhouette's."""
    import cv2

    img = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(img, cv2.convexHull(np.round(landmarks[:27]).astype(np.int32)), 1)
    return cv2.erode(img, _disc(margin)) > 0


AREAS = ("features", "outline, hair, ears")


@dataclass
class Method:
    name: str
    scores: list[Score] = field(default_factory=list)
    along: list[Score] = field(default_factory=list)  # matched only along the same direction
    areas: dict[str, list[Score]] = field(default_factory=lambda: {a: [] for a in AREAS})
    failed: int = 0
    seconds: list[float] = field(default_factory=list)

    def add(self, ours: np.ndarray, art: np.ndarray, tol: float, region: np.ndarray,
            face: np.ndarray) -> None:
        """Score one pair, over the whole region and each area of it."""
        self.scores.append(score(ours, art, tol, region))
        self.along.append(score(ours, art, tol, region, along=True))
        for area, where in zip(AREAS, (region & face, region & ~face)):
            self.areas[area].append(score(ours, art, tol, where))

    def add_failure(self) -> None:
        """A pair without a cartoon scores 0 everywhere."""
        self.failed += 1
        self.scores.append(Score(0.0, 0.0))
        self.along.append(Score(0.0, 0.0))
        for area in AREAS:
            self.areas[area].append(Score(0.0, 0.0))

    def area_row(self) -> str:
        med = [np.median([[s.precision, s.recall] for s in self.areas[a]], axis=0) for a in AREAS]
        return f"  {self.name:44s} " + "    ".join(f"{p:5.3f} {r:5.3f}" for p, r in med)

    def along_row(self) -> str:
        a = np.median([[s.precision, s.recall, s.f] for s in self.along], axis=0)
        return f"  {self.name:44s} " + " ".join(f"{v:5.3f}" for v in a)

    def table_row(self) -> str:
        a = np.array([[s.precision, s.recall, s.f] for s in self.scores])
        med, mean = np.median(a, axis=0), a.mean(axis=0)
        return (f"  {self.name:44s} " + " ".join(f"{v:5.3f}" for v in med) + "   "
                + " ".join(f"{v:5.3f}" for v in mean)
                + (f"   {np.median(self.seconds):.2f} s" if self.seconds else "")
                + (f"   ({self.failed} without a cartoon, scored 0)" if self.failed else ""))


def run(styles: list[str | None], sheet: Path | None, limit: int | None, on: str = "test",
        hair_sigma: float = 0.5) -> list[Method]:
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.face import interocular

    train, test = fs2k.split(fs2k.pairs())
    test = test if on == "test" else [p for p in train if p.frontal]
    test = test[:limit] if limit else test
    detector = LandmarkDetector()
    makers = []
    for s in styles:
        style = resolve_style(s)
        makers.append((style, Cartoonizer(style, detector)))
    off = Method(f"cartoon, style {makers[0][0].name}, strands off")  # the hair's outline alone
    bare = [Method(f"cartoon, style {st.name}, no beard/age lines") for st, _ in makers]
    methods = ([Method(f"cartoon, style {st.name}") for st, _ in makers]
               + [Method(f"template at means, style {st.name}") for st, _ in makers]
               + [Method("Canny edges of the photo"),
                  Method(f"experiment: {makers[0][0].name} + Canny in its hair"),
                  Method(f"control: {makers[0][0].name} + as many stripes there")])
    examples, t0 = [], time.perf_counter()
    for k, pair in enumerate(test):
        photo, _ = load_photo(pair.photo)
        drawing, _ = load_photo(pair.drawing)
        art = artist_lines(drawing_ink(drawing))
        shape = photo.shape[:2]
        try:
            lm = detector.find(photo).points
        except PictoonError:
            for m in [*methods, off, *bare]:
                m.add_failure()
            continue
        tol = TOLERANCE * interocular(lm)
        region, face = head_region(photo, lm, tol), face_hull(lm, shape, 2 * tol)
        maps, cartoons = [], []
        for i, (style, make) in enumerate(makers):
            t = time.perf_counter()
            try:
                cartoon = make(photo).cartoon
            except PictoonError:
                cartoon = None
            methods[i].seconds.append(time.perf_counter() - t)
            if cartoon is None:
                methods[i].add_failure()
                methods[len(makers) + i].add_failure()
                bare[i].add_failure()
                maps.append(None)
                cartoons.append(None)
                continue
            maps.append(cartoon_lines(cartoon, shape))
            cartoons.append(cartoon)
            methods[i].add(maps[-1], art, tol, region, face)
            bare[i].add(cartoon_lines(parts_off(cartoon, NEW_PARTS), shape), art, tol, region, face)
            plain = cartoon_lines(template_at_means(style, cartoon, lm), shape)
            methods[len(makers) + i].add(plain, art, tol, region, face)
        edges = canny_lines(photo)
        methods[-3].add(edges, art, tol, region, face)
        if cartoons[0] is None:
            methods[-2].add_failure()
            methods[-1].add_failure()
            off.add_failure()
        else:
            before = cartoon_lines(strands_off(cartoons[0]), shape)
            off.add(before, art, tol, region, face)
            hair = hair_fill(cartoons[0], shape, tol)
            strands = canny_lines(photo, hair_sigma) & hair
            methods[-2].add(before | strands, art, tol, region, face)
            methods[-1].add(before | stripes_like(strands, hair), art, tol, region, face)
        if sheet and len(examples) < 6 and k % 5 == 0 and all(m is not None for m in maps):
            examples.append((photo, art, maps, region, tol))
        print(f"\r  {k + 1}/{len(test)} pairs, {time.perf_counter() - t0:.0f} s", end="",
              file=sys.stderr, flush=True)
    print(file=sys.stderr)
    if sheet:
        write_sheet(sheet, examples, [st.name for st, _ in makers])
    return methods[:len(makers)] + bare + [off] + methods[len(makers):]


NEW_PARTS = ("beard", "moustache", "age_lines")
"""Parts whose gain is scored in the same run (`generator.facial_hair`, `generator.age_lines`)."""


def parts_off(cartoon, names):
    """The cartoon with the parts `names` switched off (the document's own switches)."""
    from pictoon.editor.ops import set_part_on

    for name in names:
        if name in cartoon.parts:
            cartoon = set_part_on(cartoon, name, False)
    return cartoon


def strands_off(cartoon):
    """The cartoon with its hair strands switched off (the document's own switch): the hair
    as it was drawn before strands, scored in the same run."""
    from pictoon.editor.ops import set_part_on
    from pictoon.generator.strands import PART

    return set_part_on(cartoon, PART, False) if PART in cartoon.parts else cartoon


def coloured(ours: np.ndarray, art: np.ndarray, region: np.ndarray, tol: float) -> np.ndarray:
    """Our lines over the artist's: green matched, red ours unmatched, grey the artist's
    missed; the region outside the head dimmed."""
    img = np.full(ours.shape + (3,), 255, np.uint8)
    img[~region] = (235, 235, 235)
    img[art & region & ~near(ours, tol)] = (150, 150, 150)
    img[art & region & near(ours, tol)] = (120, 170, 240)
    img[ours & region & near(art, tol)] = (0, 150, 0)
    img[ours & region & ~near(art, tol)] = (220, 0, 0)
    return img


def write_sheet(path: Path, examples, style_names: list[str]) -> None:
    """photo | artist's lines | per style: ours coloured against the artist's."""
    from PIL import Image, ImageDraw

    rows = []
    for photo, art, maps, region, tol in examples:
        cells = [photo, np.where(art[..., None], 0, 255).astype(np.uint8).repeat(3, 2)]
        cells += [coloured(m, art, region, tol) for m in maps]
        rows.append(np.hstack(cells))
    img = Image.fromarray(np.vstack(rows).repeat(2, 0).repeat(2, 1))
    ImageDraw.Draw(img).text((4, 2), "photo | artist | " + " | ".join(style_names)
                             + "  (green matched, red ours unmatched, grey missed)", fill=(0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part.png")
    img.save(tmp)
    tmp.replace(path)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--style", action="append", default=[], metavar="PATH",
                    help="also score this style (repeatable); the default style always")
    ap.add_argument("--sheet", type=Path, metavar="PNG",
                    help="write examples (photo | artist | ours); FS2K-derived: not in git")
    ap.add_argument("--limit", type=int, help="only the first N pairs (a quick look)")
    ap.add_argument("--on", choices=("test", "train"), default="test",
                    help="score the held-out test pairs (default) or the frontal training "
                         "pairs (to choose a parameter without looking at the test pairs)")
    ap.add_argument("--hair-sigma", type=float, default=0.5,
                    help="the experiment's Canny sigma for strands inside the hair (0.5, "
                         "chosen on training pairs)")
    args = ap.parse_args()
    if not (fs2k.FS2K / "pairs.csv").is_file():
        print(f"bench_artist.py: no FS2K pairs at {fs2k.FS2K}", file=sys.stderr)
        return 2
    for s in args.style:
        if not Path(s).is_file():
            print(f"bench_artist.py: no such style file: {s}", file=sys.stderr)
            return 2
    from pictoon.protocol.errors import PictoonError
    try:
        methods = run([None, *args.style], args.sheet, args.limit, args.on, args.hair_sigma)
    except PictoonError as exc:  # a damaged style file
        print(f"bench_artist.py: {exc}", file=sys.stderr)
        return 2
    n = len(methods[0].scores)
    which = "held-out test" if args.on == "test" else "TRAINING"
    print(f"\n== Lines against the artist's: {n} {which} FS2K pairs, tolerance "
          f"{TOLERANCE} IOD, head above the chin (targets: default F >= 0.55, fs2k >= 0.60)")
    print(f"  {'':44s} {'median P / R / F':17s}   {'mean P / R / F':17s}   s per cartoon")
    for m in methods:
        print(m.table_row())
    print("\n  matched only along the same direction (within 15-30 degrees): median P / R / F")
    for m in methods:
        print(m.along_row())
    print(f"\n  median P R by area: {AREAS[0]} (hull of landmarks 0-26 less 2 tolerances) | {AREAS[1]}")
    for m in methods:
        print(m.area_row())
    if args.sheet:
        print(f"  sheet: {args.sheet}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
