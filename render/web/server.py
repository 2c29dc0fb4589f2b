"""`pictoon serve`: the live cartoon as a web page, for OBS's Browser Source and web clients.

One asyncio loop (the `websockets` library parses HTTP and WebSocket alike) follows the lip
stream and serves:

- `/`: the page, which draws the outlines it is sent (SVG) and glides between them at the
  display rate; `/ws`: its WebSocket (`protocol/outlines.py` messages);
- `/lips`: every lip frame as JSON, the fields of `pictoon listen --jsonl`;
- `/cartoon.svg`, `/cartoon.toon.json`: the cartoon as it is posed right now.

Each lip frame sends the outlines of the parts that moved (the mouth as it talks, the eyes in
a blink, the brows, an expression's ramp: keys 1-9 on the page or `--control` cues), resolved
once per look, the same bytes to every page of that look, and life's head motion (`Pose.life`)
as one transform the page puts on the whole drawing. A page or client that falls behind is
skipped, never waited for (see `channel.py`). When the stream goes quiet the server eases the
mouth shut through `LipMotion`, the window's own mouth timing, and goes on sending life's
blinks and sway every 40 ms. With no page and no /lips client it is not subscribed to the
stream at all, and does nothing per frame.
"""

from __future__ import annotations

import asyncio
import hmac
import ipaddress
import json
import logging
import time
from importlib import resources
from typing import Callable
from urllib.parse import parse_qs, urlsplit

import numpy as np
import zmq
from websockets.asyncio.server import ServerConnection, broadcast, serve
from websockets.datastructures import Headers
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Request, Response

from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.client import LipSubscriber
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.life import head_affine
from pictoon.protocol.mouth import NEUTRAL_LIP
from pictoon.protocol.svg import to_svg
from pictoon.protocol.wire import FRAME_SECONDS, LipFrame

from ..lips import LipMotion
from ..pose import Pose
from .channel import WRITE_LIMIT, Channel, limit_kernel_buffer, queued
from .query import one, page_look, viewport

log = logging.getLogger("pictoon.render.web")
MAX_CLIENT_MESSAGE = 4096  # bytes; a page only ever sends {"got": n} and {"key": n}
MAX_BACKLOG = 50  # lip frames (2 s) the server may lag before it sends only the newest
PAGE_SCRIPT = "<script src=\"page.js\"></script>"


def is_loopback(host: str) -> bool:
    """Whether binding `host` keeps the server to this machine."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def page_html() -> bytes:
    """The page with its script inlined: one request, so one token check, and nothing to
    fetch from anywhere else."""
    data = resources.files("pictoon.render.web").joinpath("data")
    html = data.joinpath("index.html").read_text(encoding="utf-8")
    script = data.joinpath("page.js").read_text(encoding="utf-8")
    return html.replace(PAGE_SCRIPT, f"<script>\n{script}</script>").encode("utf-8")


class WebServer:
    """Serves one posed cartoon, driven by a lip stream, to any number of pages."""

    def __init__(self, pose: Pose, endpoint: str, motion: LipMotion | None = None,
                 host: str = "127.0.0.1", port: int = 8765, token: str | None = None):
        if not is_loopback(host) and not token:
            raise PictoonError(f"--bind {host} reaches beyond this machine: give --token too")
        self.pose, self.endpoint = pose, endpoint
        self.motion = motion or LipMotion()
        self.host, self.port, self.token = host, port, token
        self.channels: dict[tuple, Channel] = {}
        self.lip_clients: set[ServerConnection] = set()
        self.frames = 0               # lip frames taken from the stream
        self.dropped = 0              # ... of which not sent to the pages: the server lagged
        self.bad_messages = 0         # malformed messages from clients, ignored
        self.url = ""
        self._html = page_html()
        self._target: np.ndarray | None = None  # the canonical lip the pages glide towards
        self._last_frame = -float("inf")
        self._shown: Cartoon | None = None  # the pose the pages have (life's head apart)
        self._head: list[float] | None = None  # ... and its head transform (SVG's a…f)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._sub: LipSubscriber | None = None  # the lip stream, while running
        self._behind = 0  # frames taken in a row with another already waiting
        self._ticker: asyncio.TimerHandle | None = None  # the quiet-stream timer

    # -- running ---------------------------------------------------------------------------
    async def run(self, stop: asyncio.Event, ready: Callable[[str], None] | None = None) -> None:
        """Serve until `stop` is set; `ready(url)` is called once the socket listens."""
        context = zmq.Context()
        self._sub = sub = LipSubscriber(self.endpoint, status=False, hwm=100, context=context,
                                        lips=False)
        try:
            server = await serve(self._connection, self.host, self.port,
                                 process_request=self._http, compression=None,
                                 max_size=MAX_CLIENT_MESSAGE, max_queue=4,
                                 logger=logging.getLogger("pictoon.render.web.ws"),
                                 server_header=None, close_timeout=1)
        except OSError as exc:
            self._sub = None
            sub.close()
            context.term()
            raise PictoonError(f"cannot listen on {self.host}:{self.port}: "
                               f"{exc.strerror or exc}") from None
        port = server.sockets[0].getsockname()[1]
        host = f"[{self.host}]" if ":" in self.host else self.host
        self.url = f"http://{host}:{port}/" + (f"?token={self.token}" if self.token else "")
        self._loop = asyncio.get_running_loop()
        fd = sub.socket.getsockopt(zmq.FD)
        self._loop.add_reader(fd, self._take)
        try:
            if ready is not None:
                ready(self.url)
            await stop.wait()
            self._publish(time.perf_counter(), NEUTRAL_LIP.copy(), max(self.motion.ease, 0.04),
                          {"seq": None})  # pages left open show a closed mouth
        finally:
            self._quiet(None)
            self._loop.remove_reader(fd)
            self._sub = None
            sub.close()
            context.term()
            server.close()
            try:  # a browser's idle pre-connections would hold this for the whole open_timeout
                await asyncio.wait_for(server.wait_closed(), 1.0)
            except TimeoutError:
                pass

    # -- the lip stream --------------------------------------------------------------------
    # A plain ZeroMQ socket whose descriptor the loop watches, and a timer for the quiet
    # stream: a lip frame costs one callback and one `recv`, with no task to wake (on a busy
    # machine each wake-up of the loop costs some 0.15 ms, a tenth of the frame's own work).

    def _take(self) -> None:
        """Take the next lip frame, if any: called when the socket's descriptor fires, and
        again right after whatever else is due while a backlog lasts. The descriptor only
        says "look again" and stays readable until the socket's events are read, so they
        are read on every call."""
        sub = self._sub
        if sub is None:
            return
        if not sub.following:
            sub.pending()  # nothing subscribed: this only reads the events
            return
        msg = sub.recv(timeout=0)
        if msg is None:
            return
        self._behind = self._behind + 1 if sub.pending() else 0  # in a row with more waiting
        if isinstance(msg, LipFrame):
            self._guarded(self._on_frame, msg, self._behind <= MAX_BACKLOG)
        if self._behind and self._loop is not None:  # let the pages and new connections in
            self._loop.call_soon(self._take)

    def _watching(self) -> None:
        """Follow the stream while some page or /lips client is connected; with none,
        unsubscribe, so the daemon sends this server nothing and it does nothing per frame.
        On subscribing again what was queued before is dropped (from before anyone
        watched)."""
        watched = bool(self.channels or self.lip_clients)
        sub = self._sub
        if sub is not None and watched != sub.following:
            sub.follow(watched)
            if watched:
                while sub.recv(timeout=0) is not None:
                    pass
                self._behind = 0
        self._quiet(FRAME_SECONDS if watched else None)

    def _quiet(self, after: float | None) -> None:
        """(Re)arm the quiet-stream timer to fire `after` seconds from now (None: disarm)."""
        if self._ticker is not None:
            self._ticker.cancel()
            self._ticker = None
        if after is not None and self._loop is not None:
            self._ticker = self._loop.call_later(after, self._tick)

    def _tick(self) -> None:
        """The stream has been quiet for a frame and a half: every 40 ms while anyone
        watches, ease the mouth shut, follow expression ramps and life, and catch up pages
        that fell behind (while it talks, each lip frame does)."""
        self._ticker = None
        self._guarded(self._step)
        if self.channels or self.lip_clients:
            self._quiet(FRAME_SECONDS)

    def _guarded(self, step, *args) -> None:
        try:
            step(*args)
        except Exception:  # a bad frame or a bug in one step must not stop the server
            log.exception("a server step failed")

    # -- the picture -----------------------------------------------------------------------
    def current(self):
        """The cartoon as the pages are showing it now."""
        now = time.perf_counter()
        return self.pose.pose(now, self.motion.at(now))

    def _on_frame(self, frame: LipFrame, publish: bool = True) -> None:
        """Take a lip frame: to /lips, into the mouth's motion, and (when `publish`) to the
        pages; a server starved of CPU drops frames rather than fall ever further behind."""
        now = time.perf_counter()
        if self.lip_clients:
            text = json.dumps(frame.received_json(time.time()))
            broadcast([ws for ws in self.lip_clients if queued(ws) <= WRITE_LIMIT], text)
        if not self.motion.push(frame.points, now, frame.duration):
            log.warning("ignored a lip frame with malformed points (seq %d)", frame.seq)
            return
        self.pose.feed(now, frame.scalars)
        self.frames += 1
        self._last_frame = now
        self._quiet(1.5 * FRAME_SECONDS)
        for ch in self.channels.values():
            if ch.stale:
                ch.resync()
        if not publish:
            self.dropped += 1
            return
        glide = self.motion.glide
        self._publish(now, self.motion.at(now + glide), glide,
                      {"seq": frame.seq, "stream": frame.stream_id, "t_wall": frame.t_wall})

    def _step(self) -> None:
        """While the stream is quiet: ease the mouth shut, follow expression ramps and life."""
        now = time.perf_counter()
        if now - self._last_frame > 1.5 * FRAME_SECONDS:
            self._publish(now, self.motion.at(now + FRAME_SECONDS), FRAME_SECONDS,
                          {"seq": None})
        for ch in self.channels.values():
            ch.resync()

    def _publish(self, now: float, target: np.ndarray | None, glide: float, info: dict) -> None:
        """Send every page what changed in the pose with lip `target`, to glide to over
        `glide` seconds: the parts whose lines moved (the mouth as it talks, the eyes in a
        blink, brows, an expression's ramp) and life's head transform, which the page applies
        to the drawing as a whole; a lip frame that changed nothing is still sent, empty,
        so the page counts it."""
        self._target = target
        if not self.channels:
            return
        cartoon = self.pose.pose(now, target, move_head=False)
        head = self._head_matrix()
        shown = {} if self._shown is None else self._shown.parts
        parts = ({n for n, part in cartoon.parts.items()  # (most are the very same objects)
                  if part is not shown[n] and not _same_part(part, shown[n])}
                 if cartoon.parts.keys() == shown.keys() else None)  # None: a part came or went
        if parts == set() and head == self._head and info.get("seq") is None:
            return
        self._shown, self._head = cartoon, head
        info = {**info, "glide": round(glide, 4)}
        for ch in self.channels.values():
            ch.send(ch.update(cartoon, parts, info, head))

    def _head_matrix(self) -> list[float] | None:
        """Life's head transform at the last pose as SVG's matrix(a b c d e f); None still."""
        state = self.pose.state
        if state is None:
            return None
        return [round(v, 5) for v in head_affine(state, self.pose.head)]

    # -- HTTP ------------------------------------------------------------------------------
    def _http(self, connection: ServerConnection, request: Request) -> Response | None:
        url = urlsplit(request.path)
        query = parse_qs(url.query)
        if self.token is not None and not hmac.compare_digest(
                (one(query, "token") or "").encode(), self.token.encode()):
            return connection.respond(401, "this server wants its token: add ?token=... to "
                                           "the address\n")
        try:
            if url.path == "/":
                page_look(query)
                return _response(200, "text/html; charset=utf-8", self._html)
            if url.path == "/cartoon.svg":
                pl = page_look(query)
                svg = to_svg(self.current(), pl.theme, pl.strokes, pl.fills,
                             background=pl.background)
                return _response(200, "image/svg+xml", svg.encode("utf-8"))
            if url.path == "/cartoon.toon.json":
                return _response(200, "application/json", self.current().dumps().encode())
            if url.path == "/ws":
                page_look(query)
                return None
            if url.path == "/lips":
                return None
        except PictoonError as exc:
            return connection.respond(400, f"{exc}\n")
        return connection.respond(404, f"nothing at {url.path}: try / /lips /cartoon.svg "
                                       "/cartoon.toon.json\n")

    # -- WebSocket clients -----------------------------------------------------------------
    async def _connection(self, ws: ServerConnection) -> None:
        if ws.request is None:  # the handler runs only after a handshake, which set it
            return
        url = urlsplit(ws.request.path)
        limit_kernel_buffer(ws)
        try:
            if url.path == "/lips":
                await self._lips_client(ws)
            else:
                await self._page_client(ws, parse_qs(url.query))
        except ConnectionClosed:
            pass

    async def _page_client(self, ws: ServerConnection, query: dict) -> None:
        pl = page_look(query)
        picture = pl.picture(self.pose.base, viewport(query))
        key = (pl.strokes.name, pl.theme.name, pl.fills, pl.size, pl.background, picture)
        ch = self.channels.get(key)
        if ch is None:  # what the other pages show, so the changes sent to all fit it too
            if self._shown is None:
                self._shown = self.pose.pose(time.perf_counter(), self._target, move_head=False)
                self._head = self._head_matrix()
            ch = self.channels[key] = Channel(pl, picture, self._shown, self._head)
            self._watching()
        try:
            ch.add(ws)
            async for message in ws:
                self._page_message(ws, ch, message)
        finally:
            ch.drop(ws)
            if not ch.clients and self.channels.get(key) is ch:
                del self.channels[key]
                self._watching()

    def _page_message(self, ws: ServerConnection, ch: Channel, message: str | bytes) -> None:
        """From the page: `{"got": n}`, how many messages it has taken, or `{"key": 0-9}`,
        which eases to that expression (0: neutral)."""
        try:
            msg = json.loads(message) if isinstance(message, str) else None
            if not isinstance(msg, dict) or len(msg) != 1:
                raise ValueError('expected {"got": n} or {"key": 0-9}')
            (name, value), = msg.items()
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"{name}: expected a whole number")
            if name == "got" and not ch.acked(ws, value):
                raise ValueError(f"got {value}: more than was sent, or fewer than before")
            if name == "key" and not 0 <= value <= 9:
                raise ValueError("key: expected 0-9")
            if name not in ("got", "key"):
                raise ValueError(f"unknown field {name!r}")
        except (ValueError, RecursionError) as exc:
            self._bad(ws, str(exc))
            return
        select = getattr(self.pose.expressions, "select", None)
        if name == "key" and select is not None:
            select(value)
            log.info("expression key %d", value)

    async def _lips_client(self, ws: ServerConnection) -> None:
        self.lip_clients.add(ws)
        self._watching()
        try:
            async for _ in ws:
                self._bad(ws, "/lips takes no messages")
        finally:
            self.lip_clients.discard(ws)
            self._watching()

    def _bad(self, ws: ServerConnection, why: str) -> None:
        self.bad_messages += 1
        if self.bad_messages <= 10 or self.bad_messages % 100 == 0:
            log.warning("ignored a message from %s: %s (%d so far)",
                        _peer(ws), why, self.bad_messages)


def _peer(ws: ServerConnection) -> str:
    address = ws.remote_address
    return f"{address[0]}:{address[1]}" if address else "a client"


def _response(status: int, content_type: str, body: bytes) -> Response:
    headers = Headers([("Content-Type", content_type), ("Content-Length", str(len(body))),
                       ("Cache-Control", "no-store"), ("X-Content-Type-Options", "nosniff")])
    return Response(status, "OK", headers, body)


def _same_part(a: Part, b: Part | None) -> bool:
    """Whether two versions of a part draw the same (the pages need nothing new for it)."""
    if b is None:
        return False
    if a is b:
        return True
    return (len(a.lines) == len(b.lines) and a.fill == b.fill and all(
        x.name == y.name and x.on == y.on and x.width == y.width and x.taper == y.taper
        and x.points.shape == y.points.shape and bool((x.points == y.points).all())
        for x, y in zip(a.lines, b.lines)))  # (np.array_equal, less its conversions)
