"""Run the demo: a cartoon from a bundled photo, its expressions, and a talking video.

With no arguments and no network it uses only what ships inside the package: a public-domain
portrait is cartoonized, the cartoon is written as JSON, SVG and PNG, every expression template
is drawn on it (expressions.png), and it says a bundled sentence (synthesised with espeak-ng)
with a few expressions on the way (talk.mp4, H.264 + AAC).
"""

from __future__ import annotations

from pathlib import Path


def add_arguments(parser) -> None:
    """The options of `pictoon demo` on `parser` (its argparse sub-parser)."""
    parser.add_argument("-o", "--out", default="demo-out", metavar="DIR",
                        help="folder for the results (default demo-out/)")


def run(args) -> int:
    """Run `pictoon demo` with the parsed `args`; returns the exit code."""
    import time

    from pictoon.demo import run_demo

    start = time.perf_counter()
    out = Path(args.out)
    print(f"pictoon demo: writing {out}/")
    run_demo(out)
    print(f"pictoon demo: done in {time.perf_counter() - start:.1f} s; open {out / 'talk.mp4'}")
    return 0
