"""Helpers `bench_serve.py` runs as processes of their own, for its same-run baselines.

    serve_baseline.py bare ENDPOINT PORT BYTES   follow the lip stream and broadcast BYTES
                                                 to every WebSocket client, nothing else
    serve_baseline.py pages URL N SECONDS        N WebSocket clients that take every message
                                                 and say so like the page does

`bare` is the least a server of this design can cost: the same ZeroMQ subscription (a plain
socket the loop watches, as `pictoon serve` has), the same `websockets` broadcast of a message
of the size `pictoon serve` sends, with no pose, no outlines and no bookkeeping. `pages` are
the clients both are measured with (Python ones: twenty browser pages take both cores).
"""

from __future__ import annotations

import asyncio
import json
import sys

import zmq
from websockets.asyncio.client import connect
from websockets.asyncio.server import ServerConnection, broadcast, serve

from pictoon.protocol.client import LipSubscriber

ACK_EVERY = 25  # as page.js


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


async def pages(url: str, n: int, seconds: float) -> None:
    async def page() -> None:
        async with connect(url, max_size=None) as ws:
            taken = 0
            async for _ in ws:
                taken += 1
                if taken % ACK_EVERY == 0:
                    await ws.send(json.dumps({"got": taken}))

    tasks = [asyncio.create_task(page()) for _ in range(n)]
    await asyncio.sleep(seconds)
    for task in tasks:
        task.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)


if __name__ == "__main__":
    if sys.argv[1] == "bare":
        asyncio.run(bare(sys.argv[2], int(sys.argv[3]), int(sys.argv[4])))
    else:
        asyncio.run(pages(sys.argv[2], int(sys.argv[3]), float(sys.argv[4])))
