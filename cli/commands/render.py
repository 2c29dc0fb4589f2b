"""Draw a cartoon: a PNG, a window, headless frames or video, driven by the lip stream.

Outputs (pick one):
  --png OUT.png            the quickest picture of the cartoon
  --window                 a live window (q/Esc quit, s screenshot, i fps/latency overlay)
  --out DIR                PNG frames (headless, EGL); --frames N of them
  --out FILE.mp4           an H.264 video through ffmpeg (--audio FILE muxes a sound track)
  --rawvideo -             raw RGB24 frames on stdout at --fps, for ffmpeg or a video call
  --virtual-cam            a virtual webcam (pyvirtualcam and a v4l2loopback device)

Expressions: --expressions smile,surprise,sad puts templates on keys 1-9 of the window (0 is
neutral); --control [ENDPOINT] takes expression cues from a PUSH socket (see protocol/README.md);
every switch eases in over --ramp seconds while the lips keep moving.

Life: with --connect or --lips the cartoon also blinks (every 3-4 s, more at phrase ends),
sways and nods its head on accents, and raises its brows with accent and pitch (the daemon's
prosody scalars); --seed N picks another, repeatable, run of it; --still turns it all off.

Motion: --connect [ENDPOINT] follows lipsyncd live (the mouth holds, then eases shut when the
stream goes silent, and picks up again when it restarts); --lips FILE.jsonl replays a recording
(`pictoon lipsync --jsonl`), frame-exactly. Without either the cartoon stands still.

Examples:
  pictoon render me.toon.json --png me.png --strokes pencil --theme colour
  lipsyncd --wav speech.wav & pictoon render me.toon.json --connect --out talk.mp4 --frames 100
  pictoon render me.toon.json --connect --rawvideo - --size 1280x720 | ffplay -f rawvideo \\
      -pixel_format rgb24 -video_size 1280x720 -framerate 25 -
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path


def add_arguments(parser) -> None:
    """The options of `pictoon render` on `parser` (its argparse sub-parser)."""
    from pictoon.protocol.client import DEFAULT_ENDPOINT
    from pictoon.protocol.look import THEMES

    from . import add_strokes_argument

    parser.add_argument("cartoon", metavar="CARTOON", help="a *.toon.json cartoon")
    out = parser.add_argument_group("outputs")
    out.add_argument("--png", metavar="OUT.png", help="write one picture and exit")
    out.add_argument("--window", action="store_true", help="show a live window (glfw)")
    out.add_argument("--headless", action="store_true",
                     help="render offscreen through EGL (the default for --out, --rawvideo)")
    out.add_argument("--out", metavar="DIR|FILE.mp4",
                     help="PNG frames into a folder, or a video when it ends in .mp4/.mkv/.mov")
    out.add_argument("--rawvideo", metavar="-", help="raw RGB24 frames on stdout ('-')")
    out.add_argument("--virtual-cam", action="store_true", help="send frames to a virtual webcam")
    out.add_argument("--audio", metavar="FILE", help="sound track for a video (--out FILE.mp4)")
    mo = parser.add_argument_group("motion")
    mo.add_argument("--connect", nargs="?", const=DEFAULT_ENDPOINT, metavar="ENDPOINT",
                    help=f"follow a lipsyncd stream (default {DEFAULT_ENDPOINT})")
    mo.add_argument("--lips", metavar="FILE.jsonl", help="replay a recorded lip stream")
    mo.add_argument("--frames", type=int, metavar="N", help="how many frames to make")
    mo.add_argument("--duration", type=float, metavar="S", help="how many seconds to make")
    mo.add_argument("--fps", type=float, default=25.0, help="frame rate (default 25)")
    mo.add_argument("--hold", type=float, default=0.3,
                    help="seconds the last mouth pose holds when the stream goes silent")
    mo.add_argument("--ease", type=float, default=0.4,
                    help="seconds the mouth then takes to ease shut")
    add_expression_arguments(parser.add_argument_group("expressions"), "in the window")
    add_life_arguments(parser)
    lk = parser.add_argument_group("look")
    add_strokes_argument(lk)
    lk.add_argument("--theme", default="paper", choices=list(THEMES),
                    help="colours: " + "; ".join(f"{t.name}: {t.about}" for t in THEMES.values()))
    lk.add_argument("--no-fill", action="store_true", help="lines only, even in a theme with fills")
    lk.add_argument("--size", metavar="WxH|N",
                    help="picture size; N sets the longer side (default: the cartoon's canvas)")


VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".avi", ".webm")


def run(args) -> int:
    """Run `pictoon render` with the parsed `args`; returns the exit code."""
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.errors import PictoonError
    from pictoon.render.gl import output_size, parse_size

    outputs = [o for o in ("png", "window", "out", "rawvideo", "virtual_cam") if getattr(args, o)]
    if len(outputs) != 1:
        raise PictoonError("choose one output: --png OUT.png, --window, --out DIR|FILE.mp4, "
                           "--rawvideo - or --virtual-cam" if not outputs else
                           "choose one output, not "
                           + " and ".join("--" + o.replace("_", "-") for o in outputs))
    if args.headless and args.window:
        raise PictoonError("--headless and --window exclude each other")
    if args.rawvideo is not None and args.rawvideo != "-":
        raise PictoonError("--rawvideo writes to stdout: give it '-'")
    if args.connect and args.lips:
        raise PictoonError("choose --connect or --lips, not both")
    if args.audio and not (args.out and args.out.lower().endswith(VIDEO_SUFFIXES)):
        raise PictoonError("--audio goes with a video output (--out FILE.mp4)")
    for name in ("frames", "fps", "duration"):
        value = getattr(args, name)
        if value is not None and value <= 0:
            raise PictoonError(f"--{name}: expected a positive number, got {value}")
    if args.hold < 0 or args.ease < 0:
        raise PictoonError("--hold and --ease must not be negative")

    cartoon = load(args.cartoon)
    size = output_size(cartoon, parse_size(args.size) if args.size else None)
    fills = not args.no_fill
    if args.png:
        from pictoon.render.gl import render_image
        from pictoon.render.sinks import save_png
        save_png(render_image(cartoon, size, args.strokes, args.theme, fills), args.png)
        return 0

    from pictoon.render.lips import LipMotion, LiveLips, RecordedLips
    from pictoon.render.player import Player
    from pictoon.render.pose import Pose

    source = LiveLips(args.connect) if args.connect else RecordedLips(args.lips) if args.lips else None
    motion = LipMotion(hold=args.hold, ease=args.ease)
    live, listener = live_expressions(args)
    life = life_of(args) if source is not None else None  # without motion it stands still
    player = Player(Pose(cartoon, live, life=life), source, motion, fps=args.fps)
    frames = args.frames
    if frames is None and args.duration is not None:
        frames = max(1, round(args.duration * args.fps))
    if frames is None and isinstance(source, RecordedLips):
        frames = round((source.duration + motion.hold + motion.ease + 0.1) * args.fps)
    if frames is None and source is None and not (args.window or args.rawvideo or args.virtual_cam):
        frames = 1
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        if args.window:
            from pictoon.render.window import run_window
            run_window(player, size, args.strokes, args.theme, fills, frames=frames,
                       title=f"pictoon render {Path(args.cartoon).name}")
        else:
            _headless(args, player, size, fills, frames, isinstance(source, LiveLips))
    finally:
        if source is not None:
            source.close()
        if listener is not None:
            listener.close()
    print(f"pictoon render: {player.stats.summary()}", file=sys.stderr)
    return 0


def add_expression_arguments(group, where: str) -> None:
    """Add --expressions, --control and --ramp to the argparse `group`, shared by the window and the
    web page (`where` the number keys work)."""
    group.add_argument("--expressions", metavar="NAMES",
                       help=f"comma-separated expression templates for keys 1-9 {where} "
                            "(0: neutral), e.g. smile,surprise,sad; each switch eases in")
    group.add_argument("--control", nargs="?", const="tcp://127.0.0.1:5557", metavar="ENDPOINT",
                       help="listen for expression cues (protocol 'pexp') on a PULL socket "
                            "(default tcp://127.0.0.1:5557)")
    group.add_argument("--ramp", type=float, default=0.35, metavar="SECONDS",
                       help="how long an expression switch takes (default 0.35)")


def add_life_arguments(parser) -> None:
    """Add --seed and --still to `parser`, shared by every command with a moving cartoon."""
    group = parser.add_argument_group("life")
    group.add_argument("--seed", type=int, default=0, metavar="N",
                       help="which run of blinks and head sway (default 0; the same seed "
                            "gives the same motion)")
    group.add_argument("--still", action="store_true",
                       help="no blinks, head motion or brows from the voice: only the mouth moves")


def life_of(args):
    """The `Life` the parsed `args` --seed and --still ask for (None: still)."""
    from pictoon.editor.expressions import make_life
    return make_life(args.seed, args.still)


def live_expressions(args, command: str = "render"):
    """The live expression palette (keys 1-9) and its control socket, when the parsed `args` ask for
    them (the options --expressions, --control, --ramp that `render` and `serve` share; `command`
    names the command in messages)."""
    if not (args.expressions or args.control):
        return None, None
    from pictoon.editor.expressions import live_palette

    live, listener = live_palette(args.expressions, args.control, args.ramp)
    if listener is not None:
        print(f"pictoon {command}: expression cues on {listener.bound_endpoint}",
              file=sys.stderr)
    return live, listener


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _headless(args, player, size, fills, frames, live: bool) -> None:
    from pictoon.render.gl import Renderer
    from pictoon.render.sinks import CameraSink, PngSink, RawSink, Sink, VideoSink

    sink: Sink
    if args.rawvideo:
        sink, realtime = RawSink(), True
        print(f"pictoon render: raw RGB24 {size[0]}x{size[1]} at {args.fps:g} fps on stdout",
              file=sys.stderr)
    elif args.virtual_cam:
        camera = CameraSink(size, args.fps)
        sink, realtime = camera, True
        print(f"pictoon render: virtual camera {camera.device}", file=sys.stderr)
    elif args.out.lower().endswith(VIDEO_SUFFIXES):
        sink, realtime = VideoSink(Path(args.out), size, args.fps, args.audio), live
    else:
        sink, realtime = PngSink(args.out), live
    with Renderer(size, args.strokes, args.theme, fills) as renderer, sink:
        try:
            player.run(renderer, sink, frames, realtime=realtime)
        except BrokenPipeError:  # the reader of --rawvideo went away: a normal way to stop
            sys.stderr.close()
