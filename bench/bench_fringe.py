"""The fringe over the forehead, measured on FS2K photos with bangs (research use: development
set only; the sheets go under /tmp, nothing of FS2K is kept).

    .venv/bin/python bench/bench_fringe.py /tmp/fringe            # every photo of DEV
    .venv/bin/python bench/bench_fringe.py /tmp/fringe 0197,0215  # some of them

Per photo, in inter-ocular distances (face frame: y down from the eyes' midpoint): the fringe's
lower edge over the forehead in the photo and in the cartoon (per column of 25 across the middle
1.2 iods, the first 0.08 iods of hair above the brow line, up to 2 iods above the eyes; `TOP`
where none), their median absolute difference, and the IoU of the cartoon's hair fill with the
photo's hair in the forehead box (1.6 iods wide, brows to 1.3 above the eyes). The photo's hair
(`photo_hair`, looked at photo by photo on the sheets): MediaPipe's person mask of the whole
photo less the pixels within a robust Lab distance of 4.5 of the skin (per channel median and
1.4826 MAD, floors 6/3/3, of the cheeks' middle halves and a disc on the nose), opened by 0.03
iods. It is right on dark and brown hair and misses part of blond and platinum hair (there the
sheets, not the figures, judge). Sheets: photo | `colour` theme | ink | check (black: both,
blue: the photo's hair alone, red: the cartoon's alone; green dots the photo's edge, magenta
the cartoon's).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
FS2K = ROOT.parent / "shared" / "data" / "fs2k_train" / "photo"
DEV = ("0112 0130 0149 0150 0159 0166 0171 0172 0176 0177 0186 0189 0191 0192 0193 0194 0195 0197 "
       "0201 0209 0211 0213 0215 0223 0232 0233 0234 0238 0239 0252 0255 0265 0268 0281 0294 0300 "
       "0301 0317 0328 0333 0335 0367 0368 0371 0378 0388 0403 1327 1345 1346 1349 1350 1358 1366 "
       "1389").split()
"""The development set: every FS2K photo with bangs or a fringe over the forehead, by eye on a
contact sheet of all 357 (`imageNNNN`)."""
XS = np.linspace(-0.6, 0.6, 25)  # the columns across the forehead's middle (face frame x)
TOP = -2.0  # the highest place searched (face frame y): "no fringe"


def face_xy(f, shape: tuple[int, int]) -> np.ndarray:
    """Each pixel's place (h, w, 2) in the face frame `f`."""
    ys, xs = np.mgrid[:shape[0], :shape[1]]
    d = np.stack([xs, ys], -1) - f.mid
    return np.stack([d @ f.ex, d @ f.ey], -1) / f.iod


def photo_hair(rgb: np.ndarray, lm: np.ndarray) -> np.ndarray:
    """The photo's hair (h, w bool), as the module's docstring says."""
    import cv2

    from pictoon.generator.line_template import FaceFrame
    from pictoon.generator.person import segment_person

    f = FaceFrame.of(lm)
    h, w = rgb.shape[:2]
    person = segment_person(rgb, (0, 0, w, h)) >= 0.5
    lab = cv2.cvtColor(cv2.GaussianBlur(rgb, (3, 3), 0), cv2.COLOR_RGB2LAB).astype(float)
    m = np.zeros((h, w), np.uint8)
    for idx in ([1, 41, 31, 48, 4], [15, 46, 35, 54, 12]):  # the cheeks' middle halves
        q = lm[idx]
        cv2.fillPoly(m, [np.round(q.mean(0) + 0.5 * (q - q.mean(0))).astype(np.int32)], 1)
    cv2.circle(m, tuple(int(v) for v in np.round(lm[29])), max(1, int(0.1 * f.iod)), 1, -1)
    s = lab[m.astype(bool)]
    med = np.median(s, 0)
    mad = np.maximum(1.4826 * np.median(np.abs(s - med), 0), [6, 3, 3])
    hair = person & (np.sqrt((((lab - med) / mad) ** 2).sum(-1)) > 4.5)
    k = np.ones((2 * max(1, int(0.03 * f.iod)) + 1,) * 2, np.uint8)
    return cv2.morphologyEx(hair.astype(np.uint8), cv2.MORPH_OPEN, k).astype(bool)


def brow_top(f, lm: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Face-frame height of the brow line at face-frame `x`, 0.06 iods above the brow points."""
    b = (lm[17:27] - f.mid) @ np.stack([f.ex, f.ey], 1) / f.iod
    o = np.argsort(b[:, 0])
    return np.interp(x, b[o, 0], b[o, 1]) - 0.06


def edges(mask: np.ndarray, f, lm: np.ndarray) -> np.ndarray:
    """Per column of `XS`: the height of the lowest 0.08 iods of `mask` above the brow line."""
    h, w = mask.shape
    out = []
    for x in XS:
        ys = np.arange(brow_top(f, lm, x), TOP, -0.01)
        p = f.mid + f.iod * (x * f.ex[None] + ys[:, None] * f.ey[None])
        px = np.clip(np.round(p).astype(int), 0, [w - 1, h - 1])
        run = np.convolve(mask[px[:, 1], px[:, 0]].astype(float), np.ones(8), "full")[7:] >= 7
        i = np.flatnonzero(run)
        out.append(ys[i[0]] if len(i) else TOP)
    return np.array(out)


def measure(rgb: np.ndarray, result) -> tuple[dict, np.ndarray]:
    """The figures of one cartoon `result` of `rgb`, and its sheet row."""
    import cv2

    from gen_b_fixtures import filled
    from pictoon.generator.line_template import FaceFrame
    from pictoon.render import render_image

    lm = result.face.points
    f = FaceFrame.of(lm)
    ref, car = photo_hair(rgb, lm), filled(result.cartoon, ("hair",))
    ep, ec = edges(ref, f, lm), edges(car, f, lm)
    fx = face_xy(f, ref.shape)
    box = (np.abs(fx[..., 0]) < 0.8) & (fx[..., 1] < brow_top(f, lm, np.clip(fx[..., 0], -0.8, 0.8)))
    box &= fx[..., 1] > -1.3
    a, b = ref & box, car & box
    row = {"photo": float(np.median(ep)), "cartoon": float(np.median(ec)),
           "err": float(np.median(np.abs(ep - ec))), "iou": float((a & b).sum() / max((a | b).sum(), 1))}
    size = rgb.shape[1::-1]
    drawn = [cv2.resize(render_image(result.cartoon, None, "ink", t)[..., :3], size)
             for t in ("colour", "paper")]
    chk = np.full_like(rgb, 255)
    chk[~box] = 230
    chk[ref & ~car], chk[car & ~ref], chk[car & ref] = (60, 60, 255), (255, 60, 60), (0, 0, 0)
    for e, c in ((ep, (0, 160, 0)), (ec, (255, 0, 255))):
        for x, y in zip(XS, e):
            p = np.round(f.mid + f.iod * (x * f.ex + y * f.ey)).astype(int)
            cv2.circle(chk, (int(p[0]), int(p[1])), 1, c, -1)
    return row, np.hstack([rgb, *drawn, chk])


def main() -> int:
    import cv2

    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.errors import PictoonError

    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    names = DEV if len(sys.argv) < 3 else sys.argv[2].split(",")
    cartoonize = Cartoonizer(resolve_style(None))
    rows: dict[str, dict | None] = {}
    cells = []
    for n in names:
        rgb = load_photo(FS2K / f"image{n}.jpg")[0]
        try:
            row, cell = measure(rgb, cartoonize(rgb))
        except PictoonError as e:
            rows[n] = None
            print(n, "refused:", e)
            continue
        rows[n] = row
        print(n, f"edge photo {row['photo']:+.2f} cartoon {row['cartoon']:+.2f} err {row['err']:.2f}"
              f" iou {row['iou']:.2f}", flush=True)
        cv2.putText(cell, f"{n} err {row['err']:.2f} iou {row['iou']:.2f}", (4, 14),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 0, 0), 1)
        cells.append(cell)
    (out / "fringe.json").write_text(json.dumps(rows, indent=1))
    for i in range(0, len(cells), 6):
        cv2.imwrite(str(out / f"sheet_{i // 6}.png"), cv2.cvtColor(np.vstack(cells[i:i + 6]),
                                                                   cv2.COLOR_RGB2BGR))
    done = [r for r in rows.values() if r]
    e, io = np.array([r["err"] for r in done]), np.array([r["iou"] for r in done])
    print(f"{len(done)} cartoons; fringe edge error median {np.median(e):.3f}, mean {e.mean():.3f}, "
          f"p90 {np.percentile(e, 90):.3f} iod; forehead hair IoU median {np.median(io):.3f}, "
          f"p10 {np.percentile(io, 10):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
