"""docs/editor.md's `pictoon animate` figure: the bundled sample cartoon saying the demo sentence
while a smile eases in and out, then a surprise — eight of the command's own PNG frames.

    .venv/bin/python bench/animate_strip.py docs/img/editor-animate.png

The frames come from `pictoon animate SAMPLE SPEECH -o DIR --expr smile:0.8@0.6-2.6 --expr
surprise:1@3.6-4.6 --still` (no life, so the same run always gives the same frames), taken at
`TIMES`, each cut to what the cartoon draws and laid side by side. Written atomically.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
from sheets import write  # noqa: E402  (bench/, beside this script)

SAMPLE = ROOT / "protocol" / "data" / "sample.toon.json"
SPEECH = ROOT / "editor" / "data" / "demo" / "speech.wav"
EXPRESSIONS = ("smile:0.8@0.6-2.6", "surprise:1@3.6-4.6")
TIMES = (0.2, 0.7, 1.2, 2.0, 3.0, 3.9, 4.4, 5.3)
"""Seconds: before the smile, easing in, held, easing out, between, the surprise twice, after."""
FPS = 25
SIZE = 320  # pixels, the frames' longer side


def main() -> int:
    """Write the strip to the path in `sys.argv[1]`; exit 2 without exactly one."""
    from PIL import Image

    if len(sys.argv) != 2:
        print("usage: animate_strip.py OUT.png", file=sys.stderr)
        return 2
    pictoon = Path(sys.executable).parent / "pictoon"
    with tempfile.TemporaryDirectory() as tmp:
        frames = Path(tmp) / "frames"
        args = [str(pictoon), "animate", str(SAMPLE), str(SPEECH), "-o", str(frames), "--still",
                "--size", str(SIZE), "--fps", str(FPS)]
        for e in EXPRESSIONS:
            args += ["--expr", e]
        run = subprocess.run(args, capture_output=True, text=True)  # its progress bar hushed
        if run.returncode:
            print(run.stderr.strip().splitlines()[-1], file=sys.stderr)
            return run.returncode
        shown = [np.asarray(Image.open(frames / f"frame_{round(t * FPS):05d}.png").convert("RGB"))
                 for t in TIMES]
    ink = np.any(np.stack(shown) < 200, axis=(0, 3))  # what any shown frame draws
    rows, cols = np.nonzero(ink)
    pad = 6
    y0, y1 = max(0, rows.min() - pad), rows.max() + pad + 1
    x0, x1 = max(0, cols.min() - pad), cols.max() + pad + 1
    write(sys.argv[1], np.hstack([f[y0:y1, x0:x1] for f in shown]))
    print(f"wrote {sys.argv[1]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
