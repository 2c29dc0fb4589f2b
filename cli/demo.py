"""`pictoon demo`: every module once, from what ships in the package, offline.

A bundled public-domain portrait is cartoonized, the cartoon is written as JSON, SVG and PNG,
every expression template is drawn on it, and it speaks a bundled sentence (synthesised once
with espeak-ng by `tools/make_demo_speech.py`, and shipped) with a few expressions on the way,
blinking and moving its head.
"""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

EXPRESSIONS = ("surprise:0.6@0.1-1.0", "smile:0.9@2.3-3.6", "wink:1@3.6-4.3")


def data(name: str) -> Path:
    """The path of the demo's data file `name` (the portrait, the speech) inside the installed
    package."""
    return Path(str(resources.files("pictoon.editor").joinpath("data", "demo", name)))


def run_demo(out: Path, progress: bool = True) -> list[tuple[str, Path]]:
    """Make everything into the folder `out` (progress bars when `progress`); returns (what, where)
    for each result."""
    from pictoon.editor.expressions import Timeline, make_life, parse_key
    from pictoon.editor.picture import template_sheet
    from pictoon.editor.templates import library
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.svg import save_svg
    from pictoon.render import render_image
    from pictoon.render.sinks import save_png

    from .animate import animate

    out.mkdir(parents=True, exist_ok=True)
    made = []

    def say(what: str, path: Path) -> None:
        made.append((what, path))
        if progress:
            print(f"  {what:<22} {path}", flush=True)

    photo = out / "portrait.jpg"
    shutil.copyfile(data("portrait.jpg"), photo)
    say("the photo", photo)
    image, scale = load_photo(photo)
    cartoon = Cartoonizer(resolve_style("default"))(image, scale).cartoon
    cartoon.meta["title"] = "pictoon demo"
    cartoon = cartoon.framed()  # the head, not the photo's undrawn shoulders
    cartoon.save(out / "cartoon.toon.json")
    say("the cartoon", out / "cartoon.toon.json")
    save_svg(cartoon, out / "cartoon.svg")
    say("as SVG", out / "cartoon.svg")
    save_png(render_image(cartoon, 512), out / "cartoon.png")
    say("as PNG", out / "cartoon.png")
    lib = library()
    save_png(template_sheet(cartoon, list(lib.values()), cell=180), out / "expressions.png")
    say("expression sheet", out / "expressions.png")
    speech = out / "speech.wav"
    shutil.copyfile(data("speech.wav"), speech)
    timeline = Timeline([parse_key(e, cartoon, lib) for e in EXPRESSIONS])
    animate(cartoon, speech, out / "talk.mp4", timeline, size=512, progress=progress,
            life=make_life(0))
    say("talking video", out / "talk.mp4")
    return made

