"""pictoon.protocol: everything that crosses a boundary, defined once.

The cartoon document (`Cartoon`, `load`, SVG export), the canonical mouth frame, and the
lip-stream wire format with its ZeroMQ endpoints. Depends on numpy (and pyzmq for sockets).
"""

from .cartoon import CORE_PARTS, Cartoon, Line, Part, load, loads
from .errors import CartoonError, PictoonError, ProtocolError
from .wire import LipFrame, Status, decode, encode_lip, encode_status

__all__ = [
    "CORE_PARTS", "Cartoon", "Line", "Part", "load", "loads",
    "CartoonError", "PictoonError", "ProtocolError",
    "LipFrame", "Status", "decode", "encode_lip", "encode_status",
]
