"""The interactive editor: a glfw window showing the cartoon through the renderer.

Click a part to select it: its box, scale handles (corners), turn handle (the circle above) and
control points appear. Drag a point to move it, the box to move the part, a handle to scale or
turn it. The palette on the right previews a template live; its saliency follows the slider
and the mouse wheel until Enter (or any other edit) keeps it. Every change is one undo step.
Press h for the keys.
"""

from __future__ import annotations

import json
import logging
import math
import os
import string
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Line, load
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.geometry import catmull_rom

from . import ops
from .history import Document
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
from .templates import (
    MAX_SALIENCY,
    Template,
    library,
    save_template,
    template_from_edit,
    user_dir,
)

log = logging.getLogger(__name__)
PANEL = 250  # panel width, pixels
SLIDER_TOP = 2.0  # the slider's right end (the wheel may go on to MAX_SALIENCY)
PICK = 9.0  # how near (pixels) a click must be to a point or stroke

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
    ("o", "switch the selected line on/off"),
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


@dataclass
class Drag:
    """A mouse drag in progress: what it moves and where it started (cartoon pixels)."""

    kind: str  # "point", "move", "scale", "rotate", "slider"
    start: np.ndarray
    line: str = ""
    index: int = 0
    centre: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass
class Preview:
    """A template being previewed on top of the document's open step."""

    template: Template
    saliency: float


@dataclass
class Naming:
    """A template name being typed: it starts as a free default, which the first key replaces."""

    mode: str
    text: str
    fresh: bool = True


NAME_CHARS = frozenset(string.ascii_letters + string.digits + "-_.")  # safe in a file name


class Editor:
    """The editor's state and actions, independent of the window that feeds it events."""

    def __init__(self, path: str | os.PathLike, cartoon: Cartoon | None = None):
        self.path = Path(path)
        self.doc = Document(cartoon if cartoon is not None else load(self.path), self.path)
        self.original = self.doc.cartoon
        self.lib = library()
        self.palette = list(self.lib.values())
        self.part: str | None = None
        self.line: str | None = None
        self.preview: Preview | None = None
        self.saliency = 1.0
        self.drag: Drag | None = None
        self.adding: list[np.ndarray] | None = None
        self.naming: Naming | None = None
        self.show_help = False
        self.status = "click a part to select it; h for help"
        self.quit_armed = False
        self._wheel_part: str | None = None
        self._wheel = 1.0

    @property
    def cartoon(self) -> Cartoon:
        return self.doc.cartoon

    def say(self, text: str) -> None:
        self.status = text
        log.info(text)

    # -- steps --------------------------------------------------------------------------------
    def settle(self) -> None:
        """Keep whatever step is open (a preview, a wheel scale)."""
        self.doc.commit()
        self.preview = None

    def do(self, op, *args, label: str | None = None) -> None:
        self.settle()
        try:
            self.doc.do(op, *args, label=label)
        except PictoonError as exc:
            self.say(str(exc))

    def undo(self) -> None:
        self.preview = None
        label = self.doc.undo()
        self._keep_selection()
        self.say(f"undid {label}" if label else "nothing to undo")

    def redo(self) -> None:
        self.preview = None
        label = self.doc.redo()
        self._keep_selection()
        self.say(f"redid {label}" if label else "nothing to redo")

    def _keep_selection(self) -> None:
        if self.part not in self.cartoon.parts:
            self.part = self.line = None
        elif self.line not in [ln.name for ln in self.cartoon.parts[self.part].lines]:
            self.line = None

    # -- templates ----------------------------------------------------------------------------
    def pick_template(self, index: int, only_part: bool = False) -> None:
        """Preview palette template `index`; picking the previewed one again keeps it."""
        if not 0 <= index < len(self.palette):
            return
        t = self.palette[index]
        if self.preview and self.preview.template.name == t.name:
            self.keep_preview()
            return
        self.settle()
        if only_part and self.part and t.parts:
            if self.part not in t.parts:
                self.say(f"{t.name} does not change {self.part}")
                return
            t = replace(t, parts={self.part: t.parts[self.part]}, name=t.name)
        self.doc.begin(f"template {t.name}")
        self.preview = Preview(t, self.saliency)
        self._show_preview()

    def set_saliency(self, value: float) -> None:
        self.saliency = float(min(max(value, 0.0), MAX_SALIENCY))
        if self.preview:
            self.preview.saliency = self.saliency
            self._show_preview()

    def _show_preview(self) -> None:
        p = self.preview
        try:
            shown = p.template.apply(self.doc.base, p.saliency)
        except PictoonError as exc:  # e.g. a caricature of a cartoon without landmarks
            self.drop_preview()
            self.say(str(exc))
            return
        self.doc.preview(shown)
        where = ", ".join(p.template.parts) or "every part"  # a caricature moves them all
        self.say(f"{p.template.name} at {p.saliency:.2f} on {where}: Enter keeps, Esc drops")

    def keep_preview(self) -> None:
        if self.preview:
            name, s = self.preview.template.name, self.preview.saliency
            self.settle()
            self.say(f"applied {name} at {s:.2f}")

    def drop_preview(self) -> None:
        if self.preview:
            self.doc.cancel()
            self.preview = None
            self.say("preview dropped")

    def name_template(self, mode: str = "change") -> None:
        """Start typing a name for the template `save_template` will make (Enter saves it)."""
        self.naming = Naming(mode, self._free_name())
        self._say_naming()

    def type_name(self, ch: str) -> None:
        n = self.naming
        ch = "-" if ch == " " else ch
        if n is None or ch not in NAME_CHARS:
            return
        n.text = (ch if n.fresh else n.text + ch)[:60]
        n.fresh = False
        self._say_naming()

    def erase_name(self) -> None:
        if self.naming is not None:
            self.naming.text = "" if self.naming.fresh else self.naming.text[:-1]
            self.naming.fresh = False
            self._say_naming()

    def cancel_naming(self) -> None:
        self.naming = None
        self.say("template not saved")

    def finish_naming(self) -> None:
        n = self.naming
        if n is None:
            return
        if not n.text.strip("-_."):
            self.say("a template needs a name: type one, or Esc")
        elif (user_dir() / f"{n.text}.json").exists():
            self.say(f"a template {n.text!r} exists: type another name, or Esc")
        else:
            self.naming = None
            self.save_template(n.mode, n.text)

    def _say_naming(self) -> None:
        n = self.naming
        self.say(f"{n.mode} template name: {n.text}_   (Enter saves, Esc cancels)")

    def _free_name(self) -> str:
        stem = f"{self.path.name.split('.')[0]}-{self.part or 'face'}"
        n = 1
        while (user_dir() / f"{stem}-{n}.json").exists():
            n += 1
        return f"{stem}-{n}"

    def save_template(self, mode: str = "change", name: str | None = None) -> None:
        """Save the selected part (or every changed part) as a template in the user folder."""
        self.settle()
        parts = [self.part] if self.part else None
        name = name or self._free_name()
        try:
            t = template_from_edit(self.original, self.cartoon, name, mode, parts,
                                   f"saved from {self.path.name}")
        except PictoonError as exc:
            self.say(str(exc))
            return
        t.path = save_template(t, user_dir() / f"{name}.json")
        self.lib[name] = t
        self.palette.append(t)
        self.say(f"saved {mode} template {name} ({', '.join(t.parts)})")

    # -- files --------------------------------------------------------------------------------
    def save(self) -> None:
        self.settle()
        self.doc.save()
        self.say(f"saved {self.path}")

    def _beside(self, suffix: str) -> Path:
        return self.path.with_name(self.path.name.split(".")[0] + suffix)

    def export(self, kind: str) -> None:
        from pictoon.protocol.svg import save_svg
        self.settle()
        target = self._beside(f".{kind}")
        if kind == "svg":
            save_svg(self.cartoon, target)
        else:
            from pictoon.render import render_image
            from pictoon.render.sinks import save_png
            save_png(render_image(self.cartoon), target)
        self.say(f"exported {target.name}")

    def save_keyframe(self) -> None:
        self.settle()
        n = 1
        while self._beside(f".key{n}.toon.json").exists():
            n += 1
        target = self._beside(f".key{n}.toon.json")
        key = replace(self.cartoon, meta={**self.cartoon.meta, "keyframe_of": self.path.name})
        key.save(target)
        self.say(f"saved key frame {target.name} (use it with pictoon animate --expr)")

    # -- parts and lines ----------------------------------------------------------------------
    def select(self, part: str | None, line: str | None = None) -> None:
        self.part, self.line = part, line
        if part:
            self.say(f"{part}" + (f" / {line}" if line else "") + ": drag points, box, handles")
        else:
            self.say("nothing selected")

    def next_part(self, step: int = 1) -> None:
        names = list(self.cartoon.parts)
        i = names.index(self.part) if self.part in names else -1 if step > 0 else 0
        self.select(names[(i + step) % len(names)])

    def toggle_line(self) -> None:
        if self.part and self.line:
            on = self.cartoon.parts[self.part].line(self.line).on
            self.do(ops.set_line_on, self.part, self.line, not on,
                    label=f"{'off' if on else 'on'} {self.line}")
            self.say(f"{self.part}.{self.line} {'off' if on else 'on'}")
        else:
            self.say("select a line first (click on it)")

    def delete_line(self) -> None:
        if self.part and self.line:
            self.do(ops.delete_line, self.part, self.line, label=f"delete {self.line}")
            self.say(f"deleted {self.part}.{self.line}")
            self.line = None
        else:
            self.say("select a line first (click on it)")

    def nudge(self, scale: float = 1.0, turn: float = 0.0, shift=(0.0, 0.0)) -> None:
        if not self.part:
            self.say("select a part first")
            return
        if scale != 1.0:
            self.do(ops.scale_part, self.part, scale, label=f"scale {self.part}")
        if turn:
            self.do(ops.rotate_part, self.part, turn, label=f"turn {self.part}")
        if any(shift):
            self.do(ops.translate_part, self.part, np.asarray(shift, float),
                    label=f"move {self.part}")

    def wheel_scale(self, notches: float) -> None:
        """Scale the selected part, all wheel notches in a row making one step."""
        if not self.part:
            return
        if not (self.doc.stepping and self.drag is None and self.preview is None
                and self._wheel_part == self.part):
            self.settle()
            self.doc.begin(f"scale {self.part}")
            self._wheel_part, self._wheel = self.part, 1.0
        self._wheel *= 1.04 ** notches
        self.doc.preview(ops.scale_part(self.doc.base, self.part, self._wheel))

    def start_line(self) -> None:
        self.settle()
        self.adding = []
        self.say(f"adding a line to {self.part or 'a new part extra'}: click points, Enter ends")

    def finish_line(self) -> None:
        pts, self.adding = self.adding, None
        if pts is None or len(pts) < 2:
            self.say("a line needs two points or more")
            return
        part = self.part or "extra"
        width = float(np.median([ln.width for _, ln in self.cartoon.lines()] or [3.0]))
        self.do(ops.add_line, part, Line("line", np.array(pts), width=width), label="add line")
        self.select(part, self.cartoon.parts[part].lines[-1].name)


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
        self._panel_key = None
        self._fb = glfw.get_framebuffer_size(self.win)
        self.stats_path = stats
        self.frame_times: list[float] = []
        self.drag_frames: list[float] = []
        self.dirty = True
        self.mouse = np.zeros(2)
        self.mods = 0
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
        w, h = self.size
        return Rect(0, 0, max(1, w - PANEL), max(1, h))

    def fit(self) -> tuple[float, float, float]:
        c, area = self.ed.cartoon, self.canvas
        k = min(area.w / c.width, area.h / c.height)
        return k, (area.w - c.width * k) / 2, (area.h - c.height * k) / 2

    def to_screen(self, pts: np.ndarray) -> np.ndarray:
        k, ox, oy = self.fit()
        return np.asarray(pts, float) * k + [ox, oy]

    def to_cartoon(self, xy: np.ndarray) -> np.ndarray:
        k, ox, oy = self.fit()
        return (np.asarray(xy, float) - [ox, oy]) / k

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

    # -- hit testing --------------------------------------------------------------------------
    def _points(self) -> list[tuple[str, int, np.ndarray]]:
        """The selected part's control points as (line, index, screen xy), a lip point once."""
        if not self.ed.part:
            return []
        out, seen = [], set()
        for ln in self.ed.cartoon.parts[self.ed.part].lines:
            for i, p in enumerate(ln.points):
                if ln.lip_indices is not None:
                    if ln.lip_indices[i] in seen:
                        continue
                    seen.add(ln.lip_indices[i])
                out.append((ln.name, i, self.to_screen(p)))
        return out

    def _box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The selected part's box on screen (top-left, bottom-right), padded."""
        if not self.ed.part:
            return None
        pts = ops.part_points(self.ed.cartoon.parts[self.ed.part])
        if not len(pts):
            return None
        s = self.to_screen(pts)
        return s.min(axis=0) - 8, s.max(axis=0) + 8

    def _handles(self) -> dict[str, np.ndarray]:
        box = self._box()
        if box is None:
            return {}
        (x0, y0), (x1, y1) = box
        return {"scale0": np.array([x0, y0]), "scale1": np.array([x1, y0]),
                "scale2": np.array([x1, y1]), "scale3": np.array([x0, y1]),
                "rotate": np.array([(x0 + x1) / 2, y0 - 26])}

    def _nearest_line(self, xy: np.ndarray, parts) -> tuple[float, str | None, str | None]:
        best = (math.inf, None, None)
        for part in parts:
            for ln in part.lines:
                if len(ln.points) < 2:
                    continue
                path = self.to_screen(catmull_rom(ln.points, ln.closed and len(ln.points) > 2, 6))
                d = _distance_to_path(xy, path)
                if d < best[0]:
                    best = (d, part.name, ln.name)
        return best

    def _pick_part(self, xy: np.ndarray) -> tuple[str | None, str | None]:
        d, part, line = self._nearest_line(xy, self.ed.cartoon.parts.values())
        if d <= PICK * 1.5:
            return part, line
        inside = []
        for p in self.ed.cartoon.parts.values():
            pts = ops.part_points(p)
            if len(pts):
                s = self.to_screen(pts)
                lo, hi = s.min(axis=0), s.max(axis=0)
                if (lo <= xy).all() and (xy <= hi).all():
                    inside.append((float(np.prod(hi - lo)), p.name))
        return (min(inside)[1], None) if inside else (None, None)

    # -- mouse --------------------------------------------------------------------------------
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
            if ed.drag is not None:
                kind, ed.drag = ed.drag.kind, None
                if kind != "slider":
                    ed.doc.commit()
            return
        if button_ == glfw.MOUSE_BUTTON_RIGHT:
            ed.select(None)
            return
        if button_ != glfw.MOUSE_BUTTON_LEFT:
            return
        ed.quit_armed = False
        if not self.canvas.contains(*xy):
            self._panel_click(xy, mods)
            return
        if ed.adding is not None:
            ed.adding.append(self.to_cartoon(xy))
            ed.say(f"{len(ed.adding)} points: click more, Enter ends, Esc drops")
            return
        self._canvas_press(xy)

    def _canvas_press(self, xy: np.ndarray) -> None:
        ed = self.ed
        here = self.to_cartoon(xy)
        if ed.part:
            for line, i, s in self._points():
                if np.hypot(*(s - xy)) <= PICK:
                    ed.settle()
                    ed.line = line
                    ed.drag = Drag("point", here, line, i)
                    ed.doc.begin(f"drag {ed.part}.{line}[{i}]")
                    ed.say(f"{ed.part} / {line} point {i}")
                    return
            centre = ops.part_centre(ed.cartoon.parts[ed.part])
            for name, s in self._handles().items():
                if np.hypot(*(s - xy)) <= PICK + 2:
                    ed.settle()
                    kind = name.rstrip("0123")
                    ed.drag = Drag(kind, here, centre=centre)
                    ed.doc.begin(f"{kind} {ed.part}")
                    return
            lo, hi = self._box()
            if (lo <= xy).all() and (xy <= hi).all():
                d, part, line = self._nearest_line(xy, ed.cartoon.parts.values())
                if d <= PICK and part != ed.part:  # another part's stroke: select that
                    ed.select(part, line)
                    return
                if d <= PICK:
                    ed.line = line
                ed.settle()
                ed.drag = Drag("move", here)
                ed.doc.begin(f"move {ed.part}")
                ed.say(f"{ed.part}" + (f" / {ed.line}" if ed.line else ""))
                return
        part, line = self._pick_part(xy)
        ed.select(part, line)

    def _on_cursor(self, win, x, y) -> None:
        ed = self.ed
        if ed.drag is None:
            return
        self._touch()
        xy = self._cursor()
        if ed.drag.kind == "slider":
            self._slide(xy)
            return
        here, d = self.to_cartoon(xy), ed.drag
        base = ed.doc.base
        if d.kind == "point":
            ed.doc.preview(ops.move_point(base, ed.part, d.line, d.index, here))
        elif d.kind == "move":
            ed.doc.preview(ops.translate_part(base, ed.part, here - d.start))
        elif d.kind == "scale":
            k = np.hypot(*(here - d.centre)) / max(np.hypot(*(d.start - d.centre)), 1e-6)
            ed.doc.preview(ops.scale_part(base, ed.part, max(k, 0.05), about=d.centre))
        elif d.kind == "rotate":
            a0 = math.atan2(*(d.start - d.centre)[::-1])
            a1 = math.atan2(*(here - d.centre)[::-1])
            ed.doc.preview(ops.rotate_part(base, ed.part, a1 - a0, about=d.centre))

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
                ed.drag = Drag("slider", xy)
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
        if self.ed.drag is not None and self.ed.drag.kind != "slider":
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
        marks = [s for _, _, s in self._points()] + list(self._handles().values())
        if ed.adding:
            marks += list(self.to_screen(np.array(ed.adding)))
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

        box = self._box()
        if box is not None:
            (x0, y0), (x1, y1) = at(box[0]), at(box[1])
            draw.rectangle([x0, y0, x1, y1], fill=ACCENT_SOFT[:3] + (25,),
                           outline=ACCENT_SOFT[:3] + (200,), width=2)
            hs = {k: at(v) for k, v in self._handles().items()}
            draw.line([(x0 + x1) / 2, y0, *hs["rotate"]], fill=ACCENT_SOFT[:3] + (200,), width=2)
            point(draw, hs["rotate"], 7, (255, 255, 255, 255))
            for k in ("scale0", "scale1", "scale2", "scale3"):
                square(draw, hs[k], 6)
        for line, _, s in self._points():
            chosen = line == ed.line
            point(draw, at(s), 5 if chosen else 4,
                  ACCENT_SOFT[:3] + (255,) if chosen else (255, 255, 255, 230))
        if ed.adding:
            pts = [at(p) for p in self.to_screen(np.array(ed.adding))]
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
        glfw = self.glfw
        try:
            while not glfw.window_should_close(self.win):
                if self.dirty:
                    self.dirty = False
                    self.frame()
                if self.ed.drag is not None:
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


def _distance_to_path(p: np.ndarray, path: np.ndarray) -> float:
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                               1e-12), 0, 1)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)))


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
    """Open the editor window on a cartoon file; returns when it closes."""
    return EditorWindow(Editor(path), size, strokes, stats).run()
