"""SVG export: every stroke as a filled outline, so browsers and Inkscape show what we draw."""

from __future__ import annotations

import os
from xml.sax.saxutils import escape

import numpy as np

from .atomic import write_atomic
from .cartoon import Cartoon
from .geometry import line_ribbons, polygons


def _path_data(polys: list[np.ndarray]) -> str:
    parts = []
    for poly in polys:
        coords = " ".join(f"{x:.2f},{y:.2f}" for x, y in poly)
        parts.append(f"M{coords}Z")
    return "".join(parts)


def to_svg(cartoon: Cartoon, ink: str = "#1a1a1a", background: str | None = "#ffffff") -> str:
    """The cartoon as an SVG document: one `<path>` per line, grouped by part."""
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{cartoon.width}" height="{cartoon.height}"'
        f' viewBox="0 0 {cartoon.width} {cartoon.height}">',
        f"<title>{escape(cartoon.meta.get('title', 'pictoon cartoon'))}</title>",
    ]
    if background:
        out.append(f'<rect width="100%" height="100%" fill="{background}"/>')
    for part in cartoon.parts.values():
        out.append(f'<g id="{escape(part.name)}" fill="{ink}" fill-rule="nonzero">')
        for line in part.lines:
            if not line.on or len(line.points) < 2:
                continue
            polys = [p for rib in line_ribbons(line.points, line.width, line.taper, line.closed,
                                               line.splits) for p in polygons(rib)]
            if polys:
                out.append(f'<path data-line="{escape(line.name)}" d="{_path_data(polys)}"/>')
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def save_svg(cartoon: Cartoon, path: str | os.PathLike, **kw) -> None:
    write_atomic(path, to_svg(cartoon, **kw))
