"""Does the cartoon carry what tells faces apart? Its measurements against the photo's.

    .venv/bin/python bench/bench_likeness.py [--plot docs/img/generator-likeness.png]

On the 40 held-out test portraits (never in the default style's training), each cartoon's
lines are measured and so is the photo (its 68 landmarks, found by dlib independently of the
lines): eye aspect ratio (height / width of the eye's outline), mouth width / face width,
upper and lower lip thickness and brow-to-eye distance (inter-ocular distances, IOD), face
width / height (brows to chin). All in the face's own axes (eyes level). Pearson r across the
faces, target >= 0.8 each (issue #12). Baseline in the same run: the style's template at
its prior means (and the style's mean lips) warped onto the same landmarks, i.e. the cartoon
without looking at the photo beyond its landmarks.

The cartoon is built on these same landmarks, so this measures how much of the face's
geometry survives into the lines, not agreement with an independent truth.

The mouth's state too: drawn open and with teeth where the eye saw lips apart and teeth
(`generator/training/default/mouths.json`, labels of the held-out portraits; the thresholds
were set on the calibration ones), and the drawn inner-lip gap against the photo's landmarks'.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"
SPLIT = json.loads((ROOT / "generator" / "training" / "default" / "portraits.json").read_text())
MOUTHS = json.loads((ROOT / "generator" / "training" / "default" / "mouths.json").read_text())
"""The portraits' mouths labelled by eye (teeth or closed; `generator/teeth.py`'s calibration
and the held-out test set)."""

MEASURES = ("eye aspect ratio", "mouth width / face width", "upper lip thickness (IOD)",
            "lower lip thickness (IOD)", "brow to eye (IOD)", "face width / height")


def _face(points: np.ndarray, lm: np.ndarray) -> np.ndarray:
    """Points in the face's axes (eyes level, one IOD a unit), from the photo's landmarks."""
    from pictoon.generator.hair import to_face
    from pictoon.generator.line_template import FaceFrame

    return to_face(FaceFrame.of(lm), points)


def _extent(p: np.ndarray, axis: int) -> float:
    return float(p[:, axis].max() - p[:, axis].min())


def photo_measures(lm: np.ndarray) -> list[float]:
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


def mouth_measures(cartoon, name: str) -> list[float]:
    """The mouth's state: photo's inner gap (landmarks), the drawn mouth's, whether it is drawn
    open and with teeth, and the eye's label (1 teeth, 0 closed) for portrait `name`."""
    from pictoon.protocol import mouth as m

    mouth = cartoon.parts["mouth"]
    drawn = float(m.inner_gaps(mouth.lip).mean())
    teeth = bool(cartoon.meta.get(m.PHOTO_MOUTH, {}).get("teeth"))
    return [float(m.inner_gaps(cartoon.landmarks[48:68]).mean()), drawn, float(drawn > 1e-6),
            float(teeth), float(MOUTHS["test"][name] == "teeth")]


def measure(names: list[str]) -> dict[str, np.ndarray]:
    from dataclasses import replace

    from pictoon.generator import align, line_template
    from pictoon.protocol.face import interocular
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style

    style = resolve_style(None)
    cz = Cartoonizer(style)
    priors = style.template_priors
    rows: dict[str, list] = {"photo": [], "ours": [], "baseline": [], "mouth": []}
    for k, name in enumerate(names):
        photo, scale = load_photo(PORTRAITS / f"{name}.jpg")
        res = cz(photo, scale)
        lm = res.cartoon.landmarks
        plain = line_template.warp_parts(
            priors.parts(), lambda q: style.aligner.points_to_photo(q, res.face.points),
            interocular(res.face.points) / align.IOD)
        base = replace(res.cartoon, parts={**res.cartoon.parts, **plain})
        rows["photo"].append(photo_measures(lm))
        rows["ours"].append(cartoon_measures(res.cartoon))
        rows["baseline"].append(cartoon_measures(base))
        rows["mouth"].append(mouth_measures(res.cartoon, name))
        print(f"\r  {k + 1}/{len(names)} portraits", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return {k: np.array(v) for k, v in rows.items()}


def plot(rows: dict[str, np.ndarray], r: dict[str, np.ndarray], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(11, 7))
    for i, ax in enumerate(axes.ravel()):
        x = rows["photo"][:, i]
        ax.scatter(x, rows["baseline"][:, i], s=14, c="#bbbbbb",
                   label=f"template at its means, r {r['baseline'][i]:.2f}")
        ax.scatter(x, rows["ours"][:, i], s=16, c="#c0392b",
                   label=f"cartoon, r {r['ours'][i]:.2f}")
        ax.set_title(MEASURES[i], fontsize=10)
        ax.set_xlabel("photo (landmarks)", fontsize=8)
        ax.set_ylabel("cartoon", fontsize=8)
        ax.legend(fontsize=7, loc="upper left")
        ax.tick_params(labelsize=7)
    fig.suptitle("40 held-out portraits: the cartoon's measurements against the photo's")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--plot", type=Path, help="write the scatter plots (PNG)")
    args = p.parse_args()
    names = SPLIT["test"]
    rows = measure(names)
    r = {k: np.array([np.corrcoef(rows["photo"][:, i], rows[k][:, i])[0, 1]
                      for i in range(len(MEASURES))]) for k in ("ours", "baseline")}
    print(f"\n== Likeness: Pearson r, cartoon vs photo, {len(names)} held-out portraits "
          "(target >= 0.8 each)")
    print(f"  {'measure':30s} {'cartoon':>8s} {'template at means':>18s}")
    for i, m in enumerate(MEASURES):
        print(f"  {m:30s} {r['ours'][i]:8.2f} {r['baseline'][i]:18.2f}"
              f"   {'met' if r['ours'][i] >= 0.8 else 'NOT met'}")
    mouths = rows["mouth"]
    eye, opened, teeth = mouths[:, 4] > 0, mouths[:, 2] > 0, mouths[:, 3] > 0
    n = len(names)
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
    gap_r = np.corrcoef(mouths[:, 0], mouths[:, 1])[0, 1]
    print(f"  inner-lip gap, cartoon vs photo landmarks  r {gap_r:.2f}   (before: the mouth was "
          "always closed, gap 0, no correlation)")
    if args.plot:
        plot(rows, r, args.plot)
        print(f"  plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
