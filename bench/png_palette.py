"""PNG pictures rewritten with a palette, in place: a template sheet's flat line art is 3-6 times
smaller so, and looks the same (`bench/bench_generator.py`'s contact sheet does the same).

    .venv/bin/python bench/png_palette.py docs/img/editor-templates.png [...]

Median-cut, no dithering: the same picture always gives the same file. Written atomically.
"""

from __future__ import annotations

import sys
from pathlib import Path

COLOURS = 128


def palette(path: Path, colours: int = COLOURS) -> None:
    """The PNG at `path` rewritten as a `colours`-colour palette picture (same pixels' size)."""
    from PIL import Image

    from pictoon.protocol.atomic import atomic_path

    with Image.open(path) as img:
        rgb = img.convert("RGB")
    quantized = rgb.quantize(colours, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    with atomic_path(path, ".png") as tmp:
        quantized.save(tmp, optimize=True)


def main(argv: list[str]) -> int:
    """Each PNG named in `argv`, rewritten; exit 2 on a name that is no PNG file."""
    if not argv:
        print("usage: png_palette.py PICTURE.png [...]", file=sys.stderr)
        return 2
    for name in argv:
        path = Path(name)
        if path.suffix.lower() != ".png" or not path.is_file():
            print(f"png_palette.py: {name} is no PNG file", file=sys.stderr)
            return 2
        palette(path)
        print(f"{name}: {COLOURS}-colour palette, {path.stat().st_size // 1024} KB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
