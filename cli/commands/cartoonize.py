"""Turn a frontal face photo into a personal vector cartoon in a learned style.

The photo's face and 68 landmarks are found (BlazeFace, dlib's model), the face is warped to
the style's mean shape, the expected sketch is sampled from the style's training pairs, the
style's line template is matched to it, and the lines are warped back and joined by the hair
contour.
The cartoon (`*.toon.json`) is in the photo's pixel frame and keeps the 68 landmarks.

Examples:
  pictoon cartoonize me.jpg -o me.toon.json --svg --png
  pictoon cartoonize me.jpg -o me.toon.json --png me.png --strokes pencil --theme colour
  pictoon cartoonize me.jpg -o me.toon.json --style my-artist.style.npz --sketch sketch.png

Two faces: the largest is drawn (a note says so, and where it is: crop the photo to draw
another). No face, a face cut by the border, a
side view, or an unreadable file: exit code 2 and one line; nothing is written.
"""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(parser) -> None:
    """The options of `pictoon cartoonize` on `parser` (its argparse sub-parser)."""
    from pictoon.protocol.look import STROKES, THEMES

    parser.add_argument("photo", metavar="PHOTO", help="a photo (JPEG, PNG, ...) of a frontal face")
    parser.add_argument("-o", "--output", required=True, metavar="OUT.toon.json",
                        help="the cartoon to write")
    parser.add_argument("--svg", nargs="?", const=True, metavar="OUT.svg",
                        help="also write an SVG (default name: beside OUT)")
    parser.add_argument("--png", nargs="?", const=True, metavar="OUT.png",
                        help="also write a PNG, rendered with OpenGL (default name: beside OUT)")
    parser.add_argument("--sketch", metavar="OUT.png",
                        help="also write the expected sketch T' (aligned frame) as a picture")
    parser.add_argument("--style", default="default", metavar="STYLE",
                        help="the learned style: a *.style.npz from 'pictoon train-style' "
                             "(default: the shipped style)")
    parser.add_argument("--strokes", default="ink", choices=list(STROKES),
                        help="stroke look for --svg/--png, kept in the cartoon: "
                             + "; ".join(f"{s.name}: {s.about}" for s in STROKES.values()))
    parser.add_argument("--theme", default="paper", choices=list(THEMES),
                        help="colours for --svg/--png: "
                             + "; ".join(f"{t.name}: {t.about}" for t in THEMES.values()))


def _beside(output: Path, value, suffix: str) -> Path | None:
    if value is None:
        return None
    if value is True:
        name = output.name[: -len(".toon.json")] if output.name.endswith(".toon.json") else output.stem
        return output.with_name(name + suffix)
    return Path(value)


def run(args) -> int:
    """Cartoonize, then write every output. Only what the asked-for outputs need is imported
    (the SVG writer, the PNG encoder, OpenGL): the command's time is mostly its start-up."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.atomic import write_atomic

    output = Path(args.output)
    svg_path = _beside(output, args.svg, ".svg")
    png_path = _beside(output, args.png, ".png")
    make = Cartoonizer(resolve_style(args.style))  # its set-up goes on while the photo is read
    photo, scale = load_photo(args.photo)
    result = make(photo, scale)
    cartoon = result.cartoon
    cartoon.meta["strokes"] = args.strokes
    cartoon.meta["source"] = Path(args.photo).name
    # make every output first, then write them all: an error leaves nothing half-written
    files: list[tuple[Path, bytes]] = [(output, (cartoon.dumps() + "\n").encode())]
    if svg_path:
        from pictoon.protocol.svg import to_svg
        files.append((svg_path, to_svg(cartoon, theme=args.theme, strokes=args.strokes).encode()))
    if png_path:
        from pictoon.render.gl import render_image
        from pictoon.render.sinks import png_bytes
        files.append((png_path, png_bytes(render_image(cartoon, None, args.strokes, args.theme))))
    if args.sketch:
        import numpy as np

        from pictoon.render.sinks import png_bytes
        files.append((Path(args.sketch),
                      png_bytes(np.round(255 * (1 - result.t_prime)).astype(np.uint8))))
    for note in result.notes:
        print(f"pictoon cartoonize: note: {note}", file=sys.stderr)
    for path, data in files:
        write_atomic(path, data)
    return 0
