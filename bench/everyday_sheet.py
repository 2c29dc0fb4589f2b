"""The everyday photos' contact sheets (`tests/data/everyday/`: public-domain portraits from the
registries' packages, GRID video frames, CC BY 4.0, and synthetic variants of them).

    .venv/bin/python bench/everyday_sheet.py docs/img/everyday_sheet.jpg docs/img/everyday_faces.jpg \
        --steps docs/img/everyday_steps.jpg --cartoons /tmp/everyday-cartoons

The first (docs/generator.md): per photo, the photo | the cartoon in the `colour` theme | the
check: the cartoon's filled head against the expected head above the chin (white: both, red:
the cartoon's alone, blue: the expected alone), with the name, how a variant was made and the
figures `tests/test_gen_everyday.py` asserts. The second (the README): each real photo and its
cartoon side by side. `--steps`: the paper's steps (`generator.report.pipeline_strip`) for two
of the GRID frames; `--cartoons DIR`: every cartoon as `DIR/NAME.toon.json` (for `pictoon
templates --sheet`). All are written atomically; refused photos are drawn as such. It prints
the figures per photo and their median, lowest and p90.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from sheets import grid, write  # noqa: E402  (bench/, beside this script)

STEPS = ("grid-lrwp9a", "grid-lbax4n")  # long hair, talking; glasses, talking


def label(img: np.ndarray, lines: list[str]) -> np.ndarray:
    """`img` (h, w, 3) under a white band with `lines` of text (three at most)."""
    import cv2

    band = np.full((46, img.shape[1], 3), 255, np.uint8)
    for i, text in enumerate(lines[:3]):
        cv2.putText(band, text, (4, 13 + 14 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (20, 20, 20), 1,
                    cv2.LINE_AA)
    return np.vstack([band, img])


def head_crop(s, *images: np.ndarray) -> list[np.ndarray]:
    """`images` (each the size of `s.rgb`) cut to the head and shoulders round the reference
    landmarks: a box 4.6 x 5.2 inter-ocular distances from 2.6 above the eyes, made smaller
    (same shape) where the photo is, and moved inside it, so every cell has one shape."""
    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(s.landmarks)
    h, w = s.rgb.shape[:2]
    k = min(1.0, w / (4.6 * f.iod), h / (5.2 * f.iod))
    bw, bh = int(4.6 * f.iod * k), int(5.2 * f.iod * k)
    x0 = int(np.clip(f.mid[0] - bw / 2, 0, w - bw))
    y0 = int(np.clip(f.mid[1] - 2.6 * f.iod * k, 0, h - bh))
    return [im[y0:y0 + bh, x0:x0 + bw] for im in images]


def fit(img: np.ndarray, h: int) -> np.ndarray:
    """`img` scaled to height `h` (area-averaged)."""
    import cv2

    return cv2.resize(img, (int(round(img.shape[1] * h / img.shape[0])), h),
                      interpolation=cv2.INTER_AREA)


def check(cartoon, s) -> np.ndarray:
    """The head check (h, w, 3): the photo dimmed, both masks' agreement coloured."""
    from gen_b_fixtures import above_chin, filled

    head = filled(cartoon) & above_chin(s.person.shape, s.landmarks)
    want = s.head()
    out = (0.35 * s.rgb).astype(np.uint8)
    out[head & want] = (235, 235, 235)
    out[head & ~want] = (230, 40, 40)
    out[~head & want] = (40, 90, 240)
    return out


def main() -> int:
    import argparse

    import cv2

    import everyday
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.report import pipeline_strip
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError
    from pictoon.render import render_image

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sheet", help="the contact sheet with the head check (JPEG)")
    ap.add_argument("faces", help="the real photos and their cartoons (JPEG)")
    ap.add_argument("--steps", help="also the paper's steps for two GRID frames (JPEG)")
    ap.add_argument("--cartoons", type=Path, help="also save every cartoon here as NAME.toon.json")
    args = ap.parse_args()
    cartoonize = Cartoonizer(resolve_style(None))
    big, small, rows, steps = [], [], [], []
    for name in everyday.names():
        s = everyday.sample(name)
        try:
            result = cartoonize(s.rgb)
        except PictoonError as e:
            print(f"{name}: refused ({e})")
            photo, = head_crop(s, s.rgb)
            blank = np.full_like(photo, 255)
            big.append(label(np.hstack([fit(p, 200) for p in (photo, blank, blank)]),
                             [name, "refused", str(e)[:60]]))
            if not s.synthetic:
                small.append(np.hstack([fit(photo, 180), fit(blank, 180)]))
            continue
        cartoon = result.cartoon
        if args.cartoons:
            args.cartoons.mkdir(parents=True, exist_ok=True)
            cartoon.save(args.cartoons / f"{name}.toon.json")
        m = everyday.measure(cartoon, s)
        rows.append(m)
        drawn = render_image(cartoon, None, "ink", "colour")[..., :3]
        drawn = cv2.resize(drawn, s.rgb.shape[1::-1], interpolation=cv2.INTER_AREA)
        how = "synthetic: " + s.synthetic.split(",")[0].split(" (")[0] if s.synthetic else "real photo"
        how = how if len(how) <= 60 else how[:how.rindex(" ", 0, 58)] + " ..."
        text = [name, how, f"head IoU {m.head_iou:.2f}  eyes {m.eye_error:.3f}  mouth "
                f"{m.mouth_error:.3f}" + ("" if m.hair_on_hat is None else
                                          f"  hair on hat {m.hair_on_hat:.2f}")]
        photo, drawn, checked = head_crop(s, s.rgb, drawn, check(cartoon, s))
        big.append(label(np.hstack([fit(p, 200) for p in (photo, drawn, checked)]), text))
        if not s.synthetic:
            small.append(np.hstack([fit(photo, 180), fit(drawn, 180)]))
        if name in STEPS:
            paper = render_image(cartoon, None, "ink", "paper")[..., :3]
            steps.append(pipeline_strip(s.rgb, result, paper, 200))
        print(f"{name:16s} head IoU {m.head_iou:.3f}  eyes {m.eye_error:.3f}  mouth {m.mouth_error:.3f}"
              f"  in bounds {m.in_bounds}  hair on hat {m.hair_on_hat}  headwear {m.headwear}")
    write(args.sheet, grid(big, 2), 88)
    write(args.faces, grid(small, 3), 85)
    if args.steps:
        write(args.steps, grid(steps, 1), 88)
    v = np.array([m.head_iou for m in rows])
    e = np.array([m.eye_error for m in rows])
    mo = np.array([m.mouth_error for m in rows])
    print(f"{len(rows)} cartoons of {len(everyday.names())}; head IoU median {np.median(v):.3f}, "
          f"lowest {v.min():.3f}, {(v >= 0.7).mean():.0%} >= 0.70; eyes median {np.median(e):.3f} "
          f"p90 {np.percentile(e, 90):.3f}; mouth corners median {np.median(mo):.3f} "
          f"p90 {np.percentile(mo, 90):.3f} inter-ocular")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
