"""How a cartoon looks: named stroke looks (`strokes`), colour themes, and the cartoon resolved into the
fills and strokes every drawing path paints (OpenGL and SVG alike, so both show one picture).

A stroke look's geometry (width, taper, wobble) is shared by every path; its shading (pencil grain,
the brush texture) is the renderer's, and SVG shows such strokes as solid ink. Fills come from
parts that name a fill kind (`hair`, `skin`, `lips`) and are painted under all strokes.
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
from .face import eye_centres, interocular
from .geometry import Strokes, catmull_rom, signed_area, split_strokes, strokes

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


# -- fill regions ---------------------------------------------------------------------------
def _fills(cartoon: Cartoon, drawing: Drawing, teeth: dict[int, tuple[np.ndarray, list]]
           ) -> list[tuple[str, str, np.ndarray]]:
    """The fill regions (part, kind, polygon (n, 2)) of `cartoon` drawn as `drawing`, with the
    mouths' `teeth` shapes, in the parts' order (`resolve` sorts them by `FILL_ORDER`)."""
    by_part: dict[str, list[tuple[Line, np.ndarray, bool]]] = {}
    for k in range(drawing.strokes.count):
        name, line = drawing.lines[drawing.stroke_line[k]]
        by_part.setdefault(name, []).append((line, drawing.stroke_path(k),
                                             bool(drawing.strokes.closed[k])))
    hair = None  # the outline of the head over the face, and the hair region
    hat = None  # a hat's outline: the skin runs up to its underside (the hair lies over it)
    hidden = None  # a switched-off hat's points: the skin still runs up to where it was
    centre = np.zeros(2)  # the head's centre, where there is hair
    for part in cartoon.parts.values():
        if part.fill == "hair" and by_part.get(part.name):
            centre = _head_centre(cartoon, by_part)
            hair = _hair_region(by_part[part.name], centre)
        if part.fill == "headwear" and by_part.get(part.name):
            hat = _chain([(p, c) for _, p, c in by_part[part.name]])
        elif part.fill == "headwear" and part.lines:  # switched off: the hair round it is
            hidden = np.vstack([ln.points for ln in part.lines])  # pieces, not a head's outline
    out = []
    for part in cartoon.parts.values():
        if part.fill not in FILL_ORDER:
            continue
        paths = by_part.get(part.name, [])
        if part.fill == "lips" and part.lip is not None:
            outer = _covering(paths, set(range(12)), set(range(12)))
            inner = _covering(paths, set(range(12, 20)), set(range(12, 20)) | {0, 6})
            if outer:  # lips are coloured only where their whole outline is drawn
                out.append((part.name, "lips", _chain(outer)))
            out.append((part.name, "mouth", _chain(inner) if inner
                        else catmull_rom(part.lip[12:], closed=True, samples=8)))
            out += [(part.name, "teeth", teeth[id(ln)][0]) for ln in part.lines
                    if ln.on and id(ln) in teeth]
        elif part.name == NECK:  # (its lines, and so its skin, come as fills: `_shades`)
            continue
        elif paths and part.fill == "skin":
            jaw = _chain(_longest_line(paths))
            top = hat if hat is not None else hidden
            head = _underside(top, jaw) if top is not None else None if hair is None else hair[0]
            ears = _ear_rims(paths)
            outline = with_ears(jaw, ears) if ears else jaw
            out.append((part.name, "skin", _dome(outline) if head is None
                        else _close_over(outline, head, trim=True)))
            if top is None and hair is not None and not _spans(hair[0], jaw, centre):
                edge = _inner_edge(np.vstack(hair[1]), centre)  # the rim is one side only
                out.append((part.name, "skin", _close_over(jaw, edge)))
            elif top is None and hair is not None and hair[1]:  # up to the hair beside the cheeks
                points = np.vstack(hair[1])
                out += [(part.name, "skin", gap) for gap in _cheek_gaps(
                    outline, _inner_edge(points, centre), centre, _inner_edge(points, centre, CHEEK_STEP))]
            if hat is None and hidden is not None:  # switched off: the crown it hid, not a gap
                out.append((part.name, "skin", _dome(jaw)))
            out += [(part.name, "skin", ear_region(jaw, rim)) for rim in ears]
        elif paths and part.fill == "hair":
            out += [(part.name, "hair", region) for region in hair[1]] if hair else []
        elif part.fill == "beard":  # each closed outline; the rest no border
            out += [(part.name, part.fill, p) for _, p, c in paths if c]
        elif part.fill == ORNAMENT:  # each closed outline a piece, in its own colour
            out += [(part.name, piece_kind(ln.name), p) for ln, p, c in paths if c]
        elif paths:
            out.append((part.name, part.fill, _chain([(p, c) for _, p, c in paths])))
    return [f for f in out if len(f[2]) >= 3]


def _teeth(part: Part, line: Line) -> tuple[np.ndarray, list[np.ndarray]]:
    """The teeth fill and the visible pieces of the teeth `line` of the mouth `part` (once per
    `resolve`: the pieces are stroked, the fill painted)."""
    assert part.lip is not None
    return mouth.teeth_shape(part.lip, line.points, margin=line.width / mouth.mouth_width(part.lip))


def _head_centre(cartoon: Cartoon, by_part) -> np.ndarray:
    """A point inside the head, below the hairline: the eyes' midpoint a little lowered (as
    the hair step measures from), else the middle of the face's or the hair's lines."""
    if cartoon.landmarks is not None:
        left, right = eye_centres(cartoon.landmarks)
        d = right - left
        return (left + right) / 2 + 0.35 * np.array([-d[1], d[0]])
    for part in cartoon.parts.values():
        if part.fill == "skin" and part.name != NECK and by_part.get(part.name):
            pts = np.vstack([p for _, p, _ in by_part[part.name]])
            return (pts.min(0) + pts.max(0)) / 2
    pts = np.vstack([p for paths in by_part.values() for _, p, _ in paths])
    return (pts.min(0) + pts.max(0)) / 2


def _angles(p: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Degrees around `centre`, image-up counter-clockwise, from straight down (-90) over the
    crown (90) back to straight down (270): hair never crosses below the face."""
    d = p - centre
    return (np.degrees(np.arctan2(-d[:, 1], d[:, 0])) + 90.0) % 360.0 - 90.0


def _hair_region(paths, centre: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """The head's outline over the face (the `back*` strokes in order over the crown) and
    the hair regions (none for a bald head: no hairline drawn).

    A region runs round the crown along the outer (`back`) strokes, then back along the
    inner ones (the fringe, where hair meets the face), each set ordered and oriented by
    its angle round the head's centre. So the outline never crosses itself, whatever order
    the strokes come in; a small piece whose span another piece already covers (a notch in
    the hairline, a curl) is drawn but left out of the region. Round a bald crown, each
    side's hairline (`side_left*`, `side_right*`) closes its own region with the outer
    strokes from its span's top down to their end on that side: the hairline stops above the
    ear, and a patch wide at the temple cut at its angle left a wedge of skin in the hair.
    Hair given as closed lines, or without `back` strokes, is its lines chained end to end."""
    outer = [(p, c) for ln, p, c in paths if ln.name.startswith("back") and not c]
    if not outer or any(c for _, _, c in paths):
        whole = _chain([(p, c) for _, p, c in paths])
        return whole, [whole]
    groups: dict[str, list[tuple[np.ndarray, bool]]] = {}
    for ln, p, c in paths:
        if not ln.name.startswith("back"):
            side = next((s for s in ("side_left", "side_right") if ln.name.startswith(s)), "")
            groups.setdefault(side, []).append((p, c))
    rim = _ring(outer, centre, rising=True)
    regions = []
    for side, inner in groups.items():
        ring = _ring(inner, centre, rising=False)
        if side:  # the rim from this side's span on down to its end
            a, span = _angles(rim, centre), _angles(ring, centre)
            low = a >= span.min() if side == "side_left" else a <= span.max()
            regions.append(np.vstack([rim[low], ring]))
        else:
            regions.append(np.vstack([rim, ring]))
    return rim, regions


def _ring(pieces: list[tuple[np.ndarray, bool]], centre: np.ndarray, rising: bool) -> np.ndarray:
    """Open paths ordered by angle round `centre` (rising or falling), each oriented that way;
    a path whose angular span mostly lies within the longer ones' is left out."""
    spans = []
    for p, _ in pieces:
        a = _angles(p, centre)
        if (a[-1] > a[0]) != rising:
            p, a = p[::-1], a[::-1]
        spans.append((float(np.hypot(*np.diff(p, axis=0).T).sum()), p, a.min(), a.max(), a[0]))
    kept: list[tuple] = []
    for s in sorted(spans, key=lambda s: -s[0]):
        own = max(s[3] - s[2], 1e-6)
        shared = sum(max(0.0, min(s[3], k[3]) - max(s[2], k[2])) for k in kept)
        if not kept or shared < 0.3 * own:
            kept.append(s)
    kept.sort(key=lambda s: s[4] if rising else -s[4])
    return np.vstack([s[1] for s in kept])


def _ear_rims(paths) -> list[np.ndarray]:
    """The rim of each drawn ear among (line, path, closed) triples: its line's first stroke (a
    generated ear's second is the inner curl from the lobe)."""
    rims: dict[int, np.ndarray] = {}
    for ln, p, c in paths:
        if ln.name.startswith("ear") and not c and id(ln) not in rims:
            rims[id(ln)] = p
    return list(rims.values())


def _ear_ends(jaw: np.ndarray, rim: np.ndarray) -> tuple[np.ndarray, int, int]:
    """The `rim` (n, 2) oriented from the end nearer the `jaw`'s (m, 2) end it hangs by to the
    other, and the indices of the jaw's points nearest those two ends (top, lobe)."""
    i, j = (int(np.argmin(np.hypot(*(jaw - end).T))) for end in (rim[0], rim[-1]))
    near_start = min(i, j) < len(jaw) - 1 - max(i, j)  # hangs by the jaw's first end
    if (i > j) == near_start:
        rim, i, j = rim[::-1], j, i
    return rim, i, j


def with_ears(jaw: np.ndarray, rims: list[np.ndarray]) -> np.ndarray:
    """The face's outline (k, 2): the `jaw` (m, 2) with each ear's rim (each (n, 2)) in place of
    the jaw's stretch it stands beside, so a skin fill closed over the head takes the ears in,
    and no paper shows between an ear, the face and the hair."""
    first, last, start, end = [], [], 0, len(jaw)
    for rim in rims:
        rim, top, lobe = _ear_ends(jaw, rim)
        if top < len(jaw) - 1 - top:  # the jaw's first end: the ear, then the jaw on
            first, start = [rim], max(start, lobe)
        else:
            last, end = [rim[::-1]], min(end, lobe + 1)
    return np.vstack([*first, jaw[start:end], *last]) if start < end else jaw


def ear_region(jaw: np.ndarray, rim: np.ndarray) -> np.ndarray:
    """An ear's skin (k, 2): its `rim` (n, 2) closed back along the `jaw` (m, 2) between the
    jaw's points nearest its ends, not by its chord (which left paper between ear and face)."""
    rim, top, lobe = _ear_ends(jaw, rim)
    a, b = sorted((top, lobe))
    stretch = jaw[a:b + 1]
    return np.vstack([rim, stretch if lobe < top else stretch[::-1]])


def _longest_line(paths) -> list[tuple[np.ndarray, bool]]:
    """The strokes of the longest line among (line, path, closed) triples: a part's outline
    (ears, folds and the like are details)."""
    length: dict[int, float] = {}
    for ln, p, _ in paths:
        length[id(ln)] = length.get(id(ln), 0.0) + float(np.hypot(*np.diff(p, axis=0).T).sum())
    best = max(length, key=lambda k: length[k])
    return [(p, c) for ln, p, c in paths if id(ln) == best]


def _cheek_gaps(jaw: np.ndarray, edge: np.ndarray, centre: np.ndarray,
                fine: np.ndarray | None = None) -> list[np.ndarray]:
    """The strips (each (k, 2)) between the `jaw` (m, 2) and the hair's inner `edge` (n, 2, in
    `_angles` order round `centre`) below each of the jaw's ends, as far down as the hair keeps
    within `TRIM_REACH` of the jaw: hair hugging the cheek, its inner edge outside the face's
    outline, left paper between the two (the head's outline ends further out, and lower). Between
    the `edge`'s points the strip follows `fine` (a denser inner edge, (l, 2)) where given: chords
    across a curl of the hair left slivers of paper under them (the reach is judged on `edge`:
    on `fine` a curl's tip out of reach cut the strip short above the rest of the curl)."""
    reach = TRIM_REACH * float(np.hypot(*(jaw[-1] - jaw[0])))
    a, ends = _angles(edge, centre), _angles(jaw[[0, -1]], centre)
    left = int(np.argmax(ends))  # the jaw's end on the image-left, at the larger angle
    out = []
    for end, below in ((0 if left == 0 else -1, a > ends.max()), (-1 if left == 0 else 0, a < ends.min())):
        pts = edge[below][np.argsort(a[below])]
        pts = pts if end == (0 if left == 0 else -1) else pts[::-1]  # downwards from the end
        near = np.hypot(*(pts[:, None] - jaw[None]).T).min(axis=0) < reach if len(pts) else []
        kept = pts[:int(np.argmin(np.r_[near, False]))]
        if len(kept) < 2:
            continue
        if fine is not None:
            af, ak = _angles(fine, centre), _angles(kept[[0, -1]], centre)
            run = fine[(af > ak.min()) & (af < ak.max())]
            run = run[np.argsort(_angles(run, centre))]
            kept = np.vstack([kept[:1], run if ak[1] > ak[0] else run[::-1], kept[-1:]])
        k = int(np.argmin(np.hypot(*(jaw - kept[-1]).T)))
        back = jaw[k::-1] if end == 0 else jaw[k:]  # up the jaw to the end the strip started at
        out.append(np.vstack([jaw[end][None], kept, back]))
    return out


CHEEK_STEP = 1.0
"""The sectors (degrees) the cheek strips follow the hair's inner edge in between its 3-degree
points (`_cheek_gaps`)."""
TRIM_REACH = 0.15
"""How near (a share of the jaw's ends' distance) the head's outline must end to the jaw for the
skin to join it there (`_close_over`)."""
TRIM_DEPTH = 0.6
"""How far down the jaw (a share of the chin's depth below its ends) that joint may lie."""


def _close_over(jaw: np.ndarray, head: np.ndarray, trim: bool = False) -> np.ndarray:
    """The jaw (m, 2) closed over the top by the head's outline (n, 2), so skin runs up under
    the hair. With `trim`, each end of the outline that ends above the chin joins the jaw at
    the jaw's point nearest it, not at the jaw's end: hair ending beside the cheek, outside
    the jaw, closed to the jaw's top by a chord left paper between the jaw and the hair. Only
    where that point is near (`TRIM_REACH`) and high on the jaw (`TRIM_DEPTH`): an outline
    ending below the chin or far from the jaw (hair over the shoulders, a curl beside the
    chin) still joins the jaw's end, as the nearest point would take in the backdrop beside the
    neck."""
    if np.hypot(*(head[0] - jaw[-1])) > np.hypot(*(head[-1] - jaw[-1])):
        head = head[::-1]
    if not trim:
        return _joined(jaw, head)
    a, b = jaw[0], jaw[-1]
    n = np.array([-(b - a)[1], (b - a)[0]])
    n = n / max(float(np.hypot(*n)), 1e-9)
    depth = (jaw - a) @ n
    if depth.mean() < 0:  # the chin's side of the ends' chord
        n, depth = -n, -depth
    chin, half = float(depth.max()), max(int(np.argmax(depth)), 1)
    reach = TRIM_REACH * float(np.hypot(*(b - a)))

    def joint(end: np.ndarray, stretch: np.ndarray) -> int | None:
        k = int(np.argmin(np.hypot(*(stretch - end).T)))
        near = np.hypot(*(stretch[k] - end)) < reach and (stretch[k] - a) @ n < TRIM_DEPTH * chin
        return k if near and float((end - a) @ n) < chin else None

    i, j = joint(head[-1], jaw[:half]), joint(head[0], jaw[half:])
    return _joined(jaw[i or 0:len(jaw) if j is None else half + j + 1], head)


def _joined(jaw: np.ndarray, head: np.ndarray) -> np.ndarray:
    """The polygon (k, 2) of the `jaw` (m, 2) then the `head` (n, 2), each cut where a chord
    joining their ends would cross either (`_unhooked`), so it never crosses itself."""
    head = _unhooked(head, jaw[0])
    jaw = _unhooked(jaw[::-1], head[-1])[::-1]  # (past an ear's top, on the way to the lock)
    head = _unhooked(head[::-1], jaw[-1])[::-1]
    return np.vstack([_unhooked(jaw, head[0]), head])


def _unhooked(head: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The `head` outline (n, 2) cut where the chord closing it from its last point back to `end`
    (2,) last crosses it, that point put in its place: long hair hanging beside the neck ends
    below the jaw, and its chord up to the jaw's top cut through the lock's outer edge, the skin
    filled outside the hair (a triangulator fills a polygon crossing itself arbitrarily). What
    is left of the chord runs under the hair, and the skin stops at the lock's outline."""
    if len(head) < 3:
        return head
    a, b = head[:-2], head[1:-1]  # (the last segment ends where the chord starts)
    d, e = end - head[-1], b - a
    den = d[0] * e[:, 1] - d[1] * e[:, 0]
    w = a - head[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t, u = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den, (w[:, 0] * d[1] - w[:, 1] * d[0]) / den
    hit = np.nonzero((den != 0) & (t > 1e-9) & (t <= 1) & (u >= 0) & (u <= 1))[0]
    if not len(hit):
        return head
    k = hit[np.argmax(t[hit])]
    return np.vstack([head[:k + 1], head[-1] + t[k] * d])


def _spans(rim: np.ndarray, jaw: np.ndarray, centre: np.ndarray, slack: float = 20.0) -> bool:
    """Whether the head's outline `rim` (n, 2) runs over the crown from the `jaw`'s (m, 2) one end
    to the other, round `centre` (2,), within `slack` degrees of each. The hair's split into
    `back` and `fringe` strokes can leave the outer strokes one side only (a busy backdrop's
    spike: `back` from the crown down the left, `fringe` all the rest); the jaw closed over
    that alone stopped the skin at a chord at eye level, the forehead and eyes left unfilled,
    so there the skin is also closed over the hair's inner edge (`_inner_edge`)."""
    a, ends = _angles(rim, centre), _angles(jaw[[0, -1]], centre)
    return bool(a.min() <= ends.min() + slack and a.max() >= ends.max() - slack)


def _inner_edge(points: np.ndarray, centre: np.ndarray, step: float = 3.0) -> np.ndarray:
    """The nearest of `points` (n, 2) to `centre` (2,) in each `step`-degree sector, in angle
    order (rising, as `_angles` counts): the hair's whole inner edge over the face, whichever of
    its strokes draw it, so a skin fill closed over it runs up to where the hair begins (the
    farthest points, its outer edge, let skin show in the notch beside a spike)."""
    a = _angles(points, centre)
    r = np.hypot(*(points - centre).T)
    sector = np.floor(a / step).astype(int)
    order = np.lexsort((r, sector))  # by sector, the nearest first
    first = np.r_[True, np.diff(sector[order]) != 0]
    return points[order[first]]


def _underside(hat: np.ndarray, jaw: np.ndarray) -> np.ndarray:
    """The stretch of a closed `hat` outline between its points nearest the `jaw`'s two ends that
    faces the jaw (the brim's underside, not the crown)."""
    i, j = (int(np.argmin(np.hypot(*(hat - end).T))) for end in (jaw[-1], jaw[0]))
    n = len(hat)
    one, other = hat[(i + np.arange((j - i) % n + 1)) % n], hat[(j + np.arange((i - j) % n + 1)) % n]
    centre = jaw.mean(axis=0)
    near = min((one, other[::-1]), key=lambda a: float(np.hypot(*(a - centre).T).mean()))
    return near


def _covering(paths, need: set[int], allowed: set[int]) -> list[tuple[np.ndarray, bool]]:
    """The drawn mouth lines that keep to the lip points `allowed`, if together they pass
    through every point in `need` (so they outline a region); else none."""
    mine = [(ln, p, c) for ln, p, c in paths if ln.lip_indices and set(ln.lip_indices) <= allowed]
    covered = set().union(*(set(ln.lip_indices) for ln, _, _ in mine)) if mine else set()
    return [(p, c) for _, p, c in mine] if need <= covered else []


def _chain(paths: list[tuple[np.ndarray, bool]]) -> np.ndarray:
    """Join open paths end to end into one outline (nearest end next, reversed as needed);
    with no open path, the largest closed one."""
    open_ = [p for p, c in paths if not c]
    if not open_:
        return max((p for p, _ in paths), key=lambda p: abs(signed_area(p)))
    chain = [open_.pop(0)]
    while open_:  # (each distance once: a mouth's two lips join on every lip frame)
        end = chain[-1][-1]
        near = [(np.hypot(*(p[0] - end)), np.hypot(*(p[-1] - end))) for p in open_]
        i = int(np.argmin([min(a, b) for a, b in near])) if len(near) > 1 else 0
        p, (head, tail) = open_.pop(i), near[i]
        chain.append(p if head <= tail else p[::-1])
    return np.concatenate(chain)


def neck_fill(sides: list[np.ndarray], samples: int = 12) -> np.ndarray:
    """The neck's region (n, 2) between its two side paths (each (m, 2), from the jaw down): down
    one side, across the lower ends by an arc sagging a quarter of their gap (a drawn neck's
    base, not a cut), up the other side; closed over the jaw by the chord of their tops, which
    the face's skin covers."""
    a, b = sides
    if a[0][1] > a[-1][1]:  # from the top down
        a = a[::-1]
    if np.hypot(*(b[-1] - a[-1])) < np.hypot(*(b[0] - a[-1])):  # up from its lower end
        b = b[::-1]
    end, start = a[-1], b[0]
    gap = max(float(np.hypot(*(start - end))), 1e-9)
    n = np.array([-(start - end)[1], (start - end)[0]]) / gap
    if np.dot(n, (a[0] + b[-1]) / 2 - end) > 0:
        n = -n
    s = np.linspace(0.0, 1.0, samples)[1:-1, None]
    arc = end + s * (start - end) + n * (0.25 * gap) * np.sin(np.pi * s)
    return np.vstack([a, arc, b])


def _dome(poly: np.ndarray, samples: int = 24) -> np.ndarray:
    """Close an open, U-shaped outline (a jaw) with the cranium it implies: a half ellipse over
    the gap, bulging away from the outline, so a skin fill covers the forehead too."""
    a, b = poly[0], poly[-1]
    seg = np.hypot(*np.diff(poly, axis=0).T).sum()
    gap = np.hypot(*(b - a))
    if gap < 0.3 * seg or gap < 1e-6:
        return poly
    m = (a + b) / 2
    n = np.array([-(b - a)[1], (b - a)[0]]) / gap
    if np.dot(n, poly.mean(0) - m) > 0:
        n = -n
    th = np.linspace(0, np.pi, samples)[1:-1, None]
    arc = m + (b - m) * np.cos(th) + n * (0.9 * gap / 2) * np.sin(th)
    return np.vstack([poly, arc])
