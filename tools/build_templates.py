"""The predefined templates, made by editing the sample cartoon and saving each edit.

Each expression below (and the two templates life moves the face with, in `data/life/`) is
drawn as a change of the neutral sample face in part-normalised coordinates (x right, y down,
centred on the part, in units of its size; the mouth in its canonical lip frame), then saved
with `template_from_edit` like any user template. `make templates` (this file) writes them to
`editor/data/templates/` and `editor/data/life/`; a test checks the shipped files are what
this makes. A developer tool: not installed with the package.
"""

from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from pictoon.editor.ops import Frame, add_line, get_part, part_frame, with_part
from pictoon.editor.templates import Template, save_template, template_from_edit
from pictoon.protocol.cartoon import Cartoon, Line
from pictoon.protocol.sample import sample_cartoon

DATA = Path(__file__).resolve().parent.parent / "editor" / "data"  # templates/, life/
Shape = Callable[[np.ndarray], np.ndarray]
EYES, BROWS = ("eye_left", "eye_right"), ("brow_left", "brow_right")
OUTER_UP, OUTER_LOW = [0, 1, 2, 3, 4, 5, 6], [6, 7, 8, 9, 10, 11, 0]
INNER_UP, INNER_LOW = [12, 13, 14, 15, 16], [16, 17, 18, 19, 12]


def inward(part: str) -> float:
    """+1 where the face's centre lies to the part's right (the image-left eye and brow)."""
    return 1.0 if part.endswith("_left") else -1.0


@lru_cache(maxsize=None)
def neutral_frame(part: str) -> Frame:
    """The sample's part frames: every edit is drawn in the neutral face's frames, so that
    one edit moving a part does not shift the frame the next edit is drawn in."""
    return part_frame(sample_cartoon(), part)


def edit_line(c: Cartoon, part: str, line: str, shape: Shape) -> Cartoon:
    """Reshape one line in its part's normalised frame."""
    frame = neutral_frame(part)
    p = get_part(c, part).copy()
    ln = p.line(line)
    ln.points = frame.from_canonical(shape(frame.to_canonical(ln.points)))
    return with_part(c, p)


def edit_lip(c: Cartoon, shape: Shape) -> Cartoon:
    """Reshape the mouth's 20 lip points in the canonical lip frame."""
    frame = neutral_frame("mouth")
    mouth = get_part(c, "mouth")
    return with_part(c, mouth.with_lip(frame.from_canonical(shape(frame.to_canonical(mouth.lip)))))


def add_norm(c: Cartoon, part: str, line: Line) -> Cartoon:
    """Add a line given in the part's normalised frame (its width in part units too)."""
    frame = neutral_frame(part)
    return add_line(c, part, Line(line.name, frame.from_canonical(line.points),
                                  width=line.width * frame.width, taper=line.taper,
                                  closed=line.closed))


def dy(f: Callable[[np.ndarray], np.ndarray], idx=slice(None)) -> Shape:
    """A shape that moves points `idx` down by f(x)."""
    def shape(p: np.ndarray) -> np.ndarray:
        p = p.copy()
        p[idx, 1] += f(p[idx, 0])
        return p
    return shape


def chain(*shapes: Shape) -> Shape:
    def shape(p: np.ndarray) -> np.ndarray:
        for s in shapes:
            p = s(p)
        return p
    return shape


def widen(k: float) -> Shape:
    def shape(p: np.ndarray) -> np.ndarray:
        return p * [k, 1.0]
    return shape


def lids(c: Cartoon, upper: float = 0.0, lower: float = 0.0, eyes=EYES,
         squash_iris: bool = False) -> Cartoon:
    """Move the middle of the upper and lower lids down by `upper` / `lower` (part units).

    With `squash_iris` the iris is cut by the lowered upper lid (its top follows the lid).
    """
    def bump(x: np.ndarray) -> np.ndarray:  # 1 in the middle, 0 at the corners
        return np.clip(1.0 - (2.0 * x) ** 2, 0.0, 1.0)

    for e in eyes:
        c = edit_line(c, e, "upper_lid", dy(lambda x: upper * bump(x)))
        c = edit_line(c, e, "lower_lid", dy(lambda x: lower * bump(x)))
        if squash_iris:
            lid = get_part(c, e).line("upper_lid")
            lid_y = neutral_frame(e).to_canonical(lid.points)[1:3, 1].mean()

            def cut(p: np.ndarray, y=lid_y) -> np.ndarray:
                p = p.copy()
                p[:, 1] = np.maximum(p[:, 1], y + 0.02)
                return p
            c = edit_line(c, e, "iris", cut)
    return c


def brows(c: Cartoon, raise_: float = 0.0, inner: float = 0.0, arch: float = 1.0,
          shift: float = 0.0) -> Cartoon:
    """Brows up by `raise_`, their inner ends down by `inner`, arch scaled, moved inward."""
    for b in BROWS:
        k = inward(b)
        c = edit_line(c, b, "brow", chain(
            lambda p: p * [1.0, arch],
            dy(lambda x, k=k: -raise_ + inner * (0.5 + k * x)),
            lambda p, k=k: p + [k * shift, 0.0]))
    return c


# -- the expressions --------------------------------------------------------------------------
def smile(c: Cartoon) -> Cartoon:
    c = edit_lip(c, chain(widen(1.08), dy(lambda x: -0.17 * (2 * x) ** 2 + 0.02)))
    return lids(c, lower=-0.07)


def grin(c: Cartoon) -> Cartoon:
    open_ = lambda x: np.sqrt(np.clip(1.0 - (2.0 * x) ** 2, 0.0, 1.0))  # noqa: E731 (a D)
    c = edit_lip(c, chain(widen(1.2), dy(lambda x: -0.2 * (2 * x) ** 2 + 0.03),
                          dy(lambda x: 0.2 * open_(x), OUTER_LOW[1:-1]),
                          dy(lambda x: 0.32 * open_(x), INNER_LOW[1:-1]),
                          dy(lambda x: -0.03 * open_(x), INNER_UP[1:-1])))
    c = add_norm(c, "mouth", Line("teeth", [[-0.4, 0.0], [-0.2, 0.12], [0.2, 0.12], [0.4, 0.0]],
                                  width=0.012, taper=(0.2, 0.2)))
    c = lids(c, upper=0.05, lower=-0.1)
    return brows(c, raise_=0.04)


def rage(c: Cartoon) -> Cartoon:
    box = lambda x: np.clip(1.0 - (2.1 * x) ** 4, 0.0, 1.0)  # noqa: E731 (a boxy opening)
    c = edit_lip(c, chain(widen(0.92), dy(lambda x: 0.1 * (2 * x) ** 2),
                          dy(lambda x: -0.08 * box(x), OUTER_UP[1:-1]),
                          dy(lambda x: -0.06 * box(x), INNER_UP[1:-1]),
                          dy(lambda x: 0.3 * box(x), INNER_LOW[1:-1]),
                          dy(lambda x: 0.3 * box(x), OUTER_LOW[1:-1])))
    c = add_norm(c, "mouth", Line("teeth", [[-0.32, 0.12], [0.0, 0.14], [0.32, 0.12]],
                                  width=0.012, taper=(0.1, 0.1)))
    for e in EYES:  # lids pressed flat and down towards the nose
        k = inward(e)
        c = edit_line(c, e, "upper_lid", dy(lambda x, k=k: 0.16 * np.clip(0.3 + k * x, 0, 1)))
    c = lids(c, lower=-0.04)
    return brows(c, raise_=0.02, inner=0.34, arch=0.3, shift=0.04)


def sad(c: Cartoon) -> Cartoon:
    c = edit_lip(c, chain(widen(0.9), dy(lambda x: 0.28 * (2 * x) ** 2 - 0.07)))
    for e in EYES:  # outer ends of the upper lids droop
        k = inward(e)
        c = edit_line(c, e, "upper_lid", dy(lambda x, k=k: 0.08 * np.clip(0.3 - k * x, 0, 1)))
    return brows(c, raise_=0.04, inner=-0.4, arch=0.5)


def _ellipse(n: int, rx: float, ry: float, cy: float, start: float, stop: float) -> np.ndarray:
    a = np.linspace(start, stop, n)
    return np.stack([rx * np.cos(a), cy + ry * np.sin(a)], axis=1)


def surprise(c: Cartoon) -> Cartoon:
    def o_mouth(p: np.ndarray) -> np.ndarray:
        p = p.copy()
        # iBUG order: from the left corner over the top to the right, then back underneath
        p[:12] = _ellipse(13, 0.24, 0.3, 0.12, np.pi, 3 * np.pi)[:12]
        p[12:20] = _ellipse(9, 0.2, 0.22, 0.13, np.pi, 3 * np.pi)[:8]
        return p
    c = edit_lip(c, o_mouth)
    c = lids(c, upper=-0.12, lower=0.05)
    c = brows(c, raise_=0.13, arch=1.6)
    return edit_line(c, "face", "contour", dy(lambda x: 0.05 * np.clip(1 - (2.2 * x) ** 2, 0, 1)))


def grimace(c: Cartoon) -> Cartoon:
    """Tongue out over the lower lip; the lip's middle is hidden behind the tongue."""
    c = edit_lip(c, chain(widen(1.05), dy(lambda x: 0.06 * (1 - (2 * x) ** 2), INNER_LOW[1:-1]),
                          dy(lambda x: 0.05 * (1 - (2 * x) ** 2), OUTER_LOW[1:-1]),
                          dy(lambda x: -0.04 * (2 * x) ** 2)))
    mouth = get_part(c, "mouth").copy()
    mouth.lines = [ln for ln in mouth.lines if ln.name not in ("lower_lip", "inner_lower")]
    keep = mouth.lip
    mouth.lines += [Line("lower_lip_right", keep[[6, 7]], width=2.4, taper=(0.4, 0.1),
                         lip_indices=(6, 7)),
                    Line("lower_lip_left", keep[[11, 0]], width=2.4, taper=(0.1, 0.4),
                         lip_indices=(11, 0))]
    c = with_part(c, mouth)
    frame = neutral_frame("mouth")
    left, right = frame.to_canonical(keep[[11, 7]])
    tongue = np.array([right, [0.3, 0.33], [0.14, 0.55], [-0.02, 0.58], [-0.18, 0.52],
                       [-0.3, 0.3], left])
    c = add_norm(c, "mouth", Line("tongue", tongue, width=0.022, taper=(0.15, 0.15)))
    c = add_norm(c, "mouth", Line("tongue_groove", [[0.0, 0.2], [-0.01, 0.36]],
                                  width=0.016, taper=(0.5, 0.5)))
    return lids(c, upper=0.08, lower=-0.06)


def shut(c: Cartoon, e: str) -> Cartoon:
    """One eye shut: the upper lid down past the lower, which goes, and the iris flattened
    under the lid (SWITCH_AT says when they switch off)."""
    c = edit_line(c, e, "upper_lid", dy(lambda x: 0.32 * np.clip(1 - (2 * x) ** 2, 0, 1) + 0.02))
    c = edit_line(c, e, "lower_lid", dy(lambda x: -0.04 * np.clip(1 - (2 * x) ** 2, 0, 1)))
    c = edit_line(c, e, "iris", lambda p: p * [1.0, 0.1] + [0.0, 0.14])
    eye = get_part(c, e).copy()
    eye.line("iris").on = False
    eye.line("lower_lid").on = False
    return with_part(c, eye)


def wink(c: Cartoon) -> Cartoon:
    c = shut(c, "eye_right")
    c = edit_line(c, "brow_right", "brow", dy(lambda x: 0.08 + 0 * x))
    return edit_lip(c, dy(lambda x: -0.2 * np.clip(2 * x, 0, 1) ** 2 + 0.02 * (2 * x)))


def blink(c: Cartoon) -> Cartoon:
    """Both eyes shut as the wink shuts one: at saliency 0…1 the lids of a blink
    (`protocol/life.py` drives it)."""
    for e in EYES:
        c = shut(c, e)
    return c


def brows_up(c: Cartoon) -> Cartoon:
    """The brows of a stressed syllable or a rising voice (`protocol/life.py` drives it)."""
    return brows(c, raise_=0.2, arch=1.15)


def disgust(c: Cartoon) -> Cartoon:
    sneer = lambda x: 0.14 * np.exp(-((x + 0.22) / 0.16) ** 2)  # noqa: E731 left upper lip up
    c = edit_lip(c, chain(widen(0.95), dy(lambda x: 0.1 * (2 * x) ** 2 - 0.02),
                          dy(lambda x: -sneer(x), OUTER_UP), dy(lambda x: -sneer(x), INNER_UP)))
    for line in ("wing_left", "wing_right"):
        c = edit_line(c, "nose", line, lambda p: p + [0.0, -0.1])
    c = edit_line(c, "nose", "tip", dy(lambda x: -0.04 - 0.02 * (1 - (2 * x) ** 2)))
    c = lids(c, upper=0.05, lower=-0.07)
    return brows(c, inner=0.22, arch=0.6, shift=0.05)


def sleepy(c: Cartoon) -> Cartoon:
    c = lids(c, upper=0.13, lower=-0.01, squash_iris=True)
    c = brows(c, raise_=0.03, inner=-0.06, arch=0.7)
    return edit_lip(c, chain(widen(0.94), dy(lambda x: 0.05 * (2 * x) ** 2)))


def _cheeks(k: float) -> Shape:
    """Face contour out (k > 0) or in, most at the cheeks and jaw, ends fixed."""
    def shape(p: np.ndarray) -> np.ndarray:
        p = p.copy()
        w = np.clip((p[:, 1] + 0.42) / 0.45, 0, 1) ** 1.2 * np.clip(1.6 - 2.0 * p[:, 1], 0, 1)
        p[:, 0] *= 1.0 + 2.0 * k * w
        return p
    return shape


def fat(c: Cartoon) -> Cartoon:
    c = edit_line(c, "face", "contour", chain(_cheeks(0.12), dy(
        lambda x: 0.05 * np.clip(1 - (2.2 * x) ** 2, 0, 1))))
    c = add_norm(c, "face", Line("double_chin", [[-0.17, 0.34], [0.0, 0.38], [0.17, 0.34]],
                                 width=0.012, taper=(0.45, 0.45)))
    c = edit_line(c, "hair", "back", lambda p: p * [1.05, 1.0])
    return edit_line(c, "nose", "tip", widen(1.1))


def thin(c: Cartoon) -> Cartoon:
    chin = lambda x: 0.07 * np.clip(1 - (2.6 * x) ** 2, 0, 1)  # noqa: E731 longer, pointier
    return edit_line(c, "face", "contour", chain(_cheeks(-0.1), dy(chin)))


def big_eyes(c: Cartoon) -> Cartoon:
    for e in EYES:
        for line, k in (("upper_lid", 1.4), ("lower_lid", 1.4), ("iris", 1.6)):
            c = edit_line(c, e, line, lambda p, k=k: p * k + [0.0, 0.02])
    return brows(c, raise_=0.1)


PREDEFINED: dict[str, tuple[Callable[[Cartoon], Cartoon], str, str]] = {
    "smile": (smile, "change", "closed smile: corners up, cheeks lift the lower lids"),
    "grin": (grin, "change", "broad grin: wide open smile with teeth, eyes squeezed"),
    "rage": (rage, "change", "rage: brows down and in, glaring lids, shouting mouth"),
    "sad": (sad, "change", "sad: brows up in the middle, drooping lids, corners down"),
    "surprise": (surprise, "change", "surprise: brows high, eyes wide, jaw dropped in an O"),
    "grimace": (grimace, "replace", "grimace: tongue out, eyes squeezed"),
    "wink": (wink, "change", "wink: the right eye shut, a crooked smile"),  # see SWITCH_AT
    "disgust": (disgust, "change", "disgust: nose wrinkled, upper lip raised on one side"),
    "sleepy": (sleepy, "change", "sleepy: heavy lids over the irises, relaxed brows"),
    "fat": (fat, "change", "fat face: full cheeks and jaw, a double chin"),
    "thin": (thin, "change", "thin face: hollow cheeks, long narrow chin"),
    "big_eyes": (big_eyes, "change", "big eyes: eyes and irises enlarged, brows lifted"),
}


LIFE: dict[str, tuple[Callable[[Cartoon], Cartoon], str, str]] = {
    "blink": (blink, "change", "blink: both eyes shut"),
    "brows_up": (brows_up, "change", "brows up: a stressed syllable"),
}
"""The templates life moves the face with (`expressions.make_life`), kept out of the palette
in `data/life/`: a blink is not an expression to pick."""

SHUT_SWITCH = {"iris": 0.7, "lower_lid": 0.8}
SWITCH_AT = {"wink": {"eye_right": SHUT_SWITCH},
             "blink": {"eye_left": SHUT_SWITCH, "eye_right": SHUT_SWITCH}}
"""Saliencies where lines switch off, where the default (0.5) is too early: a shutting eye's
iris goes once the lid has nearly closed over it."""


def build(made: dict[str, tuple[Callable[[Cartoon], Cartoon], str, str]] = PREDEFINED
          ) -> list[Template]:
    neutral = sample_cartoon()
    out = []
    for name, (make, mode, description) in made.items():
        edited = make(neutral)
        parts = None
        if mode == "replace":  # a replace template carries only the parts it redraws
            parts = [p for p in ("mouth", *EYES) if p in edited.parts]
        t = template_from_edit(neutral, edited, name, mode, parts, description)
        for part, lines in SWITCH_AT.get(name, {}).items():
            t.parts[part].off.update(lines)
        out.append(t)
    return out


def main(argv: list[str] | None = None) -> int:
    root = Path(argv[0]) if argv else DATA
    for sub, made in (("templates", PREDEFINED), ("life", LIFE)):
        folder = root / sub
        folder.mkdir(parents=True, exist_ok=True)
        for t in build(made):
            save_template(t, folder / f"{t.name}.json")
            print(f"wrote {folder / (t.name + '.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
