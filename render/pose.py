"""The per-frame pose: base cartoon → expressions → the lip frame on the resulting mouth.

An expression hook is any `Callable[[Cartoon, float], Cartoon]` (the editor's templates and key
frames supply one): it gets the base cartoon and the animation time in seconds and returns the
cartoon as it should look then, smiling, frowning, raising brows. The lip frame is applied last,
onto the mouth the expressions left, with `onto_mouth`: so the lips speak within a smile.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.mouth import onto_mouth

Expression = Callable[[Cartoon, float], Cartoon]

LIP_GAIN = 1.0
"""How much more boldly the cartoon's lips move than the lip frames say. The lip model is
calibrated so its openings span a tracked speaker's (`daemon/learn.py`), so the lips move as
much as the speaker's; a user who wants a bolder cartoon raises it. The neutral mouth stays as
drawn whatever the gain."""


@dataclass
class Pose:
    """Poses one cartoon frame by frame: `pose(t, lip)` → the cartoon to draw."""

    base: Cartoon
    expressions: Expression | None = None
    lip_gain: float = LIP_GAIN

    def pose(self, t: float, lip: np.ndarray | None = None) -> Cartoon:
        """The cartoon at time `t` with the canonical lip frame `lip` (None: as drawn)."""
        cartoon = self.base if self.expressions is None else self.expressions(self.base, t)
        if lip is None or cartoon.mouth is None or cartoon.mouth.lip is None:
            return cartoon
        return cartoon.with_lip(onto_mouth(lip, cartoon.mouth.lip, self.lip_gain))
