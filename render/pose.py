"""The per-frame pose: base cartoon → expressions → life's blink and brows → the lip frame on
the resulting mouth → life's head motion.

An expression hook is any `Callable[[Cartoon, float], Cartoon]` (the editor's templates and key
frames supply one): it gets the base cartoon and the animation time in seconds and returns the
cartoon as it should look then, smiling, frowning, raising brows. The lip frame is applied
onto the mouth the expressions left, with `onto_mouth` (its `MouthMap` kept for a whole
talk): so the lips speak within a smile. A
`Life` (`protocol/life.py`), fed the lip frames' scalars through `feed`, blinks and raises the
brows on top of the expressions and moves the finished head as one transform.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable

import numpy as np

from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.life import HeadFrame, Life, LifeState, head_transform
from pictoon.protocol.mouth import PHOTO_MOUTH, MouthMap, rest_lip

Expression = Callable[[Cartoon, float], Cartoon]

LIP_GAIN = 1.0
"""How much more boldly the cartoon's lips move than the lip frames say. The lip model is
calibrated so its openings span a tracked speaker's (`daemon/learn.py`), so the lips move as
much as the speaker's; a user who wants a bolder cartoon raises it. The neutral mouth stays as
drawn whatever the gain."""

LIFE_STEPS = 100
"""Life's blink and brow weights are laid on in steps of 1/100: a full brow raise moves the
sample cartoon's brows 19 px of its 512, so a step is 0.2 px at 512 px and 0.4 px at 1080 (and
the window and the web page glide between frames)."""
MAX_FEATURED = 1024  # stepped results kept for one expressed cartoon, of each kind


@dataclass
class Pose:
    """Poses one cartoon frame by frame: `pose(t, lip)` → the cartoon to draw."""

    base: Cartoon
    expressions: Expression | None = None
    lip_gain: float = LIP_GAIN
    life: Life | None = None
    state: LifeState | None = field(default=None, init=False)  # life at the last pose
    _featured_from: Cartoon | None = field(default=None, init=False, repr=False)
    _blinked: dict[int, Cartoon] = field(default_factory=dict, init=False, repr=False)
    _browed: dict[int, Cartoon] = field(default_factory=dict, init=False, repr=False)
    _featured: dict[tuple[int, int], Cartoon] = field(default_factory=dict, init=False,
                                                       repr=False)
    _rested: tuple[tuple[bytes, str, float], MouthMap] | None = field(default=None, init=False,
                                                                       repr=False)
    _lipped: tuple[Cartoon, bytes, float, Cartoon] | None = field(default=None, init=False,
                                                                  repr=False)

    def feed(self, t: float, scalars: dict[str, float]) -> None:
        """A lip frame's scalars, in effect from time `t`, for life (nothing without one)."""
        if self.life is not None:
            self.life.feed(t, scalars)

    @cached_property
    def head(self) -> HeadFrame:
        """The head's pivot and size, from the base cartoon (an expression does not move it)."""
        return HeadFrame.of(self.base)

    def _features(self, cartoon: Cartoon, state: LifeState) -> Cartoon:
        """Life's blink and brows laid onto `cartoon`, their weights in steps of 1/LIFE_STEPS.

        Laying a template on costs more than the rest of a pose, and the brows follow the
        voice on every frame: for the cartoon the expressions last gave (the base itself when
        none run) the shut eyes are kept per stepped blink, the raised brows per stepped brow
        and the two merged per pair (`Life.merged`), so a new pair lays on one template at
        most (a cartoon without landmarks: the brows again after a new blink), and a part
        whose stepped weight did not change is the very same object (the web server then
        knows it unchanged without comparing points)."""
        assert self.life is not None
        blink, brow = round(state.blink * LIFE_STEPS), round(state.brow * LIFE_STEPS)
        if self._featured_from is not cartoon or len(self._featured) >= MAX_FEATURED:
            self._featured_from, self._featured, self._blinked, self._browed = cartoon, {}, {}, {}
        out = self._featured.get((blink, brow))
        if out is None:
            life = self.life
            eyes = _kept(self._blinked, blink, lambda: life.eyes_shut(cartoon, self.base,
                                                                      blink / LIFE_STEPS))
            brows = _kept(self._browed, brow, lambda: life.brows_raised(cartoon, brow / LIFE_STEPS))
            out = self._featured[(blink, brow)] = life.merged(eyes, brows, cartoon,
                                                              brow / LIFE_STEPS)
        return out

    def _rest(self, cartoon: Cartoon) -> MouthMap:
        """The map of lip frames onto the mouth lip sync rests on in `cartoon` (`rest_lip`: the
        photo's opening closed), kept while its mouth's points, `meta.photo_mouth` and the
        gain are the same: every lip frame of a talk would close the same opening and work
        out the same mouth frame again."""
        assert cartoon.mouth is not None and cartoon.mouth.lip is not None
        key = (np.asarray(cartoon.mouth.lip).tobytes(), repr(cartoon.meta.get(PHOTO_MOUTH)),
               self.lip_gain)
        if self._rested is None or self._rested[0] != key:
            self._rested = key, MouthMap.of(rest_lip(cartoon.mouth.lip, cartoon.meta),
                                            self.lip_gain)
        return self._rested[1]

    def _with_lip(self, cartoon: Cartoon, lip: np.ndarray) -> Cartoon:
        """`cartoon` with the canonical lip `lip` (20, 2) on its mouth; the very same object
        as last time when the cartoon and the lip are (a silent stream repeats one neutral
        frame: then nothing is posed again, and the web server sees the mouth unchanged
        without comparing its points)."""
        if type(lip) is not np.ndarray or lip.dtype != np.float64:  # (LipMotion's already is)
            lip = np.asarray(lip, dtype=np.float64)
        key = lip.tobytes()
        last = self._lipped
        if last is not None and last[0] is cartoon and last[1] == key and last[2] == self.lip_gain:
            return last[3]
        out = cartoon.with_lip(self._rest(cartoon).onto(lip))
        self._lipped = cartoon, key, self.lip_gain, out
        return out

    def pose(self, t: float, lip: np.ndarray | None = None, move_head: bool = True) -> Cartoon:
        """The cartoon at time `t` with the canonical lip frame `lip` (None: as drawn);
        `move_head=False` leaves life's head transform (`head_matrix(self.state, self.head)`)
        to the caller, as the web page applies it to the drawing as a whole."""
        cartoon = self.base if self.expressions is None else self.expressions(self.base, t)
        if self.life is not None:
            self.state = self.life.at(t)
            cartoon = self._features(cartoon, self.state)
        if lip is not None and cartoon.mouth is not None and cartoon.mouth.lip is not None:
            cartoon = self._with_lip(cartoon, lip)
        if self.state is not None and move_head:
            cartoon = head_transform(cartoon, self.state, self.head)
        return cartoon


def _kept(kept: dict[int, Cartoon], key: int, make: Callable[[], Cartoon]) -> Cartoon:
    """`kept[key]`, made by `make()` and kept the first time it is asked for."""
    out = kept.get(key)
    if out is None:
        out = kept[key] = make()
    return out
