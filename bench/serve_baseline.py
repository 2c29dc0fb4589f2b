"""Helpers `bench_serve.py` runs as processes of their own, for its same-run baselines.

    serve_baseline.py bare ENDPOINT PORT BYTES   follow the lip stream and broadcast BYTES
                                                 to every WebSocket client, nothing else
    serve_baseline.py pages URL N SECONDS [OUT]  N WebSocket clients that take every message
                                                 and say so like the page does (OUT: what
                                                 each got, as JSON: `Tally`)
    serve_baseline.py slow URL SECONDS DELAY OUT one client that takes a message every DELAY
                                                 seconds, a page that lags (`Tally` to OUT)

`bare` is the least a server of this design can cost: the same ZeroMQ subscription (a plain
socket the loop watches, as `pictoon serve` has), the same `websockets` broadcast of a message
of the size `pictoon serve` sends, with no pose, no outlines and no bookkeeping. `pages` are
the clients both are measured with (Python ones: twenty browser pages take both cores).
"""

from __future__ import annotations

import asyncio
import json
import struct
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import zmq
from websockets.asyncio.client import connect
from websockets.asyncio.server import ServerConnection, broadcast, serve

from pictoon.protocol.atomic import atomic_path
from pictoon.protocol.client import LipSubscriber

ACK_EVERY = 100  # as page.js
ACK_IDLE = 0.2  # seconds without a message before a page says what it took, as page.js


@dataclass
class Tally:
    """What one client took: messages, bytes, scenes, lip frames, the lip frames it never got
    (gaps in a stream's `seq`), and the messages of no lip frame after the first (a skipped
    page's catch-ups, and the server's own steps when the stream pauses) and their bytes."""

    messages: int = 0
    bytes: int = 0
    scenes: int = 0
    frames: int = 0
    lost: int = 0
    catch_ups: int = 0
    catch_up_bytes: int = 0
    _last: tuple | None = None  # (stream, seq) of the last lip frame

    def take(self, data: bytes) -> None:
        """Count message `data` (u32 header length, JSON header, points)."""
        (n,) = struct.unpack_from("<I", data)
        header = json.loads(data[4:4 + n])
        self.messages += 1
        self.bytes += len(data)
        self.scenes += header.get("type") == "scene"
        if header.get("seq") is None and self.messages > 1:
            self.catch_ups += 1
            self.catch_up_bytes += len(data)
        if header.get("seq") is not None:
            self.frames += 1
            now = (header.get("stream"), header["seq"])
            if self._last is not None and self._last[0] == now[0] and now[1] > self._last[1] + 1:
                self.lost += now[1] - self._last[1] - 1
            self._last = now

    def public(self) -> dict:
        """The counts, for JSON."""
        return {k: v for k, v in asdict(self).items() if not k.startswith("_")}


async def bare(endpoint: str, port: int, size: int) -> None:
    clients: set[ServerConnection] = set()
    message = bytes(size)

    async def handler(ws: ServerConnection) -> None:
        clients.add(ws)
        try:
            async for _ in ws:
                pass
        finally:
            clients.discard(ws)

    sub = LipSubscriber(endpoint, status=False, hwm=100, context=zmq.Context())

    def take() -> None:
        while sub.recv(timeout=0) is not None:
            broadcast(clients, message)

    loop = asyncio.get_running_loop()
    loop.add_reader(sub.socket.getsockopt(zmq.FD), take)
    async with serve(handler, "127.0.0.1", port, compression=None):
        print(f"pictoon serve: http://127.0.0.1:{port}/ (bare broadcast)", file=sys.stderr,
              flush=True)
        loop.call_soon(take)
        await asyncio.Future()


async def pages(url: str, n: int, seconds: float, out: str | None = None) -> None:
    tallies = [Tally() for _ in range(n)]

    async def page(tally: Tally) -> None:
        async with connect(url, max_size=None) as ws:
            taken = 0
            async for message in ws:
                taken += 1
                if out is not None:
                    tally.take(message)  # type: ignore[arg-type]
                if taken % ACK_EVERY == 0:
                    await ws.send(json.dumps({"got": taken}))

    await _for(seconds, [page(t) for t in tallies])
    if out is not None:
        _write(out, [t.public() for t in tallies])


async def slow(url: str, seconds: float, delay: float, out: str) -> None:
    """A page that takes a message every `delay` seconds and acks as page.js does (every
    `ACK_EVERY` messages and after `ACK_IDLE` s without one), so the server skips it."""
    tally = Tally()

    async def page() -> None:
        async with connect(url, max_size=None) as ws:
            taken = acked = 0
            while True:
                try:
                    message = await asyncio.wait_for(ws.recv(), ACK_IDLE)
                except TimeoutError:
                    if taken != acked:
                        await ws.send(json.dumps({"got": taken}))
                        acked = taken
                    continue
                taken += 1
                tally.take(message)  # type: ignore[arg-type]
                if taken % ACK_EVERY == 0:
                    await ws.send(json.dumps({"got": taken}))
                    acked = taken
                await asyncio.sleep(delay)

    await _for(seconds, [page()])
    _write(out, [tally.public()])


async def _for(seconds: float, jobs: list) -> None:
    tasks = [asyncio.create_task(job) for job in jobs]
    await asyncio.sleep(seconds)
    for task in tasks:
        task.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)


def _write(out: str, tallies: list[dict]) -> None:
    with atomic_path(Path(out)) as tmp:
        tmp.write_text(json.dumps(tallies), encoding="utf-8")


if __name__ == "__main__":
    if sys.argv[1] == "bare":
        asyncio.run(bare(sys.argv[2], int(sys.argv[3]), int(sys.argv[4])))
    elif sys.argv[1] == "slow":
        asyncio.run(slow(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]))
    else:
        asyncio.run(pages(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]),
                          sys.argv[5] if len(sys.argv) > 5 else None))
