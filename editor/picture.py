"""Pictures the editor makes with the renderer: the template sheet (`render.sinks.save_png`
writes it)."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np

from pictoon.protocol.cartoon import Cartoon

from .ops import transform_part
from .templates import Template

INK = (40, 40, 40)
MUTED = (120, 120, 120)


@lru_cache(maxsize=8)
def font(size: int):
    """PIL's built-in font at `size` pixels (cached: the panel asks for the same few sizes every
    frame)."""
    from PIL import ImageFont
    return ImageFont.load_default(size=size)


def face_box(cartoon: Cartoon, margin: float = 0.1) -> tuple[float, float, float, float]:
    """The bounding box (x0, y0, x1, y1) of what `cartoon` draws, grown by `margin` of its size."""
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


SHEET_SALIENCIES = (0.5, 1.0)


def template_sheet(cartoon: Cartoon, templates: list[Template],
                   saliencies: tuple[float, ...] | None = None, cell: int = 200,
                   strokes: str = "ink", theme: str = "paper") -> np.ndarray:
    """Every one of `templates` applied to `cartoon` at each saliency, as tiles beside the original:
    an (H, W, 3) uint8 RGB picture.

    Each tile is one template (its name and mode above, one `cell`-pixel picture per saliency, in
    the look `strokes` on `theme`); the first tile is the cartoon as it is. Without `saliencies`, a
    template that names its own (`Template.sheet`, e.g. caricature's three strengths) shows those,
    the others 0.5 and 1."""
    from PIL import Image, ImageDraw

    from pictoon.render import Renderer

    tiles: list[tuple[str, str, list[tuple[float | None, Cartoon]]]] = [
        ("original", "", [(None, cartoon)])]
    tiles += [(t.name, t.mode, [(s, t.apply(cartoon, s)) for s in
                                saliencies or t.sheet or SHEET_SALIENCIES]) for t in templates]
    boxes = np.array([face_box(v, 0.12) for _, _, shots in tiles for _, v in shots])
    box = (*boxes[:, :2].min(axis=0), *boxes[:, 2:].max(axis=0))  # every picture fits
    aspect = (box[3] - box[1]) / (box[2] - box[0])
    cw, ch = cell, round(cell * aspect)
    k = max(len(shots) for _, _, shots in tiles[1:]) if templates else 1
    cols = max(1, min(len(tiles), math.ceil(math.sqrt(len(tiles) * ch / (2 * cw) * 1.6))))
    head, foot, gap = 30, 22, 14
    th = head + ch + foot
    # rows of `cols` two-picture tiles and the original, or one tile of the most pictures
    budget = max(cols * (2 * cw + gap) + cw, k * cw)
    places = _flow([len(shots) * cw for _, _, shots in tiles], budget, gap)
    rows = 1 + max(row for _, row, _ in places)
    sheet = Image.new("RGB", (max(x + w for x, _, w in places) + gap, rows * (th + gap) + gap),
                      (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    with Renderer((cw, ch), strokes, theme) as r:
        for (name, mode, shots), (x, row, tw) in zip(tiles, places):
            y = gap + row * (th + gap)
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


def _flow(widths: list[int], budget: int, gap: int) -> list[tuple[int, int, int]]:
    """(x, row, width) of tiles laid out left to right in rows no wider than `budget`."""
    out, x, row = [], gap, 0
    for w in widths:
        if x > gap and x + w > gap + budget:
            x, row = gap, row + 1
        out.append((x, row, w))
        x += w + gap
    return out
