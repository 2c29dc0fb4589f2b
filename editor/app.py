"""The interactive editor: a glfw window showing the cartoon through the renderer.

The window draws and lays out; what a click, drag or key does is the GUI-free
`session.Editor`'s, which the window forwards its events to.

Click a part to select it: its box, scale handles (corners), turn handle (the circle above) and
control points appear. Drag a point to move it, the box to move the part, a handle to scale or
turn it. The palette on the right previews a template live; its saliency follows the slider
and the mouse wheel until Enter (or any other edit) keeps it. Every change is one undo step.
Press h for the keys.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError

from .overlay import (
    ACCENT_SOFT,
    MUTED,
    PANEL_BG,
    TEXT,
    Layer,
    Rect,
    button,
    help_box,
    new_picture,
    point,
    slider,
    square,
)
from .picture import font
from .pointer import View, control_points, handles, part_box
from .session import Editor

PANEL = 250  # panel width, pixels
SLIDER_TOP = 2.0  # the slider's right end (the wheel may go on to MAX_SALIENCY)

HELP = [
    ("click", "select a part (again: the line under the cursor)"),
    ("drag", "point: move it; box: move the part"),
    ("drag handles", "corner: scale the part; circle: turn it"),
    ("palette", "preview a template (shift-click: on the selected part only)"),
    ("wheel / slider", "saliency of the previewed template (else: scale the part)"),
    ("Enter / Esc", "keep / drop the preview (or the line being added)"),
    ("1 .. 9", "preview palette template 1..9"),
    ("Tab", "next part"),
    ("+ - [ ] arrows", "scale, turn, move the selected part"),
    ("o", "switch the selected line (or the part's lines) on/off"),
    ("Delete / x", "delete the selected line"),
    ("a", "add a line: click its points, Enter to finish"),
    ("ctrl-z / ctrl-y", "undo / redo (also z / y)"),
    ("ctrl-s / s", "save the cartoon"),
    ("e / p", "export SVG / PNG beside the cartoon"),
    ("t / T", "name the selection as a change / replace template; Enter saves it"),
    ("k", "save the cartoon as a key frame"),
    ("h", "this help"),
    ("q", "quit (twice when there are unsaved changes)"),
]


class EditorWindow:
    """The glfw window around an `Editor`: layout, drawing, mouse and keys."""

    def __init__(self, editor: Editor, size: int | None = None, strokes: str = "ink",
                 stats: str | None = None):
        import glfw
        import moderngl

        from pictoon.render import Renderer

        self.glfw, self.ed = glfw, editor
        if not glfw.init():
            raise PictoonError("cannot open a window: no display (is DISPLAY set?)")
        c = editor.cartoon
        side = size or min(760, max(640, c.width, c.height))
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        self.win = glfw.create_window(side + PANEL, side, f"pictoon edit - {editor.path.name}",
                                      None, None)
        if not self.win:
            glfw.terminate()
            raise PictoonError("cannot open a window with OpenGL 3.3")
        glfw.make_context_current(self.win)
        glfw.swap_interval(1)
        self.ctx = moderngl.create_context()
        self.renderer = Renderer((side, side), strokes, ctx=self.ctx)
        self.panel_layer, self.canvas_layer = Layer(self.ctx), Layer(self.ctx)
        self._panel_key: tuple | None = None
        self._fb = glfw.get_framebuffer_size(self.win)
        self.stats_path = stats
        self.frame_times: list[float] = []
        self.drag_frames: list[float] = []
        self.dirty = True
        self.mouse = np.zeros(2)
        self.mods = 0
        self.sliding = False  # the saliency slider is being dragged
        self._swallow_char = False
        glfw.set_mouse_button_callback(self.win, self._on_button)
        glfw.set_cursor_pos_callback(self.win, self._on_cursor)
        glfw.set_scroll_callback(self.win, self._on_scroll)
        glfw.set_key_callback(self.win, self._on_key)
        glfw.set_char_callback(self.win, self._on_char)
        glfw.set_framebuffer_size_callback(self.win, self._on_resize)
        glfw.set_window_refresh_callback(self.win, lambda *_: self._touch())

    # -- layout -------------------------------------------------------------------------------
    def _touch(self) -> None:
        self.dirty = True

    def _on_resize(self, win, w: int, h: int) -> None:
        self._fb = (w, h)
        self._panel_key = None
        self._touch()

    @property
    def size(self) -> tuple[int, int]:
        """The framebuffer size (asking the X server each time costs a round trip)."""
        return self._fb

    @property
    def canvas(self) -> Rect:
        """The canvas's rectangle in window pixels: the window left of the panel."""
        w, h = self.size
        return Rect(0, 0, max(1, w - PANEL), max(1, h))

    def view(self) -> View:
        """How the canvas shows the cartoon now (it follows the window's size)."""
        return View.fit(self.ed.cartoon, self.canvas.w, self.canvas.h)

    def widgets(self) -> dict[str, Rect]:
        """Where each panel widget is (window pixels)."""
        x0 = self.canvas.w + 14
        w = PANEL - 28
        out = {}
        y = 64
        rows = max(1, int((self.size[1] - 64 - 236) // 26))
        for i in range(min(len(self.ed.palette), rows)):
            out[f"template:{i}"] = Rect(x0, y, w, 23)
            y += 26
        out["slider"] = Rect(x0 + 6, y + 26, w - 12, 22)
        y += 62
        names = ["undo", "redo", "save", "help", "svg", "png", "template", "keyframe"]
        for i, name in enumerate(names):
            out[f"button:{name}"] = Rect(x0 + (i % 2) * (w // 2 + 2), y + (i // 2) * 30,
                                         w // 2 - 2, 26)
        return out

    def _selection(self) -> tuple[list[tuple[str, int, np.ndarray]], tuple | None]:
        """The selected part's control points and box on screen, for drawing."""
        part = self.ed.cartoon.parts.get(self.ed.part) if self.ed.part else None
        if part is None:
            return [], None
        view = self.view()
        return control_points(part, view), part_box(part, view)

    # -- mouse: forwarded to the editor ---------------------------------------------------------
    def _cursor(self) -> np.ndarray:
        wx, wy = self.glfw.get_cursor_pos(self.win)
        ww, wh = self.glfw.get_window_size(self.win)
        fw, fh = self.size
        return np.array([wx * fw / max(ww, 1), wy * fh / max(wh, 1)])

    def _on_button(self, win, button_, action, mods) -> None:
        glfw, ed = self.glfw, self.ed
        self._touch()
        xy = self._cursor()
        if action == glfw.RELEASE:
            self.sliding = False
            ed.release()
        elif button_ == glfw.MOUSE_BUTTON_RIGHT:
            ed.select(None)
        elif button_ == glfw.MOUSE_BUTTON_LEFT:
            if self.canvas.contains(*xy):
                ed.press(xy, self.view())
            else:
                ed.quit_armed = False
                self._panel_click(xy, mods)

    def _on_cursor(self, win, x, y) -> None:
        if self.sliding:
            self._touch()
            self._slide(self._cursor())
        elif self.ed.drag is not None:
            self._touch()
            self.ed.drag_to(self._cursor(), self.view())

    def _on_scroll(self, win, dx, dy) -> None:
        self._touch()
        ed = self.ed
        if ed.preview is not None or not self.canvas.contains(*self._cursor()):
            ed.set_saliency(round(ed.saliency + 0.05 * dy, 4))
            if ed.preview is None:
                ed.say(f"saliency for the next template: {ed.saliency:.2f}")
        elif ed.part:
            ed.wheel_scale(dy)

    def _panel_click(self, xy: np.ndarray, mods: int) -> None:
        ed = self.ed
        for name, rect in self.widgets().items():
            if not rect.contains(*xy) and not (name == "slider" and Rect(
                    rect.x - 10, rect.y - 6, rect.w + 20, rect.h + 12).contains(*xy)):
                continue
            kind, _, what = name.partition(":")
            if kind == "template":
                ed.pick_template(int(what), only_part=bool(mods & self.glfw.MOD_SHIFT))
            elif kind == "slider":
                self.sliding = True
                self._slide(xy)
            else:
                {"undo": ed.undo, "redo": ed.redo, "save": ed.save, "svg": lambda: ed.export("svg"),
                 "png": lambda: ed.export("png"), "template": ed.name_template,
                 "keyframe": ed.save_keyframe, "help": self._toggle_help}[what]()
            return

    def _slide(self, xy: np.ndarray) -> None:
        rect = self.widgets()["slider"]
        self.ed.set_saliency(round(SLIDER_TOP * (xy[0] - rect.x) / rect.w, 3))
        if self.ed.preview is None:
            self.ed.say(f"saliency for the next template: {self.ed.saliency:.2f}")

    def _toggle_help(self) -> None:
        self.ed.show_help = not self.ed.show_help

    # -- keys ---------------------------------------------------------------------------------
    def _on_key(self, win, key, scancode, action, mods) -> None:
        glfw, ed = self.glfw, self.ed
        if action not in (glfw.PRESS, glfw.REPEAT):
            return
        self._touch()
        self._swallow_char = False
        ctrl = bool(mods & glfw.MOD_CONTROL)
        shift = bool(mods & glfw.MOD_SHIFT)
        if key != glfw.KEY_Q:
            ed.quit_armed = False
        if ed.naming is not None:  # typing a template name: the letters come by _on_char
            {glfw.KEY_ENTER: ed.finish_naming, glfw.KEY_KP_ENTER: ed.finish_naming,
             glfw.KEY_ESCAPE: ed.cancel_naming,
             glfw.KEY_BACKSPACE: ed.erase_name}.get(key, lambda: None)()
            return
        step = 10.0 if shift else 1.0
        keys = {
            glfw.KEY_ESCAPE: self._escape,
            glfw.KEY_ENTER: self._enter, glfw.KEY_KP_ENTER: self._enter,
            glfw.KEY_TAB: lambda: ed.next_part(-1 if shift else 1),
            glfw.KEY_DELETE: ed.delete_line, glfw.KEY_BACKSPACE: ed.delete_line,
            glfw.KEY_LEFT: lambda: ed.nudge(shift=(-step, 0)),
            glfw.KEY_RIGHT: lambda: ed.nudge(shift=(step, 0)),
            glfw.KEY_UP: lambda: ed.nudge(shift=(0, -step)),
            glfw.KEY_DOWN: lambda: ed.nudge(shift=(0, step)),
            glfw.KEY_F1: self._toggle_help,
        }
        if ctrl:
            keys.update({glfw.KEY_Z: ed.redo if shift else ed.undo, glfw.KEY_Y: ed.redo,
                         glfw.KEY_S: ed.save})
        if key in keys:
            keys[key]()
            return
        if ctrl:
            return
        letters = {
            glfw.KEY_Z: ed.undo, glfw.KEY_Y: ed.redo, glfw.KEY_S: ed.save,
            glfw.KEY_H: self._toggle_help, glfw.KEY_E: lambda: ed.export("svg"),
            glfw.KEY_P: lambda: ed.export("png"), glfw.KEY_O: ed.toggle_line,
            glfw.KEY_X: ed.delete_line, glfw.KEY_A: ed.start_line, glfw.KEY_K: ed.save_keyframe,
            glfw.KEY_T: lambda: self._start_naming("replace" if shift else "change"),
            glfw.KEY_Q: self._quit,
        }
        if key in letters:
            letters[key]()
        elif glfw.KEY_1 <= key <= glfw.KEY_9:
            ed.pick_template(key - glfw.KEY_1, only_part=shift)

    def _start_naming(self, mode: str) -> None:
        self.ed.name_template(mode)
        self._swallow_char = True  # the "t" of this key press is not the name's first letter

    def _on_char(self, win, codepoint) -> None:
        # layout-independent symbols for scale and turn
        ch = chr(codepoint)
        if self._swallow_char:
            self._swallow_char = False
        elif self.ed.naming is not None:
            self._touch()
            self.ed.type_name(ch)
        elif ch in "+=-_[]":
            self._touch()
            self.ed.nudge(scale={"+": 1.05, "=": 1.05, "-": 1 / 1.05, "_": 1 / 1.05}.get(ch, 1.0),
                          turn={"[": -math.radians(3), "]": math.radians(3)}.get(ch, 0.0))

    def _escape(self) -> None:
        ed = self.ed
        if ed.show_help:
            ed.show_help = False
        elif ed.adding is not None:
            ed.adding = None
            ed.say("line dropped")
        elif ed.preview:
            ed.drop_preview()
        else:
            ed.select(None)

    def _enter(self) -> None:
        if self.ed.adding is not None:
            self.ed.finish_line()
        else:
            self.ed.keep_preview()

    def _quit(self) -> None:
        ed = self.ed
        if ed.doc.dirty and not ed.quit_armed:
            ed.quit_armed = True
            ed.say("unsaved changes: q again quits without saving, s saves")
            return
        self.glfw.set_window_should_close(self.win, True)

    # -- drawing ------------------------------------------------------------------------------
    def frame(self) -> None:
        """Draw one frame: the cartoon, the panel (repainted only when its state changed) and the
        marks of the selection, then swap buffers."""
        t0 = time.perf_counter()
        w, h = self.size
        area = self.canvas
        self.renderer.resize((int(area.w), int(area.h)))
        self.renderer.draw(self.ed.cartoon, top_down=False, letterbox=False)
        self.ctx.screen.use()
        self.ctx.viewport = (0, 0, w, h)
        self.ctx.copy_framebuffer(self.ctx.screen, self.renderer.framebuffer)
        key = self._panel_state()
        if key != self._panel_key:
            self._panel_key = key
            self.panel_layer.upload(self._paint_panel())
        self.panel_layer.show(area.w, 0, (w, h))
        layer = self._paint_canvas()
        if layer is not None:
            pic, x, y = layer
            self.canvas_layer.upload(pic)
            self.canvas_layer.show(x, y, (w, h))
        self.glfw.swap_buffers(self.win)
        self.frame_times.append(time.perf_counter() - t0)
        if self.ed.drag is not None:
            self.drag_frames.append(time.perf_counter())

    def _paint_canvas(self):
        """The layer over the cartoon (selection, handles, points, help), cut to what it
        covers so that a drag uploads a small picture; None when there is nothing to show."""
        ed = self.ed
        area = self.canvas
        if ed.show_help:
            pic, draw = new_picture((int(area.w), int(area.h)))
            help_box(draw, Rect(0, 0, area.w, area.h), HELP)
            return pic, 0, 0
        points, box = self._selection()
        marks = [s for _, _, s in points] + list(handles(box).values())
        if ed.adding:
            marks += list(self.view().to_screen(np.array(ed.adding)))
        if not marks:
            return None
        pts = np.array(marks)
        lo = np.floor(np.maximum(pts.min(axis=0) - 12, 0))
        hi = np.ceil(np.minimum(pts.max(axis=0) + 12, [area.w, area.h]))
        if (hi <= lo).any():
            return None
        pic, draw = new_picture((int(hi[0] - lo[0]), int(hi[1] - lo[1])))

        def at(p):
            return tuple(np.asarray(p, float) - lo)

        if box is not None:
            (x0, y0), (x1, y1) = at(box[0]), at(box[1])
            draw.rectangle([x0, y0, x1, y1], fill=ACCENT_SOFT[:3] + (25,),
                           outline=ACCENT_SOFT[:3] + (200,), width=2)
            hs = {k: at(v) for k, v in handles(box).items()}
            draw.line([(x0 + x1) / 2, y0, *hs["rotate"]], fill=ACCENT_SOFT[:3] + (200,), width=2)
            point(draw, hs["rotate"], 7, (255, 255, 255, 255))
            for k in ("scale0", "scale1", "scale2", "scale3"):
                square(draw, hs[k], 6)
        for line, _, s in points:
            chosen = line == ed.line
            point(draw, at(s), 5 if chosen else 4,
                  ACCENT_SOFT[:3] + (255,) if chosen else (255, 255, 255, 230))
        if ed.adding:
            pts = [at(p) for p in self.view().to_screen(np.array(ed.adding))]
            if len(pts) > 1:
                draw.line(pts, fill=(230, 80, 40, 255), width=2)
            for p in pts:
                point(draw, p, 4, (230, 80, 40, 255), outline=(230, 80, 40, 255))
        return pic, lo[0], lo[1]

    def _panel_state(self) -> tuple:
        ed = self.ed
        p = ed.preview
        return (self.size, ed.status, ed.part, ed.line, ed.saliency, ed.doc.dirty,
                ed.doc.can_undo, ed.doc.can_redo, len(ed.palette),
                None if p is None else (p.template.name, p.saliency))

    def _paint_panel(self):
        ed = self.ed
        w, h = self.size
        x0 = self.canvas.w
        pic, draw = new_picture((PANEL, h))
        draw.rectangle([0, 0, PANEL, h], fill=PANEL_BG)
        draw.line([0, 0, 0, h], fill=(210, 210, 210, 255), width=1)
        title = ed.path.name + (" *" if ed.doc.dirty else "")
        draw.text((14, 14), title, fill=TEXT, font=font(16))
        sel = ed.part or "no part selected"
        if ed.line:
            sel += f" / {ed.line}"
        draw.text((14, 38), sel, fill=MUTED, font=font(13))
        for name, r in self.widgets().items():
            rect = Rect(r.x - x0, r.y, r.w, r.h)
            kind, _, what = name.partition(":")
            if kind == "template":
                t = ed.palette[int(what)]
                on = ed.preview is not None and ed.preview.template.name == t.name
                key = f"{int(what) + 1}" if int(what) < 9 else ""
                button(draw, rect, f"{key}  {t.name}" if key else f"    {t.name}", on,
                       note=f"{ed.preview.saliency:.2f}" if on else t.mode[0])
            elif kind == "slider":
                slider(draw, rect, ed.saliency, SLIDER_TOP, f"saliency {ed.saliency:.2f}")
            else:
                enabled = {"undo": ed.doc.can_undo, "redo": ed.doc.can_redo}.get(what, True)
                button(draw, rect, what, False, size=13, muted=not enabled)
        lines = _wrap(ed.status, 30)[:3]
        y = h - 16 * len(lines) - 14  # the last line clear of the bottom edge
        for chunk in lines:
            draw.text((14, y), chunk, fill=TEXT, font=font(12))
            y += 16
        return pic

    # -- running ------------------------------------------------------------------------------
    def run(self) -> int:
        """Show the window until it is closed, drawing only when something changed; returns the exit
        code (0) and writes the `--stats` file, if asked."""
        glfw = self.glfw
        try:
            while not glfw.window_should_close(self.win):
                if self.dirty:
                    self.dirty = False
                    self.frame()
                if self.ed.drag is not None or self.sliding:
                    glfw.poll_events()
                else:
                    glfw.wait_events_timeout(0.1)
        finally:
            self._write_stats()
            self.renderer.close()
            glfw.destroy_window(self.win)
            glfw.terminate()
        return 0

    def _write_stats(self) -> None:
        if not self.stats_path:
            return
        times = np.array(self.frame_times[1:] or [0.0]) * 1000
        drag = np.array(self.drag_frames)
        gaps = np.diff(drag)
        gaps = gaps[gaps < 0.25]  # pauses between drags are not frames
        stats = {"frames": len(self.frame_times), "draw_ms_median": float(np.median(times)),
                 "draw_ms_p95": float(np.percentile(times, 95)),
                 "drag_frames": int(len(drag)),
                 "drag_fps": float(1.0 / gaps.mean()) if len(gaps) else 0.0,
                 "renderer": self.ctx.info.get("GL_RENDERER", "")}
        Path(self.stats_path).write_text(json.dumps(stats, indent=1) + "\n")


def _wrap(text: str, width: int) -> list[str]:
    out, line = [], ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > width:
            out.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return out + ([line] if line else [])


def run_editor(path: str | os.PathLike, size: int | None = None, strokes: str = "ink",
               stats: str | None = None) -> int:
    """Open the editor window on the cartoon file `path` (a `size`-pixel square canvas, default by
    the cartoon; strokes in the look `strokes`) and return when it closes; with `stats`, frame
    timings are written there as JSON."""
    return EditorWindow(Editor(path), size, strokes, stats).run()
