"""What a template does to one part (`PartSpec`, `Move`), and the bounds every template keeps.

Everything here is in *part-normalised* coordinates (`ops.part_frame`: the mouth's canonical lip
frame, or the part's box centre and size in the face's tilt), so the same spec fits every face.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pictoon.protocol.cartoon import Line
from pictoon.protocol.errors import PictoonError

from .match import even

EDIT_MODES = ("change", "replace")  # what an edit can be saved as
MODES = (*EDIT_MODES, "caricature")
SWAP_AT = 0.5  # saliency at which lines only one side has appear, vanish or swap
MAX_SALIENCY = 3.0


class TemplateError(PictoonError):
    """A template file or name that cannot be used; says which and why."""


def check_saliency(s: float) -> float:
    """`s` as a float, or a `TemplateError` unless it is finite and in [0, MAX_SALIENCY]
    (beyond that the shapes fold over)."""
    s = float(s)
    if not (math.isfinite(s) and 0.0 <= s <= MAX_SALIENCY):
        raise TemplateError(f"saliency must be in [0, {MAX_SALIENCY:g}], got {s:g}")
    return s


@dataclass
class Move:
    """How one existing line moves (change mode): its neutral points and their shift."""

    source: np.ndarray  # (n, 2) neutral control points, part-normalised
    delta: np.ndarray  # (n, 2) their displacement, part-normalised
    closed: bool = False


@dataclass
class PartSpec:
    """What a template does to one part.

    `lip`: change mode, the 20 lip points' shift in the mouth frame; replace mode, the lip
    itself. `moves` (change) and `lines` (replace: the whole part) are normalised; `add`
    lines appear; `off`/`on`/`remove` map a line name to the saliency where it happens.
    """

    lip: np.ndarray | None = None  # (20, 2)
    moves: dict[str, Move] = field(default_factory=dict)
    lines: list[Line] = field(default_factory=list)
    add: list[Line] = field(default_factory=list)
    off: dict[str, float] = field(default_factory=dict)
    on: dict[str, float] = field(default_factory=dict)
    remove: dict[str, float] = field(default_factory=dict)

    @cached_property
    def shapes(self) -> dict[str, tuple[np.ndarray, bool]]:
        """The lines targets are matched against, evenly resampled (made once: matching is
        most of the cost of applying a template)."""
        lines = ({k: (m.source, m.closed) for k, m in self.moves.items()} if self.moves else
                 {ln.name: (ln.points, ln.closed) for ln in self.lines})
        return {k: (even(p, c), c) for k, (p, c) in lines.items() if len(p) >= 2}
