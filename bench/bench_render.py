"""Renderer benchmarks: tessellation, headless frame rates (MSAA + capture), lip-to-pixels latency.

Targets (issue #5, CPU-only machine, Mesa llvmpipe): 512x512 anti-aliased with capture >= 60 fps,
1280x720 >= 25 fps, tessellating a full cartoon <= 2 ms. Each figure is printed with its
baseline from the same process: per-line tessellation (the path SVG export and the raster ink
took before the batched one) and a bare clear-and-read frame of the same size.

    .venv/bin/python bench/bench_render.py [--quick]
"""

from __future__ import annotations

import argparse
import threading
import time
import uuid

import numpy as np

from pictoon.protocol.cartoon import Cartoon
from pictoon.protocol.client import LipPublisher
from pictoon.protocol.geometry import line_ribbons
from pictoon.protocol.mouth import INNER_LOWER, NEUTRAL_LIP
from pictoon.protocol.sample import sample_cartoon
from pictoon.protocol.wire import LipFrame
from pictoon.render import Renderer
from pictoon.render.gl import FILL_TOLERANCE
from pictoon.render.lips import LipMotion, LiveLips
from pictoon.render.player import Player
from pictoon.render.pose import Pose
from pictoon.render.sinks import Sink
from pictoon.render.tessellate import mesh


def best_of(fn, repeats: int, rounds: int = 5) -> float:
    """Seconds per call, best round of `rounds` (the machine is shared: the best is the
    least disturbed)."""
    fn()
    best = float("inf")
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - t) / repeats)
    return best


def talking(cartoon, k: int):
    """The cartoon with its mouth at step k of a talking cycle (so every frame re-tessellates)."""
    from pictoon.protocol.mouth import onto_mouth
    lip = NEUTRAL_LIP.copy()
    amount = 0.2 * abs(np.sin(k * 0.4))
    lip[list(INNER_LOWER), 1] += amount
    lip[[8, 9, 10], 1] += amount
    return cartoon.with_lip(onto_mouth(lip, cartoon.mouth.lip))


def bench_tessellation(cartoon, repeats: int) -> None:
    r = Renderer((512, 512), "ink", "colour")
    scale = 1.0

    def batched():
        mesh(r.drawing(cartoon), r.theme, FILL_TOLERANCE / scale)

    def per_line():
        for _, line in cartoon.lines():
            line_ribbons(line.points, line.width, line.taper, line.closed, line.splits)

    ours, base = best_of(batched, repeats), best_of(per_line, repeats)
    d = r.drawing(cartoon)
    print(f"tessellate full cartoon (colour theme, fills): {1000 * ours:6.2f} ms "
          f"({len(d.strokes.path)} samples, {len(d.lines)} lines, {r.theme.name} fills) "
          f"target <= 2 ms {'OK' if ours <= 0.002 else 'MISSED'}")
    print(f"  baseline per-line line_ribbons:               {1000 * base:6.2f} ms  "
          f"(batched is {base / ours:.1f}x faster, and it also builds the GL vertices)")
    r.close()


def bench_fps(cartoon, size, target: float, repeats: int) -> None:
    frames = [talking(cartoon, k) for k in range(16)]
    counter = iter(range(10 ** 9))
    blank = Cartoon(cartoon.width, cartoon.height, {})
    with Renderer(size) as bare:  # the baseline: clear, resolve and read an empty canvas
        base = best_of(lambda: bare.render(blank), repeats)
    print(f"{size[0]}x{size[1]}, 4x MSAA, capture included (target >= {target:g} fps); "
          f"empty canvas (clear+resolve+read) {1 / base:6.1f} fps")
    for strokes, theme in (("ink", "paper"), ("ink", "colour"), ("pencil", "colour"), ("brush", "paper")):
        with Renderer(size, strokes, theme) as r:
            dt = best_of(lambda: r.render(frames[next(counter) % len(frames)]), repeats)
            print(f"  {strokes:6s} {theme:6s} {1 / dt:6.1f} fps  {1000 * dt:5.1f} ms/frame "
                  f"{'OK' if 1 / dt >= target else 'MISSED'}  ({r.last_vertices} vertices, "
                  f"{r.samples}x MSAA)")


class Null(Sink):
    def write(self, image):
        pass


def bench_latency(cartoon, seconds: float) -> None:
    address = f"ipc:///tmp/pictoon-bench-{uuid.uuid4().hex[:12]}"
    source = LiveLips(address)
    player = Player(Pose(cartoon), source, LipMotion(), fps=60)
    stop = threading.Event()

    def publish():
        with LipPublisher(address) as pub:
            time.sleep(0.3)
            k = 0
            while not stop.is_set():
                lip = NEUTRAL_LIP.copy()
                lip[list(INNER_LOWER), 1] += 0.2 * abs(np.sin(k * 0.4))
                pub.send(LipFrame(seq=k, t=0.04 * k, points=lip, scalars={}, weights=np.zeros(0),
                                  t_wall=time.time()))
                k += 1
                time.sleep(0.04)

    thread = threading.Thread(target=publish)
    thread.start()
    with Renderer((512, 512)) as r:
        stats = player.run(r, Null(), frames=int(seconds * 60), realtime=True)
    stop.set()
    thread.join()
    source.close()
    lat, e2e = 1000 * np.array(stats.latency), 1000 * np.array(stats.end_to_end)
    print(f"stream-to-pixels latency, 512x512 at 60 fps display, 25 fps lip stream "
          f"({len(lat)} lip frames):")
    print(f"  frame taken from the socket -> pixels read back: mean {lat.mean():5.1f} ms, "
          f"p95 {np.percentile(lat, 95):5.1f} ms")
    print(f"  daemon send (wall clock) -> pixels read back:    mean {e2e.mean():5.1f} ms, "
          f"p95 {np.percentile(e2e, 95):5.1f} ms (includes waiting for the next display frame)")
    print(f"  display rate achieved: {stats.fps:.1f} fps")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    repeats = 5 if args.quick else 20
    cartoon = sample_cartoon()
    ctx = Renderer((8, 8)).ctx
    print(f"OpenGL: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']})")
    bench_tessellation(cartoon, 50 if not args.quick else 10)
    bench_fps(cartoon, (512, 512), 60, repeats)
    bench_fps(cartoon, (1280, 720), 25, max(3, repeats // 2))
    bench_latency(cartoon, 2.0 if args.quick else 5.0)


if __name__ == "__main__":
    main()
