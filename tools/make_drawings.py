"""Make the default style's training drawings from its portraits (reproducible).

    tools/make_drawings.py            # all training portraits
    tools/make_drawings.py --sheet drawings.png A000357 B001228

There is no artist's hand here, so each drawing is the line template fitted to the photo's
own evidence: the template starts on the photo's 68 landmarks; every line then moves, within
its own spread, to the curve that best follows a dark thin line ("valley": lids, creases,
folds, nostrils, brows) or an edge (face contour, ears, iris); optional details (double
eyelids, nasolabial folds, chin, ears) are drawn where that evidence stands out from the
surrounding skin. The hair comes from `hair_mask.py`'s segmentation. Every drawing was then looked
at over its photo, and what the procedure got wrong is fixed by the per-photo corrections
in `training/default/corrections.json` (switch a line, shift or replace its points).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import cv2
import numpy as np

from pictoon.generator import hair as hair_mod
from pictoon.generator.line_template import (
    LinePrior,
    default_priors,
    iris_radius,
    spec,
    warp_parts,
)
from pictoon.generator.matching import claim, match_line
from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.face import interocular

REPO = Path(__file__).resolve().parent.parent
TRAINING = REPO / "generator" / "training" / "default"
PORTRAITS = REPO.parent / "shared" / "data" / "portraits"
UP = 2.0  # the evidence is computed on the photo scaled up by this much

STYLE_ON = {"eye_left.crease", "eye_right.crease", "face.fold_left", "face.fold_right", "face.chin",
            "nose.nostril_left", "nose.nostril_right"}
"""Lines the default style draws only where the photo shows them; the others are always
drawn (lids, brows, contour, nose wings and tip, lip line, lower lip) or never (the outer
upper lip and the nose bridge: the style leaves them out)."""
STYLE_OFF = {"mouth.upper_lip", "nose.bridge_left", "nose.bridge_right"}

CONTRAST = {"eye_left.crease": 0.16, "eye_right.crease": 0.16, "face.fold_left": 0.12,
            "face.fold_right": 0.12, "face.chin": 0.14, "nose.nostril_left": 0.12, "nose.nostril_right": 0.12}
"""How far above the surrounding skin's evidence a detail's line must score to be drawn."""

SPREAD_GAIN = 1.5  # photo fits may stray further than the style's aligned-frame prior
PINNED = {"nose.wing_left": 0.4, "nose.wing_right": 0.4, "face.fold_left": 1.0,
          "face.fold_right": 1.0, "eye_left.upper_lid": 0.6, "eye_right.upper_lid": 0.6,
          "eye_left.lower_lid": 0.6, "eye_right.lower_lid": 0.6, "eye_left.crease": 1.0,
          "eye_right.crease": 1.0}
"""Lines held closer to their landmark start (spread factor): the default style draws the
nose wings and lids where the landmarks put them, and folds run from the wing past the mouth
corner (the irises are placed by `_iris`; `_tidy_eye` then keeps each eye's lines in order)."""
EARS = {"face.ear_left": 1, "face.ear_right": 15}  # jaw landmark at the ear's middle


@dataclass(frozen=True)
class Evidence:
    """Photo responses in [0, 1], at UP times the photo's size."""

    valley: np.ndarray  # dark thin lines
    edge: np.ndarray  # boundaries
    background: float  # typical valley response on the skin (the detail threshold's zero)
    lab: np.ndarray  # the scaled-up photo in CIE Lab
    skin: tuple[np.ndarray, np.ndarray]  # mean and covariance of the cheeks' Lab colour


def evidence(rgb: np.ndarray, landmarks: np.ndarray) -> Evidence:
    """Valley (Sato tubeness of dark ridges) and edge (gradient magnitude) maps, each scaled
    so the face's strong responses reach 1."""
    from skimage.filters import sato

    big = cv2.resize(rgb, None, fx=UP, fy=UP, interpolation=cv2.INTER_CUBIC)
    lab = cv2.cvtColor(big, cv2.COLOR_RGB2LAB)
    gray = lab[..., 0].astype(np.float64) / 255.0
    iod = interocular(landmarks) * UP
    valley = sato(gray, sigmas=(0.02 * iod, 0.035 * iod), black_ridges=True)
    smooth = cv2.GaussianBlur(gray, (0, 0), 0.02 * iod)
    edge = np.hypot(cv2.Sobel(smooth, cv2.CV_64F, 1, 0), cv2.Sobel(smooth, cv2.CV_64F, 0, 1))
    face = _face_mask(landmarks * UP, gray.shape)
    out = []
    for img in (valley, edge):
        top = np.percentile(img[face], 99.0) if face.any() else img.max()
        out.append(np.clip(img / max(top, 1e-9), 0, 1))
    cheeks = _cheek_mask(landmarks * UP, gray.shape)
    labf = lab.astype(np.float64)
    skin = labf[cheeks] if cheeks.sum() > 10 else labf.reshape(-1, 3)
    return Evidence(out[0], out[1], float(np.median(out[0][cheeks])) if cheeks.any() else 0.05,
                    labf, (skin.mean(axis=0), np.cov(skin, rowvar=False) + np.eye(3) * 9.0))


def _skin_fraction(ev: Evidence, pts: np.ndarray) -> float:
    """Share of the pixels inside a closed outline whose colour is the cheeks' (Mahalanobis
    distance under 3): an ear shows as skin beside the jaw, hair or backdrop do not."""
    mask = np.zeros(ev.valley.shape, np.uint8)
    cv2.fillPoly(mask, [np.round(pts).astype(np.int32)], 1)
    pix = ev.lab[mask.astype(bool)]
    if len(pix) < 5:
        return 0.0
    mu, cov = ev.skin
    d = pix - mu
    maha = np.einsum("ij,jk,ik->i", d, np.linalg.inv(cov), d)
    return float((maha < 9.0).mean())


def _iris(ev: Evidence, lm: np.ndarray, side: int, iod: float) -> np.ndarray:
    """Iris circle: centred on the darkest part between the lids, radius from the lid gap."""
    idx = list(range(36, 42)) if side < 0 else list(range(42, 48))
    mask = np.zeros(ev.valley.shape, np.uint8)
    cv2.fillPoly(mask, [np.round(lm[idx]).astype(np.int32)], 1)
    ys, xs = np.nonzero(mask)
    if len(xs) < 5:
        return default_priors(lm)[f"eye_{'left' if side < 0 else 'right'}.iris"].mean
    dark = np.clip(60.0 - ev.lab[ys, xs, 0] * 100 / 255, 0, None) ** 2
    if dark.sum() <= 0:
        dark = np.ones_like(dark)
    centre = np.array([np.average(xs, weights=dark), np.average(ys, weights=dark)])
    eye = lm[idx]
    gap = np.ptp(eye[:, 1])
    r = float(np.clip(0.5 * gap, 0.05 * iod, 0.1 * iod))
    ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    return centre + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def _face_mask(lm: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    hull = cv2.convexHull(np.round(lm).astype(np.int32))
    cv2.fillConvexPoly(mask, hull, 1)
    return mask.astype(bool)


def _cheek_mask(lm: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Skin without features: below the eyes, beside the nose, above the mouth corners."""
    mask = np.zeros(shape, np.uint8)
    for pts in (lm[[1, 41, 31, 48, 4]], lm[[15, 46, 35, 54, 12]]):
        cv2.fillConvexPoly(mask, np.round(pts).astype(np.int32), 1)
    return mask.astype(bool)


def _plausible(key: str, pts: np.ndarray, lm: np.ndarray) -> bool:
    """Shape checks on a fitted detail: a "fold" whose lower end runs into the mouth corner
    is the corner's shadow, not a nasolabial fold."""
    if key.startswith("face.fold_"):
        corner = lm[48 if key.endswith("left") else 54]
        return bool(np.hypot(*(pts[-1] - corner)) > 0.1 * interocular(lm))
    return True


def fit_drawing(rgb: np.ndarray, landmarks: np.ndarray, seed: int = 0) -> dict[str, Part]:
    """The template fitted to one photo's evidence (photo frame), before corrections."""
    lm_big = np.asarray(landmarks, np.float64) * UP
    ev = evidence(rgb, landmarks)
    priors = default_priors(lm_big)
    rng = np.random.default_rng(seed)
    claimed = np.zeros_like(ev.valley)
    points: dict[str, np.ndarray] = {}
    on: dict[str, bool] = {}
    order = sorted(priors.lines, key=lambda lp: (lp.key in STYLE_ON or lp.key in STYLE_OFF
                                                 or lp.key in EARS))
    for lp in order:
        s = spec(lp.key)
        img = ev.edge if s.evidence == "edge" else ev.valley
        gain = PINNED.get(lp.key, SPREAD_GAIN)
        if lp.key.endswith(".iris"):
            pts = _iris(ev, lm_big, -1 if "left" in lp.key else 1, interocular(lm_big))
            wide = LinePrior(**{**lp.__dict__, "mean": pts, "cov": lp.cov * 0.05})
        else:
            wide = LinePrior(**{**lp.__dict__, "cov": lp.cov * gain ** 2})
        fit = match_line(img, wide, rng, claimed)
        points[lp.key] = fit.points
        if lp.key in EARS:
            on[lp.key] = _skin_fraction(ev, fit.points) > 0.45
        elif lp.key in STYLE_OFF:
            on[lp.key] = False
        elif lp.key in STYLE_ON:
            base = 0.0 if s.evidence == "edge" else ev.background
            on[lp.key] = fit.score - base > CONTRAST[lp.key] and _plausible(lp.key, fit.points,
                                                                              lm_big)
        else:
            on[lp.key] = True
        if on[lp.key]:
            claimed = np.maximum(claimed, claim(lp, fit.points, claimed.shape))
    parts = priors.parts(points, on)
    for side in ("eye_left", "eye_right"):
        _tidy_eye(parts[side], interocular(lm_big))
    return warp_parts(parts, lambda p: p / UP, 1.0 / UP)


def _curve_y(pts: np.ndarray, x: np.ndarray) -> np.ndarray:
    from pictoon.protocol.geometry import catmull_rom

    c = catmull_rom(pts, samples=8)
    order = np.argsort(c[:, 0])
    return np.interp(x, c[order, 0], c[order, 1])


def _tidy_eye(eye: Part, iod: float) -> None:
    """An artist's eye: lower lid below the upper one, the double eyelid above the lid and
    within its length (no hook down onto the corner), the iris inside the opening."""
    upper, lower = eye.line("upper_lid"), eye.line("lower_lid")
    crease, iris = eye.line("crease"), eye.line("iris")
    lo = lower.points
    lo[1:-1, 1] = np.maximum(lo[1:-1, 1], _curve_y(upper.points, lo[1:-1, 0]) + 0.02 * iod)
    x0, x1 = sorted(upper.points[[0, -1], 0])
    cp = crease.points
    cp[:, 0] = np.clip(cp[:, 0], x0 - 0.02 * iod, x1 + 0.02 * iod)
    cp[:, 1] = np.minimum(cp[:, 1], _curve_y(upper.points, cp[:, 0]) - 0.035 * iod)
    centre = iris.points.mean(axis=0)
    gap = float(_curve_y(lower.points, centre[:1])[0] - _curve_y(upper.points, centre[:1])[0])
    r = iris_radius(gap, iod)
    centre[1] = 0.5 * (_curve_y(lower.points, centre[:1])[0] + _curve_y(upper.points, centre[:1])[0])
    ang = np.linspace(0, 2 * np.pi, len(iris.points), endpoint=False)
    iris.points = centre + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def apply_corrections(parts: dict[str, Part], fixes: Mapping[str, Mapping]) -> dict[str, Part]:
    """Per-photo corrections: {"part.line": {"on": bool, "shift": [dx, dy],
    "points": [[x, y], ...], "move": {"index": [dx, dy]}}} in photo pixels."""
    for key, fix in fixes.items():
        if key.startswith("_"):
            continue
        part, name = key.split(".", 1)
        ln = parts[part].line(name)
        if "points" in fix:
            ln.points = np.asarray(fix["points"], np.float64).reshape(-1, 2)
        if "shift" in fix:
            ln.points = ln.points + np.asarray(fix["shift"], np.float64)
        for idx, d in fix.get("move", {}).items():
            ln.points[int(idx)] += np.asarray(d, np.float64)
        if "on" in fix:
            ln.on = bool(fix["on"])
    return parts


def draw_portrait(rgb: np.ndarray, landmarks: np.ndarray, fixes: Mapping | None = None,
                  name: str = "", with_hair: bool = True) -> Cartoon:
    """One training drawing: template fit, hair, corrections; a cartoon in the photo frame."""
    parts = fit_drawing(rgb, landmarks)
    hair = hair_mod.hair_part(rgb, landmarks, None) if with_hair else None
    ordered = {"hair": hair} if hair is not None else {}
    ordered.update(parts)
    ordered = apply_corrections(ordered, fixes or {})
    h, w = rgb.shape[:2]
    return Cartoon(w, h, ordered, landmarks=landmarks, style="default",
                   generator="tools/make_drawings.py",
                   meta={"title": f"training drawing of {name}" if name else "training drawing",
                         "photo": f"{name}.jpg" if name else ""})


def drawing_sheet(shown: list[tuple[str, np.ndarray, Cartoon]], path: Path, cols: int = 3,
                  zoom: float = 1.5) -> None:
    """A PNG to look at: per portrait, the drawing over its photo and the drawing alone."""
    from PIL import Image, ImageDraw

    from pictoon.generator.draw import ink, overlay

    tiles = []
    for pid, rgb, cartoon in shown:
        big = cv2.resize(rgb, None, fx=zoom, fy=zoom, interpolation=cv2.INTER_CUBIC)
        parts = warp_parts(cartoon.parts, lambda p: p * zoom, zoom)
        over = overlay(big, parts, width_scale=0.7)
        alone = (255 * (1 - ink(parts, big.shape[:2]))).astype(np.uint8)
        tile = np.hstack([over, np.repeat(alone[..., None], 3, axis=2)])
        im = Image.fromarray(tile)
        ImageDraw.Draw(im).text((4, 4), pid, fill=(255, 255, 0))
        tiles.append(np.asarray(im))
    rows = [np.hstack(tiles[i:i + cols] + [np.full_like(tiles[0], 255)] *
                      (cols - len(tiles[i:i + cols]))) for i in range(0, len(tiles), cols)]
    Image.fromarray(np.vstack(rows)).save(path)


def load_list(which: str = "train") -> list[str]:
    return json.loads((TRAINING / "portraits.json").read_text())[which]


def main(argv: list[str] | None = None) -> int:
    from tqdm import tqdm

    from pictoon.generator.landmarks import LandmarkDetector
    from pictoon.generator.photo import load_photo

    ap = argparse.ArgumentParser(prog="tools/make_drawings.py",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("ids", nargs="*", help="portrait ids (default: the training list)")
    ap.add_argument("--portraits", type=Path, default=PORTRAITS, help="folder of the photos")
    ap.add_argument("--out", type=Path, default=TRAINING, help="where the *.toon.json go")
    ap.add_argument("--sheet", type=Path, help="also write a contact sheet PNG to look at")
    ap.add_argument("--no-hair", action="store_true", help="leave the hair out")
    ap.add_argument("--cols", type=int, default=3, help="portraits per contact-sheet row")
    ap.add_argument("--no-corrections", action="store_true",
                    help="skip corrections.json (to see what the procedure alone draws)")
    args = ap.parse_args(argv)
    ids = args.ids or load_list("train")
    fixes_path = TRAINING / "corrections.json"
    fixes = {} if args.no_corrections or not fixes_path.is_file() else \
        json.loads(fixes_path.read_text())
    detector = LandmarkDetector(light=False)  # HOG boxes: the committed drawings were made so
    args.out.mkdir(parents=True, exist_ok=True)
    shown = []
    for pid in tqdm(ids, desc="drawings"):
        rgb, _ = load_photo(args.portraits / f"{pid}.jpg")
        face = detector.find(rgb)
        cartoon = draw_portrait(rgb, face.points, fixes.get(pid, {}), pid, not args.no_hair)
        cartoon.save(args.out / f"{pid}.toon.json")
        shown.append((pid, rgb, cartoon))
    if args.sheet:
        for k in range(0, len(shown), 2 * args.cols):
            path = args.sheet if len(shown) <= 2 * args.cols else \
                args.sheet.with_name(f"{args.sheet.stem}-{k // (2 * args.cols) + 1}.png")
            drawing_sheet(shown[k:k + 2 * args.cols], path, args.cols)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
