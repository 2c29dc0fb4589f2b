"""The line template of a style: named lines per part, their landmark start and their priors.

A drawing is a set of lines L_i = {c_i, theta_i}: an on/off switch and a few control points
(paper, section 1). The template names every line a drawing may have (double eyelids, lower
lids, nostrils, nose wings, lip line, chin, ears, nasolabial folds...), says how to place it
from the 68 iBUG landmarks, and how it is stroked. `fit_priors` learns from training drawings
p(c_i) (how often the artist draws the line) and p(theta_i) (a Gaussian over its control
points in the aligned frame), plus the artist's width, taper and stroke splits per line.

Mouth lines never own points: they index the mouth's 20 lip control points (`lip_indices`),
so a lip frame from the lip-sync daemon moves every generated mouth (see protocol/mouth.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from pictoon.protocol import mouth as m
from pictoon.protocol.cartoon import Line, Part
from pictoon.protocol.face import eye_centres, interocular
from pictoon.protocol.geometry import along, catmull_rom


# -- the face frame the template is placed in -------------------------------------------------
@dataclass(frozen=True)
class FaceFrame:
    """68 landmarks with the face's own axes: `ex` along the eyes, `ey` down the face, both
    scaled to one inter-ocular distance `iod`, so offsets read the same in any photo; `mid`
    is the eyes' midpoint."""

    lm: np.ndarray
    iod: float
    ex: np.ndarray
    ey: np.ndarray
    mid: np.ndarray

    @classmethod
    def of(cls, landmarks: np.ndarray) -> "FaceFrame":
        """The face frame of 68 `landmarks` (68, 2): the eye centres' midpoint, the eye line's
        direction and the inter-ocular distance."""
        lm = np.asarray(landmarks, dtype=np.float64).reshape(68, 2)
        left, right = eye_centres(lm)
        v = right - left
        iod = max(float(np.hypot(*v)), 1e-9)
        ex = v / iod
        return cls(lm, iod, ex, np.array([-ex[1], ex[0]]), (left + right) / 2)

    def at(self, base: int | Sequence[int] | np.ndarray, dx: float = 0.0, dy: float = 0.0,
           side: int = 1) -> np.ndarray:
        """A point at landmark `base` (or the mean of several, or a given point) moved by
        (dx, dy) inter-ocular distances; `side` -1 mirrors dx for the image-left features,
        so a positive dx always points away from the face's midline."""
        if isinstance(base, np.ndarray):
            p = base
        elif isinstance(base, (int, np.integer)):
            p = self.lm[base]
        else:
            p = self.lm[list(base)].mean(axis=0)
        return p + self.iod * (side * dx * self.ex + dy * self.ey)


# -- the template ---------------------------------------------------------------------------
Builder = Callable[[FaceFrame], np.ndarray]


@dataclass(frozen=True)
class LineSpec:
    """One template line: where it starts from the landmarks and how it is stroked.

    `width` is in inter-ocular distances; `on` is the switch before any training;
    `spread` (inter-ocular distances) is how far the line may stray from its landmark start
    when no training drawing constrains it; `evidence` says what photo response draws it
    ("valley": a dark thin line, "edge": a boundary); a `detail` (double eyelid, fold, ear...)
    is matched after the main lines, so it cannot take their ink.
    """

    part: str
    name: str
    build: Builder
    width: float
    taper: tuple[float, float] = (0.3, 0.3)
    closed: bool = False
    splits: tuple[int, ...] = ()
    lip_indices: tuple[int, ...] | None = None
    on: bool = True
    spread: float = 0.04
    evidence: str = "valley"
    detail: bool = False

    @property
    def key(self) -> str:
        """The line's key `part.name`, as styles and stroke looks name it."""
        return f"{self.part}.{self.name}"


IRIS_WIDTH = 0.06
"""The iris's stroke width (inter-ocular distances): about its diameter, so it reads as a
dark iris filling the eye's opening, not as a small loop."""


def iris_radius(gap: float, iod: float) -> float:
    """Radius of the iris's centre line for an eye opening `gap` high in a face `iod` across the
    eyes: the stroke's outer edge reaches the lids."""
    return float(np.clip(0.5 * gap - 0.5 * IRIS_WIDTH * iod, 0.015 * iod, 0.05 * iod))


def _eye(side: int) -> list[LineSpec]:
    """Eye lines, outer corner first (36 on the image-left eye, 45 on the image-right)."""
    part = "eye_left" if side < 0 else "eye_right"
    if side < 0:
        outer, up1, up2, inner, lo1, lo2 = 36, 37, 38, 39, 40, 41
    else:
        outer, up1, up2, inner, lo1, lo2 = 45, 44, 43, 42, 47, 46

    def upper(f: FaceFrame) -> np.ndarray:
        return f.lm[[outer, up1, up2, inner]]

    def lower(f: FaceFrame) -> np.ndarray:
        return f.lm[[inner, lo1, lo2, outer]]

    def crease(f: FaceFrame) -> np.ndarray:
        return np.array([f.at(outer, 0.01, -0.05, side), f.at(up1, 0.0, -0.09, side),
                         f.at(up2, 0.0, -0.09, side), f.at(inner, -0.02, -0.05, side)])

    def iris(f: FaceFrame) -> np.ndarray:
        lm = f.lm
        centre = lm[[up1, up2, lo1, lo2]].mean(axis=0)
        gap = 0.5 * (np.hypot(*(lm[lo2] - lm[up1])) + np.hypot(*(lm[lo1] - lm[up2])))
        r = iris_radius(gap, f.iod)
        ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
        return centre + r * (np.cos(ang)[:, None] * f.ex + np.sin(ang)[:, None] * f.ey)

    return [
        LineSpec(part, "upper_lid", upper, 0.034, (0.2, 0.35), spread=0.015),
        LineSpec(part, "lower_lid", lower, 0.027, (0.35, 0.35), spread=0.02),
        LineSpec(part, "crease", crease, 0.018, (0.4, 0.4), on=False, spread=0.035,
                 detail=True),
        LineSpec(part, "iris", iris, IRIS_WIDTH, closed=True, spread=0.02),
    ]


def _brow(side: int) -> LineSpec:
    idx = list(range(17, 22)) if side < 0 else list(range(26, 21, -1))  # outer end first
    part = "brow_left" if side < 0 else "brow_right"
    return LineSpec(part, "brow", lambda f: f.lm[idx], 0.06, (0.55, 0.15), spread=0.03,
                    evidence="valley")


def _nose() -> list[LineSpec]:
    def wing(side: int) -> Builder:
        base = 31 if side < 0 else 35
        return lambda f: np.array([f.at(base, 0.0, -0.16, side), f.at(base, 0.06, -0.06, side),
                                   f.at(base, 0.02, 0.02, side), f.at(base, -0.05, 0.03, side)])

    def nostril(side: int) -> Builder:
        a, b = (31, 32) if side < 0 else (35, 34)
        return lambda f: np.array([f.at(a, -0.03, -0.01, side), f.at([a, b], 0.0, -0.035, side),
                                   f.at(b, -0.02, -0.01, side)])

    def bridge(side: int) -> Builder:
        return lambda f: np.array([f.at(27, 0.09, 0.05, side), f.at(29, 0.1, 0.0, side),
                                   f.at(30, 0.12, 0.02, side)])

    return [
        LineSpec("nose", "wing_left", wing(-1), 0.026, (0.5, 0.3), spread=0.035),
        LineSpec("nose", "wing_right", wing(1), 0.026, (0.5, 0.3), spread=0.035),
        LineSpec("nose", "nostril_left", nostril(-1), 0.026, (0.3, 0.3), spread=0.025,
                 detail=True),
        LineSpec("nose", "nostril_right", nostril(1), 0.026, (0.3, 0.3), spread=0.025,
                 detail=True),
        LineSpec("nose", "tip", lambda f: f.lm[[32, 33, 34]], 0.022, (0.4, 0.4), spread=0.025),
        LineSpec("nose", "bridge_left", bridge(-1), 0.02, (0.5, 0.5), on=False, spread=0.04,
                 detail=True),
        LineSpec("nose", "bridge_right", bridge(1), 0.02, (0.5, 0.5), on=False, spread=0.04,
                 detail=True),
    ]


def _mouth() -> list[LineSpec]:
    def lip_line(idx: tuple[int, ...]) -> Builder:
        return lambda f: neutral_lip(f.lm, halfway=True)[list(idx)]

    specs = [("upper_lip", m.OUTER_UPPER, 0.022, (0.45, 0.45), True),
             ("lower_lip", (8, 9, 10), 0.03, (0.45, 0.45), True),
             ("lip_line", (0, *m.INNER_UPPER_LINE, 6), 0.032, (0.25, 0.25), True),
             ("inner_lower", (6, 16, 17, 18, 19, 12, 0), 0.024, (0.3, 0.3), True)]
    return [LineSpec("mouth", name, lip_line(idx), w, taper, lip_indices=idx, on=on,
                     spread=0.015)
            for name, idx, w, taper, on in specs]


def _face() -> list[LineSpec]:
    jaw = [0, 2, 4, 6, 8, 10, 12, 14, 16]

    def ear(side: int) -> Builder:
        top, mid, low = (0, 1, 3) if side < 0 else (16, 15, 13)
        return lambda f: np.array([f.at(top, 0.02, -0.12, side), f.at(top, 0.19, 0.0, side),
                                   f.at(mid, 0.22, 0.12, side), f.at(low, 0.05, 0.0, side)])

    def fold(side: int) -> Builder:
        wing, corner = (31, 48) if side < 0 else (35, 54)
        return lambda f: np.array([f.at(wing, 0.09, -0.04, side), f.at(corner, 0.14, -0.12, side),
                                   f.at(corner, 0.14, 0.1, side)])

    def chin(f: FaceFrame) -> np.ndarray:
        c = f.lm[57] + 0.5 * (f.lm[8] - f.lm[57])
        return np.array([f.at(c, -0.13, -0.03), f.at(c), f.at(c, 0.13, -0.03)])

    return [
        LineSpec("face", "contour", lambda f: f.lm[jaw], 0.036, (0.2, 0.2), splits=(3, 5),
                 spread=0.03, evidence="edge"),
        LineSpec("face", "ear_left", ear(-1), 0.03, (0.3, 0.4), spread=0.05, evidence="edge",
                 detail=True),
        LineSpec("face", "ear_right", ear(1), 0.03, (0.3, 0.4), spread=0.05, evidence="edge",
                 detail=True),
        LineSpec("face", "fold_left", fold(-1), 0.022, (0.5, 0.6), on=False, spread=0.05,
                 detail=True),
        LineSpec("face", "fold_right", fold(1), 0.022, (0.5, 0.6), on=False, spread=0.05,
                 detail=True),
        LineSpec("face", "chin", chin, 0.022, (0.5, 0.5), on=False, spread=0.05, detail=True),
    ]


TEMPLATE: tuple[LineSpec, ...] = tuple(
    [*_face(), _brow(-1), _brow(1), *_eye(-1), *_eye(1), *_nose(), *_mouth()])
"""Every line the default template knows, in drawing order. Hair comes from `hair.py`."""

PART_ORDER = ("hair", "face", "brow_left", "brow_right", "eye_left", "eye_right", "nose", "mouth")


def spec(key: str) -> LineSpec:
    """The template line called `key` (`part.name`); a `KeyError` if there is none."""
    for s in TEMPLATE:
        if s.key == key:
            return s
    raise KeyError(f"the template has no line {key!r}")


def neutral_lip(landmarks: np.ndarray, halfway: bool = False) -> np.ndarray:
    """The 20 lip points of these landmarks (68, 2) with the mouth closed (`mouth.closed_lip`):
    each lip moved towards the other by half the gap between them, the corners kept, so each
    lip keeps its own thickness and the mouth stays where it is; lip sync rests on it, and a
    photo's open mouth is drawn open over it (`teeth.photo_mouth`). `halfway` moves only the
    inner edges to meet halfway, which gave every open-mouthed face a thick upper lip: the
    committed training drawings were made so, and reproduce."""
    lip = np.asarray(landmarks, dtype=np.float64).reshape(68, 2)[48:68].copy()
    if halfway:
        up, lo = list(m.INNER_UPPER), list(m.INNER_LOWER)
        lip[up] = lip[lo] = (lip[up] + lip[lo]) / 2
        return lip
    return m.closed_lip(lip)


def build_lines(landmarks: np.ndarray) -> dict[str, Part]:
    """The template placed on these landmarks (any frame): every line, each at its default
    switch, widths in this frame's pixels. Hair is not included."""
    f = FaceFrame.of(landmarks)
    parts: dict[str, Part] = {}
    for s in TEMPLATE:
        parts.setdefault(s.part, Part(s.part))
        parts[s.part].lines.append(Line(s.name, s.build(f), on=s.on, width=s.width * f.iod,
                                        taper=s.taper, closed=s.closed, splits=s.splits,
                                        lip_indices=s.lip_indices))
    parts["mouth"] = Part("mouth", parts["mouth"].lines, neutral_lip(landmarks, halfway=True),
                          fill="lips")
    parts["face"].fill = "skin"
    return parts


# -- helpers on parts -------------------------------------------------------------------------
def warp_parts(parts: Mapping[str, Part], fn: Callable[[np.ndarray], np.ndarray],
               scale: float = 1.0) -> dict[str, Part]:
    """Copies of `parts` with every control point (and the mouth's lip) mapped by `fn`
    ((n, 2) -> (n, 2)) and every width multiplied by `scale` (the frames' IOD ratio)."""
    out = {}
    for name, part in parts.items():
        lines = [replace(ln, points=fn(ln.points.copy()), width=ln.width * scale)
                 for ln in part.lines]
        lip = None if part.lip is None else fn(part.lip.copy())
        out[name] = Part(name, lines, lip, part.fill)
    return out


def resample(points: np.ndarray, n: int, closed: bool = False) -> np.ndarray:
    """`n` control points (n, 2) spaced evenly along the curve through `points` (m, 2), round the
    loop when `closed` (the artist's own drawings may use any number; the prior needs the
    template's count)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) == n:
        return pts.copy()
    if len(pts) < 2:
        return np.repeat(pts[:1], n, axis=0)
    curve = catmull_rom(pts, closed=closed, samples=16)  # a closed curve returns to its start
    return along(curve, np.linspace(0.0, 1.0, n, endpoint=not closed))


# -- priors -----------------------------------------------------------------------------------
@dataclass
class LinePrior:
    """p(c_i) and p(theta_i) of one line, the artist's stroke for it, and the match-score
    distributions for the line drawn / not drawn (set by `calibrate`, else defaults)."""

    part: str
    name: str
    p_on: float
    mean: np.ndarray  # (n, 2) aligned frame
    cov: np.ndarray  # (2n, 2n) over the flattened control points
    width: float  # aligned-frame pixels
    taper: tuple[float, float]
    closed: bool = False
    splits: tuple[int, ...] = ()
    lip_indices: tuple[int, ...] | None = None
    n_seen: int = 0  # training drawings that drew it
    score_on: tuple[float, float] = (0.35, 0.12)  # mean, sd of the match score when drawn
    score_off: tuple[float, float] = (0.03, 0.04)  # ... and when the artist left it out
    detail: bool = False  # matched after the main lines

    @property
    def key(self) -> str:
        """The line's key `part.name`, as styles and stroke looks name it."""
        return f"{self.part}.{self.name}"

    @property
    def n(self) -> int:
        """The number of control points."""
        return len(self.mean)

    def line(self, points: np.ndarray | None = None, on: bool | None = None) -> Line:
        """The prior as a `Line`: its mean shape, or `points` (n, 2) if given; drawn when `on`
        (default: when it is drawn in most training drawings)."""
        return Line(self.name, self.mean.copy() if points is None else points,
                    on=self.p_on >= 0.5 if on is None else on, width=self.width,
                    taper=self.taper, closed=self.closed, splits=self.splits,
                    lip_indices=self.lip_indices)

    def to_dict(self) -> dict[str, Any]:
        """The prior as JSON (stored in a style's header)."""
        return {"part": self.part, "name": self.name, "p_on": self.p_on,
                "mean": self.mean.tolist(), "cov": self.cov.tolist(), "width": self.width,
                "taper": list(self.taper), "closed": self.closed, "splits": list(self.splits),
                "lip_indices": None if self.lip_indices is None else list(self.lip_indices),
                "n_seen": self.n_seen, "score_on": list(self.score_on),
                "score_off": list(self.score_off), "detail": self.detail}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "LinePrior":
        """The prior stored in a style's header `d`."""
        lip = d.get("lip_indices")
        return cls(d["part"], d["name"], float(d["p_on"]), np.array(d["mean"], dtype=np.float64),
                   np.array(d["cov"], dtype=np.float64), float(d["width"]), tuple(d["taper"]),
                   bool(d.get("closed", False)), tuple(d.get("splits", ())),
                   None if lip is None else tuple(lip), int(d.get("n_seen", 0)),
                   tuple(d.get("score_on", (0.35, 0.12))), tuple(d.get("score_off", (0.03, 0.04))),
                   bool(d.get("detail", False)))


LID_FOLLOW = 1.0
"""The default share of the way the matched eyelids move to the template on the landmarks.
Matching in the aligned frame, where every eye is warped onto the mean eye, flattens each
eye by a share of its own unrelated to the photo's (docs/generator.md, Likeness); on the
lids' landmarks the cartoon carries the person's eye. Chosen on development sets only
(`bench/likeness_lids.py`): from w 0 to 1 the eye aspect's r rises 0.830 -> 0.951 on the 41
training portraits and 0.877 -> 0.976 on FS2K's 269 frontal training pairs, whose artist F rises
too (eyes 0.7130 -> 0.7261 mean, higher on 221 pairs, lower on 47; whole head 0.6033 ->
0.6047), every step of 0.25 higher than the last (the means; no median falls); the committed
training drawings' lids lie closest at 0.5 (0.0091 IOD, 0.0096 at 1, 0.0105 at 0), but those
drawings are in the style's own sampler, which favours the lids as matched. `train-style`
keeps this value (see docs/generator.md)."""


@dataclass
class TemplatePriors:
    """The priors of every line of a style, in its aligned frame (mean shape `mean_shape`)."""

    lines: list[LinePrior]
    lip: np.ndarray  # (20, 2) the style's neutral lip in the aligned frame
    mean_shape: np.ndarray  # (68, 2)
    n_drawings: int = 0
    fills: dict[str, str] = field(default_factory=lambda: {"face": "skin", "mouth": "lips"})
    lid_follow: float = LID_FOLLOW
    """How far the matched eyelids are pulled to the template on the landmarks (their prior
    means, which the warp lays on the photo's eye), 0 (as matched) to 1 (see `LID_FOLLOW`)."""

    @property
    def iod(self) -> float:
        """The inter-ocular distance of the mean shape (aligned pixels)."""
        return interocular(self.mean_shape)

    def __getitem__(self, key: str) -> LinePrior:
        for lp in self.lines:
            if lp.key == key:
                return lp
        raise KeyError(f"no prior for line {key!r}")

    def parts(self, points: Mapping[str, np.ndarray] | None = None,
              on: Mapping[str, bool] | None = None, lip: np.ndarray | None = None
              ) -> dict[str, Part]:
        """Parts from chosen control points and switches per line key (missing keys: the
        prior mean and the more likely switch); the mouth rests on `lip` (else the prior's)."""
        points, on = points or {}, on or {}
        parts: dict[str, Part] = {}
        for lp in self.lines:
            parts.setdefault(lp.part, Part(lp.part, fill=self.fills.get(lp.part)))
            parts[lp.part].lines.append(lp.line(points.get(lp.key), on.get(lp.key)))
        if "mouth" in parts:
            mouth = parts["mouth"]
            parts["mouth"] = Part("mouth", mouth.lines, self.lip if lip is None else lip,
                                  mouth.fill)
        return parts

    def to_dict(self) -> dict[str, Any]:
        """The priors as JSON (stored in a style's header)."""
        return {"lines": [lp.to_dict() for lp in self.lines], "lip": self.lip.tolist(),
                "mean_shape": self.mean_shape.tolist(), "n_drawings": self.n_drawings,
                "fills": dict(self.fills), "lid_follow": self.lid_follow}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "TemplatePriors":
        """The priors stored in a style's header `d`; a style written before `lid_follow` was a
        setting draws the eyes at today's `LID_FOLLOW` (its lids' flattening was no choice of
        its artist's, see `LID_FOLLOW`). A share outside [0, 1] is a damaged header."""
        follow = float(d.get("lid_follow", LID_FOLLOW))
        if not 0.0 <= follow <= 1.0:
            raise ValueError(f"lid_follow {follow} is outside [0, 1]")
        return cls([LinePrior.from_dict(x) for x in d["lines"]],
                   np.array(d["lip"], dtype=np.float64),
                   np.array(d["mean_shape"], dtype=np.float64), int(d.get("n_drawings", 0)),
                   dict(d.get("fills", {"face": "skin", "mouth": "lips"})), follow)


MIN_SD = 0.012
"""Floor of a control point's prior spread (inter-ocular distances): lines pinned to landmarks
in every training drawing may still move a pixel to meet the sketch."""
SHRINK = 0.2
"""Covariance shrinkage towards its diagonal: 40 drawings are few for 18 dimensions."""


def default_priors(mean_shape: np.ndarray) -> TemplatePriors:
    """Untrained priors: the template on `mean_shape` (68, 2), its default switches, and each line's
    `spread` as an isotropic Gaussian."""
    f = FaceFrame.of(mean_shape)
    lines = []
    for s in TEMPLATE:
        pts = s.build(f)
        lines.append(LinePrior(s.part, s.name, 0.7 if s.on else 0.3, pts,
                               np.eye(pts.size) * (s.spread * f.iod) ** 2, s.width * f.iod,
                               s.taper, s.closed, s.splits, s.lip_indices, detail=s.detail))
    return TemplatePriors(lines, neutral_lip(mean_shape, halfway=True),
                          np.asarray(mean_shape, float).copy())


def fit_priors(drawings: Sequence[Mapping[str, Part]], mean_shape: np.ndarray) -> TemplatePriors:
    """Learn the priors from training `drawings` already mapped into the aligned frame, round
    `mean_shape` (68, 2).

    p(c_i) = (drawn + 1) / (drawings + 2); p(theta_i) = Gaussian of the drawn instances' control
    points (resampled to the template's count), shrunk towards its diagonal and floored at `MIN_SD`;
    with fewer than 3 drawn instances, the template's own start and spread stand in. Width, taper
    and splits are the artist's (median / most common). Lines a drawing has that the template does
    not know join the priors as they are."""
    base = default_priors(mean_shape)
    iod = base.iod
    n = len(drawings)
    known = {lp.key for lp in base.lines}
    extra: dict[str, LinePrior] = {}
    for d in drawings:
        for part in d.values():
            if part.name == "hair":
                continue
            for ln in part.lines:
                key = f"{part.name}.{ln.name}"
                if key not in known and key not in extra and len(ln.points) >= 2:
                    extra[key] = LinePrior(part.name, ln.name, 0.5, ln.points.copy(),
                                           np.eye(ln.points.size) * (0.04 * iod) ** 2, ln.width,
                                           ln.taper, ln.closed, ln.splits, ln.lip_indices,
                                           detail=True)
    lines = []
    for lp in [*base.lines, *extra.values()]:
        drawn = [ln for d in drawings for ln in _lines_named(d, lp.part, lp.name) if ln.on]
        lp.p_on = (len(drawn) + 1) / (n + 2)
        lp.n_seen = len(drawn)
        if drawn:
            lp.width = float(np.median([ln.width for ln in drawn]))
            lp.taper = tuple(np.median([ln.taper for ln in drawn], axis=0))
            lp.splits = _most_common([ln.splits for ln in drawn if len(ln.points) == lp.n]
                                     or [lp.splits])
        if len(drawn) >= 3 and lp.lip_indices is None:
            x = np.stack([resample(ln.points, lp.n, lp.closed).ravel() for ln in drawn])
            lp.mean = x.mean(axis=0).reshape(-1, 2)
            cov = np.cov(x, rowvar=False, bias=False)
            cov = (1 - SHRINK) * cov + SHRINK * np.diag(np.diag(cov))
            lp.cov = cov + np.eye(len(cov)) * (MIN_SD * iod) ** 2
        lines.append(lp)
    lips = [d["mouth"].lip for d in drawings if "mouth" in d and d["mouth"].lip is not None]
    lip = np.mean(lips, axis=0) if lips else base.lip
    for lp in lines:
        if lp.lip_indices is not None:
            lp.mean = lip[list(lp.lip_indices)].copy()
    fills = {p.name: p.fill for d in drawings for p in d.values() if p.fill and p.name != "hair"}
    return TemplatePriors(lines, lip, np.asarray(mean_shape, float).copy(), n,
                          fills or dict(base.fills))


def _lines_named(d: Mapping[str, Part], part: str, name: str) -> Iterable[Line]:
    p = d.get(part)
    return [] if p is None else [ln for ln in p.lines if ln.name == name]


def _most_common(items: list[tuple[int, ...]]) -> tuple[int, ...]:
    counts: dict[tuple[int, ...], int] = {}
    for it in items:
        counts[tuple(it)] = counts.get(tuple(it), 0) + 1
    return max(counts, key=lambda k: counts[k])
