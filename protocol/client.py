"""Small ZeroMQ endpoints for the lip stream: a publisher and a self-healing subscriber.

PUB/SUB over any ZeroMQ transport (tcp://, ipc://, inproc://). A PUB socket never blocks:
when a subscriber is slow its queue fills to the high-water mark and further frames for it are
dropped, so one bad client cannot stall the daemon. SUB sockets reconnect by themselves when
the publisher restarts; a restart shows as a new `stream_id`.
"""

from __future__ import annotations

import logging
import time

import zmq

from .errors import ProtocolError
from .wire import TOPIC_LIP, TOPIC_STATUS, ExpressionCue, LipFrame, Status, decode, encode_lip, encode_status

DEFAULT_ENDPOINT = "tcp://127.0.0.1:5556"
log = logging.getLogger("pictoon.protocol")


def bound_socket(kind: int, endpoint: str, context: zmq.Context | None = None,
                 options: dict[int, int] | None = None) -> zmq.Socket:
    """A socket of `kind` (zmq.PUB, zmq.PULL, …) with LINGER 0 and the socket `options` set, from
    `context` (default: the process's), bound to `endpoint`.

    A failed bind (address in use, a malformed endpoint) is a `ProtocolError` naming the endpoint,
    and leaks no socket."""
    sock = (context or zmq.Context.instance()).socket(kind)
    sock.setsockopt(zmq.LINGER, 0)
    for option, value in (options or {}).items():
        sock.setsockopt(option, value)
    try:
        sock.bind(endpoint)
    except zmq.ZMQError as exc:
        sock.close()
        raise ProtocolError(f"cannot bind {endpoint}: {exc}") from None
    return sock


class LipPublisher:
    """Bind a PUB socket and send lip frames and status messages on it."""

    def __init__(self, endpoint: str = DEFAULT_ENDPOINT, hwm: int = 50,
                 context: zmq.Context | None = None):
        # an XPUB is a PUB that also hears subscriptions
        self.socket = bound_socket(zmq.XPUB, endpoint, context, {zmq.SNDHWM: hwm})
        self.endpoint = endpoint
        self.sent = 0
        self.subscribed = False

    @property
    def bound_endpoint(self) -> str:
        """The endpoint actually bound (resolves `tcp://127.0.0.1:*`)."""
        return self.socket.getsockopt_string(zmq.LAST_ENDPOINT)

    def send(self, message: LipFrame | Status) -> None:
        """Encode and publish one `message` (a lip frame on `plip`, a status on `psta`)."""
        data = encode_lip(message) if isinstance(message, LipFrame) else encode_status(message)
        try:
            self.socket.send(data, zmq.NOBLOCK)
            self.sent += 1
        except zmq.Again:  # PUB drops rather than blocks; kept for transports that push back
            pass

    def wait_for_subscriber(self, timeout: float | None = None) -> bool:
        """Wait until some subscriber has subscribed to lip frames; False on timeout.

        PUB/SUB drops what is sent before a subscriber's subscription arrives, so a publisher
        of a bounded stream (a file sent as fast as possible) waits here first.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while not self.subscribed:
            wait = None if deadline is None else deadline - time.monotonic()
            if wait is not None and wait <= 0:
                return False
            if self.socket.poll(None if wait is None else max(1, int(wait * 1000))):
                if self.socket.recv().startswith(b"\x01" + TOPIC_LIP):
                    self.subscribed = True
        return True

    def close(self, linger: float = 0.0) -> None:
        """Close; `linger` seconds let frames still queued reach their subscribers."""
        self.socket.close(linger=int(linger * 1000))

    def __enter__(self) -> "LipPublisher":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class LipSubscriber:
    """Connect to a lip stream; `recv` returns decoded messages, skipping malformed ones.

    With `conflate=True` only the newest lip frame is kept (what a renderer wants: the latest
    pose, never a backlog); otherwise up to `hwm` messages queue (what a recorder wants).
    `lips=False` connects without subscribing to lip frames, until `follow(True)`.
    """

    def __init__(self, endpoint: str = DEFAULT_ENDPOINT, conflate: bool = False,
                 status: bool = True, hwm: int = 1000, context: zmq.Context | None = None,
                 lips: bool = True):
        self._ctx = context or zmq.Context.instance()
        self.socket = self._ctx.socket(zmq.SUB)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.setsockopt(zmq.RECONNECT_IVL, 100)
        self.socket.setsockopt(zmq.RECONNECT_IVL_MAX, 1000)
        if conflate:
            self.socket.setsockopt(zmq.CONFLATE, 1)  # keeps one message of any topic
            status = False
        else:
            self.socket.setsockopt(zmq.RCVHWM, hwm)
        self.following = lips  # subscribed to lip frames
        if lips:
            self.socket.setsockopt(zmq.SUBSCRIBE, TOPIC_LIP)
        if status:
            self.socket.setsockopt(zmq.SUBSCRIBE, TOPIC_STATUS)
        try:
            self.socket.connect(endpoint)
        except zmq.ZMQError as exc:
            self.socket.close()
            raise ProtocolError(f"cannot connect to {endpoint}: {exc}") from None
        self.endpoint = endpoint
        self.bad_messages = 0
        self.restarts = 0
        self._stream_id: int | None = None

    def recv(self, timeout: float | None = None) -> LipFrame | Status | None:
        """The next valid message, or None once `timeout` seconds pass without one. With
        `timeout=0` (a loop whose descriptor fired) it only tries to take one, with no poll
        before: the poll cost as much as the receive."""
        if timeout == 0:
            while True:
                try:
                    data = self.socket.recv(zmq.NOBLOCK)
                except zmq.Again:
                    return None
                msg = self._accept(data)
                if msg is not None:
                    return msg
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            wait = None if deadline is None else max(0.0, deadline - time.monotonic())
            if not self.socket.poll(None if wait is None else int(wait * 1000)):
                return None
            msg = self._accept(self.socket.recv())
            if msg is not None:
                return msg

    async def arecv(self) -> LipFrame | Status:
        """The next valid message, awaited on an asyncio loop (make the subscriber with a
        `zmq.asyncio.Context` for this; `recv` and `latest` are then unavailable)."""
        while True:
            msg = self._accept(await self.socket.recv())
            if msg is not None:
                return msg

    def follow(self, lips: bool) -> None:
        """Subscribe to lip frames, or unsubscribe: the publisher then sends this subscriber
        none (`lips=False` at construction connects without subscribing)."""
        if lips != self.following:
            self.socket.setsockopt(zmq.SUBSCRIBE if lips else zmq.UNSUBSCRIBE, TOPIC_LIP)
            self.following = lips

    def pending(self) -> bool:
        """Whether another message is already waiting (the last one taken is not the newest)."""
        return bool(self.socket.getsockopt(zmq.EVENTS) & zmq.POLLIN)

    def _accept(self, data: bytes) -> LipFrame | Status | None:
        """Decode a received message, counting (and logging) a malformed one as None."""
        try:
            msg = decode(data)
        except ProtocolError as exc:
            self.bad_messages += 1
            log.warning("dropped a malformed message: %s", exc)
            return None
        if isinstance(msg, ExpressionCue):  # a cue goes to a renderer, never on the lip stream
            self.bad_messages += 1
            log.warning("dropped an expression cue: not a lip-stream message")
            return None
        if self._stream_id is not None and msg.stream_id != self._stream_id:
            self.restarts += 1
            log.info("publisher restarted (stream %08x)", msg.stream_id)
        self._stream_id = msg.stream_id
        return msg

    def latest(self) -> LipFrame | None:
        """Drain what is queued without waiting and return the newest lip frame, if any."""
        newest = None
        while True:
            msg = self.recv(timeout=0)
            if msg is None:
                return newest
            if isinstance(msg, LipFrame):
                newest = msg

    def close(self) -> None:
        """Close the socket at once (linger 0: nothing waits to be sent)."""
        self.socket.close(linger=0)

    def __enter__(self) -> "LipSubscriber":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
