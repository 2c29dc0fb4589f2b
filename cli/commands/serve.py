"""Serve the live cartoon as a local web page: a Browser Source for OBS, and the lip stream on WebSocket.

Open the printed address in a browser, or add it to OBS as a Browser Source (then OBS's
virtual camera takes it into any call). It follows lipsyncd like `pictoon render --connect`:
the mouth glides between lip frames, holds, then eases shut when the stream goes silent, and
picks up again when the daemon restarts.

  /                    the page; look: ?strokes=ink|pen|pencil|brush &theme=paper|colour|sepia|night
                       &fill=0 &size=WxH|N &bg=paper|transparent|#rrggbb (transparent: an overlay)
  /lips                WebSocket: every lip frame as JSON (the fields of `pictoon listen --jsonl`)
  /cartoon.svg         the cartoon as posed now (same look parameters)
  /cartoon.toon.json   the cartoon as posed now

It binds 127.0.0.1 by default; binding any other address needs --token, and with --token every
request must carry ?token=T (401 without). Keys 1-9 on the page ease to --expressions, 0 back.
The page blinks, sways and nods with the voice like `pictoon render` (--seed N, --still).

Examples:
  lipsyncd --mic &  pictoon serve me.toon.json          # then open http://127.0.0.1:8765/
  pictoon serve me.toon.json --expressions smile,surprise --control
  pictoon serve me.toon.json --bind 0.0.0.0 --token "$(openssl rand -hex 16)"
"""

from __future__ import annotations

import asyncio
import signal
import sys


def add_arguments(parser) -> None:
    """The options of `pictoon serve` on `parser` (its argparse sub-parser)."""
    from pictoon.commands.render import add_expression_arguments, add_life_arguments
    from pictoon.protocol.client import DEFAULT_ENDPOINT

    parser.add_argument("cartoon", metavar="CARTOON", help="a *.toon.json cartoon")
    parser.add_argument("--connect", default=DEFAULT_ENDPOINT, metavar="ENDPOINT",
                        help=f"the lipsyncd stream to follow (default {DEFAULT_ENDPOINT})")
    parser.add_argument("--bind", default="127.0.0.1", metavar="ADDRESS",
                        help="address to listen on (default 127.0.0.1, this machine only)")
    parser.add_argument("--port", type=int, default=8765,
                        help="port to listen on (default 8765; 0 picks a free one)")
    parser.add_argument("--token", metavar="T",
                        help="require ?token=T on every request (needed beyond loopback)")
    parser.add_argument("--hold", type=float, default=0.3,
                        help="seconds the last mouth pose holds when the stream goes silent")
    parser.add_argument("--ease", type=float, default=0.4,
                        help="seconds the mouth then takes to ease shut")
    add_expression_arguments(parser, "on the page")
    add_life_arguments(parser)


def run(args) -> int:
    """Serve the page and `/lips` until interrupted, with the parsed `args`; returns the exit
    code (2 and one line for a cartoon that does not load or a token rule broken)."""
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.errors import PictoonError
    from pictoon.render.lips import LipMotion
    from pictoon.render.pose import Pose
    from pictoon.render.web import WebServer

    if not 0 <= args.port <= 65535:
        raise PictoonError(f"--port: expected 0-65535, got {args.port}")
    if args.hold < 0 or args.ease < 0 or args.ramp < 0:
        raise PictoonError("--hold, --ease and --ramp must not be negative")
    if args.token is not None and not args.token.strip():
        raise PictoonError("--token must not be empty")
    cartoon = load(args.cartoon)
    from pictoon.commands.render import life_of, live_expressions

    live, listener = live_expressions(args, "serve")
    try:
        server = WebServer(Pose(cartoon, live, life=life_of(args)), args.connect,
                           LipMotion(args.hold, args.ease), args.bind, args.port, args.token)
        asyncio.run(_serve(server))
    finally:
        if listener is not None:
            listener.close()
    dropped = f" ({server.dropped} not shown: the server fell behind)" if server.dropped else ""
    print(f"pictoon serve: stopped after {server.frames} lip frames{dropped}", file=sys.stderr)
    return 0


async def _serve(server) -> None:
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)

    def ready(url: str) -> None:
        print(f"pictoon serve: {url} (following {server.endpoint})", file=sys.stderr, flush=True)

    await server.run(stop, ready)

