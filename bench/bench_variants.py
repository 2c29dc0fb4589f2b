"""Robustness sweep: portraits made to look like the photos users take, cartoonized as the
command does (a file written, read by `load_photo`, cartoonized at its scale).

    .venv/bin/python bench/bench_variants.py --set train --set fs2k --sheet /tmp/variants.jpg
    .venv/bin/python bench/bench_variants.py --set test --against main     # before/after

Sets: `train` (the default style's 41 training portraits) and `fs2k` (40 frontal-flagged FS2K
photos of its training split; research use: its figures and pictures stay under /tmp) are the
development photos numbers are chosen on; `test` (the 40 held-out portraits) is only reported.
Each photo is first cartoonized as it is: its landmarks and its filled head above the chin are
the reference. Each variant is a transform of the photo with a known affine map (or none): the
variant's eye centres and mouth corners are compared with the reference's mapped through it
(mean of the four, in reference inter-ocular distances), and its filled head above the mapped
chin with the reference head mapped the same way (IoU). Per variant the table gives the
cartoon rate, the refusals with their message, placement median / p90 and head IoU median /
share >= 0.70, the hair kept (median share of the reference cartoon's hair fill the variant's
covers, and how many keep under half: a bald head has the hair's silhouette, so the IoU misses
hair lost); for two faces, which one was drawn and whether a note said so. `--against REV` runs
the sweep on REV and on this tree in two child processes at once (`revisions.export`)
and prints both tables.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import subprocess
import sys
import tempfile
import zlib
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
PORTRAITS = ROOT.parent / "shared" / "data" / "portraits"


@dataclass
class Made:
    """A variant's file (`data`, its `suffix`), the affine map (2, 3) from the source photo's
    pixels to the variant's upright pixels, and whether it mirrors (left and right swap)."""

    data: bytes
    suffix: str
    matrix: np.ndarray
    mirrored: bool = False


@dataclass
class Outcome:
    """One variant of one photo: refused (`error`), or its placement error and head IoU."""

    error: str = ""
    placement: float = float("nan")
    iou: float = float("nan")
    hair: float = float("nan")
    notes: list[str] = field(default_factory=list)
    took_other: bool = False


def jpeg(rgb: np.ndarray, quality: int = 92, exif: bytes | None = None) -> bytes:
    """`rgb` (h, w, 3) or gray (h, w) uint8 as JPEG bytes (with an `exif` block)."""
    from PIL import Image

    buf = io.BytesIO()
    kw = {"exif": exif} if exif else {}
    Image.fromarray(rgb).save(buf, "JPEG", quality=quality, **kw)
    return buf.getvalue()


def warp(rgb: np.ndarray, m: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """`rgb` moved by the affine `m` (2, 3) into a (w, h) = `size` canvas, edges replicated."""
    import cv2

    return cv2.warpAffine(rgb, m, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def frame(lm: np.ndarray) -> tuple[np.ndarray, float, float]:
    """The eyes' midpoint, the inter-ocular distance and the face's width (jaw 0 to 16)."""
    mid = (lm[36:42].mean(0) + lm[42:48].mean(0)) / 2
    iod = float(np.hypot(*(lm[42:48].mean(0) - lm[36:42].mean(0))))
    return mid, iod, float(np.hypot(*(lm[16] - lm[0])))


def scale_shift(k: float, t: tuple[float, float]) -> np.ndarray:
    return np.array([[k, 0, t[0]], [0, k, t[1]]], float)


def v_phone(rgb, lm, other, rng) -> Made:
    """A 12 Mpx phone photo (3000 x 4000), the face 15-25 % of the width, off-centre, JPEG q 60."""
    mid, _, fw = frame(lm)
    w, h = 3000, 4000
    k = rng.uniform(0.15, 0.25) * w / fw
    cx, cy = rng.uniform(0.3, 0.7) * w, rng.uniform(0.3, 0.45) * h
    m = scale_shift(k, (cx - k * mid[0], cy - k * mid[1]))
    return Made(jpeg(warp(rgb, m, (w, h)), 60), ".jpg", m)


def v_crown(rgb, lm, other, rng) -> Made:
    """The face filling the frame (its width 85 % of 900 px), the top edge 0.4 inter-ocular
    distances above the brows: the crown and most hair cut off."""
    mid, iod, fw = frame(lm)
    w = 900
    k = 0.85 * w / fw
    top = lm[17:27, 1].min() - 0.4 * iod
    m = scale_shift(k, (w / 2 - k * mid[0], -k * top))
    return Made(jpeg(warp(rgb, m, (w, int(1.25 * w)))), ".jpg", m)


def v_chin(rgb, lm, other, rng) -> Made:
    """The bottom edge halfway between the lower lip and the chin: the chin cut."""
    cut = int(lm[57, 1] + 0.5 * (lm[8, 1] - lm[57, 1]))
    return Made(jpeg(np.ascontiguousarray(rgb[:cut])), ".jpg", scale_shift(1, (0, 0)))


def v_bokeh(rgb, lm, other, rng) -> Made:
    """Portrait mode: outside the person (the segmentation model's mask, feathered) blurred
    with a Gaussian of 0.4 inter-ocular distances."""
    import cv2

    from pictoon.generator.person import head_box, segment_person

    _, iod, _ = frame(lm)
    p = cv2.GaussianBlur(segment_person(rgb, head_box(lm)), (0, 0), 0.05 * iod)[..., None]
    blur = cv2.GaussianBlur(rgb, (0, 0), 0.4 * iod)
    out = np.round(p * rgb + (1 - p) * blur).astype(np.uint8)
    return Made(jpeg(out), ".jpg", scale_shift(1, (0, 0)))


def v_side(rgb, lm, other, rng) -> Made:
    """Strong side light: the image-left half of the face 3x darker in linear light, a ramp
    0.3 inter-ocular distances wide across the face's midline."""
    mid, iod, _ = frame(lm)
    ex = (lm[42:48].mean(0) - lm[36:42].mean(0)) / iod
    ys, xs = np.mgrid[:rgb.shape[0], :rgb.shape[1]]
    t = ((np.stack([xs, ys], -1) - mid) @ ex) / (0.15 * iod)
    gain = (1 / 3 + 2 / 3 / (1 + np.exp(-t)))[..., None]
    lin = (rgb / 255.0) ** 2.2 * gain
    return Made(jpeg(np.round(255 * lin ** (1 / 2.2)).astype(np.uint8)), ".jpg", scale_shift(1, (0, 0)))


def v_grey(rgb, lm, other, rng) -> Made:
    """A greyscale photo (a one-channel JPEG)."""
    g = np.round(rgb @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)
    return Made(jpeg(g), ".jpg", scale_shift(1, (0, 0)))


def v_mirror(rgb, lm, other, rng) -> Made:
    """A mirrored selfie."""
    w = rgb.shape[1]
    return Made(jpeg(np.ascontiguousarray(rgb[:, ::-1])), ".jpg",
                np.array([[-1, 0, w - 1], [0, 1, 0]], float), mirrored=True)


def smaller(lm: np.ndarray, other: tuple[np.ndarray, float], k: float = 0.8) -> np.ndarray:
    """The other photo scaled so its face is `k` times as large as the one with `lm` (68, 2):
    `other` is its RGB (h, w, 3) and eye distance."""
    import cv2

    f = k * frame(lm)[1] / other[1]
    return cv2.resize(other[0], None, fx=f, fy=f, interpolation=cv2.INTER_AREA)


def v_two(rgb, lm, other, rng) -> Made:
    """Two photos joined side by side, the other person's face 0.8 times as large, on the
    right, bottoms aligned."""
    import cv2

    h = rgb.shape[0]
    o = smaller(lm, other)[-h:]
    o = cv2.copyMakeBorder(o, h - o.shape[0], 0, 0, 0, cv2.BORDER_REPLICATE)
    return Made(jpeg(np.hstack([rgb, o])), ".jpg", scale_shift(1, (0, 0)))


def v_q15(rgb, lm, other, rng) -> Made:
    """Heavy JPEG compression, quality 15."""
    return Made(jpeg(rgb, 15), ".jpg", scale_shift(1, (0, 0)))


def v_group(rgb, lm, other, rng) -> Made:
    """A wide group-like shot (1920 x 1080): the face 30 px between the eyes, between two
    copies of another photo, its face 0.8 times as large."""
    mid, iod, _ = frame(lm)
    w, h = 1920, 1080
    k = 30.0 / iod
    m = scale_shift(k, (w / 2 - k * mid[0], 0.4 * h - k * mid[1]))
    out = warp(rgb, m, (w, h))
    o = smaller(lm * k, other)
    oh, ow = o.shape[:2]
    y = int(0.4 * h - 0.45 * oh)
    for x in (int(w / 2 - k * mid[0] - 1.2 * ow), int(w / 2 + k * (rgb.shape[1] - mid[0]) + 0.2 * ow)):
        out[max(y, 0):y + oh, max(x, 0):x + ow] = o[max(-y, 0):h - y, max(-x, 0):w - x]
    return Made(jpeg(out, 85), ".jpg", m)


def v_rolled(rgb, lm, other, rng) -> Made:
    """The head rolled by 12-18 degrees either way about the eyes' midpoint."""
    import cv2

    mid, _, _ = frame(lm)
    angle = rng.choice([-1, 1]) * rng.uniform(12, 18)
    m = cv2.getRotationMatrix2D((float(mid[0]), float(mid[1])), float(angle), 1.0)
    return Made(jpeg(warp(rgb, m, rgb.shape[1::-1])), ".jpg", m)


def v_exif(rgb, lm, other, rng) -> Made:
    """A phone JPEG stored sideways or upside down with its EXIF orientation (6, 8 or 3)."""
    from PIL import Image

    tag = int(rng.choice([6, 8, 3]))
    stored = {6: np.rot90(rgb, 1), 8: np.rot90(rgb, -1), 3: rgb[::-1, ::-1]}[tag]
    exif = Image.Exif()
    exif[0x0112] = tag
    return Made(jpeg(np.ascontiguousarray(stored), 90, exif.tobytes()), ".jpg", scale_shift(1, (0, 0)))


VARIANTS: dict[str, Callable] = {
    "phone-12mpx": v_phone, "crown-cut": v_crown, "chin-cut": v_chin, "portrait-blur": v_bokeh,
    "side-light": v_side, "greyscale": v_grey, "mirrored": v_mirror, "two-people": v_two,
    "jpeg-q15": v_q15, "group-wide": v_group, "rolled": v_rolled, "exif-rotated": v_exif,
}


def photo_files(which: str) -> list[Path]:
    """The photos of a set: `train`, `test` (portraits.json) or `fs2k` (40 frontal-flagged
    photos of bench/fs2k.py's training split, evenly spread)."""
    if which == "fs2k":
        import fs2k

        train = [p for p in fs2k.split(fs2k.pairs())[0] if p.frontal]
        return [train[round(i * len(train) / 40)].photo for i in range(40)]
    lists = json.loads((ROOT / "generator" / "training" / "default" / "portraits.json").read_text())
    return [PORTRAITS / f"{pid}.jpg" for pid in lists[which]]


MIRROR = np.r_[16:-1:-1, 26:21:-1, 21:16:-1, 27:31, 35:30:-1, 45:41:-1, 47, 46, 39:35:-1, 41, 40,
                54:47:-1, 59:54:-1, 64:59:-1, 67:64:-1]
"""The iBUG index of each landmark's mirror image (left and right swap)."""


def mapped(ref: np.ndarray, made: Made) -> np.ndarray:
    """The reference landmarks `ref` (68, 2) where the variant `made` puts them, renumbered
    after a mirror."""
    p = ref @ made.matrix[:, :2].T + made.matrix[:, 2]
    return p[MIRROR] if made.mirrored else p


def placement(lm: np.ndarray, ref: np.ndarray, made: Made) -> float:
    """Mean distance of the eye centres and mouth corners of `lm` (68, 2) from the reference's
    `ref` mapped by `made`, in the mapped reference's inter-ocular distances."""
    want = mapped(ref, made)
    pts = lambda p: np.array([p[36:42].mean(0), p[42:48].mean(0), p[48], p[54]])  # noqa: E731
    return float(np.hypot(*(pts(lm) - pts(want)).T).mean() / frame(want)[1])


def head(cartoon, lm: np.ndarray, kinds: tuple[str, ...] = ("skin", "hair", "headwear")
         ) -> np.ndarray:
    """The cartoon's fills of `kinds` (its filled head; `("hair",)`: its hair) above the chin of
    `lm` (68, 2): (h, w) bool."""
    from gen_b_fixtures import above_chin, filled

    return filled(cartoon, kinds) & above_chin((cartoon.height, cartoon.width), lm)


def head_iou(cartoon, ref_head: np.ndarray, ref_lm: np.ndarray, made: Made) -> float:
    """IoU of the variant cartoon's head with the reference head (h, w) bool mapped by `made`."""
    import cv2

    moved = cv2.warpAffine(ref_head.astype(np.uint8), made.matrix, (cartoon.width, cartoon.height),
                           flags=cv2.INTER_NEAREST, borderValue=0).astype(bool)
    got = head(cartoon, mapped(ref_lm, made))
    return float((got & moved).sum() / max((got | moved).sum(), 1))


def hair_kept(cartoon, ref_hair: np.ndarray, ref_lm: np.ndarray, made: Made) -> float:
    """The share of the reference cartoon's hair fill above the chin (h, w) bool, mapped by `made`,
    that the variant cartoon's hair fill covers (NaN where the reference has no hair): a bald
    head has the hair's silhouette too, so the head IoU misses hair lost."""
    import cv2

    moved = cv2.warpAffine(ref_hair.astype(np.uint8), made.matrix, (cartoon.width, cartoon.height),
                           flags=cv2.INTER_NEAREST, borderValue=0).astype(bool)
    if not moved.any():
        return float("nan")
    return float((head(cartoon, mapped(ref_lm, made), ("hair",)) & moved).sum() / moved.sum())


def sweep(sets: list[str], names: list[str], limit: int, sheet: str | None) -> dict:
    """Every variant of every photo of `sets`: {variant: [Outcome...]}, and the refused originals."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError

    make = Cartoonizer(resolve_style(None))
    files = [f for s in sets for f in photo_files(s)[:limit or None]]
    out: dict[str, list[Outcome]] = {n: [] for n in names}
    cells: dict[str, list] = {n: [] for n in names}
    refused = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, path in enumerate(files):
            rgb, _ = load_photo(path)
            try:
                ref = make(rgb).cartoon
            except PictoonError as e:
                refused.append(f"{path.name}: {e}")
                continue
            ref_lm = ref.landmarks
            ref_head = head(ref, ref_lm)
            ref_hair = head(ref, ref_lm, ("hair",))
            o_rgb = load_photo(files[(i + 7) % len(files)])[0]
            try:
                other = (o_rgb, make.detector.find(o_rgb).interocular)
            except PictoonError:
                other = (o_rgb, frame(ref_lm)[1])
            for n in names:
                rng = np.random.default_rng(zlib.crc32(f"{path.name} {n}".encode()))
                made = VARIANTS[n](rgb, ref_lm, other, rng)
                f = Path(tmp) / f"v{made.suffix}"
                f.write_bytes(made.data)
                o = Outcome()
                try:
                    photo, scale = load_photo(f)
                    res = make(photo, scale)
                except PictoonError as e:
                    o.error = str(e)
                    out[n].append(o)
                    continue
                c, o.notes = res.cartoon, res.notes
                o.placement = placement(c.landmarks, ref_lm, made)
                o.took_other = o.placement > 1.0
                if not o.took_other:
                    o.iou = head_iou(c, ref_head, ref_lm, made)
                    o.hair = hair_kept(c, ref_hair, ref_lm, made)
                out[n].append(o)
                if sheet and len(cells[n]) < 4:
                    cells[n].append(_cell(photo, scale, c, made, ref_lm, n, o))
    if sheet:
        _write_sheet(sheet, cells)
    return {"outcomes": out, "refused": refused, "photos": len(files)}


def _cell(photo, scale, cartoon, made, ref_lm, name, o) -> np.ndarray:
    """The variant photo and its cartoon (colour theme) side by side round the face, labelled."""
    import cv2
    from everyday_sheet import fit, label

    from pictoon.render import render_image

    drawn = render_image(cartoon, None, "ink", "colour")[..., :3]
    drawn = cv2.resize(drawn, photo.shape[1::-1], interpolation=cv2.INTER_AREA)
    mid, iod, _ = frame(cartoon.landmarks * scale)
    h, w = photo.shape[:2]
    x0, x1 = int(max(0, mid[0] - 2.6 * iod)), int(min(w, mid[0] + 2.6 * iod))
    y0, y1 = int(max(0, mid[1] - 2.8 * iod)), int(min(h, mid[1] + 3.0 * iod))
    crop = [fit(np.ascontiguousarray(a[y0:y1, x0:x1]), 200) for a in (photo, drawn)]
    text = [name, f"place {o.placement:.3f}  IoU {o.iou:.2f}", "; ".join(o.notes)[:48]]
    return label(np.hstack(crop), text)


def _write_sheet(path: str, cells: dict[str, list]) -> None:
    from sheets import grid, write

    flat = [c for n in cells for c in cells[n]]
    if flat:
        h = max(c.shape[0] for c in flat)
        flat = [np.pad(c, ((0, h - c.shape[0]), (0, 0), (0, 0)), constant_values=255) for c in flat]
        write(path, grid(flat, 4), 85)


def table(result: dict) -> str:
    """The sweep's figures, one row per variant."""
    rows = [f"{result['photos']} photos, {len(result['refused'])} refused as they are"
            + "".join(f"\n  refused: {r}" for r in result["refused"]),
            f"{'variant':14s} {'cartoons':>9s} {'place med':>9s} {'p90':>6s} {'IoU med':>8s}"
            f" {'>=0.70':>6s} {'hair kept':>9s} {'<0.5':>5s}  notes / refusals"]
    for n, os_ in result["outcomes"].items():
        ok = [o for o in os_ if not o.error]
        pl = np.array([o.placement for o in ok if not o.took_other])
        iou = np.array([o.iou for o in ok if not o.took_other])
        why = Counter(o.error.split(" (")[0][:70] for o in os_ if o.error)
        extra = []
        if any(o.took_other for o in ok):
            extra.append(f"other face drawn {sum(o.took_other for o in ok)}")
        noted = sum(bool(o.notes) for o in ok)
        if noted:
            extra.append(f"noted {noted}: {ok[[bool(o.notes) for o in ok].index(True)].notes[0]}")
        extra += [f"{k} x{v}" for k, v in why.most_common(3)]
        q = lambda a, p: f"{np.percentile(a, p):.3f}" if len(a) else "-"  # noqa: E731
        share = f"{(iou >= 0.7).mean():.0%}" if len(iou) else "-"
        kept = np.array([o.hair for o in ok if not o.took_other and np.isfinite(o.hair)])
        rows.append(f"{n:14s} {len(ok):4d}/{len(os_):<4d} {q(pl, 50):>9s} {q(pl, 90):>6s} "
                    f"{q(iou, 50):>8s} {share:>6s} {q(kept, 50):>9s} {int((kept < 0.5).sum()):5d}"
                    f"  {'; '.join(extra)}")
    return "\n".join(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", choices=["train", "fs2k", "test"], dest="sets")
    ap.add_argument("--variant", action="append", choices=list(VARIANTS), dest="variants")
    ap.add_argument("--limit", type=int, default=0, help="photos per set (0: all)")
    ap.add_argument("--sheet", help="a contact sheet (four photos per variant), under /tmp for FS2K")
    ap.add_argument("--against", metavar="REV", help="also run REV, in a child process, first")
    args = ap.parse_args()
    sets, names = args.sets or ["train"], args.variants or list(VARIANTS)
    if args.against:  # both trees at once (the figures are no timings), printed in turn
        from revisions import export

        with tempfile.TemporaryDirectory() as tmp:
            runs = []
            for label, rev in ((args.against, args.against), ("this tree", None)):
                dest = Path(tmp) / label.replace(" ", "_").replace("/", "_")
                what = export(rev, dest)
                cmd = [sys.executable, __file__, "--limit", str(args.limit)]
                cmd += [a for s in sets for a in ("--set", s)] + [a for n in names for a in ("--variant", n)]
                env = {**os.environ, "PYTHONPATH": str(dest / "site")}
                runs.append((f"== {label}: {what}", subprocess.Popen(
                    cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)))
            for title, proc in runs:
                print(title + "\n" + proc.communicate()[0], flush=True)
        return 0
    print(table(sweep(sets, names, args.limit, args.sheet)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
