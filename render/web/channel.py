"""The pages that asked for one look: the outlines they show, and sending without waiting.

Every page of a look gets the same bytes, computed once per change. A page tells how many
messages it has taken (`{"got": n}`); one that is more than `MAX_IN_FLIGHT` messages behind,
or whose socket has more than `WRITE_LIMIT` bytes queued, is slow: it is skipped (never waited
for) until it has caught up with what it was sent, and then given one frame of the newest
layers it lacks (those that changed since the last message it got: the mouth, as a rule), or
the whole scene where the layers themselves changed meanwhile. So a slow page shows the
present a little less smoothly instead of the past ever later (the kernel's socket buffers
alone could hold a minute of frames), and catching up costs it and the server a frame's
bytes, not a scene's.
"""

from __future__ import annotations

import socket
from dataclasses import replace
from typing import Iterable

from websockets.asyncio.server import ServerConnection, broadcast
from websockets.frames import Frame, Opcode
from websockets.protocol import State

from pictoon.protocol import look, outlines
from pictoon.protocol.cartoon import Cartoon, Part
from pictoon.protocol.outlines import Layer

from .query import PageLook, spacing

WRITE_LIMIT = 256 * 1024  # bytes queued for one page before it counts as slow
# messages a page may have been sent and not yet said it took: two seconds of frames (50) past
# the 100 a page takes between two acknowledgements (the page's ACK_EVERY), so a page is
# skipped once it is two seconds behind at least, six at most
MAX_IN_FLIGHT = 150
SEND_BUFFER = 128 * 1024  # the kernel's share per socket: a stalled page shows up soon
MAX_KEPT = 512  # parts whose layers a look keeps, to send again when the very part comes back


def limit_kernel_buffer(ws: ServerConnection) -> None:
    """Cap the socket's kernel send buffer (Linux grows it to megabytes otherwise, hiding a
    stalled reader from `queued` for many seconds)."""
    sock = ws.transport.get_extra_info("socket") if ws.transport is not None else None
    if sock is not None:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER)


def queued(ws: ServerConnection) -> float:
    """Bytes waiting in a connection's write buffer (infinite once it is closing: nothing
    more should be written to it)."""
    transport = ws.transport
    if transport is None or transport.is_closing():
        return float("inf")
    return transport.get_write_buffer_size()


def framed(message: bytes) -> bytes:
    """`message` as the one binary WebSocket frame a server sends it in (unmasked, with no
    extension: compression is off), the same bytes for every page."""
    return Frame(Opcode.BINARY, message).serialize(mask=False, extensions=[])


def write(clients: Iterable[ServerConnection], message: bytes, frame: bytes) -> None:
    """Hand `frame` (`framed(message)`) to each open client's transport: one write a page,
    where `websockets.broadcast` would frame the message again for each. A connection that
    is mid-way through anything else (a fragmented send, data of its own not yet written,
    an extension) gets `message` through `broadcast`, which knows what it must do."""
    for ws in clients:
        protocol = ws.protocol
        if protocol.state is not State.OPEN:
            continue
        if (protocol.extensions or protocol.expect_continuation_frame
                or getattr(protocol, "writes", True) or getattr(ws, "send_in_progress", None)):
            broadcast([ws], message)
        else:
            ws.transport.write(frame)


class Channel:
    """One look (strokes, theme, fills, picture size, background) and the pages showing it."""

    def __init__(self, page_look: PageLook, picture: tuple[int, int], cartoon: Cartoon,
                 head: list[float] | None = None):
        self.look, self.picture = page_look, picture
        self.head = head  # the transform the page puts on the whole drawing (life's head)
        self.canvas = (cartoon.width, cartoon.height)
        self.spacing = spacing(cartoon, picture)
        self.own = look.own_colours(cartoon)
        self.fills = page_look.fills and bool(page_look.theme.fills)
        # per page: messages [sent, taken, and the version of the layers it was last sent]
        self.clients: dict[ServerConnection, list[int]] = {}
        self.stale: set[ServerConnection] = set()
        self.layers: dict[str, Layer] = {ly.id: ly for ly in self._resolve(cartoon)}
        self.version = 0  # one more for each message `update` makes
        self._changed: dict[str, int] = {}  # layer id -> the version that last changed it
        self._scene_at = 0  # the version of the last scene (the layers' order changed)
        self._kept: dict[int, tuple[Part, list[Layer]]] = {}  # layers of parts seen, by id
        self._caught_up: tuple[bytes, bytes] | None = None  # the scene for pages that join
        self._catch_up: dict[int, tuple[bytes, bytes]] = {}  # version -> its catch-up frame

    def _resolve(self, cartoon: Cartoon) -> list[Layer]:
        drawing = look.resolve(cartoon, self.look.strokes, spacing=self.spacing, fills=self.fills)
        return outlines.layers(drawing, self.look.theme)

    def scene(self, info: dict) -> bytes:
        """Everything a page needs to draw the current picture from nothing."""
        body = list(self.layers.values())
        header = {"type": "scene", "canvas": list(self.canvas),
                  "size": list(self.picture) if self.look.size is not None else None,
                  "background": self.look.background, "head": self.head, **info,
                  "layers": [outlines.paint(ly, self.look.theme, self.look.strokes, self.own)
                             for ly in body]}
        return outlines.encode(header, body)

    def update(self, cartoon: Cartoon, parts: set[str] | None, info: dict,
               head: list[float] | None = None) -> bytes:
        """Bring the layers up to `cartoon` (and the drawing's transform to `head`) and return
        the message that does the same for the pages: a frame of the layers of `parts` (None:
        all) that changed, or a scene where a layer the pages never had appeared (a line
        switched on that was off when they connected, a part that came)."""
        self._caught_up = None
        self._catch_up.clear()
        self.version += 1
        if head != self.head:
            self.head = head
            info = {**info, "head": head}
        if parts is not None and not parts:  # no part moved: the frame still counts
            return outlines.encode({"type": "frame", **info}, [])
        moved = self._moved(cartoon, parts) if parts is not None else None
        if moved is not None:
            self.layers.update((ly.id, ly) for ly in moved)
            self._changed.update((ly.id, self.version) for ly in moved)
            return outlines.encode({"type": "frame", **info}, moved)
        layers = self._merged(cartoon, self._resolve(cartoon))
        same = list(layers) == list(self.layers)
        self.layers = layers
        if not same:
            self._scene_at = self.version
            return self.scene(info)
        self._changed.update((key, self.version) for key in layers)
        return outlines.encode({"type": "frame", **info}, list(layers.values()))

    def _moved(self, cartoon: Cartoon, parts: set[str]) -> list[Layer] | None:
        """The layers of `parts` that changed, in the order the pages have them, or None where
        a layer the pages never had appeared (it needs its place in the painting order: a
        scene). A layer the pages have that is now switched off (an iris in a blink) is sent
        empty and kept so, so a blink costs no scene.

        A part that resolves on its own (`look.self_contained`) and is the very object it was
        on a frame before (a life pose's brows at a stepped weight seen before) takes that
        frame's layers (the mouth, posed anew by every lip frame, is never kept: it would only
        push the brows out); the rest are resolved together, and with every part that has a fill
        when one of them is not self-contained (the skin is closed over by the hair or a hat,
        the hair laid round the face)."""
        fresh = {k: v for k, v in cartoon.parts.items() if k in parts}
        got: dict[str, Layer] = {}
        for name in list(fresh):
            kept = self._kept.get(id(fresh[name]))
            if kept is not None and kept[0] is fresh[name]:
                got.update((ly.id, ly) for ly in kept[1])
                del fresh[name]
        if fresh:
            if len(self._kept) >= MAX_KEPT:
                self._kept.clear()
            together = fresh
            if not all(look.self_contained(part) for part in fresh.values()):
                together = {k: v for k, v in cartoon.parts.items()
                            if k in fresh or v.fill is not None}
            for ly in self._resolve(replace(cartoon, parts=together)):
                part = fresh.get(ly.part)
                if part is None:
                    continue
                got[ly.id] = ly
                if look.self_contained(part) and part.lip is None:
                    self._kept.setdefault(id(part), (part, []))[1].append(ly)
        want = [k for k, ly in self.layers.items() if ly.part in parts]
        if not got.keys() <= set(want):
            return None
        return [got.get(k) or replace(self.layers[k], polys=[]) for k in want
                if k in got or self.layers[k].polys]

    def _merged(self, cartoon: Cartoon, new: list[Layer]) -> dict[str, Layer]:
        """The layers of a whole resolve, with those the pages had that are switched off now
        kept, empty, after the layer they followed (so they come back without a scene)."""
        present = {ly.id: ly for ly in new}
        after: dict[str | None, list[Layer]] = {}
        last = None
        for key, ly in self.layers.items():
            if key in present:
                last = key
            elif ly.part in cartoon.parts:
                after.setdefault(last, []).append(replace(ly, polys=[]))
        out = {ly.id: ly for ly in after.get(None, [])}
        for key, ly in present.items():
            out[key] = ly
            out.update((off.id, off) for off in after.get(key, []))
        return out

    def add(self, ws: ServerConnection) -> None:
        """A new page: it gets the whole current scene."""
        self.clients[ws] = [0, 0, self.version]
        self._deliver(ws, *self._current())

    def _catching_up(self, since: int) -> tuple[bytes, bytes]:
        """For a page last sent the layers of version `since` (and never a scene after it):
        one frame of the current layers changed since, snapped to (no glide), with the head's
        transform, and its WebSocket frame; made once per version for every page that stopped
        there."""
        made = self._catch_up.get(since)
        if made is None:
            body = [ly for key, ly in self.layers.items() if self._changed.get(key, 0) > since]
            message = outlines.encode({"type": "frame", "seq": None, "glide": 0,
                                       "head": self.head}, body)
            made = self._catch_up[since] = message, framed(message)
        return made

    def _current(self) -> tuple[bytes, bytes]:
        """The current scene (no lip frame's number) and its WebSocket frame, made once for
        all the pages that join or catch up before the next change."""
        if self._caught_up is None:
            message = self.scene({"seq": None})
            self._caught_up = message, framed(message)
        return self._caught_up

    def acked(self, ws: ServerConnection, count: int) -> bool:
        """The page says it has taken `count` messages; False if that cannot be true."""
        books = self.clients.get(ws)
        if books is None or not books[1] <= count <= books[0]:
            return False
        books[1] = count
        return True

    def _lagging(self, ws: ServerConnection, allowed: float) -> bool:
        sent, taken, _ = self.clients[ws]
        return sent - taken > allowed or queued(ws) > WRITE_LIMIT * allowed / MAX_IN_FLIGHT

    def _deliver(self, ws: ServerConnection, message: bytes, frame: bytes) -> None:
        books = self.clients[ws]
        books[0] += 1
        books[2] = self.version
        write([ws], message, frame)

    def send(self, message: bytes) -> None:
        """Queue `message` for every page that keeps up, framed once for all; mark the others
        stale."""
        ready = []
        for ws, books in self.clients.items():
            if ws in self.stale or self._lagging(ws, MAX_IN_FLIGHT):
                self.stale.add(ws)
            else:
                books[0] += 1
                books[2] = self.version
                ready.append(ws)
        write(ready, message, framed(message))

    def resync(self) -> None:
        """Bring each stale page that has caught up with what it was sent to the current
        picture: a frame of the layers that changed since its last message, or the whole
        scene where a scene went out while it was skipped."""
        for ws in [ws for ws in self.stale if not self._lagging(ws, 2)]:
            self.stale.discard(ws)
            since = self.clients[ws][2]
            self._deliver(ws, *(self._current() if since < self._scene_at
                                else self._catching_up(since)))

    def drop(self, ws: ServerConnection) -> None:
        """Forget page `ws` (it left): nothing more is sent to it or waited for."""
        self.clients.pop(ws, None)
        self.stale.discard(ws)
