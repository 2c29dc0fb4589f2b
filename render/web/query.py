"""A page's look from its URL: `?strokes=pencil&theme=colour&fill=0&size=512&bg=transparent`.

Parsed once here for the page, its WebSocket and /cartoon.svg, so they agree; a bad value is a
`PictoonError` the server answers with 400 and one line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from pictoon.protocol import look
from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.look import StrokeLook, Theme

from ..gl import SAMPLE_SPACING, output_size, parse_size

_COLOUR = re.compile(r"#[0-9a-fA-F]{6}")
_YES, _NO = ("1", "true", "yes", "on"), ("0", "false", "no", "off")
TRANSPARENT = ("transparent", "none")


@dataclass(frozen=True)
class PageLook:
    """Stroke look, theme, fills, picture size (None: the browser's viewport) and background
    (a colour, or None for transparent)."""

    strokes: StrokeLook
    theme: Theme
    fills: bool
    size: tuple[int, int] | int | None
    background: str | None

    def picture(self, cartoon: Cartoon, viewport: tuple[int, int] | None) -> tuple[int, int]:
        """Picture size in CSS pixels: `size` as `pictoon render --size` reads it, else the
        viewport, else the cartoon's canvas."""
        if self.size is not None:
            return output_size(cartoon, self.size)
        return viewport or (cartoon.width, cartoon.height)


def one(query: dict[str, list[str]], name: str) -> str | None:
    """The value of `name` in a parsed query string (the last one given wins)."""
    values = query.get(name)
    return values[-1] if values else None


def page_look(query: dict[str, list[str]]) -> PageLook:
    """The look a page asks for; unknown parameters are ignored, bad values refused."""
    strokes = look.stroke_look(one(query, "strokes") or "ink")
    theme = look.theme(one(query, "theme") or "paper")
    fill = (one(query, "fill") or "1").lower()
    if fill not in _YES + _NO:
        raise PictoonError(f"fill: expected 1 or 0, got {fill!r}")
    size_text = one(query, "size")
    try:
        size = parse_size(size_text) if size_text else None
    except PictoonError:
        raise PictoonError(f"size: expected WxH or N in 1..8192, got {size_text!r}") from None
    bg = one(query, "bg") or "paper"
    if bg.lower() in TRANSPARENT:
        background = None
    elif bg == "paper":
        background = theme.paper
    elif _COLOUR.fullmatch(bg):
        background = bg
    else:
        raise PictoonError(f"bg: expected paper, transparent or #rrggbb, got {bg!r}")
    return PageLook(strokes, theme, fill in _YES, size, background)


def viewport(query: dict[str, list[str]]) -> tuple[int, int] | None:
    """The browser's viewport the page reports on its WebSocket (`vw`, `vh`), if sane."""
    try:
        w, h = int(one(query, "vw") or 0), int(one(query, "vh") or 0)
    except ValueError:
        return None
    return (w, h) if 1 <= w <= 8192 and 1 <= h <= 8192 else None


def spacing(cartoon: Cartoon, picture: tuple[int, int]) -> float:
    """Curve sampling step in canvas units for a picture: the GL renderer's, so a page of the
    same size gets the same outlines as `pictoon render --png`."""
    scale = min(picture[0] / cartoon.width, picture[1] / cartoon.height)
    return SAMPLE_SPACING / scale
