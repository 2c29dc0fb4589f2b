"""Life between the words: blinks, a moving head and brows that follow the voice.

A cartoon that only moves its mouth looks dead within seconds. `Life` turns a lip stream's
scalars (`voice`, and when the daemon sends them `pitch`, `voiced`, `accent`; absent ones read
0) into a `LifeState` at any time: how far the eyes are shut, how far the brows are up, and one
head transform. It is causal (a live stream can drive it), and deterministic: the same seed and
the same frames at the same times give the same states, whatever the display rate asks.

- **Blinks** come at log-normal intervals (median 3.5 s), sooner at a phrase end (voice that
  stops after a second of talk), each 130–270 ms, fully shut over a 60 ms plateau around
  its middle (so a 25 fps frame always sees it shut), now and then a double blink.
- **The head** sways slowly (a few incommensurate sines) and nods on accents (a critically
  damped follower of `accent`, with a small tilt kick of random side at each accent onset),
  bounded to `MAX_TILT` degrees and `MAX_SHIFT` of the face height.
- **Brows** rise with `accent` and with pitch above the speaker's median.

Every output uses this one module: the renderer's `Pose` (window, video, `animate`, the web
page) lays the state onto the cartoon with the editor's own templates (the `blink` template
shuts the eyes the way `wink` shuts one; `brows_up` raises them) and `head_transform`; the
daemon's VMC sender turns it into `Blink_L`/`Blink_R` and the `Head` bone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Callable

import numpy as np

from .cartoon import Cartoon
from .geometry import smoothstep

Operation = Callable[[Cartoon, float], Cartoon]
"""A change by a fraction 0…1 (a template's `apply`): how life shuts eyes and raises brows."""

STEP = 0.01              # seconds: the dynamics' fixed step (independent of the display rate)
BLINK_MEDIAN = 3.5       # seconds between spontaneous blinks (log-normal median)
BLINK_SIGMA = 0.45       # log-normal spread
BLINK_GAP = (1.0, 9.0)   # the shortest and longest interval
BLINK_LENGTH = (0.13, 0.27)  # seconds, start to fully open again
SHUT_HOLD = 0.06         # seconds fully shut, around the middle of each blink
DOUBLE_CHANCE = 0.1      # a second blink right after the first
PHRASE_TALK = 1.0        # seconds of voice before a silence counts as a phrase end
PHRASE_CHANCE = 0.5      # of blinking at a phrase end ...
PHRASE_REST = 2.0        # ... if the last blink was at least this long ago
MAX_TILT = 4.0           # degrees
MAX_SHIFT = 0.03         # of the face height
NOD_SHIFT = 0.02         # face heights down at a full nod
NOD_PITCH = 6.0          # degrees of head pitch at a full nod (VMC)
NOD_TIME = 0.06          # seconds: the nod's response time to an accent
ACCENT_TILT = 1.5        # degrees of tilt kicked in by an accent onset
SWAY_TILT = 1.3          # degrees
SWAY_SHIFT = 0.006       # face heights
BROW_ACCENT, BROW_PITCH = 0.8, 0.06  # brow raise per unit accent, per semitone above the median
BROW_UP, BROW_DOWN = 0.06, 0.3       # seconds: brows rise fast and settle slowly
EYES_SHUT_BY_EXPRESSION = 0.6  # an expression leaving less of an eye open than this: no blinks
CATCH_UP = 1.0           # seconds: a longer gap (nobody asked, or the clock went back) restarts
_NOD_RATE = 1.0 / NOD_TIME  # the nod follower's rate, 1/s, and the tilt kick's
_KICK_RATE = _NOD_RATE / 2.0
_BROW_RISE, _BROW_SETTLE = 1.0 - math.exp(-STEP / BROW_UP), 1.0 - math.exp(-STEP / BROW_DOWN)


@dataclass(frozen=True)
class LifeState:
    """Life at one moment: eyes shut 0…1, brows up 0…1, and the head's motion.

    `nod` is 0…1 (how far down a nod has taken the head), `tilt` degrees (clockwise on
    screen), `shift` the head's translation in face heights (x right, y down, the nod's
    included).
    """

    blink: float = 0.0
    brow: float = 0.0
    nod: float = 0.0
    tilt: float = 0.0
    shift: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0  # degrees, the sway's turn (VMC only; a drawing does not turn)

    def vmc_blendshapes(self) -> dict[str, float]:
        """The VRM blink clips, both eyes alike."""
        b = round(float(np.clip(self.blink, 0.0, 1.0)), 4)
        return {"Blink_L": b, "Blink_R": b}

    def head_quaternion(self) -> tuple[float, float, float, float]:
        """The head bone's local rotation (x, y, z, w) in Unity's axes (left-handed, y up):
        a nod pitches it forward about x, the tilt rolls it about z, the sway turns it about
        y."""
        pitch = math.radians(NOD_PITCH * self.nod)
        yaw, roll = math.radians(self.yaw), math.radians(-self.tilt)
        cx, sx = math.cos(pitch / 2), math.sin(pitch / 2)
        cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
        cz, sz = math.cos(roll / 2), math.sin(roll / 2)
        # Unity's Euler order: z, then x, then y (q = qy * qx * qz)
        return (cy * sx * cz + sy * cx * sz, sy * cx * cz - cy * sx * sz,
                cy * cx * sz - sy * sx * cz, cy * cx * cz + sy * sx * sz)


STILL = LifeState()


def blink_closure(u: float, length: float) -> float:
    """How shut the eyes are `u` seconds into a blink lasting `length`: a fast close, fully
    shut for `SHUT_HOLD` around the middle, a slower opening."""
    if not 0.0 <= u < length:
        return 0.0
    ramp = max(length - SHUT_HOLD, 1e-6)
    close, shut = 0.4 * ramp, 0.4 * ramp + SHUT_HOLD
    if u < close:
        x = u / close
    elif u <= shut:
        return 1.0
    else:
        x = (length - u) / (length - shut)
    return smoothstep(x)


@dataclass
class Life:
    """Blinks, head motion and brows from a lip stream's scalars; `still` keeps all at rest.

    Feed each lip frame with `feed(t, scalars)` at the time it takes effect and ask `at(t)`
    for the state; times are seconds on any clock that only goes forward. `shut` and
    `raise_brows` lay a state onto a cartoon (`features`); without them only the head moves.
    """

    seed: int = 0
    still: bool = False
    shut: Operation | None = None
    raise_brows: Operation | None = None
    blinks: list[tuple[float, float]] = field(default_factory=list, init=False)  # (start, length)
    _rng: np.random.Generator = field(init=False, repr=False)
    _t: float = field(default=0.0, init=False, repr=False)  # the dynamics' clock
    _started: bool = field(default=False, init=False, repr=False)  # has it seen a time yet
    _t0: float = field(default=0.0, init=False, repr=False)
    _queue: list[tuple[float, dict]] = field(default_factory=list, init=False, repr=False)
    _input: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        # sway: three sines per axis, periods 5-15 s, phases from the seed
        self._sines = self._rng.uniform([5.0, 0.0], [15.0, 2 * math.pi],
                                        size=(3, 3, 2)).tolist()  # plain floats: every pose
        self._next = math.inf
        self._talk = 0.0
        self._nod = self._nod_v = 0.0
        self._kick = self._kick_v = 0.0
        self._kick_side = 1.0
        self._brow = 0.0
        self._accent_on = False
        self._inputs = (0.0, 0.0, 0.0, 0.0)  # voice, pitch, accent, voiced, bounded (`_take`)
        self.blinked = 0  # blinks begun (a double blink counts two)

    # -- input ---------------------------------------------------------------------------------
    def feed(self, t: float, scalars: dict[str, float]) -> None:
        """A lip frame's scalars, in effect from time `t`."""
        if not self.still:
            self._sync(t)
            self._queue.append((float(t), dict(scalars)))
            if len(self._queue) > CATCH_UP / STEP:  # fed but not asked: only the last counts
                self._queue.pop(0)

    def at(self, t: float) -> LifeState:
        """The state at time `t` (earlier than a time already asked: the dynamics stay)."""
        if self.still:
            return STILL
        self._sync(t)
        if t - self._t > CATCH_UP:
            self._restart(t)
        while self._t + STEP <= t + 1e-9:
            self._step()
        blink = max((blink_closure(t - s, n) for s, n in self.blinks), default=0.0)
        tilt, sx, sy, yaw = self._sway_at(t - self._t0)
        tilt += ACCENT_TILT * self._kick_side * self._kick
        dx, dy = sx, sy + NOD_SHIFT * self._nod
        norm = math.hypot(dx, dy)
        if norm > MAX_SHIFT:
            dx, dy = dx * MAX_SHIFT / norm, dy * MAX_SHIFT / norm
        return LifeState(blink, self._brow, min(max(float(self._nod), 0.0), 1.0),
                         min(max(float(tilt), -MAX_TILT), MAX_TILT), (dx, dy), yaw)

    # -- the dynamics ----------------------------------------------------------------------------
    def _sync(self, t: float) -> None:
        """Start the clock at the first time seen; a clock gone back (a restarted stream)
        starts it again."""
        if not self._started:
            self._started = True
            self._t = self._t0 = float(t)
            self._next = self._t + self._rng.uniform(0.5, BLINK_MEDIAN)
        elif t < self._t - CATCH_UP:
            self._queue = []
            self._t0 += t - self._t  # the sway goes on where it was
            self._restart(t)

    def _restart(self, t: float) -> None:
        """Jump to time `t` at rest (after a gap nobody watched): the latest input due holds,
        the next blink comes afresh."""
        due = [q for q in self._queue if q[0] <= t]
        if due:
            self._take(due[-1][1])
        self._queue = [q for q in self._queue if q[0] > t]
        self._t = float(t)
        self._nod = self._nod_v = self._kick = self._kick_v = self._brow = self._talk = 0.0
        self.blinks = [(s, n) for s, n in self.blinks if s + n > t]
        self._next = t + self._rng.uniform(0.5, BLINK_MEDIAN)

    def _step(self) -> None:
        self._t += STEP
        now = self._t
        while self._queue and self._queue[0][0] <= now + 1e-9:
            self._take(self._queue.pop(0)[1])
        voice, pitch, accent, voiced = self._inputs
        # blinks: a phrase end (voice stopping after talk) may bring the next one forward
        if voice >= 0.5:
            self._talk += STEP
        elif voice < 0.3:
            if self._talk >= PHRASE_TALK and now - self._last_blink() >= PHRASE_REST \
                    and self._rng.random() < PHRASE_CHANCE:
                self._next = min(self._next, now + self._rng.uniform(0.05, 0.25))
            self._talk = 0.0
        if now >= self._next:
            self._blink(now)
        blinks = self.blinks  # in order of their ends: only the first can be the next to go
        if blinks and blinks[0][0] + blinks[0][1] <= now - 2.0:
            self.blinks = [(s, n) for s, n in blinks if s + n > now - 2.0]
        # nod: a critically damped follower of the accent; an accent onset kicks a tilt
        w = _NOD_RATE
        self._nod_v += STEP * (w * w * (accent - self._nod) - 2.0 * w * self._nod_v)
        self._nod += STEP * self._nod_v
        onset = accent > 0.5
        if onset and not self._accent_on:
            self._kick_side = float(self._rng.choice([-1.0, 1.0]))
        self._accent_on = onset
        kick_target = accent if onset else 0.0
        wk = _KICK_RATE
        self._kick_v += STEP * (wk * wk * (kick_target - self._kick) - 2.0 * wk * self._kick_v)
        self._kick += STEP * self._kick_v
        # brows: up with the accent and with pitch above the median while voiced
        target = min(1.0, BROW_ACCENT * accent + BROW_PITCH * max(pitch, 0.0) * voiced)
        self._brow += (target - self._brow) * (_BROW_RISE if target > self._brow
                                               else _BROW_SETTLE)

    def _take(self, scalars: dict) -> None:
        """Make `scalars` the input: its four numbers are read once here, not on every step."""
        self._input = scalars
        self._inputs = (self._scalar("voice"), min(max(self._scalar("pitch"), -24.0), 24.0),
                        min(max(self._scalar("accent"), 0.0), 1.0),
                        min(max(self._scalar("voiced"), 0.0), 1.0))

    def _scalar(self, name: str) -> float:
        """The input's scalar `name`; absent or not a finite number reads 0."""
        try:
            value = float(self._input.get(name, 0.0))
        except (TypeError, ValueError):
            return 0.0
        return value if math.isfinite(value) else 0.0

    def _last_blink(self) -> float:
        return self.blinks[-1][0] if self.blinks else -math.inf

    def _blink(self, now: float) -> None:
        length = self._rng.uniform(*BLINK_LENGTH)
        self.blinks.append((now, length))
        self.blinked += 1
        end = now + length
        if self._rng.random() < DOUBLE_CHANCE:
            second = self._rng.uniform(*BLINK_LENGTH)
            self.blinks.append((end + self._rng.uniform(0.06, 0.14), second))
            self.blinked += 1
            end = self.blinks[-1][0] + second
        gap = float(np.clip(self._rng.lognormal(math.log(BLINK_MEDIAN), BLINK_SIGMA), *BLINK_GAP))
        self._next = end + gap

    def _sway_at(self, t: float) -> tuple[float, float, float, float]:
        """The slow sway: tilt (degrees), x and y shift (face heights), yaw (degrees)."""
        wave = [(math.sin(2 * math.pi * t / p0 + f0) + math.sin(2 * math.pi * t / p1 + f1)
                 + math.sin(2 * math.pi * t / p2 + f2)) / 3
                for (p0, f0), (p1, f1), (p2, f2) in self._sines]
        return SWAY_TILT * wave[0], SWAY_SHIFT * wave[1], 0.5 * SWAY_SHIFT * wave[2], \
            2.0 * wave[1]

    # -- onto a cartoon ------------------------------------------------------------------------
    def features(self, expressed: Cartoon, base: Cartoon, state: LifeState) -> Cartoon:
        """Blink and brows of `state` laid onto `expressed`, the cartoon the expressions made of
        `base`: `merged(eyes_shut(...), brows_raised(...))`, each laid onto `expressed` alone, so a
        caller can keep either result apart from the other (`Pose` does)."""
        return self.merged(self.eyes_shut(expressed, base, state.blink),
                           self.brows_raised(expressed, state.brow), expressed, state.brow)

    def eyes_shut(self, expressed: Cartoon, base: Cartoon, blink: float) -> Cartoon:
        """The eyes of `expressed` (made of `base`) shut by `blink` in [0, 1]; no blink while an
        expression has shut the eyes already (a wink, sleepy lids)."""
        if self.shut is not None and blink > 0 and not eyes_closed_by(expressed, base):
            return self.shut(expressed, blink)
        return expressed

    def brows_raised(self, expressed: Cartoon, brow: float) -> Cartoon:
        """The brows of `expressed` raised by `brow` (0: at rest)."""
        if self.raise_brows is not None and brow > 1e-3:
            return self.raise_brows(expressed, brow)
        return expressed

    def merged(self, blinked: Cartoon, browed: Cartoon, expressed: Cartoon, brow: float) -> Cartoon:
        """`blinked` with the parts `browed` changed from `expressed` put in: the brows laid on
        after the blink. Their templates touch different parts, and a template's frame turns
        with the landmarks, not the lids (`editor.ops.face_angle`), so this is the cartoon that
        raising `blinked`'s brows by `brow` gives; that is done instead for a cartoon without
        landmarks (its frame turns with the eyes), or where both changed one part or the brows
        changed more than parts."""
        if browed is expressed or blinked is expressed:
            return browed if blinked is expressed else blinked
        ours = expressed.parts
        changed = {n: p for n, p in browed.parts.items() if ours.get(n) is not p}
        if (expressed.landmarks is None or browed.parts.keys() != ours.keys()
                or changed.keys() & {n for n, p in blinked.parts.items() if ours.get(n) is not p}
                or not _same_but_parts(browed, expressed)):
            return self.brows_raised(blinked, brow)
        return replace(blinked, parts={**blinked.parts, **changed})


def _same_but_parts(a: Cartoon, b: Cartoon) -> bool:
    """Whether cartoons `a` and `b` agree in everything but their parts (arrays by value)."""
    for f in fields(Cartoon):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name != "parts" and x is not y and not (
                isinstance(x, np.ndarray) and isinstance(y, np.ndarray) and np.array_equal(x, y)):
            return False
    return True


# -- geometry ----------------------------------------------------------------------------------
def eye_gap(cartoon: Cartoon, eye: str) -> float | None:
    """The opening between the lids of `eye` ("eye_left" or "eye_right") of `cartoon` at their
    middles (pixels; 0 when its lower lid is off, as in a wink), or None when the eye has no such
    lids."""
    part = cartoon.parts.get(eye)
    if part is None:
        return None
    lids = {ln.name: ln for ln in part.lines}
    upper, lower = lids.get("upper_lid"), lids.get("lower_lid")
    if upper is None or lower is None or len(upper.points) < 2 or len(lower.points) < 2:
        return None
    if not lower.on:
        return 0.0
    return max(0.0, _middle(lower.points)[1] - _middle(upper.points)[1])


def _middle(points: np.ndarray) -> np.ndarray:
    """The point halfway along a polyline."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    half = s[-1] / 2
    return np.array([np.interp(half, s, points[:, k]) for k in range(2)])


def eyes_closed_by(expressed: Cartoon, base: Cartoon) -> bool:
    """Whether the expressions that made `expressed` left either eye less than
    `EYES_SHUT_BY_EXPRESSION` as open as in `base`."""
    for eye in ("eye_left", "eye_right"):
        before, after = eye_gap(base, eye), eye_gap(expressed, eye)
        if before and after is not None and after < EYES_SHUT_BY_EXPRESSION * before:
            return True
    return False


@dataclass(frozen=True)
class HeadFrame:
    """Where a cartoon's head turns: the pivot (the chin) and the face height."""

    pivot: np.ndarray
    height: float

    @classmethod
    def of(cls, cartoon: Cartoon) -> "HeadFrame":
        """The head's frame in `cartoon`: it turns about the bottom centre of the face contour's
        box (the chin) and is as tall as that box; without a face contour, every drawn line's."""
        face = cartoon.parts.get("face")
        pts = face.control_points() if face is not None else np.zeros((0, 2))
        if len(pts) < 2:
            drawn = [ln.points for _, ln in cartoon.lines() if ln.on and len(ln.points)]
            pts = np.vstack(drawn) if drawn else np.array([[0.0, 0.0], [1.0, 1.0]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return cls(np.array([(lo[0] + hi[0]) / 2, hi[1]]), max(float(hi[1] - lo[1]), 1e-6))


def head_matrix(state: LifeState, head: HeadFrame) -> np.ndarray:
    """The head's one transform for `state` in the frame `head`, as a 2×3 matrix [[a, c, e], [b, d,
    f]] (x' = a x + c y + e, y' = b x + d y + f): the tilt about the pivot, then the shift."""
    a, b, c, d, e, f = head_affine(state, head)
    return np.array([[a, c, e], [b, d, f]])


def head_affine(state: LifeState, head: HeadFrame) -> tuple[float, float, float, float, float,
                                                              float]:
    """`head_matrix` as the six numbers (a, b, c, d, e, f) of SVG's matrix(a b c d e f), in
    plain floats: the web server sends it every frame, and a 2×2 product in NumPy costs more
    to call than to compute."""
    t = math.radians(state.tilt)
    cos, sin = math.cos(t), math.sin(t)
    px, py = head.pivot.tolist()
    dx, dy = state.shift
    return (cos, sin, -sin, cos, px - (cos * px - sin * py) + dx * head.height,
            py - (sin * px + cos * py) + dy * head.height)


def head_transform(cartoon: Cartoon, state: LifeState, head: HeadFrame | None = None) -> Cartoon:
    """The whole of `cartoon` (every part: the hair and ears go with the face) moved by `state`'s
    one rotation and translation, about `head` (default: the cartoon's own `HeadFrame`)."""
    if state.tilt == 0.0 and state.shift == (0.0, 0.0):
        return cartoon
    m = head_matrix(state, head or HeadFrame.of(cartoon))
    return cartoon.mapped(lambda p: p @ m[:, :2].T + m[:, 2])
