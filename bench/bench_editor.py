"""Editor speed: applying templates, and the interactive editor's frame rate while dragging.

- template application on the sample cartoon (target: <= 5 ms each), against copying the
  cartoon (the cheapest possible edit) as the baseline;
- `pictoon edit` in a real window on Xvfb (Mesa llvmpipe), a control point dragged by xdotool
  for a few seconds (target: >= 30 fps), against the renderer alone drawing the same frames
  offscreen (what any frame costs before the editor adds anything).

Run: .venv/bin/python bench/bench_editor.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))


def per_call(f, n: int) -> float:
    f()
    t = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - t) / n


def bench_templates() -> None:
    from pictoon.editor.templates import library
    from pictoon.protocol.sample import sample_cartoon

    c = sample_cartoon()
    base = per_call(c.copy, 200)
    print(f"baseline: copying the cartoon {base * 1e3:.3f} ms")
    worst = 0.0
    for name, t in library().items():
        dt = min(per_call(lambda t=t: t.apply(c, 0.8), 50) for _ in range(3))
        worst = max(worst, dt)
        print(f"  apply {name:<10} {dt * 1e3:6.3f} ms  ({dt / base:5.1f} x copy)")
    print(f"template apply, worst: {worst * 1e3:.2f} ms (target <= 5 ms): "
          f"{'OK' if worst <= 0.005 else 'TOO SLOW'}")


def bench_window(seconds: float = 4.0) -> None:
    from pictoon.editor.app import PANEL
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.render import Renderer
    from xvfb import Xvfb

    c = sample_cartoon()
    x = Xvfb().start()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            path, stats = Path(tmp) / "face.toon.json", Path(tmp) / "stats.json"
            c.save(path)
            proc = subprocess.Popen([sys.executable, "-m", "pictoon.main", "edit", str(path),
                                     "--stats", str(stats)], env={**x.env, "XDG_CONFIG_HOME": tmp})
            wid = x.wait_window("pictoon edit")
            x.xdotool("windowmove", "--sync", wid, "0", "0")
            time.sleep(1.0)
            geo = dict(v.split("=") for v in x.xdotool("getwindowgeometry", "--shell", wid).split())
            side = int(geo["HEIGHT"])
            k = min((int(geo["WIDTH"]) - PANEL) / c.width, side / c.height)
            brow = c.parts["brow_left"].line("brow").points
            sx, sy = (brow[2] * k).round().astype(int)
            x.xdotool("mousemove", "--sync", str(sx), str(sy), "click", "1")
            time.sleep(0.3)
            moves = []
            n = int(seconds * 100)
            for i in range(n):  # a point dragged in circles, a move every 10 ms
                a = 2 * np.pi * i / 100
                moves += ["mousemove", str(int(sx + 30 * np.sin(a))),
                          str(int(sy - 20 + 20 * np.cos(a))), "sleep", "0.01"]
            x.xdotool("mousemove", str(sx), str(sy), "mousedown", "1", *moves, "mouseup", "1")
            time.sleep(0.3)
            x.xdotool("key", "--window", wid, "q", "q")
            proc.wait(20)
            s = json.loads(stats.read_text())
    finally:
        x.stop()
    with Renderer((side, side)) as r:
        offscreen = per_call(lambda: (r.draw(c), r.framebuffer), 30)
    print(f"baseline: renderer alone, offscreen {side}x{side}: {offscreen * 1e3:.1f} ms/frame "
          f"({1 / offscreen:.0f} fps)")
    print(f"editor window while dragging ({s['renderer']}): {s['drag_fps']:.1f} fps over "
          f"{s['drag_frames']} frames; frame {s['draw_ms_median']:.1f} ms median, "
          f"{s['draw_ms_p95']:.1f} ms p95 ({s['draw_ms_median'] / 1e3 / offscreen:.2f} x the "
          f"renderer alone) (target >= 30 fps): {'OK' if s['drag_fps'] >= 30 else 'TOO SLOW'}")


if __name__ == "__main__":
    bench_templates()
    bench_window()
