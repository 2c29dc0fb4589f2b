"""The likeness contact sheet (`bench/bench_likeness.py --sheet`): the faces that differ most,
photo beside cartoon, with their measures printed.

Six picks from the measured sets' real photos (a synthetic variant is a copy of its original),
by the photo's own measures, each face picked once: the most open and the narrowest eyes (eye
aspect ratio), the fullest and the thinnest lips (upper + lower thickness), the widest and the
narrowest face (width / height). Each pair of extremes is one row, so a row reads as "the
cartoon of the one against the cartoon of the other".
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from everyday_sheet import fit, label  # noqa: E402  (bench/, beside this script)
from sheets import grid, write  # noqa: E402

PICKS = (("most open eyes", lambda m: m[0], max), ("narrowest eyes", lambda m: m[0], min),
         ("fullest lips", lambda m: m[2] + m[3], max), ("thinnest lips", lambda m: m[2] + m[3], min),
         ("widest face", lambda m: m[5], max), ("narrowest face", lambda m: m[5], min))
"""(why it is shown, the value it is picked by from a face's `MEASURES` row, max or min)."""
HEIGHT = 230  # a cell's picture height, pixels


def picks(pool: list[tuple[str, list[float]]]) -> list[tuple[str, str]]:
    """(why, name) for each of `PICKS` from `pool` ((name, photo measures) of the candidate
    faces), in `PICKS`' order, no face twice."""
    out: list[tuple[str, str]] = []
    for why, value, extreme in PICKS:
        left = [(n, m) for n, m in pool if n not in {name for _, name in out}]
        out.append((why, extreme(left, key=lambda f: value(f[1]))[0]))
    return out


def face_crop(rgb: np.ndarray, landmarks: np.ndarray, *images: np.ndarray) -> list[np.ndarray]:
    """`images` (each the size of `rgb`, (h, w, 3)) cut to one box round the face of
    `landmarks` (68, 2): 3.6 x 4.5 inter-ocular distances from 2.1 above the eyes, made smaller
    (same shape) where the photo is, and moved inside it."""
    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(landmarks)
    h, w = rgb.shape[:2]
    k = min(1.0, w / (3.6 * f.iod), h / (4.5 * f.iod))
    bw, bh = int(3.6 * f.iod * k), int(4.5 * f.iod * k)
    x0 = int(np.clip(f.mid[0] - bw / 2, 0, w - bw))
    y0 = int(np.clip(f.mid[1] - 2.1 * f.iod * k, 0, h - bh))
    return [im[y0:y0 + bh, x0:x0 + bw] for im in images]


def sheet(measured: dict, path: Path) -> None:
    """Write the sheet of the faces that differ most among `measured` ({set: bench_likeness.Rows}
    kept with their photos and cartoons) to `path` (JPEG or PNG, atomically)."""
    import cv2

    from pictoon.render import render_image

    pool, where = [], {}
    for which, rows in measured.items():
        for k, name in enumerate(rows.names):
            if name == rows.groups[k]:
                pool.append((name, rows.photo[k]))
                where[name] = (which, rows, k)
    cells = []
    for why, name in picks(pool):
        which, rows, k = where[name]
        rgb, cartoon = rows.kept[name]
        scale = max(1.0, 2 * HEIGHT / rgb.shape[0])  # drawn at twice the cell, at least
        big = cv2.resize(rgb, None, fx=scale, fy=scale, interpolation=cv2.INTER_CUBIC)
        drawn = cartoon.mapped(lambda q, s=scale: (q + 0.5) * s - 0.5)
        drawn.width, drawn.height = big.shape[1], big.shape[0]
        picture = render_image(drawn, None, "ink", "colour")[..., :3]
        photo, picture = face_crop(big, drawn.landmarks, big, picture)
        a, b = rows.photo[k], rows.ours[k]
        text = [f"{why}: {name} ({which})",
                f"photo   eye {a[0]:.2f}  lips {a[2]:.2f}+{a[3]:.2f}  face w/h {a[5]:.2f}",
                f"cartoon eye {b[0]:.2f}  lips {b[2]:.2f}+{b[3]:.2f}  face w/h {b[5]:.2f}"]
        cells.append(label(np.hstack([fit(photo, HEIGHT), fit(picture, HEIGHT)]), text))
    write(path, grid(cells, 2), 88)
