"""How near the cartoon's fills stay to the person's colours under everyday light (issue #12).

    .venv/bin/python bench/bench_colours.py --set train [--seed 1]        # calibration
    .venv/bin/python bench/bench_colours.py --set test --seed 2 --sheet /tmp/colours.png
    .venv/bin/python bench/bench_colours.py --set everyday [--colours-from REV]   # REV's colours.py
    .venv/bin/python bench/bench_colours.py --set fs2k --hues --against HEAD~1   # hair's hue

Each portrait is seen under the everyday lights of `tests/photo_light.py` (dark, very dark and
noisy, bright, very bright, tungsten, shade, fluorescent, two gammas, a dim tungsten room; the
strengths drawn by `--seed`), built here at run time and not kept. Each photo goes through the
cartoon's own steps (landmarks, segmentation, `photo_colours`); its skin, hair and beard fills are
compared, as CIE Delta E 2000, with the fills today's code gives the *original* photo: before
(today's code, no correction) and after (`light.measure`'s correction). The originals' own
shift is reported too (a good photo should keep its fills), and the skin across skin tones
(the portraits' thirds by the original's skin lightness). `--set everyday` compares each
variant of the everyday test photos with its real photo. `--sheet` draws photo | before | after
(the original's cartoon in the `colour` theme with each fill) for the `--sheet-names` portraits
under a few lights, or (`--set everyday`) for every everyday photo, its head cropped.

`--hues` counts the photos whose hair lies past natural hair's hue (`colours.HUE_MOST`) and the
dark fills of olive hue, and lists the fills that change (with `--sheet`: photo | each version's
fills on its cartoon, for the changed photos or the `--sheet-names`). `--against REV` puts REV's
`generator/colours.py` beside this tree's on the same segmentations and light (before | after),
for `--hues` and `--looks`; `--set fs2k` (research use: figures only, nothing kept) is the FS2K
photos, development like `train`.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import types
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
from sheets import grid, write  # noqa: E402

import photo_light  # noqa: E402  (tests/)
from pictoon.generator import colours, facial_hair, hair_mask, light  # noqa: E402
from pictoon.generator.landmarks import default_detector  # noqa: E402
from pictoon.generator.style import resolve_style  # noqa: E402

NONE = light.Correction()


def hex_lab(colour: str) -> np.ndarray:
    """CIE Lab of `#rrggbb`."""
    c = np.array([[[int(colour[i:i + 2], 16) for i in (1, 3, 5)]]], np.float32) / 255
    return cv2.cvtColor(c, cv2.COLOR_RGB2LAB)[0, 0].astype(float)


def delta_e(a: str | None, b: str | None) -> float:
    """CIE Delta E 2000 between two `#rrggbb` (nan where either is missing)."""
    from skimage.color import deltaE_ciede2000

    if a is None or b is None:
        return float("nan")
    return float(deltaE_ciede2000(hex_lab(a), hex_lab(b)))


class Fills:
    """The fills of photos by the cartoon's own steps, before and after the correction."""

    def __init__(self, module: types.ModuleType = colours) -> None:
        """`module`: the `colours` module whose `photo_colours` samples (`colours_of`)."""
        self.model, self.detector = resolve_style(None).hair_model, default_detector()
        self.colours = module

    def __call__(self, rgb: np.ndarray) -> tuple[dict, dict] | None:
        """(before, after) fills of `rgb`, or None where no face is found."""
        try:
            lm = self.detector.find(rgb).points
        except Exception:  # the detector's refusals: counted as a lost photo
            return None
        seg = hair_mask.segment(rgb, lm, self.model)
        found = facial_hair.find(rgb, lm)
        fills = []
        for correction in (NONE, light.measure(rgb, lm)):
            got = self.colours.photo_colours(rgb, seg, lm, correction)
            beard = facial_hair.beard_colour(rgb, found, lm, correction)
            fills.append(got | ({"beard": beard} if got and beard else {}))
        return fills[0], fills[1]


def portrait_rows(names: list[str], seed: int, fills: Fills) -> list[dict]:
    """One row per portrait and light: its fills and the reference (today's on the original)."""
    from gen_fixtures import rgb

    rows = []
    for name in names:
        photo = rgb(name)
        ref = fills(photo)
        if ref is None:
            continue
        rows.append(dict(name=name, light="original", ref=ref[0], before=ref[0], after=ref[1]))
        for lt in photo_light.variants(seed):
            got = fills(lt.apply(photo))
            rows.append(dict(name=name, light=lt.name, ref=ref[0],
                             before=None if got is None else got[0],
                             after=None if got is None else got[1]))
    return rows


def everyday_rows(fills: Fills) -> list[dict]:
    """One row per everyday photo and variant, the variant against its real photo."""
    import everyday

    m = everyday.manifest()
    refs = {p["name"]: fills(everyday.sample(p["name"]).rgb) for p in m["photos"]}
    rows = []
    for name, ref in refs.items():
        if ref is not None:
            rows.append(dict(name=name, light="original", ref=ref[0], before=ref[0], after=ref[1]))
    for v in m["variants"]:
        ref = refs.get(v["of"])
        if ref is None:
            continue
        got = fills(everyday.sample(v["name"]).rgb)
        rows.append(dict(name=v["name"], light=v["name"], ref=ref[0],
                         before=None if got is None else got[0],
                         after=None if got is None else got[1]))
    return rows


def _stats(values: list[float]) -> str:
    v = [x for x in values if x == x]
    if not v:
        return "      -      "
    return f"{statistics.median(v):5.1f} / {np.percentile(v, 90):5.1f}"


PARTS = ("skin", "hair", "beard")
"""The fills compared (a beard only where the face has facial hair)."""


def report(rows: list[dict]) -> None:
    """Delta E 2000 median / p90 per light and in all, per fill of `PARTS`, before and after."""
    lights = list(dict.fromkeys(r["light"] for r in rows))
    print(f"{'light':16s} {'n':>3s}  " + "  ".join(f"{p + ' ' + w:>13s}" for p in PARTS
                                                 for w in ("before", "after")) + "  lost")
    for group in lights + ["all variants"]:
        sel = [r for r in rows if (r["light"] == group) or (group == "all variants"
                                                              and r["light"] != "original")]
        lost = sum(r["before"] is None for r in sel)
        cols = []
        for part in PARTS:
            for when in ("before", "after"):
                cols.append(_stats([delta_e(r["ref"].get(part), (r[when] or {}).get(part))
                                    for r in sel]))
        print(f"{group:16s} {len(sel):3d}  " + "  ".join(cols) + f"  {lost}")


def tones(rows: list[dict]) -> None:
    """The skin by thirds of the originals' skin lightness: Delta E and the lightness shift."""
    ref_l = {r["name"]: hex_lab(r["ref"]["skin"])[0] for r in rows
             if r["light"] == "original" and "skin" in r["ref"]}
    cuts = np.percentile(list(ref_l.values()), [100 / 3, 200 / 3])
    print(f"\nskin tones (original's skin fill L; thirds at {cuts[0]:.1f}, {cuts[1]:.1f}):")
    for i, label in enumerate(("darkest third", "middle third", "lightest third")):
        names = {n for n, lum in ref_l.items() if np.searchsorted(cuts, lum) == i}
        sel = [r for r in rows if r["name"] in names and r["light"] != "original" and r["before"]]
        if not sel:  # a short `--limit` run
            continue
        for when in ("before", "after"):
            de = [delta_e(r["ref"].get("skin"), r[when].get("skin")) for r in sel]
            dl = [hex_lab(r[when]["skin"])[0] - ref_l[r["name"]] for r in sel if "skin" in r[when]]
            print(f"  {label:15s} {when:6s} n={len(sel):3d}  dE {_stats(de)}  "
                  f"L shift median {statistics.median(dl):+5.1f}  p10 {np.percentile(dl, 10):+5.1f}"
                  f"  p90 {np.percentile(dl, 90):+5.1f}")
        orig = [delta_e(r["ref"].get("skin"), r["after"].get("skin")) for r in rows
                if r["name"] in names and r["light"] == "original"]
        print(f"  {label:15s} original after: dE {_stats(orig)}")


SHEET_LIGHTS = ("original", "very-dark", "very-bright", "shade", "dim-tungsten")
"""The lights the sheet shows of each portrait."""


def sheet(path: str, photos: list[list[np.ndarray]], fills: Fills) -> None:
    """photo | before | after for every photo of each row of `photos` (a row: one person, its
    original first, whose cartoon is repainted with each photo's fills, so only colours differ)."""
    from dataclasses import replace

    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.render import render_image

    make = Cartoonizer(resolve_style(None))
    cells = []
    for row in photos:
        cartoon = make(row[0]).cartoon
        for shown in row:
            got = fills(shown)
            cell = [shown]
            for k in (0, 1):
                c = replace(cartoon, meta={**cartoon.meta, "colours": {} if got is None else got[k]})
                cell.append(cv2.resize(render_image(c, None, "ink", "colour"), row[0].shape[1::-1]))
            cells.append(np.hstack(cell))
    write(path, grid(cells, max(len(r) for r in photos)), scale=0.5)


def portrait_sheet(path: str, names: list[str], seed: int, fills: Fills) -> None:
    """The sheet of `names` under the `SHEET_LIGHTS` of `seed`."""
    from gen_fixtures import rgb

    lights = [photo_light.Light("original")] + photo_light.variants(seed)
    shown = [lt for lt in lights if lt.name in SHEET_LIGHTS]
    sheet(path, [[lt.apply(rgb(n)) for lt in shown] for n in names], fills)


def everyday_sheet(path: str, fills: Fills) -> None:
    """The sheet of the everyday photos: each real photo (cropped to its head) alone, in rows."""
    import everyday

    cells = []
    for n in everyday.names():
        s = everyday.sample(n)
        lm = s.landmarks
        c, iod = lm[27:36].mean(0), float(np.linalg.norm(lm[36:42].mean(0) - lm[42:48].mean(0)))
        x0, y0 = (max(0, int(v - 2.2 * iod)) for v in c)
        box = s.rgb[y0:int(c[1] + 2.2 * iod), x0:int(c[0] + 2.2 * iod)]
        cells.append([cv2.resize(box, (220, 220), interpolation=cv2.INTER_AREA)])
    sheet(path, cells, fills)


LOOKS = {"train": {"H000067": 90, "B000611": 80, "G000566": 85, "B001285": 80, "B001276": 80},
         "test": {"A000361": 85, "B000711": 80, "B001258": 80, "B001289": 90, "D000388": 90,
                  "G000021": 80, "G000445": 75, "G000563": 90},
         "everyday": {"astronaut": 75, "grid-brbk7n": 75, "grid-lbax4n": 70, "grid-lrwp9a": 70,
                      "grid-sbia1a": 60}}
"""How the hair looks, picked by eye: for each photo whose hair is blond, grey or white (and the
everyday photos' light-brown heads), the band of its hair's lightness percentiles (+-5) whose
median colour, as a swatch beside the photo, matched the hair (bald crowns whose mask is
skin and a cap's mix of cloth and hair left out)."""


def look_rows(which: str, fills: Fills, versions: dict[str, types.ModuleType]) -> list[dict]:
    """Per photo of `LOOKS[which]`: its hair's look (the picked band's median Lab, of the mask
    less its outline's mixed pixels, as the bands were picked) and each version's hair fill."""
    from pictoon.generator.line_template import FaceFrame

    photos = dict(set_photos(which))
    rows = []
    for name, band in LOOKS[which].items():
        photo = photos[name]
        lm = fills.detector.find(photo).points
        seg = hair_mask.segment(photo, lm, fills.model)
        correction = light.measure(photo, lm)
        pix = correction.lab(photo)[colours.inner(seg.hair, FaceFrame.of(lm))]
        lum = pix[:, 0]
        lo, hi = np.percentile(lum, [band - 5, min(100, band + 5)])
        look = np.median(pix[(lum >= lo) & (lum <= hi)], axis=0)
        rows.append(dict(name=name, band=band, look=colours.lab_hex(look),
                         median=float(np.median(lum)),
                         **{k: m.photo_colours(photo, seg, lm, correction)["hair"]
                            for k, m in versions.items()}))
    return rows


def report_looks(rows: list[dict], versions: list[str]) -> None:
    """Each photo's hair fill against the look, per version: Delta E 2000 and L difference."""
    print(f"{'photo':12s} {'band':>4s} {'med L':>5s} {'look L':>6s}  "
          + "  ".join(f"{k + ' dE / dL':>15s}" for k in versions))
    de: dict[str, list[float]] = {k: [] for k in versions}
    for r in rows:
        look = hex_lab(r["look"])
        cols = []
        for when in versions:
            de[when].append(delta_e(r["look"], r[when]))
            cols.append(f"{de[when][-1]:6.1f} / {hex_lab(r[when])[0] - look[0]:+5.1f}")
        print(f"{r['name']:12s} {r['band']:4d} {r['median']:5.1f} {look[0]:6.1f}  "
              + "  ".join(f"{c:>15s}" for c in cols))
    print(f"{'median dE':29s}" + "  ".join(f"{statistics.median(de[w]):15.1f}" for w in de))


def colours_of(rev: str | None) -> types.ModuleType:
    """`generator/colours.py` as it is at git revision `rev` (this tree's for None), loaded as a
    module of the installed package beside today's (its relative imports are today's)."""
    if rev is None:
        return colours
    text = subprocess.run(["git", "show", f"{rev}:generator/colours.py"], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout
    spec = importlib.util.spec_from_loader("pictoon.generator._colours_before", loader=None)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    module.__package__ = "pictoon.generator"
    exec(compile(text, f"{rev}:generator/colours.py", "exec"), module.__dict__)
    return module


def set_photos(which: str, limit: int = 0) -> list[tuple[str, np.ndarray]]:
    """(name, RGB photo) of a set: the portraits of `train` or `test`, the `everyday` photos,
    or the `fs2k` photos (read at run time, nothing kept)."""
    if which == "everyday":
        import everyday

        got = [(n, everyday.sample(n).rgb) for n in everyday.names()]
    elif which == "fs2k":
        from fs2k import pairs
        from PIL import Image

        got = [(p.name, np.asarray(Image.open(p.photo).convert("RGB"))) for p in pairs()]
    else:
        from gen_fixtures import HELD_OUT, TRAIN, rgb

        got = [(n, rgb(n)) for n in (TRAIN if which == "train" else HELD_OUT)]
    return got[: limit or None]


def hue_rows(which: str, fills: Fills, versions: dict[str, types.ModuleType],
             limit: int = 0) -> list[dict]:
    """Per photo with a hair fill: the photo's hair (the median Lab `photo_colours` samples) and
    each version's fill (`#rrggbb`), on the same segmentation and light."""
    from pictoon.generator.line_template import FaceFrame

    rows = []
    for name, photo in set_photos(which, limit):
        try:
            lm = fills.detector.find(photo).points
        except Exception:  # the detector's refusals
            continue
        seg = hair_mask.segment(photo, lm, fills.model)
        correction = light.measure(photo, lm)
        got = {k: m.photo_colours(photo, seg, lm, correction).get("hair")
               for k, m in versions.items()}
        if None in got.values():
            continue
        pix = correction.lab(photo)[colours.inner(seg.hair, FaceFrame.of(lm))]
        rows.append(dict(name=name, photo=np.median(pix, axis=0), **got))
    return rows


def _hue(lab: np.ndarray) -> float:
    return float(np.degrees(np.arctan2(lab[2], lab[1])))


def _olive(fill: np.ndarray) -> bool:
    """Whether a fill (Lab) is a dark hair's olive: under L 45, of clear colour (chroma 8 to
    `DYED`), its hue past natural dark hair's greenest (`HUE_MOST`'s first, + 2: a hex code's
    rounding)."""
    return bool(fill[0] < 45 and 8 <= np.hypot(fill[1], fill[2]) < colours.DYED
                and colours.HUE_MOST[0][1] + 2 < _hue(fill) <= 180)


def report_hues(rows: list[dict], versions: list[str]) -> None:
    """The photos whose hair lies past natural hair's hue (`HUE_MOST`), each version's olive
    fills (`_olive`), and every changed fill (Delta E 2000 from the first version's)."""
    (l0, h0), (l1, h1) = colours.HUE_MOST
    past = [r["name"] for r in rows if np.hypot(*r["photo"][1:]) < colours.DYED
            and np.interp(r["photo"][0], [l0, l1], [h0, h1]) < _hue(r["photo"]) <= 180]
    print(f"{len(rows)} photos with a hair fill; their hair past natural hair's hue: {len(past)}")
    for k in versions:
        olive = [r["name"] for r in rows if _olive(hex_lab(r[k]))]
        print(f"  {k:6s} olive fills: {len(olive)}  {' '.join(olive[:12])}")
    changed = [r for r in rows if len({r[k] for k in versions}) > 1]
    if len(versions) > 1:
        de = [delta_e(r[versions[0]], r[versions[-1]]) for r in changed]
        print(f"  fills changed: {len(changed)}, Delta E {versions[0]} -> {versions[-1]} median / p90 "
              f"{_stats(de)}, most {max(de, default=0):.1f}")
    for r in changed[:40]:
        print(f"    {r['name']:15s} hair L {r['photo'][0]:5.1f} hue {_hue(r['photo']):4.0f}  "
              + "  ".join(f"{k} {r[k]} (L {hex_lab(r[k])[0]:4.1f} hue {_hue(hex_lab(r[k])):4.0f})"
                          for k in versions))


def hue_sheet(path: str, which: str, names: list[str], fills: Fills,
              versions: dict[str, types.ModuleType]) -> None:
    """photo | each version's fills on the photo's cartoon (`colour` theme), its head cropped, for
    the photos `names` of the set `which` (never FS2K's: nothing of it is kept)."""
    from dataclasses import replace

    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.render import render_image

    make, photos, cells = Cartoonizer(resolve_style(None)), dict(set_photos(which)), []
    for name in names:
        photo = photos[name]
        cartoon = make(photo).cartoon
        lm = cartoon.landmarks
        seg = hair_mask.segment(photo, lm, fills.model)
        correction = light.measure(photo, lm)
        cell = [photo]
        for m in versions.values():
            got = m.photo_colours(photo, seg, lm, correction)
            c = replace(cartoon, meta={**cartoon.meta, "colours": {**cartoon.meta["colours"], **got}})
            cell.append(cv2.resize(render_image(c, None, "ink", "colour"), photo.shape[1::-1]))
        mid = lm[27:36].mean(0)
        iod = float(np.linalg.norm(lm[36:42].mean(0) - lm[42:48].mean(0)))
        pad, side = int(3 * iod), int(4.6 * iod)  # white past the photo's border: square crops
        x0, y0 = int(mid[0] - 2.3 * iod) + pad, int(mid[1] - 2.9 * iod) + pad  # the crown in
        crops = [cv2.copyMakeBorder(a, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=(255, 255, 255))
                 [y0:y0 + side, x0:x0 + side] for a in cell]
        cells.append(np.hstack([cv2.resize(a, (200, 200), interpolation=cv2.INTER_AREA) for a in crops]))
    write(path, grid(cells, 2))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--set", choices=("train", "test", "everyday", "fs2k"), default="train")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--limit", type=int, default=0, help="only the first N portraits")
    ap.add_argument("--sheet", help="write photo | before | after to this picture")
    ap.add_argument("--sheet-names", default="", help="comma-separated portraits for the sheet")
    ap.add_argument("--looks", action="store_true",
                    help="the hair fills of the set's light heads against how they look (LOOKS)")
    ap.add_argument("--hues", action="store_true",
                    help="the hair fills' hues against natural hair's (HUE_MOST)")
    ap.add_argument("--against", help="a git revision whose colours.py is run beside this tree's")
    ap.add_argument("--colours-from", metavar="REV",
                    help="the lights' table with REV's colours.py (run it and this tree's in turn)")
    a = ap.parse_args()
    from gen_fixtures import HELD_OUT, TRAIN

    fills = Fills(colours_of(a.colours_from) if a.colours_from else colours)
    versions = {"after": colours}
    if a.against:
        versions = {"before": colours_of(a.against), **versions}
    if a.hues:
        rows = hue_rows(a.set, fills, versions, a.limit)
        report_hues(rows, list(versions))
        if a.sheet and a.set != "fs2k":
            names = a.sheet_names.split(",") if a.sheet_names else [
                r["name"] for r in rows if len({r[k] for k in versions}) > 1]
            hue_sheet(a.sheet, a.set, names, fills, versions)
        return
    if a.set == "fs2k":
        sys.exit("--set fs2k is for --hues only")
    if a.looks:
        report_looks(look_rows(a.set, fills, versions), list(versions))
        return
    if a.set == "everyday":
        rows = everyday_rows(fills)
    else:
        names = TRAIN if a.set == "train" else HELD_OUT
        rows = portrait_rows(names[: a.limit or None], a.seed, fills)
    report(rows)
    if a.set != "everyday":
        tones(rows)
    if a.sheet and a.set == "everyday":
        everyday_sheet(a.sheet, fills)
    elif a.sheet:
        portrait_sheet(a.sheet, a.sheet_names.split(","), a.seed, fills)


if __name__ == "__main__":
    main()
