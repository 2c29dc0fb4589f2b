"""Run the demo: build a cartoon, draw it, and write everything to demo-out/.

With no arguments and no network it uses only what ships inside the package. What it makes
grows with the project: the cartoon as JSON, SVG and PNG now; an expression sheet and a talking
MP4 as the editor and animator land.
"""

from __future__ import annotations

from pathlib import Path


def add_arguments(parser) -> None:
    parser.add_argument("-o", "--out", default="demo-out", metavar="DIR",
                        help="folder for the results (default demo-out/)")


def run(args) -> int:
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.protocol.svg import save_svg
    from pictoon.render import render_image
    from pictoon.render.sinks import save_png

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cartoon = sample_cartoon()
    made = []
    cartoon.save(out / "cartoon.toon.json")
    made.append(out / "cartoon.toon.json")
    save_svg(cartoon, out / "cartoon.svg")
    made.append(out / "cartoon.svg")
    save_png(render_image(cartoon), out / "cartoon.png")
    made.append(out / "cartoon.png")
    print("pictoon demo wrote:")
    for path in made:
        print(f"  {path}")
    return 0
