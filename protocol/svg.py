"""SVG export: every stroke as a filled outline, so browsers and Inkscape show what we draw.

It paints what the OpenGL renderer paints (`look.resolve`: the same fills, curves, tapers and
style geometry, in the same order); grain and brush textures show as solid ink of the style's
mean opacity.
"""

from __future__ import annotations

import os
from xml.sax.saxutils import escape

import numpy as np

from . import look
from .atomic import write_atomic
from .cartoon import Cartoon
from .look import StrokeLook, Theme


def _path_data(polys: list[np.ndarray]) -> str:
    parts = []
    for poly in polys:
        coords = " ".join(f"{x:.2f},{y:.2f}" for x, y in poly)
        parts.append(f"M{coords}Z")
    return "".join(parts)


def to_svg(cartoon: Cartoon, theme: str | Theme = "paper", strokes: str | StrokeLook = "ink",
           fills: bool = True, ink: str | None = None,
           background: str | None | bool = True) -> str:
    """The cartoon as an SVG document: fills (unless `fills` is False), then one `<path>` per line
    in the stroke look `strokes`, grouped by part.

    `theme` picks the colours; `ink` overrides its ink; `background` is the theme's paper (True),
    none (None/False) or a colour."""
    th, st = look.theme(theme), look.stroke_look(strokes)
    ink = ink or th.ink
    paper = th.paper if background is True else (background or None)
    drawing = look.resolve(cartoon, st, fills=fills and bool(th.fills))
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{cartoon.width}" height="{cartoon.height}"'
        f' viewBox="0 0 {cartoon.width} {cartoon.height}">',
        f"<title>{escape(cartoon.meta.get('title', 'pictoon cartoon'))}</title>",
    ]
    if paper:
        out.append(f'<rect width="100%" height="100%" fill="{paper}"/>')
    if drawing.fills:
        out.append('<g id="fills">')
        for part, kind, poly in drawing.fills:
            colour = drawing.colour(th, kind)
            if colour:
                out.append(f'<path data-part="{escape(part)}" data-fill="{kind}" fill="{colour}"'
                           f' d="{_path_data([poly])}"/>')
        out.append("</g>")
    opacity = f' fill-opacity="{st.opacity:g}"' if st.opacity < 1 else ""
    group = None
    for index, (part, line) in enumerate(drawing.lines):
        if part != group:
            if group is not None:
                out.append("</g>")
            out.append(f'<g id="{escape(part)}" fill="{ink}" fill-rule="nonzero"{opacity}>')
            group = part
        out.append(f'<path data-line="{escape(line.name)}"'
                   f' d="{_path_data(drawing.line_polygons(index))}"/>')
    if group is not None:
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def save_svg(cartoon: Cartoon, path: str | os.PathLike, **kw) -> None:
    """Write `cartoon` as SVG to `path` atomically; keywords go to `to_svg`."""
    write_atomic(path, to_svg(cartoon, **kw))
