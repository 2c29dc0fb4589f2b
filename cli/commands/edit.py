"""Edit a cartoon: parts, control points and expression templates (window or script).

With only a cartoon, opens the interactive editor: click a part to select it (drag it to move,
drag its corner handles to scale, the round handle to turn), drag any control point, pick
templates from the palette and set their saliency with the slider or the mouse wheel; press h
for every key. With --apply, --scale, --rotate, --off, --on or --delete it edits without a
window and writes -o OUT (a .toon.json, .svg or .png).

examples:
  pictoon edit me.toon.json
  pictoon edit me.toon.json --apply smile:0.7 --apply fat:0.4 -o me-happy.toon.json
  pictoon edit me.toon.json --scale eye_left:1.2 --off eye_left.iris -o odd.svg
  pictoon edit me.toon.json --off hair_strands -o outline-only.svg
"""

from __future__ import annotations

import argparse
from typing import Any, Callable

from . import add_strokes_argument


def add_arguments(parser) -> None:
    """The options of `pictoon edit` on `parser` (its argparse sub-parser)."""
    parser.add_argument("cartoon", metavar="CARTOON", help="a *.toon.json cartoon")
    parser.add_argument("--apply", action="append", default=[], metavar="NAME[:SALIENCY]",
                        help="apply a template (name, or path to a template file) at a "
                             "saliency (default 1; 0 = none, >1 exaggerates); repeatable, "
                             "applied in order")
    parser.add_argument("--scale", action="append", default=[], metavar="PART:FACTOR",
                        help="scale a part about its centre (FACTOR or SX,SY)")
    parser.add_argument("--rotate", action="append", default=[], metavar="PART:DEGREES",
                        help="turn a part about its centre (clockwise on screen)")
    parser.add_argument("--off", action="append", default=[], metavar="PART[.LINE]",
                        help="switch a line off (kept, not drawn), or every line of a part, "
                             "e.g. --off hair_strands")
    parser.add_argument("--on", action="append", default=[], metavar="PART[.LINE]",
                        help="switch a line (or every line of a part) on")
    parser.add_argument("--delete", action="append", default=[], metavar="PART.LINE",
                        help="delete a line")
    parser.add_argument("-o", "--out", metavar="OUT",
                        help="where to write the result: .toon.json, .svg or .png")
    parser.add_argument("--size", type=int, default=None, metavar="PX",
                        help="PNG size / window size in pixels (default: the canvas size)")
    add_strokes_argument(parser, "stroke look for PNG and the window")
    parser.add_argument("--stats", metavar="JSON",
                        help="window: write frame timings here on exit (bench/bench_editor.py)")


def _split(text: str, sep: str, what: str) -> tuple[str, str]:
    from pictoon.protocol.errors import PictoonError

    head, mid, tail = text.partition(sep)
    if not mid or not head or not tail:
        raise PictoonError(f"expected {what}, got {text!r}")
    return head, tail


def _number(text: str, what: str) -> float:
    from pictoon.protocol.errors import PictoonError

    try:
        return float(text)
    except ValueError:
        raise PictoonError(f"{what}: {text!r} is not a number") from None


def scripted_edits(args) -> list:
    """The command line's edits as (op, args) pairs, in the order the groups are listed."""
    import math

    from pictoon.editor import ops
    from pictoon.editor.follow import carried

    steps: list[tuple[Callable[..., Any], tuple]] = []
    for item in args.scale:
        part, value = _split(item, ":", "PART:FACTOR")
        factors = [_number(v, f"--scale {item}") for v in value.split(",")]
        steps.append((carried(ops.scale_part), (part, *factors[:2])))
    for item in args.rotate:
        part, value = _split(item, ":", "PART:DEGREES")
        steps.append((carried(ops.rotate_part), (part, math.radians(_number(value, f"--rotate {item}")))))
    for flag, on in (("off", False), ("on", True)):
        for item in getattr(args, flag):
            if "." in item:
                steps.append((ops.set_line_on, (*_split(item, ".", "PART.LINE"), on)))
            else:
                steps.append((ops.set_part_on, (item, on)))
    for item in args.delete:
        steps.append((ops.delete_line, _split(item, ".", "PART.LINE")))
    return steps


def write_cartoon(cartoon, out: str, size: int | None = None, strokes: str = "ink") -> None:
    """Write `cartoon` to `out` by its suffix: .toon.json/.json, .svg or .png (`size` pixels on the
    longer side, in the look `strokes`)."""
    from pictoon.protocol.errors import PictoonError
    from pictoon.protocol.svg import save_svg

    low = out.lower()
    if low.endswith(".json"):
        cartoon.save(out)
    elif low.endswith(".svg"):
        save_svg(cartoon, out)
    elif low.endswith(".png"):
        from pictoon.render import render_image
        from pictoon.render.sinks import save_png
        save_png(render_image(cartoon, size, strokes), out)
    else:
        raise PictoonError(f"{out}: write a .toon.json, .svg or .png")


def run(args: argparse.Namespace) -> int:
    """Run `pictoon edit` with the parsed `args`: the window, or the edits and templates given on
    the command line; returns the exit code."""
    from pictoon.editor.history import Document
    from pictoon.editor.templates import library, parse_use
    from pictoon.protocol.cartoon import load
    from pictoon.protocol.errors import PictoonError

    cartoon = load(args.cartoon)
    steps = scripted_edits(args)
    if not (args.apply or steps):
        if args.out:
            raise PictoonError("nothing to do: give --apply/--scale/... with -o, "
                               "or no -o for the window")
        from pictoon.editor.app import run_editor
        return run_editor(args.cartoon, size=args.size, strokes=args.strokes, stats=args.stats)
    if not args.out:
        raise PictoonError("scripted edits need -o OUT (.toon.json, .svg or .png)")
    doc = Document(cartoon)
    lib = library() if args.apply else {}
    for text in args.apply:
        template, saliency = parse_use(text, lib)
        doc.set(template.apply(doc.cartoon, saliency), template.name)
    for op, op_args in steps:
        doc.do(op, *op_args)
    write_cartoon(doc.cartoon, args.out, args.size, args.strokes)
    print(args.out)
    return 0
