"""pictoon.protocol: everything that crosses a boundary, defined once.

Entry points: the cartoon document (`Cartoon`, `load`, `svg.save_svg`), face geometry
(`face.eye_centres`, `face.interocular`), stroke geometry and looks (`geometry`, `look.STROKES`,
`look.THEMES`), the canonical mouth frame (`mouth`), life (`life.Life`: blinks, head motion and
brows from a lip stream's scalars), the web page's outlines (`outlines`), and the lip-stream
wire format (`LipFrame`, `decode`, …) with its ZeroMQ endpoints (`client.LipPublisher`,
`client.LipSubscriber`). Depends on numpy (and pyzmq for sockets).
"""

from .cartoon import CORE_PARTS, Cartoon, Line, Part, load, loads
from .errors import CartoonError, PictoonError, ProtocolError
from .wire import LipFrame, Status, decode, encode_lip, encode_status

__all__ = [
    "CORE_PARTS", "Cartoon", "Line", "Part", "load", "loads",
    "CartoonError", "PictoonError", "ProtocolError",
    "LipFrame", "Status", "decode", "encode_lip", "encode_status",
]
