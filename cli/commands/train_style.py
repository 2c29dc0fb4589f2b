"""Learn a cartoon style from an artist's photo/drawing pairs.

--pairs DIR holds, per training face, a drawing named after its photo:
  NAME.toon.json      a vector drawing (preferred): a pictoon cartoon in the photo's pixel
                      frame, e.g. the photo's cartoon corrected in 'pictoon edit'
  NAME.drawing.png    a raster line drawing (dark lines on light paper; .jpg too) of exactly
                      the photo's size and aligned with it, e.g. a pencil tracing; the paper
                      and its grain are no ink, and the line template is fitted to the ink
and the photo NAME.jpg / NAME.png beside it (or in --photos DIR). Photos should be frontal,
without glasses or hats, and the drawings unexaggerated (the paper used 40 pairs).

Raster drawings also teach the style its hair strands: how densely, how long and how
thick the artist strokes hair (a search against the drawings' ink inside the hair, on at
most 60 pairs; a minute or more). Vector drawings keep the hand-set strands.

Writes the style (load it with 'pictoon cartoonize --style STYLE') and a report picture with
the mean shape, the line priors and a few training pairs.

Example:
  pictoon train-style --pairs my-drawings/ -o my-artist.style.npz
"""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(parser) -> None:
    """The options of `pictoon train-style` on `parser` (its argparse sub-parser)."""
    parser.add_argument("--pairs", required=True, metavar="DIR",
                        help="folder of drawings (NAME.toon.json or NAME.drawing.png/.jpg) and photos")
    parser.add_argument("--photos", metavar="DIR",
                        help="where the photos are, when not beside the drawings")
    parser.add_argument("-o", "--output", required=True, metavar="STYLE",
                        help="the style file to write (*.style.npz)")
    parser.add_argument("--name", help="the style's name (default: from the output file name)")
    parser.add_argument("--report", metavar="PNG",
                        help="report picture (default: STYLE's name with .report.png)")
    parser.add_argument("--no-calibrate", action="store_true",
                        help="skip calibrating the on/off decisions on leave-one-out sketches")


def run(args) -> int:
    """Run `pictoon train-style` with the parsed `args`; returns the exit code."""
    from tqdm import tqdm

    from pictoon.generator.report import style_report
    from pictoon.generator.train import find_pairs, train_style

    out = Path(args.output)
    stem = out.name.split(".")[0] or "style"
    report = Path(args.report) if args.report else out.with_name(stem + ".report.png")
    pairs = find_pairs(args.pairs, args.photos)

    def bar(items, desc, total):
        return tqdm(items, desc=desc, total=total, unit="pair", file=sys.stderr,
                    leave=False, disable=None)

    style = train_style(pairs, args.name or stem, progress=bar, calibrate=not args.no_calibrate)
    style.save(out)
    style_report(style, report)
    print(f"pictoon train-style: {out} ({style.n_pairs} pairs), report {report}", file=sys.stderr)
    return 0
