"""The OpenGL renderer: a cartoon in, anti-aliased pixels out, for as many frames as you like.

One `Renderer` holds a program, a multisampled framebuffer of one size and the stroke look's
textures; each frame is one tessellation, one buffer upload, one draw call, one resolve and
(for capture) one read. Headless it runs on EGL (Mesa's llvmpipe where there is no GPU); in a
window it draws into a context the window made.
"""

from __future__ import annotations

import math
import threading
from importlib import resources

import moderngl
import numpy as np

from pictoon.protocol import look
from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.look import Drawing, StrokeLook, Theme, face_unit, rgb

from .brush import brush_picture
from .tessellate import ATTRIBUTES, FLOATS, FORMAT, mesh

SHADING = {"solid": 0, "grain": 1, "brush": 2}
SAMPLE_SPACING = 2.0  # curve sampling step, output pixels
FILL_TOLERANCE = 0.5  # how far a fill's simplified outline may stray, output pixels
_local = threading.local()


def set_uniform(program: moderngl.Program, name: str, value) -> None:
    """Set the uniform `name` of a shader `program` to `value` (a number, or a tuple for a vector).

    moderngl's stubs type `program[name]` as any member (uniform, block, attribute, varying); the
    check narrows it and says which name was not a uniform."""
    member = program[name]
    if not isinstance(member, moderngl.Uniform):
        raise TypeError(f"{name!r} is not a uniform of this shader")
    member.value = value


def headless_context() -> moderngl.Context:
    """A standalone EGL context, made once per thread (making one takes a good fraction of a
    second on llvmpipe)."""
    ctx = getattr(_local, "ctx", None)
    if ctx is None:
        try:
            # the stub types **settings as dicts; moderngl takes the backend's name
            ctx = moderngl.create_standalone_context(
                backend="egl", require=330)  # type: ignore[arg-type]
        except Exception as exc:  # moderngl raises plain Exceptions for missing EGL/drivers
            raise PictoonError(f"cannot open a headless OpenGL context through EGL: {exc}") from None
        _local.ctx = ctx
    return ctx


def parse_size(text: str) -> tuple[int, int] | int:
    """`text` as `WxH` → (W, H); a single number `N` → N (the longer side, keeping the aspect)."""
    try:
        if "x" in text.lower():
            w, h = (int(v) for v in text.lower().split("x"))
            if 1 <= w <= 8192 and 1 <= h <= 8192:
                return w, h
        elif 1 <= int(text) <= 8192:
            return int(text)
    except ValueError:
        pass
    raise PictoonError(f"--size: expected WxH or N in 1..8192, got {text!r}")


def output_size(cartoon: Cartoon, size: tuple[int, int] | int | None) -> tuple[int, int]:
    """The picture size (W, H) for `cartoon` at `size` (None: its canvas; N: longer side N, keeping
    the aspect; (W, H) as it is)."""
    if size is None:
        return cartoon.width, cartoon.height
    if isinstance(size, (int, np.integer)):
        k = int(size) / max(cartoon.width, cartoon.height)
        return max(1, round(cartoon.width * k)), max(1, round(cartoon.height * k))
    return int(size[0]), int(size[1])


class Renderer:
    """Offscreen renderer of one size: `render(cartoon)` returns an (H, W, 3) uint8 RGB image.

    The cartoon's canvas is fitted into the picture, centred, keeping its aspect; paper fills
    the rest. Make one and call it for every frame (the editor, the animator, the demo do).
    """

    def __init__(self, size: tuple[int, int], strokes: str | StrokeLook = "ink",
                 theme: str | Theme = "paper", fills: bool = True, samples: int = 4,
                 ctx: moderngl.Context | None = None):
        self.ctx = ctx or headless_context()
        self.strokes, self.theme, self.fills = look.stroke_look(strokes), look.theme(theme), fills
        source = resources.files("pictoon.render").joinpath("shaders")
        self.program = self.ctx.program(vertex_shader=source.joinpath("stroke.vert").read_text(),
                                         fragment_shader=source.joinpath("stroke.frag").read_text())
        self.samples = min(samples, self.ctx.max_samples)
        pic = brush_picture()
        self._brush = self.ctx.texture((pic.shape[1], pic.shape[0]), 1,
                                       (pic * 255).astype(np.uint8).tobytes())
        self._brush.repeat_x = self._brush.repeat_y = False
        self._brush.filter = (moderngl.LINEAR, moderngl.LINEAR)  # few rows across: no moire
        self._vbo = self.ctx.buffer(reserve=FLOATS * 4 * 8192, dynamic=True)
        self._ibo = self.ctx.buffer(reserve=4 * 16384, dynamic=True)
        self._vao = self.ctx.vertex_array(self.program, [(self._vbo, FORMAT, *ATTRIBUTES)],
                                          index_buffer=self._ibo, index_element_size=4)
        set_uniform(self.program, "shading", SHADING[self.strokes.shading])
        if "brush" in self.program:
            set_uniform(self.program, "brush", 0)
        self.size = (0, 0)
        self._target_size = (0, 0)
        self._box = (0, 0, 0, 0)  # where the last frame lies in the picture: x, y, w, h
        self.resize(size)
        self.last_vertices = 0

    @staticmethod
    def _upload(buffer: moderngl.Buffer, data: np.ndarray) -> None:
        """Write `data`, growing the buffer when needed (the same GL buffer, so the vertex
        array keeps pointing at it)."""
        if data.nbytes > buffer.size:
            buffer.orphan(int(data.nbytes * 1.5))
        if data.nbytes:
            buffer.write(data.tobytes())

    def resize(self, size: tuple[int, int]) -> None:
        """Change the picture size (a window does when it is resized)."""
        self.size = (max(1, int(size[0])), max(1, int(size[1])))

    def _target(self, size: tuple[int, int]) -> None:
        if size == self._target_size:
            return
        self._release_targets()
        self._target_size = size
        self._msaa = self.ctx.framebuffer(
            color_attachments=[self.ctx.renderbuffer(size, 4, samples=self.samples)],
            depth_attachment=self.ctx.depth_renderbuffer(size, samples=self.samples))
        self._resolved = self.ctx.framebuffer(color_attachments=[self.ctx.renderbuffer(size, 4)])

    @property
    def framebuffer(self) -> moderngl.Framebuffer:
        """The single-sample framebuffer the last frame was resolved into."""
        return self._resolved

    def drawing(self, cartoon: Cartoon) -> Drawing:
        """The cartoon tessellated for this renderer's size and stroke look."""
        scale = self._fit(cartoon)[0]
        return look.resolve(cartoon, self.strokes, spacing=SAMPLE_SPACING / scale,
                            fills=self.fills and bool(self.theme.fills))

    def draw(self, cartoon: Cartoon, top_down: bool = True, letterbox: bool = True) -> None:
        """Draw `cartoon` as a frame into `framebuffer`; `top_down` puts the picture's top row first
        in memory (what a capture wants; a window wants it False). With `letterbox` the GL
        picture is just the canvas, and `read` adds the paper margins (a software rasteriser then
        spends nothing on them); without, `framebuffer` is the whole picture."""
        scale, ox, oy = self._fit(cartoon)
        w, h = self.size
        if letterbox:
            iw, ih = min(w, round(cartoon.width * scale)), min(h, round(cartoon.height * scale))
            x0, y0 = (w - iw) // 2, (h - ih) // 2
            self._box, ox, oy, w, h = (x0, y0, iw, ih), ox - x0, oy - y0, iw, ih
        else:
            self._box = (0, 0, w, h)
        self._target((w, h))
        m = mesh(self.drawing(cartoon), self.theme, FILL_TOLERANCE / scale)
        self.last_vertices = len(m.vertices)
        self._upload(self._vbo, m.vertices)
        self._upload(self._ibo, m.indices)
        flip = 1 if top_down else -1
        set_uniform(self.program, "view", (2 * scale / w, 2 * scale / h * flip,
                                           2 * ox / w - 1, (2 * oy / h - 1) * flip))
        set_uniform(self.program, "unit", face_unit(cartoon))
        self._msaa.use()
        self._msaa.clear(*rgb(self.theme.paper), 1.0, depth=1.0)
        self._brush.use(0)
        # Fills and solid strokes are opaque: painting order alone is right, and a software
        # rasteriser is much quicker without blending or depth. Textured strokes blend, and
        # their per-line depth keeps each sample from being inked twice by one line.
        self.ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST)
        if m.fill_indices:
            self._vao.render(moderngl.TRIANGLES, vertices=m.fill_indices)
        if self.strokes.shading != "solid":
            self.ctx.enable(moderngl.BLEND | moderngl.DEPTH_TEST)
            self.ctx.depth_func = "<"
            self.ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        if len(m.indices) > m.fill_indices:
            self._vao.render(moderngl.TRIANGLES, vertices=len(m.indices) - m.fill_indices,
                             first=m.fill_indices)
        self.ctx.copy_framebuffer(self._resolved, self._msaa)

    def read(self) -> np.ndarray:
        """The last frame as (H, W, 3) uint8, in the order it was drawn (see `draw`)."""
        x0, y0, iw, ih = self._box
        inner = np.frombuffer(self._resolved.read(components=3, alignment=1),
                              np.uint8).reshape(ih, iw, 3)
        w, h = self.size
        if (iw, ih) == (w, h):
            return inner
        out = np.empty((h, w, 3), np.uint8)
        out[:] = np.round(np.array(rgb(self.theme.paper)) * 255).astype(np.uint8)
        out[y0:y0 + ih, x0:x0 + iw] = inner
        return out

    def render(self, cartoon: Cartoon) -> np.ndarray:
        """`cartoon` drawn into the renderer's target and read back as (H, W, 3) uint8 RGB."""
        self.draw(cartoon)
        return self.read()

    def _fit(self, cartoon: Cartoon) -> tuple[float, float, float]:
        """Scale and offset (output pixels) that fit the canvas into the picture."""
        w, h = self.size
        scale = min(w / cartoon.width, h / cartoon.height)
        return scale, (w - cartoon.width * scale) / 2, (h - cartoon.height * scale) / 2

    def _release_targets(self) -> None:
        for name in ("_msaa", "_resolved"):
            fbo = getattr(self, name, None)
            if fbo is not None:
                for att in (*fbo.color_attachments, fbo.depth_attachment):
                    if att is not None:
                        att.release()
                fbo.release()

    def close(self) -> None:
        """Release the GL objects the renderer made (the context is shared: it stays)."""
        self._release_targets()
        for obj in (self._vao, self._vbo, self._ibo, self._brush, self.program):
            obj.release()

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


SUPERSAMPLED_PIXELS = 8_000_000
"""At most this many pixels are drawn for a supersampled still (memory and time)."""


def render_image(cartoon: Cartoon, size: tuple[int, int] | int | None = None,
                 strokes: str | StrokeLook = "ink", theme: str | Theme = "paper",
                 fills: bool = True, supersample: int = 2) -> np.ndarray:
    """One picture of `cartoon` as (H, W, 3) uint8 RGB at `size` (`output_size`), in the look
    `strokes` on `theme`, with fills unless `fills` is False (for many pictures, keep a
    `Renderer`).

    A still picture is drawn `supersample` times larger and box-filtered down: with the 4× MSAA a
    software rasteriser offers, that is 4·supersample² coverage samples per pixel, so stroke edges
    come out as smooth as a browser's exact coverage (a sticker is looked at closely; live frames
    keep plain MSAA for speed). Pictures of many megapixels, whose edges are a small share of them,
    are drawn at less (`SUPERSAMPLED_PIXELS`)."""
    w, h = output_size(cartoon, size)
    k = max(1, min(int(supersample), math.isqrt(SUPERSAMPLED_PIXELS // max(w * h, 1))))
    with Renderer((w * k, h * k), strokes, theme, fills) as r:
        big = r.render(cartoon)
    if k == 1:
        return big
    box = big.reshape(h, k, w, k, 3).mean(axis=(1, 3), dtype=np.float32)
    return np.round(box).astype(np.uint8)
