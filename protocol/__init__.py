"""pictoon.protocol: everything that crosses a boundary, defined once.

The cartoon document (`Cartoon`, `load`, `svg.save_svg`), face geometry (`face.eye_centres`,
`face.interocular`), stroke geometry and looks (`geometry`, `look.STROKES`, `look.THEMES`), the
canonical mouth frame (`mouth`), and the lip-stream wire format (`LipFrame`, `decode`, …) with
its ZeroMQ endpoints (`client.LipPublisher`, `client.LipSubscriber`). Depends on numpy (and
pyzmq for sockets).
"""

from .cartoon import CORE_PARTS, Cartoon, Line, Part, load, loads
from .errors import CartoonError, PictoonError, ProtocolError
from .wire import LipFrame, Status, decode, encode_lip, encode_status

__all__ = [
    "CORE_PARTS", "Cartoon", "Line", "Part", "load", "loads",
    "CartoonError", "PictoonError", "ProtocolError",
    "LipFrame", "Status", "decode", "encode_lip", "encode_status",
]
