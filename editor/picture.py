"""Pictures the editor makes with the renderer: a PNG of a cartoon, and the template sheet."""

from __future__ import annotations

import math
import os
from dataclasses import replace
from functools import lru_cache

import numpy as np

from pictoon.protocol.atomic import atomic_path
from pictoon.protocol.cartoon import Cartoon

from .ops import transform_part
from .templates import Template

INK = (40, 40, 40)
MUTED = (120, 120, 120)


def save_png(cartoon: Cartoon, path: str | os.PathLike, size: int | None = None,
             style: str = "ink", theme: str = "paper") -> None:
    from pictoon.render import render_image
    write_png(render_image(cartoon, size, style, theme), path)


def write_png(image: np.ndarray, path: str | os.PathLike) -> None:
    """An RGB array to a PNG, atomically."""
    from PIL import Image
    with atomic_path(path) as tmp:
        Image.fromarray(np.ascontiguousarray(image)).save(tmp, format="PNG")


@lru_cache(maxsize=8)
def font(size: int):
    from PIL import ImageFont
    return ImageFont.load_default(size=size)


def face_box(cartoon: Cartoon, margin: float = 0.1) -> tuple[float, float, float, float]:
    """The drawn face's bounding box (x0, y0, x1, y1), grown by `margin` of its size."""
    pts = np.vstack([ln.points for _, ln in cartoon.lines() if ln.on and len(ln.points)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = (hi - lo) * margin
    return (*(lo - pad), *(hi + pad))


def framed(cartoon: Cartoon, box: tuple[float, float, float, float]) -> Cartoon:
    """The cartoon on a canvas cut to `box` (so a picture shows just that region)."""
    x0, y0, x1, y1 = box
    shift = np.array([-x0, -y0])
    out = cartoon
    for name in cartoon.parts:
        out = transform_part(out, name, np.eye(2), shift=shift)
    lm = None if cartoon.landmarks is None else cartoon.landmarks + shift
    return replace(out, width=max(1, round(x1 - x0)), height=max(1, round(y1 - y0)),
                   landmarks=lm)


def template_sheet(cartoon: Cartoon, templates: list[Template],
                   saliencies: tuple[float, ...] = (0.5, 1.0), cell: int = 200,
                   style: str = "ink", theme: str = "paper") -> np.ndarray:
    """Every template applied to `cartoon` at each saliency, as tiles beside the original.

    Each tile is one template (its name and mode above, one picture per saliency); the first
    tile is the cartoon as it is.
    """
    from PIL import Image, ImageDraw

    from pictoon.render import Renderer

    box = face_box(cartoon, 0.12)
    aspect = (box[3] - box[1]) / (box[2] - box[0])
    cw, ch = cell, round(cell * aspect)
    k = len(saliencies)
    tiles = [("original", "", [(None, cartoon)])]
    tiles += [(t.name, t.mode, [(s, t.apply(cartoon, s)) for s in saliencies]) for t in templates]
    cols = max(1, min(len(tiles), math.ceil(math.sqrt(len(tiles) * ch / (k * cw) * 1.6))))
    rows = math.ceil(len(tiles) / cols)
    head, foot, gap = 30, 22, 14
    tw, th = k * cw, head + ch + foot
    sheet = Image.new("RGB", (cols * tw + (cols + 1) * gap, rows * th + (rows + 1) * gap),
                      (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    with Renderer((cw, ch), style, theme) as r:
        for i, (name, mode, shots) in enumerate(tiles):
            row, col = divmod(i, cols)
            x, y = gap + col * (tw + gap), gap + row * (th + gap)
            draw.rectangle([x - 1, y - 1, x + tw, y + th], outline=(210, 210, 210))
            draw.text((x + 8, y + 6), name, fill=INK, font=font(18))
            if mode:
                draw.text((x + tw - 8, y + 9), mode, fill=MUTED, font=font(13), anchor="ra")
            for j, (s, variant) in enumerate(shots):
                sheet.paste(Image.fromarray(r.render(framed(variant, box))), (x + j * cw, y + head))
                if s is not None:
                    draw.text((x + j * cw + cw // 2, y + head + ch + 3), f"saliency {s:g}",
                              fill=MUTED, font=font(13), anchor="ma")
    return np.asarray(sheet)
