"""The editor's 2-D layer over the rendered cartoon: panel, handles, points, help.

It is painted with Pillow into one RGBA picture the size of the window and laid over the GL
frame as a blended texture: a few shapes and some text a frame, cheap beside the cartoon, and
the same drawing code for every widget.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np
from PIL import Image, ImageDraw

from pictoon.render.gl import set_uniform

from .picture import font

PANEL_BG = (246, 246, 243, 255)
ACCENT = (36, 110, 230)
ACCENT_SOFT = (36, 110, 230, 60)
TEXT = (30, 30, 30, 255)
MUTED = (110, 110, 110, 255)
HANDLE = (255, 255, 255, 255)

_VERT = """
#version 330
uniform vec4 rect;  // x, y, w, h in clip space
in vec2 pos;
out vec2 uv;
void main() { uv = vec2(pos.x, 1.0 - pos.y); gl_Position = vec4(rect.xy + pos * rect.zw, 0.0, 1.0); }
"""
_FRAG = """
#version 330
uniform sampler2D layer;
in vec2 uv;
out vec4 colour;
void main() { colour = texture(layer, uv); }
"""


@dataclass
class Rect:
    """A rectangle in window pixels: top-left (`x`, `y`), width `w` and height `h`."""

    x: float
    y: float
    w: float
    h: float

    def contains(self, px: float, py: float) -> bool:
        """Whether the point (`px`, `py`) is inside (the right and bottom edges are not)."""
        return self.x <= px < self.x + self.w and self.y <= py < self.y + self.h

    @property
    def box(self) -> list[float]:
        """[x0, y0, x1, y1] with inclusive corners, as PIL draws rectangles."""
        return [self.x, self.y, self.x + self.w - 1, self.y + self.h - 1]


class Layer:
    """An RGBA picture laid over part of the window; uploaded again only when it changes."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=_VERT, fragment_shader=_FRAG)
        quad = np.array([0, 0, 1, 0, 0, 1, 1, 1], dtype="f4")
        self._vbo = ctx.buffer(quad.tobytes())
        self._vao = ctx.vertex_array(self.program, [(self._vbo, "2f", "pos")])
        self._tex: moderngl.Texture | None = None

    def upload(self, picture: Image.Image) -> None:
        """Send `picture` (RGBA) to the GPU, remaking the texture only when its size changed."""
        if self._tex is None or self._tex.size != picture.size:
            if self._tex is not None:
                self._tex.release()
            self._tex = self.ctx.texture(picture.size, 4)
            self._tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._tex.write(picture.tobytes())

    def show(self, x: float, y: float, window: tuple[int, int]) -> None:
        """Draw the last upload with its top-left corner at window pixel (x, y)."""
        if self._tex is None:
            return
        (w, h), (ww, wh) = self._tex.size, window
        set_uniform(self.program, "rect", (2 * x / ww - 1, 1 - 2 * (y + h) / wh, 2 * w / ww, 2 * h / wh))
        self._tex.use(0)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self._vao.render(moderngl.TRIANGLE_STRIP)
        self.ctx.disable(moderngl.BLEND)


def new_picture(size: tuple[int, int]) -> tuple[Image.Image, ImageDraw.ImageDraw]:
    """A transparent RGBA picture of `size` (w, h) and a drawing context on it."""
    pic = Image.new("RGBA", size, (0, 0, 0, 0))
    return pic, ImageDraw.Draw(pic)


def button(draw: ImageDraw.ImageDraw, rect: Rect, label: str, on: bool = False,
           size: int = 14, note: str = "", muted: bool = False) -> None:
    """Draw on `draw` a palette or panel button in `rect`: `label` on the left, `note` on the right;
    `on` fills it, `muted` greys the text; `size` is the label's font size."""
    fill = (*ACCENT, 255) if on else (255, 255, 255, 255)
    draw.rounded_rectangle(rect.box, radius=5, fill=fill, outline=(200, 200, 200, 255))
    ink = (255, 255, 255, 255) if on else (175, 175, 175, 255) if muted else TEXT
    draw.text((rect.x + 8, rect.y + rect.h / 2), label, fill=ink, font=font(size), anchor="lm")
    if note:
        draw.text((rect.x + rect.w - 8, rect.y + rect.h / 2), note, fill=ink,
                  font=font(size - 2), anchor="rm")


def slider(draw: ImageDraw.ImageDraw, rect: Rect, value: float, top: float, label: str) -> None:
    """Draw on `draw` the saliency slider in `rect`: `value` on a track from 0 to `top`, a tick at
    1, and `label` above it."""
    y = rect.y + rect.h / 2
    draw.text((rect.x, rect.y - 2), label, fill=MUTED, font=font(13), anchor="ls")
    draw.line([rect.x, y, rect.x + rect.w, y], fill=(180, 180, 180, 255), width=4)
    one = rect.x + rect.w / top
    draw.line([one, y - 7, one, y + 7], fill=(150, 150, 150, 255), width=1)
    x = rect.x + rect.w * min(max(value / top, 0.0), 1.0)
    draw.line([rect.x, y, x, y], fill=(*ACCENT, 255), width=4)
    draw.ellipse([x - 8, y - 8, x + 8, y + 8], fill=(*ACCENT, 255), outline=HANDLE, width=2)


def point(draw: ImageDraw.ImageDraw, xy, r: float, fill, outline=(*ACCENT, 255)) -> None:
    """Draw on `draw` a control point: a circle of radius `r` at `xy` (x, y) in `fill`, with an
    `outline`."""
    x, y = xy
    draw.ellipse([x - r, y - r, x + r, y + r], fill=fill, outline=outline, width=2)


def square(draw: ImageDraw.ImageDraw, xy, r: float) -> None:
    """Draw on `draw` a scale handle: a square of half-side `r` at `xy` (x, y)."""
    x, y = xy
    draw.rectangle([x - r, y - r, x + r, y + r], fill=HANDLE, outline=(*ACCENT, 255), width=2)


def help_box(draw: ImageDraw.ImageDraw, area: Rect, lines: list[tuple[str, str]]) -> None:
    """Draw on `draw` the help over `area`: a dark box listing `lines` as (keys, what they do)."""
    draw.rounded_rectangle(Rect(area.x + 20, area.y + 20, area.w - 40, area.h - 40).box,
                           radius=12, fill=(20, 24, 32, 225))
    draw.text((area.x + 44, area.y + 40), "pictoon edit - keys and mouse",
              fill=(255, 255, 255, 255), font=font(18))
    y = area.y + 76
    step = min(22, (area.h - 120) / max(len(lines), 1))
    for key, what in lines:
        draw.text((area.x + 44, y), key, fill=(140, 190, 255, 255), font=font(14))
        draw.text((area.x + 190, y), what, fill=(235, 235, 235, 255), font=font(14))
        y += step
