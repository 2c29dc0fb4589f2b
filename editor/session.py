"""The editor's state and actions, GUI-free: the document with undo, the selection, template
previews and their saliency, naming a new template, adding a line, and pointer drags that move,
scale and turn parts or move one control point.

A window (`app.EditorWindow`) only forwards its events here, in canvas pixels with the `View`
it draws through; tests drive an `Editor` the same way without one.
"""

from __future__ import annotations

import logging
import math
import os
import string
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pictoon.protocol.cartoon import Cartoon, Line, load
from pictoon.protocol.errors import PictoonError

from . import ops
from .follow import carried, follow
from .history import Document
from .pointer import (
    HANDLE_PICK,
    PICK,
    Drag,
    View,
    control_points,
    handles,
    nearest_line,
    part_box,
    pick_part,
)
from .templates import (
    MAX_SALIENCY,
    Template,
    library,
    save_template,
    template_from_edit,
    user_dir,
)

log = logging.getLogger(__name__)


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
        """The cartoon as shown now (a preview or drag included)."""
        return self.doc.cartoon

    def say(self, text: str) -> None:
        """Show `text` in the status line (and log it)."""
        self.status = text
        log.info(text)

    # -- steps --------------------------------------------------------------------------------
    def settle(self) -> None:
        """Keep whatever step is open (a preview, a wheel scale)."""
        self.doc.commit()
        self.preview = None

    def do(self, op, *args, label: str | None = None) -> None:
        """Apply the part operation `op(cartoon, *args)` as one undo step called `label`, keeping
        any open step first; an edit the cartoon refuses is said, not raised. Parts riding on
        the edited ones (the glasses on the eyes) are carried along (`follow.carried`)."""
        self.settle()
        try:
            self.doc.do(carried(op), *args, label=label)
        except PictoonError as exc:
            self.say(str(exc))

    def undo(self) -> None:
        """Undo the last step (dropping a preview), keeping the selection where it still exists."""
        self._history(self.doc.undo(), "undid", "undo")

    def redo(self) -> None:
        """Redo the last undone step, keeping the selection where it still exists."""
        self._history(self.doc.redo(), "redid", "redo")

    def _history(self, label: str | None, did: str, verb: str) -> None:
        self.preview = None
        self._keep_selection()
        self.say(f"{did} {label}" if label else f"nothing to {verb}")

    def _keep_selection(self) -> None:
        if self.part not in self.cartoon.parts:
            self.part = self.line = None
        elif self.line not in [ln.name for ln in self.cartoon.parts[self.part].lines]:
            self.line = None

    # -- templates ----------------------------------------------------------------------------
    def pick_template(self, index: int, only_part: bool = False) -> None:
        """Preview palette template `index` (on the selected part alone when `only_part`); picking
        the previewed one again keeps it."""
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
        """Set the saliency for the previewed (or next) template to `value`, clamped to [0,
        MAX_SALIENCY]; a preview follows at once."""
        self.saliency = float(min(max(value, 0.0), MAX_SALIENCY))
        if self.preview:
            self.preview.saliency = self.saliency
            self._show_preview()

    def _show_preview(self) -> None:
        p = self.preview
        if p is None:
            return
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
        """Keep the previewed template as one undo step."""
        if self.preview:
            name, s = self.preview.template.name, self.preview.saliency
            self.settle()
            self.say(f"applied {name} at {s:.2f}")

    def drop_preview(self) -> None:
        """Drop the previewed template: the cartoon is as before it."""
        if self.preview:
            self.doc.cancel()
            self.preview = None
            self.say("preview dropped")

    def name_template(self, mode: str = "change") -> None:
        """Start typing a name for the `mode` ("change" or "replace") template `save_template` will
        make (Enter saves it)."""
        self.naming = Naming(mode, self._free_name())
        self._say_naming()

    def type_name(self, ch: str) -> None:
        """Type character `ch` into the template name (a space types '-'; characters unsafe in a
        file name are ignored)."""
        n = self.naming
        ch = "-" if ch == " " else ch
        if n is None or ch not in NAME_CHARS:
            return
        n.text = (ch if n.fresh else n.text + ch)[:60]
        n.fresh = False
        self._say_naming()

    def erase_name(self) -> None:
        """Erase the name's last character (all of the offered default)."""
        if self.naming is not None:
            self.naming.text = "" if self.naming.fresh else self.naming.text[:-1]
            self.naming.fresh = False
            self._say_naming()

    def cancel_naming(self) -> None:
        """Stop naming: no template is saved."""
        self.naming = None
        self.say("template not saved")

    def finish_naming(self) -> None:
        """Save the template under the typed name, unless the name is empty or taken (then say so
        and go on typing)."""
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
        if n is None:
            return
        self.say(f"{n.mode} template name: {n.text}_   (Enter saves, Esc cancels)")

    def _free_name(self) -> str:
        stem = f"{self.path.name.split('.')[0]}-{self.part or 'face'}"
        n = 1
        while (user_dir() / f"{stem}-{n}.json").exists():
            n += 1
        return f"{stem}-{n}"

    def save_template(self, mode: str = "change", name: str | None = None) -> None:
        """Save the selected part (or every changed part) as a `mode` template called `name`
        (default: a free one) in the user folder; it joins the palette."""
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
        """Keep any open step and write the cartoon to its file."""
        self.settle()
        self.doc.save()
        self.say(f"saved {self.path}")

    def _beside(self, suffix: str) -> Path:
        return self.path.with_name(self.path.name.split(".")[0] + suffix)

    def export(self, kind: str) -> None:
        """Write the cartoon beside its file as `kind` "svg" or "png"."""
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
        """Save the cartoon as the next free key frame beside its file (`NAME.keyN.toon.json`), for
        `pictoon animate --expr`."""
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
        """Select `part` (None: nothing) and optionally its `line`, and say so."""
        self.part, self.line = part, line
        if part:
            self.say(f"{part}" + (f" / {line}" if line else "") + ": drag points, box, handles")
        else:
            self.say("nothing selected")

    def next_part(self, step: int = 1) -> None:
        """Select the part `step` places after the selected one (negative: before), wrapping."""
        names = list(self.cartoon.parts)
        i = names.index(self.part) if self.part in names else -1 if step > 0 else 0
        self.select(names[(i + step) % len(names)])

    def toggle_line(self) -> None:
        """Switch the selected line on or off; with a part selected and no line, every line of
        the part (off if any is on: one key for a set such as `hair_strands`). One undo step."""
        if self.part and self.line:
            on = self.cartoon.parts[self.part].line(self.line).on
            self.do(ops.set_line_on, self.part, self.line, not on,
                    label=f"{'off' if on else 'on'} {self.line}")
            self.say(f"{self.part}.{self.line} {'off' if on else 'on'}")
        elif self.part:
            on = any(ln.on for ln in self.cartoon.parts[self.part].lines)
            self.do(ops.set_part_on, self.part, not on,
                    label=f"{'off' if on else 'on'} {self.part}")
            self.say(f"{self.part}: every line {'off' if on else 'on'}")
        else:
            self.say("select a part or a line first (click on it)")

    def delete_line(self) -> None:
        """Delete the selected line (one undo step)."""
        if self.part and self.line:
            self.do(ops.delete_line, self.part, self.line, label=f"delete {self.line}")
            self.say(f"deleted {self.part}.{self.line}")
            self.line = None
        else:
            self.say("select a line first (click on it)")

    def nudge(self, scale: float = 1.0, turn: float = 0.0, shift=(0.0, 0.0)) -> None:
        """Scale the selected part by `scale`, turn it by `turn` radians and move it by `shift` (dx,
        dy) pixels, each one undo step."""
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
        base = self.doc.base
        self.doc.preview(follow(base, ops.scale_part(base, self.part, self._wheel)))

    def start_line(self) -> None:
        """Start adding a line: presses on the canvas become its points until `finish_line`."""
        self.settle()
        self.adding = []
        self.say(f"adding a line to {self.part or 'a new part extra'}: click points, Enter ends")

    def finish_line(self) -> None:
        """Add the line being drawn (two points or more) to the selected part, else to a part
        `extra`, and select it."""
        pts, self.adding = self.adding, None
        if pts is None or len(pts) < 2:
            self.say("a line needs two points or more")
            return
        part = self.part or "extra"
        width = float(np.median([ln.width for _, ln in self.cartoon.lines()] or [3.0]))
        self.do(ops.add_line, part, Line("line", np.array(pts), width=width), label="add line")
        self.select(part, self.cartoon.parts[part].lines[-1].name)

    # -- the pointer --------------------------------------------------------------------------
    def press(self, xy: np.ndarray, view: View) -> None:
        """A left-button press at canvas pixel `xy` (2,), the cartoon shown through `view`.

        Adding a line: a point of it. Else, on the selected part, a control point, a handle or
        the box starts a drag (one undo step, kept by `release`); a stroke of another part
        inside the box selects that part; anywhere else selects what is under the pointer
        (or nothing)."""
        xy = np.asarray(xy, float)
        self.quit_armed = False
        if self.adding is not None:
            self.adding.append(view.to_cartoon(xy))
            self.say(f"{len(self.adding)} points: click more, Enter ends, Esc drops")
            return
        if self.part is None or not self._grab(xy, view):
            self.select(*pick_part(xy, self.cartoon, view))

    def drag_to(self, xy: np.ndarray, view: View) -> None:
        """The pointer, held down since `press`, is now at canvas pixel `xy` (2,) (the cartoon shown
        through `view`): the drag's part shown changed that far from where it started, the
        parts riding on it with it (`follow`: the glasses on a dragged eye); nothing when no
        drag is on."""
        d, part = self.drag, self.part
        if d is None or part is None:
            return
        here, base = view.to_cartoon(xy), self.doc.base
        if d.kind == "point":
            shown = ops.move_point(base, part, d.line, d.index, here)
        elif d.kind == "move":
            shown = ops.translate_part(base, part, here - d.start)
        elif d.kind == "scale":
            k = np.hypot(*(here - d.centre)) / max(np.hypot(*(d.start - d.centre)), 1e-6)
            shown = ops.scale_part(base, part, max(k, 0.05), about=d.centre)
        else:  # rotate
            a0 = math.atan2(*(d.start - d.centre)[::-1])
            a1 = math.atan2(*(here - d.centre)[::-1])
            shown = ops.rotate_part(base, part, a1 - a0, about=d.centre)
        self.doc.preview(follow(base, shown))

    def release(self) -> None:
        """The button is up: a drag in progress becomes one undo step."""
        if self.drag is not None:
            self.drag = None
            self.doc.commit()

    def _grab(self, xy: np.ndarray, view: View) -> bool:
        """Start a drag on what of the selected part is at `xy`; False when nothing is (or
        when the press selected another part's stroke instead)."""
        assert self.part is not None
        part = self.cartoon.parts[self.part]
        here = view.to_cartoon(xy)
        for line, i, s in control_points(part, view):
            if np.hypot(*(s - xy)) <= PICK:
                self.line = line
                self._begin_drag(Drag("point", here, line, i), f"drag {self.part}.{line}[{i}]")
                self.say(f"{self.part} / {line} point {i}")
                return True
        box = part_box(part, view)
        for name, s in handles(box).items():
            if np.hypot(*(s - xy)) <= HANDLE_PICK:
                kind = name.rstrip("0123")
                self._begin_drag(Drag(kind, here, centre=ops.part_centre(part)),
                                 f"{kind} {self.part}")
                return True
        if box is None or not ((box[0] <= xy).all() and (xy <= box[1]).all()):
            return False
        d, other, stroke = nearest_line(xy, self.cartoon.parts.values(), view)
        if d <= PICK and other != self.part:  # another part's stroke: select that
            self.select(other, stroke)
            return True
        if d <= PICK:
            self.line = stroke
        self._begin_drag(Drag("move", here), f"move {self.part}")
        self.say(f"{self.part}" + (f" / {self.line}" if self.line else ""))
        return True

    def _begin_drag(self, drag: Drag, label: str) -> None:
        self.settle()
        self.drag = drag
        self.doc.begin(label)
