"""A talking, expressive cartoon video from a cartoon and an audio file.

The lip model turns the voice into mouth shapes (40 ms frames); --expr adds expression key
frames that ease in and out, and the lips move within whatever mouth the expression makes.
The cartoon blinks, sways and nods with the voice (--seed N for another run of it, --still for
none).
The output's kind follows its name: a video (.mp4/.mkv/.mov: H.264 with the input audio as
AAC), an animated .gif, or a folder of PNG frames. It lasts as long as the audio.

examples:
  pictoon animate me.toon.json hello.wav -o talk.mp4
  pictoon animate me.toon.json hello.wav -o talk.mp4 --expr smile:0.8@0-2.5 --expr surprise:1@3-4
  pictoon animate me.toon.json hello.wav -o frames/ --size 256
  pictoon animate me.toon.json hello.wav -o talk.gif --expr me.key1.toon.json@1-2
"""

from __future__ import annotations

from . import add_strokes_argument


def add_arguments(parser) -> None:
    """The options of `pictoon animate` on `parser` (its argparse sub-parser)."""
    from pictoon.commands.render import add_life_arguments

    parser.add_argument("cartoon", metavar="CARTOON", help="a *.toon.json cartoon")
    parser.add_argument("audio", metavar="AUDIO", help="the voice: WAV, or anything ffmpeg reads")
    parser.add_argument("-o", "--out", required=True, metavar="OUT",
                        help="talk.mp4 (.mkv, .mov), talk.gif, or a folder for PNG frames")
    parser.add_argument("--expr", action="append", default=[], metavar="NAME[:S]@START-END",
                        help="an expression from START to END seconds at saliency S (default "
                             "1); NAME is a template, a template file, or a key frame saved by "
                             "the editor (*.toon.json); repeatable")
    parser.add_argument("--ramp", type=float, default=0.35, metavar="SECONDS",
                        help="how long expressions take to ease in and out (default 0.35)")
    parser.add_argument("--size", metavar="WxH|N",
                        help="picture size; N sets the longer side (default: the canvas)")
    parser.add_argument("--fps", type=float, default=25.0, help="frame rate (default 25)")
    add_strokes_argument(parser)
    parser.add_argument("--theme", default="paper", help="colour theme")
    parser.add_argument("--model", metavar="FILE", help="a lip model (default: the shipped one)")
    add_life_arguments(parser)


def run(args) -> int:
    """Run `pictoon animate` with the parsed `args`; returns the exit code."""
    import math

    from pictoon.animate import animate
    from pictoon.commands.render import life_of
    from pictoon.editor.expressions import Timeline, parse_key
    from pictoon.editor.templates import library
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.errors import PictoonError
    from pictoon.render import parse_size

    if not (math.isfinite(args.ramp) and args.ramp >= 0):
        raise PictoonError(f"--ramp: expected seconds >= 0, got {args.ramp}")
    cartoon = load(args.cartoon)
    lib = library() if args.expr else {}
    timeline = Timeline([parse_key(e, cartoon, lib, args.ramp) for e in args.expr])
    size = parse_size(args.size) if args.size else None
    n = animate(cartoon, args.audio, args.out, timeline, size, args.fps, args.strokes, args.theme,
                args.model, life=life_of(args))
    print(f"{args.out} ({n} frames at {args.fps:g} fps)")
    return 0
