"""How a cartoon looks: named stroke looks (`strokes`), colour themes, and the cartoon resolved into the
fills and strokes every drawing path paints (OpenGL and SVG alike, so both show one picture).

A stroke look's geometry (width, taper, wobble) is shared by every path; its shading (pencil grain,
the brush texture) is the renderer's, and SVG shows such strokes as solid ink. Fills come from
parts that name a fill kind (`hair`, `skin`, `lips`) and are painted under all strokes; this
says which part paints which kind, `regions` finds their polygons.
"""

from __future__ import annotations

import functools
import re
import zlib
from dataclasses import dataclass, field
from functools import cached_property
from typing import Mapping

import numpy as np

from . import mouth
from .cartoon import NECK, Cartoon, Line, Part, is_teeth
from .errors import PictoonError
from .face import interocular
from .geometry import Strokes, split_strokes, strokes
from .regions import Paths, head_of, lip_regions, neck_fill, part_outline, skin_regions

FILL_ORDER = ("skin", "neck_line", "hair", "hair_shade", "headwear", "ornament", "beard", "beard_shade",
              "lips", "mouth", "teeth", "lens", "frame")
"""Painting order of fill kinds; `neck_line` is the neck's lines (`NECK_LINE`), `mouth` the inside
of an open mouth (from a `lips` part),
`teeth` the opening above its `teeth` line (`mouth.teeth_shape`: nothing while it is shut); a
hat (`headwear`) over the hair and the skin it covers, an ornament worn on the hair
(`ornament`: a flower crown, a headband; each closed outline a piece of its own, `piece_kind`,
in its own colour) over the hair alone; `beard` (a beard's or moustache's region, its closed
outline) lies over the skin, under the lips; a `*_shade` is the strands drawn inside that fill
(`SHADED`); `lens` is a glasses rim's inside, the skin faintly tinted (`tint`) or a sunglass's
dark glass, and `frame` the glasses' lines (`FRAMED`)."""
_RANK = {kind: i for i, kind in enumerate(FILL_ORDER)}
ORNAMENT = "ornament"
_PIECE = re.compile(r"ornament(_[0-9]+)?")
"""An ornament's piece kinds: `ornament` (its first closed line, `outline`), `ornament_2` (its
`outline_2`), ..."""


def piece_kind(line: str) -> str:
    """The fill kind of the ornament's piece that the closed line named `line` outlines
    (`outline` -> `ornament`, `outline_3` -> `ornament_3`): each flower of a crown takes its own
    colour (`meta["colours"]` under that kind, sampled from the photo), the head-wear's where it
    has none."""
    suffix = line[len("outline"):] if line.startswith("outline") else ""
    return ORNAMENT + suffix if _PIECE.fullmatch(ORNAMENT + suffix) else ORNAMENT


def base_kind(kind: str) -> str:
    """The fill kind (`FILL_ORDER`) that the fill kind `kind` is painted as: an ornament's piece
    (`ornament_2`) is an `ornament`; every other kind is itself."""
    return ORNAMENT if _PIECE.fullmatch(kind) else kind


SHADED = {"hair_strands": "hair", "beard": "beard", "moustache": "beard"}
"""Parts whose `strand_*` lines lie inside a fill (part name -> fill kind): where the theme
fills, they are painted as that fill's `*_shade` (`shade`), not in ink, which on dark hair
hardly shows (the lines' geometry is the same)."""
FRAMED = "lens"
"""Parts of this fill kind (glasses) are painted, where the theme fills, as fills alone: each
rim's inside as `lens` (a rimless pair's open lens edge closed by its chord), then every line's
stroke as `frame`, in the frame's own colour (`meta["colours"]["frame"]`, sampled on the
photo's rims; else the theme's ink), so a gold or tortoiseshell frame is not drawn black. Lines
only, every line is ink, as before."""
NECK_LINE = "neck_line"
"""Where the theme fills, the `NECK` part's lines are painted as fills of this kind (their strokes'
outlines, in the theme's ink) between the skin and the hair: hair hanging in front of the neck
covers its lines there, as it covers its skin, while the neck's skin fill keeps the lines' whole
paths (cut inside the hair's outline, the lines left paper under the chin: the fill runs between
them). Lines only, they are ink lines, as before; painted as fills they take no wobble or
texture (solid ink, as a glasses' frame)."""
_HEX = re.compile(r"#[0-9a-fA-F]{6}")
REFERENCE_EYES = 120.0
"""Inter-ocular distance (canvas units) at which stroke-look lengths (wobble, grain) are given."""


@dataclass(frozen=True)
class StrokeLook:
    """A named stroke look (`--strokes`): geometry every path shares, and a shading only GL
    shows. (Not a learned style, `generator.style.Style`, which a cartoon's lines come from.)"""

    name: str
    about: str
    width: float = 1.0       # scales every line's width
    taper: float = 1.0       # scales every line's taper fractions (at most 1)
    wobble: float = 0.0      # sideways wander, as a fraction of each line's width (not
                             # on lines that follow the lip stream: the mouth must read clearly)
    shading: str = "solid"   # solid | grain | brush
    opacity: float = 1.0     # how SVG approximates the shading's mean ink


@dataclass(frozen=True)
class Theme:
    """Ink, paper and fill colours (`#rrggbb`); a theme without fills draws lines only."""

    name: str
    about: str
    ink: str
    paper: str
    fills: Mapping[str, str] = field(default_factory=dict)
    personal: bool = False  # takes the cartoon's own fill colours (`meta["colours"]`)

    def fill(self, kind: str, own: Mapping[str, str] | None = None) -> str | None:
        """The colour of a fill kind (None: not filled): the cartoon's own colour where this
        theme takes it and the cartoon has one, else the theme's; a `*_shade` is its fill's
        colour shaded (`shade`)."""
        if kind.endswith("_shade"):
            base = self.fill(kind[:-len("_shade")], own)
            return None if base is None else shade(base)
        if kind == "lens":  # clear glass over the skin, or a sunglass's own dark glass
            base = self.fill("skin", own)
            dark = (own or {}).get("lens")
            if base is None or dark is None:
                return None if base is None else tint(base)
            return dark if self.personal else dim(tint(base))
        if kind == NECK_LINE:
            return self.ink
        if kind == "frame":
            return (own or {}).get("frame", self.ink) if self.personal else \
                self.fills.get("frame", self.ink)
        if base_kind(kind) == ORNAMENT:  # worn on the hair: the piece's own colour, or the hat's
            piece = (own or {}).get(kind) if self.personal else None
            return piece or self.fill("headwear", own)
        if kind not in self.fills:
            return None
        return (own or {}).get(kind, self.fills[kind]) if self.personal else self.fills[kind]


STROKES: dict[str, StrokeLook] = {s.name: s for s in (
    StrokeLook("ink", "clean ink: solid strokes with the cartoon's own widths and tapers"),
    StrokeLook("pen", "fine pen: thin, nearly even lines", width=0.45, taper=0.35),
    StrokeLook("pencil", "soft graphite: paper grain and a slight hand wobble", width=0.85,
          taper=0.7, wobble=0.35, shading="grain", opacity=0.7),
    StrokeLook("brush", "ink brush: a bristle texture bent along each stroke (skeletal strokes)",
          width=1.8, taper=1.4, shading="brush", opacity=0.9),
)}

THEMES: dict[str, Theme] = {t.name: t for t in (
    Theme("paper", "dark ink on white paper, lines only", "#1a1a1a", "#ffffff"),
    Theme("colour", "warm ink and paper with skin, hair, hat and lip fills (the photo's own "
          "hair, skin and hat colours where the cartoon keeps them)", "#2b1d16", "#fbf6ee",
          {"skin": "#f5d6bb", "hair": "#6b4630", "beard": "#6b4630", "lips": "#d77f7c",
           "mouth": "#6a2a2e", "teeth": "#fffcf4", "headwear": "#58708a"},
          personal=True),
    Theme("sepia", "brown ink on cream, soft fills", "#4a3426", "#f3e7d0",
          {"skin": "#ecd5b2", "hair": "#8a6446", "beard": "#8a6446", "lips": "#c98f76",
           "mouth": "#5b3a2b", "teeth": "#fbf4e4", "headwear": "#7d6e58"}),
    Theme("night", "pale lines on midnight blue, muted fills", "#e9e6f2", "#1d2233",
          {"skin": "#353c5a", "hair": "#13151f", "beard": "#13151f", "lips": "#8b4c66",
           "mouth": "#0b0c12", "teeth": "#b9b6c8", "headwear": "#262c44"}),
)}


def _named(kind: str, table: dict, value):
    if not isinstance(value, str):
        return value
    try:
        return table[value]
    except KeyError:
        raise PictoonError(f"unknown {kind} {value!r} (choose from {', '.join(table)})") from None


def stroke_look(name: str | StrokeLook) -> StrokeLook:
    """A stroke look by name (a `StrokeLook` passes through)."""
    return _named("strokes", STROKES, name)


def theme(name: str | Theme) -> Theme:
    """A theme by name (a `Theme` passes through)."""
    return _named("theme", THEMES, name)


def own_colours(cartoon: Cartoon) -> dict[str, str]:
    """The cartoon's own fill colours (`meta["colours"]`, e.g. sampled from the photo by
    cartoonize), the well-formed `#rrggbb` ones only: meta is free-form."""
    given = cartoon.meta.get("colours")
    if not isinstance(given, Mapping):
        return {}
    return {k: v for k, v in given.items()
            if base_kind(k) in FILL_ORDER and isinstance(v, str) and _HEX.fullmatch(v)}


def shade(colour: str) -> str:
    """A shade of the `#rrggbb` `colour` that shows on it: a dark colour lightened 45 % of the
    way to white, a light one darkened to 60 % (strands on dark or on blond hair)."""
    r, g, b = rgb(colour)
    light = 0.2126 * r + 0.7152 * g + 0.0722 * b
    mixed = [c + 0.45 * (1 - c) if light < 0.45 else 0.6 * c for c in (r, g, b)]
    return "#" + "".join(f"{round(255 * c):02x}" for c in mixed)


def tint(colour: str) -> str:
    """The `#rrggbb` `colour` seen through a faint glass: 25 % of the way to a pale blue-grey."""
    mixed = [c + 0.25 * (g - c) for c, g in zip(rgb(colour), (0.72, 0.82, 0.9))]
    return "#" + "".join(f"{round(255 * c):02x}" for c in mixed)


def dim(colour: str, k: float = 0.3) -> str:
    """The `#rrggbb` `colour` darkened to `k` of its brightness: dark glass over it."""
    return "#" + "".join(f"{round(255 * k * c):02x}" for c in rgb(colour))


def rgb(colour: str) -> tuple[float, float, float]:
    """The `#rrggbb` `colour` as floats (r, g, b) in [0, 1]."""
    c = colour.lstrip("#")
    return int(c[0:2], 16) / 255.0, int(c[2:4], 16) / 255.0, int(c[4:6], 16) / 255.0


def face_unit(cartoon: Cartoon) -> float:
    """Canvas units of `cartoon` per REFERENCE_EYES, so stroke-look lengths scale with the face, not
    the canvas."""
    if cartoon.landmarks is not None:
        eyes = interocular(cartoon.landmarks)
        if eyes > 1e-6:
            return float(eyes / REFERENCE_EYES)
    return max(cartoon.width, cartoon.height) / 512.0


@dataclass(frozen=True)
class Drawing:
    """A cartoon resolved for painting: fills first (in FILL_ORDER), then every drawn line's
    strokes in the cartoon's order."""

    strokes: Strokes
    stroke_line: np.ndarray                  # (S,) index into `lines` of each stroke
    lines: list[tuple[str, Line]]            # (part name, line) of every drawn line
    fills: list[tuple[str, str, np.ndarray]]  # (part name, kind, closed polygon)
    colours: dict[str, str] = field(default_factory=dict)  # the cartoon's own fill colours

    def colour(self, theme: Theme, kind: str) -> str | None:
        """The colour `theme` paints a fill kind of this drawing in (None: not at all)."""
        return theme.fill(kind, self.colours)

    def stroke_path(self, k: int) -> np.ndarray:
        """The centre path (m, 2) of stroke `k`, as the stroke arrays hold it."""
        return self.strokes.path[self.strokes.start[k]:self.strokes.start[k + 1]]

    def line_polygons(self, index: int) -> list[np.ndarray]:
        """Every stroke of drawn line `index` as closed polygons (fold-free pieces and discs,
        one winding): the outline SVG and the web page fill, nonzero."""
        return [p for k in self._line_strokes[index] for p in self._stroke_polygons[k]]

    @cached_property
    def _line_strokes(self) -> list[list[int]]:
        """The strokes of each drawn line."""
        out: list[list[int]] = [[] for _ in self.lines]
        for k, index in enumerate(self.stroke_line.tolist()):
            out[index].append(k)
        return out

    @cached_property
    def _stroke_polygons(self) -> list[list[np.ndarray]]:
        """Every stroke's polygons, computed together the first time a line's are asked."""
        return self.strokes.outline_polygons()


def resolve(cartoon: Cartoon, look: str | StrokeLook = "ink", spacing: float = 1.5,
            fills: bool = True) -> Drawing:
    """Tessellate every drawn line of `cartoon` in stroke `look`, and find the fill regions (unless
    `fills` is False).

    `spacing` is the curve sampling step in canvas units (smaller for a bigger picture)."""
    st = stroke_look(look)
    lines, ctrl, width, wobble, taper, closed, seed, owner = [], [], [], [], [], [], [], []
    shaded: list[tuple[str, Line, str]] = []  # (part, line, fill kind) painted as fills
    teeth: dict[int, tuple[np.ndarray, list[np.ndarray]]] = {}  # by id of the teeth line
    for part, line in cartoon.lines():
        if not line.on:
            continue
        if is_teeth(part, line):
            teeth[id(line)] = _teeth(part, line)
        if len(line.points) < 2:
            continue
        if fills and part.name in SHADED and line.name.startswith("strand"):
            shaded.append((part.name, line, SHADED[part.name] + "_shade"))
            continue
        if fills and part.fill == FRAMED:
            shaded.append((part.name, line, "frame"))
            continue
        if fills and part.name == NECK:
            shaded.append((part.name, line, NECK_LINE))
            continue
        pieces = [s for s in (teeth[id(line)][1] if id(line) in teeth else
                              split_strokes(line.points, line.closed, line.splits)) if len(s) >= 2]
        if not pieces:
            continue
        lines.append((part.name, line))
        tp = (min(1.0, line.taper[0] * st.taper), min(1.0, line.taper[1] * st.taper))
        wander = 0.0 if line.lip_indices is not None else st.wobble * line.width * st.width
        h = _seed(part.name, line.name)
        for i, s in enumerate(pieces):
            ctrl.append(s)
            width.append(line.width * st.width)
            wobble.append(wander)
            taper.append(tp)
            closed.append(line.closed)
            seed.append(h + i)
            owner.append(len(lines) - 1)
    if not ctrl:  # (lines painted as fills alone, the glasses' and the neck's, may still be drawn)
        empty = strokes([np.zeros((2, 2))], [0.0], [(0.0, 0.0)], [False])
        alone = sorted(_shades(shaded, st, spacing), key=lambda f: _RANK[base_kind(f[1])])
        return Drawing(empty, np.zeros(0, int), [], alone, own_colours(cartoon))
    period = 90.0 * face_unit(cartoon) if st.wobble else 90.0  # (only a wobble has a period)
    sk = strokes(ctrl, width, taper, closed, samples=None, spacing=spacing,
                 wobble=wobble, seed=seed, period=period)
    drawing = Drawing(sk, np.asarray(owner), lines, [], own_colours(cartoon))
    if fills:  # (the neck's skin, from its lines painted as fills, before the face's)
        drawing.fills.extend(_shades(shaded, st, spacing))
        drawing.fills.extend(_fills(cartoon, drawing, teeth))
        # stable: a kind keeps its parts' order (an ornament's pieces their lines')
        drawing.fills.sort(key=lambda f: _RANK[base_kind(f[1])])
    return drawing


@functools.lru_cache(maxsize=4096)
def _seed(part: str, line: str) -> int:
    """The wobble seed of a line: the same for the line on every frame and in every program
    (CRC-32 of "part/line"); kept, as a talking mouth's lines ask 25 times a second."""
    return zlib.crc32(f"{part}/{line}".encode())


def _shades(shaded: list[tuple[str, Line, str]], st: StrokeLook, spacing: float
            ) -> list[tuple[str, str, np.ndarray]]:
    """The (part, line, kind) triples `shaded` (strands inside a fill, glasses' and the neck's
    lines) as fills of their kind: each stroke's outline polygons, in the stroke look `st`'s
    width and taper; a glasses rim's (`FRAMED`) centre path, closed, as its `lens`; and the
    region between the neck's two lines' centre paths as its `skin` (`neck_fill`: a side
    switched off leaves no region between)."""
    if not shaded:
        return []
    sk = strokes([ln.points for _, ln, _ in shaded], [ln.width * st.width for _, ln, _ in shaded],
                 [(min(1.0, ln.taper[0] * st.taper), min(1.0, ln.taper[1] * st.taper))
                  for _, ln, _ in shaded],
                 [ln.closed for _, ln, _ in shaded], samples=None, spacing=spacing)
    centre = [sk.path[sk.start[k]:sk.start[k + 1]] for k in range(len(shaded))]
    lenses = [(part, FRAMED, centre[k]) for k, (part, ln, kind) in enumerate(shaded)
              if kind == "frame" and ln.name.startswith("rim")]
    sides = [centre[k] for k, (_, _, kind) in enumerate(shaded) if kind == NECK_LINE]
    neck = [(NECK, "skin", neck_fill(sides))] if len(sides) == 2 else []
    return neck + lenses + [(part, kind, poly) for (part, _, kind), polys
                     in zip(shaded, sk.outline_polygons()) for poly in polys if len(poly) >= 3]


def self_contained(part: Part) -> bool:
    """Whether `part` resolves the same whatever else the cartoon holds: its lines always do,
    and so do its fills, except a face's skin (closed over by the hair) and the hair (laid
    round the head's centre)."""
    return part.fill not in ("skin", "hair")


# -- fill regions: which part paints which kind (their geometry is `regions`') ---------------
def _fills(cartoon: Cartoon, drawing: Drawing, teeth: dict[int, tuple[np.ndarray, list]]
           ) -> list[tuple[str, str, np.ndarray]]:
    """The fill regions (part, kind, polygon (n, 2)) of `cartoon` drawn as `drawing`, with the
    mouths' `teeth` shapes, in the parts' order (`resolve` sorts them by `FILL_ORDER`)."""
    by_part: dict[str, Paths] = {}
    for k in range(drawing.strokes.count):
        name, line = drawing.lines[drawing.stroke_line[k]]
        by_part.setdefault(name, []).append((line, drawing.stroke_path(k),
                                             bool(drawing.strokes.closed[k])))
    head = head_of(cartoon, by_part)
    out = []
    for part in cartoon.parts.values():
        if part.fill not in FILL_ORDER:
            continue
        paths = by_part.get(part.name, [])
        if part.fill == "lips" and part.lip is not None:
            lips, inside = lip_regions(part.lip, paths)
            if lips is not None:  # lips are coloured only where their whole outline is drawn
                out.append((part.name, "lips", lips))
            out.append((part.name, "mouth", inside))
            out += [(part.name, "teeth", teeth[id(ln)][0]) for ln in part.lines
                    if ln.on and id(ln) in teeth]
        elif part.name == NECK:  # (its lines, and so its skin, come as fills: `_shades`)
            continue
        elif paths and part.fill == "skin":
            out += [(part.name, "skin", region) for region in skin_regions(paths, head)]
        elif paths and part.fill == "hair":
            out += [(part.name, "hair", region) for region in head.hair[1]] if head.hair else []
        elif part.fill == "beard":  # each closed outline; the rest no border
            out += [(part.name, part.fill, p) for _, p, c in paths if c]
        elif part.fill == ORNAMENT:  # each closed outline a piece, in its own colour
            out += [(part.name, piece_kind(ln.name), p) for ln, p, c in paths if c]
        elif paths:
            out.append((part.name, part.fill, part_outline(paths)))
    return [f for f in out if len(f[2]) >= 3]


def _teeth(part: Part, line: Line) -> tuple[np.ndarray, list[np.ndarray]]:
    """The teeth fill and the visible pieces of the teeth `line` of the mouth `part` (once per
    `resolve`: the pieces are stroked, the fill painted)."""
    assert part.lip is not None
    return mouth.teeth_shape(part.lip, line.points, margin=line.width / mouth.mouth_width(part.lip))
