"""A resolved drawing as outline layers for a web page: the messages of `pictoon serve`'s /ws.

A layer is what one SVG `<path>` of `svg.to_svg` holds: a fill region, or every stroke of one
line as fold-free pieces and discs (`Drawing.line_polygons`). The server sends them computed
here, so the page draws polygons and knows no stroke mathematics.

A message is binary, little-endian: u32 `H`, then `H` bytes of UTF-8 JSON (the header, padded
with spaces so that what follows is 4-byte aligned), then f32 x, y pairs: every polygon of every
layer the header lists, in its order. The header is `{"type": "scene" | "frame", "layers":
[{"id", "sizes": [points per polygon, ...], ...}], ...}`; see protocol/README.md.
"""

from __future__ import annotations

import functools
import json
import struct
from dataclasses import dataclass

import numpy as np

from .errors import ProtocolError
from .look import Drawing, StrokeLook, Theme

_LENGTH = struct.Struct("<I")
_JSON = json.JSONEncoder(separators=(",", ":"))  # made once (`json.dumps` makes one a call)


@dataclass(frozen=True)
class Layer:
    """One path's polygons; `kind` is a fill kind (`skin`, `hair`, `lips`, `mouth`) or `line`."""

    id: str
    part: str
    kind: str
    polys: list[np.ndarray]

    @property
    def sizes(self) -> list[int]:
        """The number of points of each polygon."""
        return [len(p) for p in self.polys]


def layers(drawing: Drawing, theme: Theme) -> list[Layer]:
    """The drawing's layers in painting order: the fills `theme` colours, then every line.

    Ids are stable from frame to frame: `part:kind:n` for a part's n-th fill of a kind,
    `part/line` for a line (`part/line#n` for a repeated name)."""
    out: list[Layer] = []
    seen: dict[str, int] = {}
    for part, kind, poly in drawing.fills:
        if drawing.colour(theme, kind):
            key = f"{part}:{kind}"
            seen[key] = seen.get(key, -1) + 1
            out.append(Layer(f"{key}:{seen[key]}", part, kind, [poly]))
    for index, (part, line) in enumerate(drawing.lines):
        key = f"{part}/{line.name}"
        seen[key] = seen.get(key, -1) + 1
        out.append(Layer(key if not seen[key] else f"{key}#{seen[key]}", part, "line",
                         drawing.line_polygons(index)))
    return out


def paint(layer: Layer, theme: Theme, strokes: StrokeLook, own: dict[str, str]) -> dict:
    """How the page fills `layer` in `theme` with `strokes`: its colour and opacity, what
    `svg.to_svg` writes (`own`: the cartoon's own fill colours, `look.own_colours`)."""
    if layer.kind == "line":
        return {"fill": theme.ink, "opacity": strokes.opacity}
    return {"fill": theme.fill(layer.kind, own), "opacity": 1.0}


def encode(header: dict, body: list[Layer]) -> bytes:
    """One message: `header` plus the `sizes` of each of `body`'s layers, then their points.

    `header["layers"]` (if given) holds per-layer extras in `body`'s order, e.g. colours."""
    extras = header.get("layers")
    if extras is None and "layers" not in header:  # a frame: its entries written directly
        text = _JSON.encode(header)
        sizes = [",".join([str(len(p)) for p in ly.polys]) for ly in body]
        entries = ",".join([f'{{"id":{_quoted(ly.id)},"sizes":[{n}]}}' for ly, n in zip(body, sizes)])
        data = f'{text[:-1]},"layers":[{entries}]}}' if header else f'{{"layers":[{entries}]}}'
        text_bytes = data.encode("utf-8")
    else:
        extras = extras or [{}] * len(body)
        if len(extras) != len(body):
            raise ProtocolError("outline header: one entry per layer expected")
        head = dict(header, layers=[{"id": ly.id, "sizes": ly.sizes, **ex}
                                    for ly, ex in zip(body, extras)])
        text_bytes = _JSON.encode(head).encode("utf-8")
    text_bytes += b" " * (-len(text_bytes) % 4)
    polys = [p for ly in body for p in ly.polys]
    points = np.concatenate(polys, dtype="<f4").tobytes() if polys else b""
    return b"".join((_LENGTH.pack(len(text_bytes)), text_bytes, points))


@functools.lru_cache(maxsize=1024)
def _quoted(text: str) -> str:
    """`text` as a JSON string, as `_JSON` writes it (a frame's layer ids: the same few, every
    frame)."""
    return _JSON.encode(text)


def decode(data: bytes) -> tuple[dict, dict[str, list[np.ndarray]]]:
    """The message `data` back as (header, {layer id: polygons (m, 2)}); a malformed one raises
    `ProtocolError` (for Python clients and tests; the page has its own few lines)."""
    try:
        (length,) = _LENGTH.unpack_from(data)
        header = json.loads(bytes(data[4:4 + length]).decode("utf-8"))
        points = np.frombuffer(data, "<f4", offset=4 + length).reshape(-1, 2)
        out, at = {}, 0
        for entry in header["layers"]:
            polys = []
            for n in entry["sizes"]:
                if n < 0 or at + n > len(points):
                    raise ValueError("sizes exceed the points sent")
                polys.append(points[at:at + n].astype(np.float64))
                at += n
            out[entry["id"]] = polys
    except (struct.error, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
        raise ProtocolError(f"malformed outline message: {exc}") from None
    if at != len(points):
        raise ProtocolError(f"malformed outline message: {len(points) - at} points left over")
    return header, out
