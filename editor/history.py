"""An edited cartoon with undo and redo.

Operations never change a cartoon in place (see `ops`), so the history keeps whole cartoons:
undo is a pointer step, and cartoons share every part an edit did not touch. A drag is one
step however many mouse moves it has: `begin` marks it, `preview` shows each move, and
`commit` (or the next `do`) ends it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

from pictoon.protocol.cartoon import Cartoon


class Document:
    """The cartoon being edited, its undo/redo stacks and where it is saved."""

    def __init__(self, cartoon: Cartoon, path: str | os.PathLike | None = None,
                 limit: int = 500):
        self.cartoon = cartoon
        self.path = Path(path) if path is not None else None
        self.limit = limit
        self._undo: list[tuple[Cartoon, str]] = []
        self._redo: list[tuple[Cartoon, str]] = []
        self._saved = cartoon
        self._open: Cartoon | None = None  # the cartoon a drag started from
        self._open_label = "drag"

    # -- changing -----------------------------------------------------------------------------
    def do(self, op: Callable[..., Cartoon], *args, label: str | None = None, **kw) -> Cartoon:
        """Run `op(cartoon, *args, **kw)` as one undoable step called `label` (default: the op's
        name)."""
        self.commit()
        return self.set(op(self.cartoon, *args, **kw), label or str(getattr(op, "__name__", "edit")))

    def set(self, cartoon: Cartoon, label: str = "edit") -> Cartoon:
        """Replace the cartoon by `cartoon` as one undoable step called `label`."""
        self.commit()
        if cartoon is not self.cartoon:
            self._push(self._undo, self.cartoon, label)
            self._redo.clear()
            self.cartoon = cartoon
        return cartoon

    def begin(self, label: str = "drag") -> None:
        """Start a step called `label` made of many previews (a drag)."""
        self.commit()
        self._open, self._open_label = self.cartoon, label

    def preview(self, cartoon: Cartoon) -> None:
        """Show `cartoon`, an intermediate state of the open step, without adding history."""
        if self._open is None:
            self.begin()
        self.cartoon = cartoon

    def commit(self) -> None:
        """End the open step: one undo entry if it changed anything."""
        start, self._open = self._open, None
        if start is not None and start is not self.cartoon:
            self._push(self._undo, start, self._open_label)
            self._redo.clear()

    def cancel(self) -> None:
        """Abandon the open step, back to where it began."""
        if self._open is not None:
            self.cartoon, self._open = self._open, None

    @property
    def base(self) -> Cartoon:
        """The cartoon the open step started from (the current one when none is open)."""
        return self._open if self._open is not None else self.cartoon

    @property
    def stepping(self) -> bool:
        """Whether a step is open (a drag or preview not yet committed)."""
        return self._open is not None

    # -- undo / redo --------------------------------------------------------------------------
    @property
    def can_undo(self) -> bool:
        """Whether there is a step to undo (an open one counts)."""
        return bool(self._undo) or self._open is not None

    @property
    def can_redo(self) -> bool:
        """Whether there is an undone step to redo."""
        return bool(self._redo)

    def undo(self) -> str | None:
        """Step back; returns the label of the undone step (None when there is none)."""
        return self._step(self._undo, self._redo)

    def redo(self) -> str | None:
        """Step forward again; returns the label of the redone step (None when there is none)."""
        return self._step(self._redo, self._undo)

    def _step(self, source: list, target: list) -> str | None:
        """Move one step from `source` to `target`: undo and redo are mirror images."""
        self.commit()
        if not source:
            return None
        cartoon, label = source.pop()
        self._push(target, self.cartoon, label)
        self.cartoon = cartoon
        return label

    def _push(self, stack: list, cartoon: Cartoon, label: str) -> None:
        stack.append((cartoon, label))
        del stack[:-self.limit]

    # -- saving -------------------------------------------------------------------------------
    @property
    def dirty(self) -> bool:
        """Whether the cartoon differs from the one last saved (or loaded)."""
        return self.cartoon is not self._saved

    def save(self, path: str | os.PathLike | None = None) -> Path:
        """Write the cartoon atomically (to `path`, else where it came from)."""
        self.commit()
        target = Path(path) if path is not None else self.path
        if target is None:
            raise ValueError("no path to save to")
        self.cartoon.save(target)
        self.path, self._saved = target, self.cartoon
        return target
