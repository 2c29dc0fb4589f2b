"""The lip-stream wire format: one ZeroMQ frame per message, little-endian, self-describing.

The byte layout is specified in `protocol/README.md` so that clients in any language can
decode it; this module is the reference encoder and decoder. Every message starts with a
4-byte topic (`plip` or `psta`), so SUB sockets filter by prefix and CONFLATE works (it needs
single-frame messages).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass, field

import numpy as np

from .errors import ProtocolError

TOPIC_LIP = b"plip"
TOPIC_STATUS = b"psta"
TOPIC_EXPRESSION = b"pexp"  # a control message to a live renderer (PUSH -> its PULL socket)
VERSION = 1
MAX_MESSAGE = 65536
FRAME_SECONDS = 0.04
PROSODY_SCALARS = ("pitch", "voiced", "accent")  # from the voice's melody and stress
SCALAR_NAMES = ("open", "width", "round", "voice", *PROSODY_SCALARS)  # what lipsyncd sends

# topic, version, flags, reserved, stream id, sequence, audio time, wall time, duration
_HEADER = struct.Struct("<4sBBHIQddf")
# status: topic, version, flags, reserved, stream id, sequence, wall time, JSON length
_STATUS = struct.Struct("<4sBBHIQdI")


@dataclass
class LipFrame:
    """One 40 ms frame of lip motion: canonical lip points, named scalars, class posteriors."""

    seq: int
    t: float
    points: np.ndarray
    scalars: dict[str, float]
    weights: np.ndarray
    t_wall: float = 0.0
    duration: float = FRAME_SECONDS
    model_id: str = ""
    stream_id: int = 0

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=np.float32).reshape(-1, 2)
        self.weights = np.asarray(self.weights, dtype=np.float32).reshape(-1)

    def to_json(self) -> dict:
        """The JSON fields shared by `pictoon lipsync --jsonl` and `pictoon listen --jsonl`."""
        d = {"t": round(self.t, 6), **{k: float(v) for k, v in self.scalars.items()},
             "points": self.points.astype(float).round(5).tolist(),
             "weights": self.weights.astype(float).round(5).tolist()}
        return d

    def received_json(self, now: float) -> dict:
        """What `pictoon listen --jsonl` prints for this frame received at wall time `now`:
        the `to_json` fields plus seq, t_wall and latency_ms (capture to receipt)."""
        return {**self.to_json(), "seq": self.seq, "t_wall": self.t_wall,
                "latency_ms": round((now - self.t_wall) * 1000, 3)}


@dataclass
class Status:
    """The daemon's heartbeat: sequence of the last frame and a JSON body of counters."""

    seq: int
    t_wall: float
    stream_id: int = 0
    info: dict = field(default_factory=dict)


@dataclass
class ExpressionCue:
    """Ask a live renderer to ease to an expression: a template `name` ("" for neutral) at a
    `saliency` (0 none, 1 full, > 1 exaggerated)."""

    name: str
    saliency: float = 1.0


def encode_expression(cue: ExpressionCue) -> bytes:
    """The bytes of an expression cue (topic `pexp`, JSON body: name and saliency)."""
    body = json.dumps({"name": cue.name, "saliency": float(cue.saliency)}).encode("utf-8")
    if len(body) > MAX_MESSAGE - 5:
        raise ProtocolError("expression cue too long")
    return TOPIC_EXPRESSION + bytes([VERSION]) + body


_NOT_FINITE = "a point, scalar or weight is not a finite number"


def _finite(what: str, *arrays: np.ndarray) -> None:
    if not all(np.isfinite(a).all() for a in arrays):
        raise ProtocolError(f"{what}: {_NOT_FINITE}")


def _no_constants(name: str):
    raise ProtocolError(f"status: {name} is not JSON (RFC 8259 has no NaN or Infinity)")


def encode_lip(frame: LipFrame) -> bytes:
    """The bytes of a lip frame (topic `plip`, binary layout in protocol/README.md); a
    `ProtocolError` for non-finite numbers."""
    _finite("lip frame", frame.points, frame.weights, np.fromiter(frame.scalars.values(), float))
    model = frame.model_id.encode("utf-8")
    if len(model) > 255:
        raise ProtocolError("model id longer than 255 bytes")
    names = [n.encode("utf-8") for n in frame.scalars]
    if len(frame.points) > 255 or len(names) > 255 or len(frame.weights) > 255:
        raise ProtocolError("too many points, scalars or weights (255 at most)")
    out = [
        _HEADER.pack(TOPIC_LIP, VERSION, 0, 0, frame.stream_id & 0xFFFFFFFF, frame.seq,
                     frame.t, frame.t_wall, frame.duration),
        bytes([len(model)]), model,
        bytes([len(frame.points), len(names), len(frame.weights), 0]),
        frame.points.astype("<f4").tobytes(),
    ]
    for n in names:
        if len(n) > 255:
            raise ProtocolError("scalar name longer than 255 bytes")
        out += [bytes([len(n)]), n]
    out.append(np.asarray(list(frame.scalars.values()), dtype="<f4").tobytes())
    out.append(frame.weights.astype("<f4").tobytes())
    msg = b"".join(out)
    if len(msg) > MAX_MESSAGE:
        raise ProtocolError(f"message of {len(msg)} bytes exceeds {MAX_MESSAGE}")
    return msg


def encode_status(status: Status) -> bytes:
    """The bytes of a status message (topic `psta`, JSON info); a `ProtocolError` when the info is
    not JSON."""
    try:
        body = json.dumps(status.info, separators=(",", ":"), allow_nan=False).encode("utf-8")
    except ValueError as exc:
        raise ProtocolError(f"status: {exc}") from None
    msg = _STATUS.pack(TOPIC_STATUS, VERSION, 0, 0, status.stream_id & 0xFFFFFFFF, status.seq,
                       status.t_wall, len(body)) + body
    if len(msg) > MAX_MESSAGE:
        raise ProtocolError(f"status of {len(msg)} bytes exceeds {MAX_MESSAGE}")
    return msg


class _Reader:
    def __init__(self, data: bytes, what: str):
        self.data, self.pos, self.what = data, 0, what

    def skip(self, n: int) -> int:
        """Move past the next `n` bytes; returns where they start."""
        start = self.pos
        if start + n > len(self.data):
            raise ProtocolError(f"truncated {self.what}: needs {start + n} bytes, "
                                f"has {len(self.data)}")
        self.pos = start + n
        return start

    def take(self, n: int) -> bytes:
        start = self.skip(n)
        return self.data[start:start + n]

    def byte(self) -> int:
        return self.take(1)[0]

    def floats(self, n: int) -> np.ndarray:
        """The next `n` float32 numbers, read in place and copied once."""
        return np.frombuffer(self.data, "<f4", n, self.skip(4 * n)).astype(np.float32)

    def text(self) -> str:
        raw = self.take(self.byte())
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            raise ProtocolError(f"{self.what}: text field is not UTF-8") from None

    def end(self) -> None:
        if self.pos != len(self.data):
            raise ProtocolError(f"{self.what}: {len(self.data) - self.pos} trailing bytes")


def decode(msg: bytes) -> LipFrame | Status | ExpressionCue:
    """Decode one message `msg` (a lip frame, status or expression cue); anything malformed raises
    `ProtocolError` and nothing else."""
    if not isinstance(msg, (bytes, bytearray, memoryview)):
        raise ProtocolError(f"expected bytes, got {type(msg).__name__}")
    msg = bytes(msg)
    if len(msg) > MAX_MESSAGE:
        raise ProtocolError(f"oversized message: {len(msg)} bytes (limit {MAX_MESSAGE})")
    if len(msg) < 5:
        raise ProtocolError(f"truncated message: {len(msg)} bytes")
    topic, version = msg[:4], msg[4]
    if topic not in (TOPIC_LIP, TOPIC_STATUS, TOPIC_EXPRESSION):
        raise ProtocolError(f"unknown topic {topic!r}")
    if version != VERSION:
        raise ProtocolError(f"unknown protocol version {version} (this pictoon speaks {VERSION})")
    if topic == TOPIC_EXPRESSION:
        return _decode_expression(msg)
    return _decode_lip(msg) if topic == TOPIC_LIP else _decode_status(msg)


def _decode_expression(msg: bytes) -> ExpressionCue:
    try:
        body = json.loads(msg[5:].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        raise ProtocolError("expression cue: body is not UTF-8 JSON") from None
    name = body.get("name") if isinstance(body, dict) else None
    saliency = body.get("saliency", 1.0) if isinstance(body, dict) else None
    if not isinstance(name, str) or isinstance(saliency, bool) or not isinstance(
            saliency, (int, float)) or not math.isfinite(saliency):
        raise ProtocolError("expression cue: expected {\"name\": string, \"saliency\": number}")
    return ExpressionCue(name, float(saliency))


def _decode_lip(msg: bytes) -> LipFrame:
    r = _Reader(msg, "lip frame")
    _, _, _, _, stream_id, seq, t, t_wall, duration = _HEADER.unpack(r.take(_HEADER.size))
    if not (math.isfinite(t) and math.isfinite(t_wall) and math.isfinite(duration)):
        raise ProtocolError("lip frame: non-finite time field")
    model_id = r.text()
    n_points, n_scalars, n_weights, _ = r.take(4)
    points = r.floats(2 * n_points).reshape(-1, 2)
    names = _names(r, n_scalars)
    tail = r.floats(n_scalars + n_weights)  # the scalars' values, then the weights
    r.end()
    # float32 numbers summed in float64 cannot overflow: the sum is finite exactly when each
    # number is (one reduction an array, where `_finite` takes two and a generator)
    if not math.isfinite(np.add.reduce(points, None, np.float64)
                         + np.add.reduce(tail, None, np.float64)):
        raise ProtocolError(f"lip frame: {_NOT_FINITE}")
    return LipFrame(seq=seq, t=t, points=points, scalars=dict(zip(names, tail[:n_scalars].tolist())),
                    weights=tail[n_scalars:], t_wall=t_wall, duration=duration, model_id=model_id,
                    stream_id=stream_id)


_last_names: list = [b"", ()]  # the scalar names' bytes last read, and the names


def _names(r: _Reader, count: int) -> tuple[str, ...]:
    """The `count` scalar names at `r`'s position, checked (UTF-8, none repeated). A stream
    sends the same names in every frame: the bytes last read, found again, are not parsed
    again."""
    block, names = _last_names
    if len(names) == count and r.data.startswith(block, r.pos):
        r.pos += len(block)
        return names
    start = r.pos
    names = tuple(r.text() for _ in range(count))
    if len(set(names)) != len(names):
        raise ProtocolError("lip frame: repeated scalar name")
    _last_names[:] = [r.data[start:r.pos], names]
    return names


def _decode_status(msg: bytes) -> Status:
    r = _Reader(msg, "status")
    _, _, _, _, stream_id, seq, t_wall, length = _STATUS.unpack(r.take(_STATUS.size))
    body = r.take(length)
    r.end()
    try:
        info = json.loads(body.decode("utf-8"), parse_constant=_no_constants)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        raise ProtocolError("status: body is not UTF-8 JSON") from None
    if not isinstance(info, dict):
        raise ProtocolError("status: body is not a JSON object")
    return Status(seq=seq, t_wall=t_wall, stream_id=stream_id, info=info)
