"""lipsyncd: the real-time lip-sync daemon. Audio in (microphone, sound file or raw PCM on
stdin), one lip frame per 40 ms out over ZeroMQ, plus VMC blendshapes over OSC if asked.

Examples:
  lipsyncd --mic                          # default microphone → tcp://127.0.0.1:5556
  lipsyncd --mic --device pulse --stats   # a named input, with a live status line
  lipsyncd --wav talk.wav --loop          # a file, paced in real time, over and over
  ffmpeg -re -i talk.mp4 -f s16le -ac 1 -ar 16000 - | lipsyncd --stdin --rate 16000
  lipsyncd --mic --osc 127.0.0.1:39539    # also drive VSeeFace / VNyan / Warudo (VMC): mouth,
                                          # blinks and the head bone (--still: the mouth only)
  pictoon listen --connect tcp://127.0.0.1:5556   # watch the stream as JSON lines

Subscribers get the wire format of protocol/README.md: a `plip` message per frame and a
`psta` heartbeat each second (input level, frames, dropped samples, latency percentiles).
SIGINT or SIGTERM stops it within a second; a lost microphone is reopened with backoff.
"""

from __future__ import annotations

import argparse
import logging
import math
import signal
import sys
import threading
import time

from pictoon.protocol.client import DEFAULT_ENDPOINT
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.wire import FRAME_SECONDS

from . import logs
from .logs import event

RING_SECONDS = 10.0  # how far the worker may fall behind the microphone before input is lost


class Worker:
    """The one thread that does the work: take samples from the ring, run the lip model,
    stamp and publish each frame, send OSC, and beat once a second."""

    def __init__(self, source, ring, lipsync, publisher, osc=None, stats=None,
                 stop: threading.Event | None = None):
        from .publishers import LevelMeter, Percentiles

        self.source, self.ring, self.lipsync = source, ring, lipsync
        self.publisher, self.osc, self.stats = publisher, osc, stats
        self.stop = stop or threading.Event()
        self.rate = source.rate
        self.lookahead = lipsync.lookahead * FRAME_SECONDS  # a look-ahead model's extra delay
        self.lookahead_samples = round(self.lookahead * self.rate)
        self.latency = Percentiles()  # capture → sent, per frame
        self.model_time = Percentiles()  # inside the lip model, per block that made frames
        self.started = time.monotonic()
        self.errors = 0
        self.level = LevelMeter()
        self._open = 0.0
        self.shapes = lipsync.model.basic_shapes()  # the class weights' meaning, in order

    def run(self) -> None:
        """Process the ring's blocks until stopped, with a heartbeat every second."""
        beat = time.monotonic() + 1.0
        while not self.stop.is_set():
            if self.ring.wait(timeout=min(0.1, max(0.0, beat - time.monotonic()))):
                if self.ring.available():
                    self._guarded(self.process, self.ring.read())
                if self.ring.exhausted:
                    self._guarded(self.finish)
                    break
            if time.monotonic() >= beat:
                self._guarded(self.heartbeat)
                beat = max(beat + 1.0, time.monotonic() + 0.5)

    def _guarded(self, step, *args) -> None:
        try:
            step(*args)
        except Exception as exc:  # bad data must not kill the daemon: log it and go on
            self.errors += 1
            if self.errors <= 3 or self.errors % 100 == 0:
                logs.log.exception("processing step failed", extra={"fields": {
                    "error": repr(exc), "errors": self.errors}})

    def process(self, chunk) -> None:
        """One captured block: its level, the lip frames it completes, published (a bad block
        raising is logged and counted by `run`, never the end of the daemon)."""
        self.level.add(chunk.samples)
        start = time.perf_counter()
        frames = self.lipsync.push(chunk.samples)
        if frames:
            self.model_time.add(time.perf_counter() - start)
        for frame in frames:
            self.publish(frame)

    def finish(self) -> None:
        """End of input: the model's last frames, then a final heartbeat."""
        for frame in self.lipsync.flush():
            self.publish(frame)
        self.heartbeat()

    def publish(self, frame) -> None:
        """Send `frame`, stamped with its capture time, and record its latency."""
        # t_wall: when the frame's last sample was captured. Latency: from the capture of the
        # sample that let the model emit it (the look-ahead's last) to the send.
        end = math.ceil((frame.t + frame.duration) * self.rate - 1e-6)
        frame.t_wall = self.ring.capture_time(end)
        ready = (self.ring.capture_time(end + self.lookahead_samples) if self.lookahead_samples
                 else frame.t_wall)
        sent = self.publisher.send(frame)
        self.latency.add(sent - ready)
        self._open = float(frame.scalars.get("open", 0.0))
        if self.osc:
            self.osc.send(frame.scalars, frame.t)

    def info(self) -> dict:
        """The status message's body: state, input, counts, latency percentiles, model."""
        return {"state": self.source.state, "source": self.source.name, "rate": self.rate,
                "frames": self.publisher.seq, "dropped": self.ring.dropped,
                "overflows": self.source.overflows, "errors": self.errors,
                "level_dbfs": self.level.take(), "latency_ms": self.latency.summary(),
                "model_ms": self.model_time.summary(),
                "lookahead_ms": round(self.lookahead * 1000, 1),
                "uptime_s": round(time.monotonic() - self.started, 1),
                "osc_sent": self.osc.sent if self.osc else 0, "model": self.lipsync.model_id,
                "shapes": self.shapes}

    def heartbeat(self) -> None:
        """Publish the status (and print the `--stats` line when asked)."""
        info = self.info()
        self.publisher.heartbeat(info)
        if self.stats:
            self.stats.show(info, self._open)


def build_parser() -> argparse.ArgumentParser:
    """The `lipsyncd` command line."""
    p = argparse.ArgumentParser(prog="lipsyncd", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_argument_group("input (choose one)").add_mutually_exclusive_group()
    src.add_argument("--mic", action="store_true", help="capture from a microphone (PortAudio)")
    src.add_argument("--wav", metavar="FILE", help="read a sound file (WAV, or anything ffmpeg "
                     "reads), paced in real time")
    src.add_argument("--stdin", action="store_true", help="read raw interleaved PCM from stdin")
    src.add_argument("--list-devices", action="store_true",
                     help="list the audio input devices (* marks the default) and exit")
    opt = p.add_argument_group("input options")
    opt.add_argument("--device", metavar="NAME|INDEX",
                     help="--mic: the input device (a name, part of one, or an index; "
                          "default: the system's default input)")
    opt.add_argument("--rate", type=int, metavar="HZ",
                     help="--stdin: the sample rate (default 16000); --mic: capture at this "
                          "rate instead of the device's own")
    opt.add_argument("--format", choices=("s16le", "f32le"), default="s16le",
                     help="--stdin: sample format (default s16le)")
    opt.add_argument("--channels", type=int, default=1, metavar="N",
                     help="--stdin: interleaved channels, mixed down to mono (default 1)")
    opt.add_argument("--fast", action="store_true",
                     help="--wav: as fast as possible instead of in real time")
    opt.add_argument("--loop", action="store_true", help="--wav: start again at the end, forever")
    opt.add_argument("--model", metavar="FILE", help="lip model file (default: the shipped one)")
    opt.add_argument("--posterior", choices=("net", "paper"), default=None,
                     help="class posteriors from the model's network (default when it has one) "
                          "or the paper's eq. 6-7 Gaussians")
    out = p.add_argument_group("output")
    out.add_argument("--bind", default=DEFAULT_ENDPOINT, metavar="ENDPOINT",
                     help=f"ZeroMQ endpoint to publish on: tcp://HOST:PORT, ipc://PATH, … "
                          f"(default {DEFAULT_ENDPOINT})")
    out.add_argument("--hwm", type=int, metavar="N",
                     help="frames queued per subscriber before a slow one misses frames "
                          "(default 50 = 2 s; 0 = unbounded, the default for --fast "
                          "without --loop, whose stream is bounded by the file)")
    out.add_argument("--wait-subscriber", action="store_true",
                     help="start reading input only once a subscriber is listening (so a "
                          "--fast file reaches it from its first frame)")
    out.add_argument("--osc", metavar="HOST:PORT",
                     help="also send VMC blendshapes A, I, U, E, O over OSC (VSeeFace listens "
                          "on 39539 by default), with Blink_L/Blink_R and the Head bone")
    out.add_argument("--seed", type=int, default=0, metavar="N",
                     help="which run of --osc blinks and head sway (default 0: repeatable)")
    out.add_argument("--still", action="store_true",
                     help="--osc sends the mouth only: no blinks, no head bone")
    out.add_argument("--stats", action="store_true", help="print a live status line on stderr")
    out.add_argument("--log-json", action="store_true", help="log JSON lines instead of text")
    out.add_argument("-q", "--quiet", action="store_true", help="log warnings and errors only")
    return p


def make_source(args):
    """The audio source the arguments ask for: microphone, file or standard input."""
    from . import sources

    if args.mic:
        return sources.MicSource(args.device, args.rate)
    if args.wav:
        return sources.WavSource(args.wav, fast=args.fast, loop=args.loop)
    return sources.StdinSource(args.rate or 16000, args.format, args.channels,
                               fd=sys.stdin.fileno())


def check_args(parser: argparse.ArgumentParser, args) -> None:
    """Refuse contradictory or missing options through `parser.error` (exit 2, one line)."""
    if not (args.mic or args.wav or args.stdin or args.list_devices):
        parser.error("choose an input: --mic, --wav FILE or --stdin (or --list-devices)")
    if (args.fast or args.loop) and not args.wav:
        parser.error("--fast and --loop apply to --wav only")
    if args.device is not None and not args.mic:
        parser.error("--device applies to --mic only")
    if args.rate is not None and args.wav:
        parser.error("--rate applies to --mic and --stdin (a file knows its rate)")
    if args.hwm is None:
        args.hwm = 0 if args.fast and not args.loop else 50
    if args.hwm < 0:
        parser.error("--hwm must be 0 or more")


def serve(args) -> int:
    """Run the daemon until SIGINT/SIGTERM or the end of a file; returns the exit code."""
    from pictoon.protocol.life import Life

    from .model import LipModel
    from .osc import VmcSender
    from .publishers import StatsLine, StreamPublisher
    from .ring import SampleRing
    from .stream import LipSync

    source = make_source(args)
    model = LipModel.load(args.model) if args.model else LipModel.load()
    lipsync = LipSync(model, source.rate, posterior=args.posterior)
    osc = VmcSender(args.osc, None if args.still else Life(args.seed)) if args.osc else None
    publisher = StreamPublisher(args.bind, hwm=args.hwm, model_id=lipsync.model_id)
    ring = SampleRing(int(source.rate * RING_SECONDS))
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    stats = StatsLine() if args.stats else None
    worker = Worker(source, ring, lipsync, publisher, osc, stats, stop)
    event(logging.INFO, "lipsyncd started", endpoint=publisher.endpoint, source=source.name,
          rate=source.rate, model=publisher.model_id, stream=f"{publisher.stream_id:08x}",
          osc=args.osc or "off")
    try:
        if args.wait_subscriber:
            event(logging.INFO, "waiting for a subscriber")
            while not stop.is_set() and not publisher.pub.wait_for_subscriber(0.1):
                pass
        thread = threading.Thread(target=worker.run, name="worker")
        if not stop.is_set():
            source.start(ring)
            thread.start()
            while thread.is_alive():  # signals interrupt the wait; the worker sees `stop`
                thread.join(0.5)
    finally:
        if hasattr(source, "_thread"):
            source.stop()
        if stats:
            stats.close()
        ended = ring.exhausted
        publisher.close(linger=1.0 if ended else 0.0)
        if osc:
            osc.close()
    event(logging.INFO, "lipsyncd stopped", reason="end of input" if ended else "signal",
          frames=publisher.seq, dropped=ring.dropped, errors=worker.errors)
    return 0


def main(argv: list[str] | None = None) -> int:
    """`lipsyncd` on `argv` (default: sys.argv); returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    check_args(parser, args)
    logs.setup(args.log_json, logging.WARNING if args.quiet else logging.INFO)
    try:
        if args.list_devices:
            from .sources import list_devices
            print(list_devices())
            return 0
        return serve(args)
    except PictoonError as exc:
        print(f"lipsyncd: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
