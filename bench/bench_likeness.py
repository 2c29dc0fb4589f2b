"""Does the cartoon carry what tells faces apart? Its measurements against the photo's.

    .venv/bin/python bench/bench_likeness.py [--set test|everyday|fs2k ...]
        [--plot docs/img/generator-likeness.png] [--sheet docs/img/generator-likeness-faces.jpg]

Sets: `test`, the 40 held-out test portraits (never in the default style's training; the
default); `everyday`, the everyday test photos (`tests/data/everyday/`: 6 real, 6 synthetic
variants of them); `fs2k`, FS2K's frontal-flagged photos (research use, a development set:
its figures and pictures go under /tmp, never into git; `--plot` and `--sheet` refuse a path
inside the repository for it). Each cartoon's lines are measured and so is the photo, on
its 68 landmarks: eye aspect ratio (height / width of the eye's outline), mouth width / face
width, upper and lower lip thickness and brow-to-eye distance (inter-ocular distances, IOD),
face width / height (brows to chin). All in the face's own axes (eyes level). Pearson r across
the faces, target >= 0.8 each (issue #12), with a 95 % bootstrap interval over the faces (a
synthetic variant resampled with its original). Baseline in the same run: the style's
template at its prior means (and the style's mean lips) warped onto the same landmarks, i.e.
the cartoon without looking at the photo beyond its landmarks.

The photo's landmarks are the ones the cartoon is built on (the project's own detector), so
this measures how much of the face's geometry survives into the lines, not agreement with an
independent truth. The everyday set also has reference landmarks (`masks.json`: dlib's own
HOG box and the same predictor), measured as a second column: the same model, another box.

The mouth's state too: drawn open and with teeth where the eye saw lips apart and teeth
(`generator/training/default/mouths.json`, labels of the held-out portraits; the thresholds
were set on the calibration ones; `test` only), and the drawn inner-lip gap against the
photo's landmarks'.

`--sheet`: the faces of the chosen sets (not their synthetic variants) that differ most —
the most open and the narrowest eyes, the fullest and the thinnest lips, the widest and the
narrowest face, by the photo's measures — photo beside cartoon, the values printed.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"
SPLIT = json.loads((ROOT / "generator" / "training" / "default" / "portraits.json").read_text())
MOUTHS = json.loads((ROOT / "generator" / "training" / "default" / "mouths.json").read_text())
"""The portraits' mouths labelled by eye (teeth or closed; `generator/teeth.py`'s calibration
and the held-out test set)."""

SETS = ("test", "everyday", "fs2k")
MEASURES = ("eye aspect ratio", "mouth width / face width", "upper lip thickness (IOD)",
            "lower lip thickness (IOD)", "brow to eye (IOD)", "face width / height")


def _face(points: np.ndarray, lm: np.ndarray) -> np.ndarray:
    """Points in the face's axes (eyes level, one IOD a unit), from the photo's landmarks."""
    from pictoon.generator.hair_model import to_face
    from pictoon.generator.line_template import FaceFrame

    return to_face(FaceFrame.of(lm), points)


def _extent(p: np.ndarray, axis: int) -> float:
    """The spread of points `p` (n, 2) along `axis`."""
    return float(p[:, axis].max() - p[:, axis].min())


def photo_measures(lm: np.ndarray) -> list[float]:
    """`MEASURES` of the photo, read off its 68 landmarks `lm` (68, 2)."""
    f = _face(lm, lm)
    eyes = [f[36:42], f[42:48]]
    ear = np.mean([_extent(e, 1) / _extent(e, 0) for e in eyes])
    mouth = _extent(f[48:60], 0) / _extent(f[0:17], 0)
    upper = f[61:64, 1].mean() - f[50:53, 1].mean()
    lower = f[56:59, 1].mean() - f[65:68, 1].mean()
    brow = np.mean([f[37:39, 1].mean() - f[17:22, 1].mean(),
                    f[43:45, 1].mean() - f[22:27, 1].mean()])
    shape = _extent(f[0:17], 0) / (f[8, 1] - f[17:27, 1].min())
    return [ear, mouth, upper, lower, brow, shape]


def cartoon_measures(cartoon) -> list[float]:
    """`MEASURES` of `cartoon`'s drawn lines (sampled densely), in its landmarks' face axes."""
    from pictoon.protocol.geometry import catmull_rom

    lm = cartoon.landmarks

    def line(part: str, name: str) -> np.ndarray:
        ln = cartoon.parts[part].line(name)
        return _face(catmull_rom(ln.points, ln.closed, 16), lm)

    ears = []
    for side in ("eye_left", "eye_right"):
        lids = np.vstack([line(side, "upper_lid"), line(side, "lower_lid")])
        ears.append(_extent(lids, 1) / _extent(lids, 0))
    top, mid, inner, bottom = (line("mouth", n) for n in ("upper_lip", "lip_line", "inner_lower",
                                                          "lower_lip"))
    centre = top[:, 0].mean()
    near = lambda p: p[np.abs(p[:, 0] - centre) < 0.1 * _extent(top, 0)]  # noqa: E731
    upper = near(mid)[:, 1].mean() - near(top)[:, 1].min()
    lower = near(bottom)[:, 1].max() - near(inner)[:, 1].mean()  # an open mouth's gap is no lip
    contour = line("face", "contour")
    mouth = _extent(top, 0) / _extent(contour, 0)
    brows = [line(b, "brow") for b in ("brow_left", "brow_right")]
    lids = [line(e, "upper_lid") for e in ("eye_left", "eye_right")]
    brow = np.mean([lid[:, 1].min() - b[:, 1].mean() for b, lid in zip(brows, lids)])
    brow_top = min(b[:, 1].min() for b in brows)
    shape = _extent(contour, 0) / (contour[:, 1].max() - brow_top)
    return [float(np.mean(ears)), mouth, upper, lower, brow, shape]


def mouth_measures(cartoon, name: str | None) -> list[float]:
    """The mouth's state: photo's inner gap (landmarks), the drawn mouth's, whether it is drawn
    open and with teeth, and the eye's label (1 teeth, 0 closed) for test portrait `name`
    (NaN for None: a photo of another set, unlabelled)."""
    from pictoon.protocol import mouth as m

    mouth = cartoon.parts["mouth"]
    drawn = float(m.inner_gaps(mouth.lip).mean())
    teeth = bool(cartoon.meta.get(m.PHOTO_MOUTH, {}).get("teeth"))
    return [float(m.inner_gaps(cartoon.landmarks[48:68]).mean()), drawn, float(drawn > 1e-6),
            float(teeth), float(MOUTHS["test"][name] == "teeth") if name else float("nan")]


@dataclass(frozen=True)
class Face:
    """One photo of a set: `rgb` (h, w, 3) uint8 as read (`scale` the shrink on reading),
    `group` the real photo it is (a synthetic variant's original, else its own name),
    `reference` (68, 2) landmarks found apart from the cartoonizer's run (the everyday set's
    `masks.json`: dlib's own HOG box, the same predictor) or None."""

    name: str
    rgb: np.ndarray
    scale: float
    group: str
    reference: np.ndarray | None = None


def faces(which: str) -> Iterator[Face]:
    """The photos of the set `which` (`SETS`), read one at a time."""
    from pictoon.generator.photo import load_photo

    if which == "test":
        for name in SPLIT["test"]:
            yield Face(name, *load_photo(PORTRAITS / f"{name}.jpg"), name)
    elif which == "everyday":
        sys.path.insert(0, str(ROOT / "tests"))
        import everyday

        for name in everyday.names():
            s = everyday.sample(name)
            group = next((v["of"] for v in everyday.manifest()["variants"] if v["name"] == name),
                         name)
            yield Face(name, s.rgb, 1.0, group, s.landmarks)
    else:
        from fs2k import pairs

        for p in pairs():
            if p.frontal:
                yield Face(p.name, *load_photo(p.photo), p.name)


@dataclass
class Rows:
    """A set's measurements, one row a face (`MEASURES` columns): the photo's landmarks
    (`photo`), the cartoon (`ours`), the template at its means (`baseline`), the reference
    landmarks where the set has them (`reference`, NaN rows where not), the mouth's state
    (`mouth`, `mouth_measures`' columns); `names`, `groups`, `refused` (name, why), and each
    face's photo and cartoon in `kept` when asked for (the contact sheet)."""

    names: list[str] = field(default_factory=list)
    groups: list[str] = field(default_factory=list)
    photo: list[list[float]] = field(default_factory=list)
    ours: list[list[float]] = field(default_factory=list)
    baseline: list[list[float]] = field(default_factory=list)
    reference: list[list[float]] = field(default_factory=list)
    mouth: list[list[float]] = field(default_factory=list)
    refused: list[tuple[str, str]] = field(default_factory=list)
    kept: dict[str, tuple[np.ndarray, Any]] = field(default_factory=dict)

    def array(self, key: str) -> np.ndarray:
        """The rows of `key` (`photo`, `ours`, ...) as an (n faces, columns) float array."""
        return np.array(getattr(self, key), float)


def measure(which: str, keep: bool = False) -> Rows:
    """Cartoonize every photo of the set `which` with the default style and measure photo,
    cartoon and baseline; `keep` keeps each photo and cartoon (for the contact sheet)."""
    from dataclasses import replace

    from pictoon.generator import align, line_template
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.face import interocular

    style = resolve_style(None)
    cz = Cartoonizer(style)
    priors = style.template_priors
    out = Rows()
    for k, face in enumerate(faces(which)):
        print(f"\r  {which}: {k + 1} photos", end="", file=sys.stderr, flush=True)
        try:
            res = cz(face.rgb, face.scale)
        except PictoonError as e:
            out.refused.append((face.name, str(e)))
            continue
        lm = res.cartoon.landmarks
        plain = line_template.warp_parts(
            priors.parts(), lambda q, at=res.face.points: style.aligner.points_to_photo(q, at),
            interocular(res.face.points) / align.IOD)
        base = replace(res.cartoon, parts={**res.cartoon.parts, **plain})
        out.names.append(face.name)
        out.groups.append(face.group)
        out.photo.append(photo_measures(lm))
        out.ours.append(cartoon_measures(res.cartoon))
        out.baseline.append(cartoon_measures(base))
        out.reference.append(photo_measures(face.reference) if face.reference is not None
                             else [np.nan] * len(MEASURES))
        out.mouth.append(mouth_measures(res.cartoon, face.name if which == "test" else None))
        if keep:
            out.kept[face.name] = (face.rgb, res.cartoon)
    print(file=sys.stderr)
    return out


def pearson(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson r of the paired values `x`, `y` (n,); NaN where either is constant."""
    if np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def bootstrap(x: np.ndarray, y: np.ndarray, groups: list[str], n: int = 2000,
              seed: int = 0) -> tuple[float, float]:
    """The 95 % percentile interval of `pearson(x, y)` (each (n faces,)) over `n` resamples of
    the faces' `groups` with replacement: a synthetic variant is drawn with its original, so
    near-copies do not count as independent faces."""
    rng = np.random.default_rng(seed)
    names = sorted(set(groups))
    members = [np.flatnonzero(np.array(groups) == g) for g in names]
    rs = []
    for _ in range(n):
        idx = np.concatenate([members[i] for i in rng.integers(0, len(names), len(names))])
        rs.append(pearson(x[idx], y[idx]))
    lo, hi = np.nanpercentile(rs, [2.5, 97.5])
    return float(lo), float(hi)


def plot(rows: Rows, title: str, path: Path) -> None:
    """The photo-vs-cartoon scatter of each measure (cartoon and template at its means), titled
    `title`, written to `path` (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    photo, ours, base = rows.array("photo"), rows.array("ours"), rows.array("baseline")
    fig, axes = plt.subplots(2, 3, figsize=(11, 7))
    for i, ax in enumerate(axes.ravel()):
        x = photo[:, i]
        ax.scatter(x, base[:, i], s=14, c="#bbbbbb",
                   label=f"template at its means, r {pearson(x, base[:, i]):.2f}")
        ax.scatter(x, ours[:, i], s=16, c="#c0392b", label=f"cartoon, r {pearson(x, ours[:, i]):.2f}")
        ax.set_title(MEASURES[i], fontsize=10)
        ax.set_xlabel("photo (landmarks)", fontsize=8)
        ax.set_ylabel("cartoon", fontsize=8)
        ax.legend(fontsize=7, loc="upper left")
        ax.tick_params(labelsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    from pictoon.protocol.atomic import atomic_path

    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=110, format="png")


TITLES = {"test": "held-out test portraits", "everyday": "everyday test photos",
          "fs2k": "FS2K frontal photos (development, research use)"}


def report_r(which: str, rows: Rows) -> None:
    """Print the set's Pearson r per measure: cartoon (with its bootstrap interval), template
    at its means, and the reference landmarks where the set has them."""
    photo, ours, base, ref = (rows.array(k) for k in ("photo", "ours", "baseline", "reference"))
    n, groups = len(rows.names), len(set(rows.groups))
    has_ref = not np.isnan(ref).all()
    print(f"\n== Likeness: Pearson r, cartoon vs photo, {TITLES[which]}: n {n} faces"
          + (f" ({groups} real photos)" if groups != n else "")
          + (f", {len(rows.refused)} refused" if rows.refused else "") + " (target >= 0.8 each)")
    print(f"  {'measure':28s} {'cartoon':>8s} {'95 % interval':>14s} {'template at means':>18s}"
          + (f" {'vs reference lm':>16s}" if has_ref else ""))
    for i, m in enumerate(MEASURES):
        r = pearson(photo[:, i], ours[:, i])
        lo, hi = bootstrap(photo[:, i], ours[:, i], rows.groups)
        extra = f" {pearson(ref[:, i], ours[:, i]):16.2f}" if has_ref else ""
        print(f"  {m:28s} {r:8.2f} {f'{lo:.2f}-{hi:.2f}':>14s} "
              f"{pearson(photo[:, i], base[:, i]):18.2f}{extra}   {'met' if r >= 0.8 else 'NOT met'}")
    for name, why in rows.refused:
        print(f"  refused: {name}: {why}")


def report_faces(rows: Rows) -> None:
    """Print each face's measures, photo | cartoon (a small set's r is read off these)."""
    photo, ours = rows.array("photo"), rows.array("ours")
    short = ("eye", "mouth/face", "upper", "lower", "brow-eye", "face w/h")
    print(f"  {'photo | cartoon':18s}" + "".join(f"{s:>15s}" for s in short))
    for k, name in enumerate(rows.names):
        print(f"  {name:18s}" + "".join(f"{f'{a:.3f} | {b:.3f}':>15s}"
                                        for a, b in zip(photo[k], ours[k])))


def report_mouths(rows: Rows) -> None:
    """Print the mouth's state against the eye's labels (the test portraits) and the inner-lip
    gap's r."""
    names, mouths = rows.names, rows.array("mouth")
    n = len(names)
    if not np.isnan(mouths[:, 4]).any():
        eye, opened, teeth = mouths[:, 4] > 0, mouths[:, 2] > 0, mouths[:, 3] > 0
        print(f"\n== The mouth as the photo shows it, {n} held-out portraits labelled by eye "
              f"({int(eye.sum())} teeth, {int((~eye).sum())} closed)")
        print(f"  drawn open where the eye sees lips apart   {int((opened == eye).sum())}/{n}   "
              f"(the closed rest mouth of before: {int((~eye).sum())}/{n})")
        print(f"  teeth drawn where the eye sees teeth       {int((teeth == eye).sum())}/{n}   "
              f"(before: {int((~eye).sum())}/{n}); missed {int((eye & ~teeth).sum())}, "
              f"false {int((teeth & ~eye).sum())}")
        print("  disagreeing: " + ", ".join(
            f"{name} ({'teeth' if e else 'closed'} by eye, drawn {'open' if o else 'closed'}"
            f"{' with teeth' if t else ''})" for name, e, o, t in zip(names, eye, opened, teeth)
            if t != e or o != e))
    print(f"  inner-lip gap, cartoon vs photo landmarks  r {pearson(mouths[:, 0], mouths[:, 1]):.2f}"
          f"   ({n} faces; before: the mouth was always closed, gap 0, no correlation)")


def _outside_repo(path: Path) -> bool:
    """Whether `path` lies outside this repository (where FS2K's pictures may go)."""
    return not path.resolve().is_relative_to(ROOT)


def main() -> int:
    """Measure the chosen sets, print their figures, write the plot and the contact sheet."""
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--set", nargs="+", default=["test"], choices=SETS, dest="sets",
                   help="the sets to measure (default: test)")
    p.add_argument("--plot", type=Path, help="write the first set's scatter plots (PNG)")
    p.add_argument("--sheet", type=Path,
                   help="write the contact sheet of the faces that differ most (JPEG or PNG)")
    p.add_argument("--faces", action="store_true", help="print every face's measures")
    args = p.parse_args()
    if "fs2k" in args.sets:
        for path in (args.plot, args.sheet):
            if path is not None and not _outside_repo(path):
                print(f"bench_likeness.py: {path}: FS2K is research use, its pictures go outside "
                      "the repository (e.g. /tmp)", file=sys.stderr)
                return 2
    measured = {}
    for which in args.sets:
        rows = measure(which, keep=args.sheet is not None)
        measured[which] = rows
        report_r(which, rows)
        if args.faces:
            report_faces(rows)
        report_mouths(rows)
    if args.plot:
        which = args.sets[0]
        plot(measured[which], f"{len(measured[which].names)} {TITLES[which]}: the cartoon's "
             "measurements against the photo's", args.plot)
        print(f"  plot: {args.plot}")
    if args.sheet:
        from likeness_sheet import sheet

        sheet(measured, args.sheet)
        print(f"  sheet: {args.sheet}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
