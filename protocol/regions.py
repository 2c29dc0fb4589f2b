"""The geometry of a cartoon's fill regions: the polygons its skin, hair, hat and lips are filled
in, from the centre paths of its drawn strokes.

Kept apart from `look` (stroke looks, themes, colours, `resolve`), which says what each part
paints and in what colour: this is the geometry alone, the longest and most often mended part of
the fills (the head's centre, the hair's rings round it, the ears, the skin closed over the top
under the hair or a hat). It knows nothing of looks: `look` imports it, never the other way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cartoon import NECK, Cartoon, Line
from .face import eye_centres
from .geometry import catmull_rom, signed_area

Paths = list[tuple[Line, np.ndarray, bool]]
"""A part's drawn strokes: (its line, the stroke's centre path (m, 2), whether it is closed)."""

CHEEK_STEP = 1.0
"""The sectors (degrees) the cheek strips follow the hair's inner edge in between its 3-degree
points (`_cheek_gaps`)."""
TRIM_REACH = 0.15
"""How near (a share of the jaw's ends' distance) the head's outline must end to the jaw for the
skin to join it there (`_close_over`)."""
TRIM_DEPTH = 0.6
"""How far down the jaw (a share of the chin's depth below its ends) that joint may lie."""


@dataclass(frozen=True)
class Head:
    """What the skin is closed over, found once per cartoon (`head_of`): the head's `centre`
    (2,) the hair is laid round, the `hair` (the head's outline over the face (n, 2), and the
    hair regions, each (k, 2); None without hair), a drawn hat's outline `hat` (h, 2) and a
    switched-off hat's points `hidden` (j, 2) (the skin runs up to where it was)."""

    centre: np.ndarray
    hair: tuple[np.ndarray, list[np.ndarray]] | None
    hat: np.ndarray | None
    hidden: np.ndarray | None


def head_of(cartoon: Cartoon, by_part: dict[str, Paths]) -> Head:
    """The `Head` of `cartoon`, whose drawn strokes by part name are `by_part` (each `Paths`):
    from its `hair` and `headwear` fill parts (the last of each kind that is drawn)."""
    hair = None  # the outline of the head over the face, and the hair region
    hat = None  # a hat's outline: the skin runs up to its underside (the hair lies over it)
    hidden = None  # a switched-off hat's points: the skin still runs up to where it was
    centre = np.zeros(2)  # the head's centre, where there is hair
    for part in cartoon.parts.values():
        if part.fill == "hair" and by_part.get(part.name):
            centre = _head_centre(cartoon, by_part)
            hair = _hair_region(by_part[part.name], centre)
        if part.fill == "headwear" and by_part.get(part.name):
            hat = part_outline(by_part[part.name])
        elif part.fill == "headwear" and part.lines:  # switched off: the hair round it is
            hidden = np.vstack([ln.points for ln in part.lines])  # pieces, not a head's outline
    return Head(centre, hair, hat, hidden)


def skin_regions(paths: Paths, head: Head) -> list[np.ndarray]:
    """The skin regions (each (k, 2)) of a face drawn as `paths`, under the `head`: the face's
    outline (its longest line, with the ears' rims) closed over the top by the hat's underside,
    the head's outline or the cranium its jaw implies; the hair's inner edge or the strips beside
    the cheeks where the hair leaves paper; each ear's own skin."""
    hair, hat, hidden, centre = head.hair, head.hat, head.hidden, head.centre
    jaw = _chain(_longest_line(paths))
    top = hat if hat is not None else hidden
    over = _underside(top, jaw) if top is not None else None if hair is None else hair[0]
    ears = _ear_rims(paths)
    outline = with_ears(jaw, ears) if ears else jaw
    out = [_dome(outline) if over is None else _close_over(outline, over, trim=True)]
    if top is None and hair is not None and not _spans(hair[0], jaw, centre):
        edge = _inner_edge(np.vstack(hair[1]), centre)  # the rim is one side only
        out.append(_close_over(jaw, edge))
    elif top is None and hair is not None and hair[1]:  # up to the hair beside the cheeks
        points = np.vstack(hair[1])
        out += _cheek_gaps(outline, _inner_edge(points, centre), centre,
                           _inner_edge(points, centre, CHEEK_STEP))
    if hat is None and hidden is not None:  # switched off: the crown it hid, not a gap
        out.append(_dome(jaw))
    out += [ear_region(jaw, rim) for rim in ears]
    return out


def lip_regions(lip: np.ndarray, paths: Paths) -> tuple[np.ndarray | None, np.ndarray]:
    """The lips' region (None unless the drawn `paths` outline all twelve outer points of the
    mouth's `lip` (20, 2)) and the inside of the mouth (its inner lines chained, else the
    curve through the lip's eight inner points), each (k, 2)."""
    outer = _covering(paths, set(range(12)), set(range(12)))
    inner = _covering(paths, set(range(12, 20)), set(range(12, 20)) | {0, 6})
    return (_chain(outer) if outer else None,
            _chain(inner) if inner else catmull_rom(lip[12:], closed=True, samples=8))


def part_outline(paths: Paths) -> np.ndarray:
    """A part's one outline (k, 2): its drawn `paths` joined end to end (`_chain`)."""
    return _chain([(p, c) for _, p, c in paths])


def _head_centre(cartoon: Cartoon, by_part: dict[str, Paths]) -> np.ndarray:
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


def _hair_region(paths: Paths, centre: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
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
    outer: list[tuple[np.ndarray, bool]] = [(p, c) for ln, p, c in paths
                                            if ln.name.startswith("back") and not c]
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


def _ear_rims(paths: Paths) -> list[np.ndarray]:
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


def _longest_line(paths: Paths) -> list[tuple[np.ndarray, bool]]:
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
