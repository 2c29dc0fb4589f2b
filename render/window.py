"""An on-screen window (glfw): the live cartoon, resizable, vsynced.

Keys: q or Esc quits, s saves a screenshot (PNG in the current folder), i toggles an overlay
with the frame rate and the lip latency, 1-9 ease to the expression palette's entries and 0
back to neutral (when the pose has a palette: `pictoon render --expressions`). Frames are drawn
by the same `Renderer` as headless ones (offscreen, multisampled) and copied to the window, so a
screenshot is what you see.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import cv2
import moderngl
import numpy as np

from pictoon.protocol.errors import PictoonError

from .gl import Renderer, set_uniform
from .player import Player
from .sinks import save_png

_OVERLAY_VERT = """#version 330
uniform vec4 rect; in vec2 in_corner; out vec2 uv;
void main() { uv = in_corner; gl_Position = vec4(rect.xy + in_corner * rect.zw, 0.0, 1.0); }
"""
_OVERLAY_FRAG = """#version 330
uniform sampler2D text; in vec2 uv; out vec4 frag;
void main() { frag = texture(text, vec2(uv.x, 1.0 - uv.y)); }
"""


class Overlay:
    """A line of text in the top-left corner, drawn with OpenCV into a texture."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=_OVERLAY_VERT, fragment_shader=_OVERLAY_FRAG)
        quad = np.array([0, 0, 1, 0, 0, 1, 1, 1], np.float32)
        self.vbo = ctx.buffer(quad.tobytes())
        self.vao = ctx.vertex_array(self.program, [(self.vbo, "2f", "in_corner")])
        self.texture: moderngl.Texture | None = None
        self.text: str | None = None

    def draw(self, text: str, window_size: tuple[int, int]) -> None:
        """Draw `text` in the top-left corner of a window of `window_size` (w, h) pixels; the text's
        texture is remade only when it changes."""
        texture = self.texture
        if texture is None or text != self.text:
            (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.5, 1)
            img = np.zeros((th + base + 8, tw + 12, 4), np.uint8)
            img[..., 3] = 150
            cv2.putText(img, text, (6, th + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                        (255, 255, 255, 255), 1, cv2.LINE_AA)
            if texture is not None:
                texture.release()
            texture = self.texture = self.ctx.texture((img.shape[1], img.shape[0]), 4,
                                                      img.tobytes())
            self.text = text
        w, h = window_size
        tw, th = texture.size
        set_uniform(self.program, "rect", (-1 + 8 / w, 1 - (8 + th) * 2 / h, tw * 2 / w, th * 2 / h))
        texture.use(0)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.vao.render(moderngl.TRIANGLE_STRIP)


def run_window(player: Player, size: tuple[int, int], strokes, theme, fills: bool = True,
               title: str = "pictoon", screenshots: Path = Path("."),
               frames: int | None = None) -> None:
    """Show the player's frames, `size` (W, H) pixels in the look `strokes` on `theme` (with fills
    unless `fills` is False), in a window called `title` until it is closed (or `frames` have
    been shown); `s` saves a screenshot into the folder `screenshots`."""
    import glfw

    if not glfw.init():
        raise PictoonError("cannot open a window: no display (try --headless)")
    try:
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.RESIZABLE, True)
        window = glfw.create_window(size[0], size[1], title, None, None)
        if not window:
            raise PictoonError("cannot open a window: the display refused an OpenGL 3.3 context")
        glfw.make_context_current(window)
        glfw.swap_interval(1)
        ctx = moderngl.create_context()
        renderer = Renderer(glfw.get_framebuffer_size(window), strokes, theme, fills, ctx=ctx)
        overlay = Overlay(ctx)
        state = {"overlay": False, "shot": False}

        def on_key(win, key, scancode, action, mods):
            if action != glfw.PRESS:
                return
            if key in (glfw.KEY_Q, glfw.KEY_ESCAPE):
                glfw.set_window_should_close(win, True)
            elif key == glfw.KEY_S:
                state["shot"] = True
            elif key == glfw.KEY_I:
                state["overlay"] = not state["overlay"]
            elif glfw.KEY_0 <= key <= glfw.KEY_9:  # an expression palette's 0 (neutral) to 9
                select = getattr(player.pose.expressions, "select", None)
                if select is not None:
                    select(key - glfw.KEY_0)

        glfw.set_key_callback(window, on_key)
        start = time.perf_counter()
        ticks: deque[float] = deque(maxlen=60)
        shown = 0
        while not glfw.window_should_close(window) and (frames is None or shown < frames):
            fb = glfw.get_framebuffer_size(window)
            if fb[0] > 0 and fb[1] > 0:
                renderer.resize(fb)
                renderer.draw(player.cartoon(time.perf_counter() - start), top_down=False,
                              letterbox=False)
                player.frame_ready()
                ctx.copy_framebuffer(ctx.screen, renderer.framebuffer)
                if state["shot"]:
                    state["shot"] = False
                    path = _free_name(screenshots, time.strftime("pictoon-%Y%m%d-%H%M%S"))
                    save_png(renderer.read()[::-1], path)
                    print(f"saved {path}", flush=True)
                ticks.append(time.perf_counter())
                if state["overlay"]:
                    ctx.screen.use()
                    overlay.draw(_overlay_text(ticks, player), fb)
            glfw.swap_buffers(window)
            glfw.poll_events()
            shown += 1
        player.stats.seconds = time.perf_counter() - start
        renderer.close()
    finally:
        glfw.terminate()


def _free_name(folder: Path, stem: str) -> Path:
    path, n = folder / f"{stem}.png", 1
    while path.exists():
        path, n = folder / f"{stem}-{n}.png", n + 1
    return path


def _overlay_text(ticks, player: Player) -> str:
    fps = (len(ticks) - 1) / (ticks[-1] - ticks[0]) if len(ticks) > 1 and ticks[-1] > ticks[0] else 0
    text = f"{fps:5.1f} fps"
    lat = player.stats.latency[-25:]
    if lat:
        text += f" | lip latency {1000 * np.mean(lat):5.1f} ms"
    if player.source is None:
        text += " | still"
    return text
