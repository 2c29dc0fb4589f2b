"""Print the lip stream of a running `lipsyncd` as JSON lines, one per received frame.

Each line holds the fields of `pictoon lipsync --jsonl` (t, open, width, round, voice, points,
weights) plus seq, t_wall (capture time, Unix seconds) and latency_ms (capture to receipt).
It keeps listening across daemon restarts.
"""

from __future__ import annotations

import json
import sys
import time

from pictoon.protocol.client import DEFAULT_ENDPOINT


def add_arguments(parser) -> None:
    """The options of `pictoon listen` on `parser` (its argparse sub-parser)."""
    parser.add_argument("--connect", default=DEFAULT_ENDPOINT, metavar="ENDPOINT",
                        help=f"ZeroMQ endpoint of the daemon (default {DEFAULT_ENDPOINT})")
    parser.add_argument("--jsonl", action="store_true", default=True,
                        help="one JSON object per frame (the default and only format)")
    parser.add_argument("--status", action="store_true", help="also print heartbeat messages")
    parser.add_argument("--count", type=int, default=0, metavar="N",
                        help="stop after N lip frames (default: run until interrupted)")
    parser.add_argument("--timeout", type=float, default=0.0, metavar="SECONDS",
                        help="stop when nothing arrives for this long (default: wait forever)")


def run(args) -> int:
    """Run `pictoon listen` with the parsed `args`: print each message received as a JSON
    line, until `--count` frames, `--timeout` or an interrupt; returns the exit code."""
    from pictoon.protocol.client import LipSubscriber
    from pictoon.protocol.wire import LipFrame

    received = 0
    with LipSubscriber(args.connect, status=args.status) as sub:
        while not args.count or received < args.count:
            msg = sub.recv(timeout=args.timeout or None)
            if msg is None:
                break
            now = time.time()
            if isinstance(msg, LipFrame):
                line = msg.received_json(now)
                received += 1
            else:
                line = {"status": msg.info, "seq": msg.seq, "t_wall": msg.t_wall}
            sys.stdout.write(json.dumps(line) + "\n")
            sys.stdout.flush()
    return 0
