"""`pictoon serve` benchmarks: lip frame → page DOM latency, frames applied, display rate, and
the server's CPU with twenty pages.

Targets (issue #14, page and server on this machine): lip frame published → applied in the
page's DOM median <= 15 ms, p99 <= 40 ms; every lip frame applied (none skipped at 25 fps);
requestAnimationFrame >= 50 fps in headless Chromium; the server < 5 % of a core serving 20
pages. `lipsyncd --wav --loop` on a GRID sentence feeds a real `pictoon serve`; Debian's
headless Chromium shows the pages. Clocks: the daemon stamps each frame with the wall-clock
time of its last captured sample (`t_wall`, a little *before* it is published, so the figures
are upper bounds); the page stamps with `performance.timeOrigin + now()`, the same system clock.
Baselines from the same run: a Python subscriber on the same stream (capture → received), and
the same server following the stream with no page at all.

    .venv/bin/python bench/bench_serve.py [--seconds 20]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the Chromium driver and server helpers the tests use

from cdp import Browser  # noqa: E402
from serve_fixtures import Daemon, Server, endpoint  # noqa: E402

from pictoon.protocol.client import LipSubscriber  # noqa: E402
from pictoon.protocol.wire import LipFrame  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def speech(folder: Path) -> Path:
    grid = ROOT.parent / "shared" / "data" / "grid" / "sbia1a.mpg"
    out = folder / "speech.wav"
    subprocess.run(["ffmpeg", "-v", "error", "-i", str(grid), "-ac", "1", "-ar", "16000",
                    str(out)], check=True)
    return out


def subscriber_latency(bind: str, seconds: float, out: list[float]) -> None:
    """Baseline: capture → received by a plain Python subscriber, milliseconds."""
    with LipSubscriber(bind, status=False) as sub:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            msg = sub.recv(timeout=0.5)
            if isinstance(msg, LipFrame):
                out.append(1000 * (time.time() - msg.t_wall))


def figures(name: str, ms: list[float]) -> str:
    if not ms:
        return f"{name}: no samples"
    a = np.asarray(ms)
    return (f"{name}: median {np.median(a):5.1f} ms, p99 {np.percentile(a, 99):5.1f} ms, "
            f"max {a.max():5.1f} ms ({len(a)} frames)")


def gaps(records: list[list]) -> tuple[int, int]:
    """(frames applied, frames skipped) from a page's [stream, seq, ...] records."""
    skipped = 0
    for a, b in zip(records, records[1:]):
        if a[0] == b[0] and b[1] > a[1] + 1:
            skipped += b[1] - a[1] - 1
    return len(records), skipped


def measure(browser: Browser, server: Server, bind: str, pages: int, seconds: float) -> dict:
    """Open `pages` pages, then watch for `seconds`: latencies, skips, rAF rate, server CPU."""
    size = "512" if pages == 1 else "160"
    opened = [browser.page(server.page(size=size), int(size), int(size)) for _ in range(pages)]
    for page in opened:
        page.wait_for("window.pictoon && pictoon.frames > 10", 60)
    time.sleep(1.0)
    base = []
    probe = threading.Thread(target=subscriber_latency, args=(bind, seconds, base))
    start = [page.evaluate("[pictoon.rafs, performance.now(), pictoon.applied.length]")
             for page in opened]
    cpu0, t0 = cpu_seconds(server.process.pid), time.monotonic()
    probe.start()
    time.sleep(seconds)
    cpu = (cpu_seconds(server.process.pid) - cpu0) / (time.monotonic() - t0)
    probe.join()
    taken, drawn, skipped, applied, fps = [], [], 0, 0, []
    for page, (rafs, t_ms, n0) in zip(opened, start):
        rafs1, t1 = page.evaluate("[pictoon.rafs, performance.now()]")
        fps.append((rafs1 - rafs) / ((t1 - t_ms) / 1000))
        records = page.evaluate("pictoon.applied")[n0:]
        done = page.evaluate("pictoon.drawn")
        first = records[0][1] if records else 0
        taken += [1000 * (r[3] - r[2]) for r in records]
        drawn += [1000 * (r[3] - r[2]) for r in done if r[1] >= first]
        n, s = gaps(records)
        applied += n
        skipped += s
    for page in opened:
        page.close()
    return {"taken": taken, "drawn": drawn, "base": base, "skipped": skipped,
            "applied": applied, "fps": fps, "cpu": cpu}


def frame_work(rounds: int = 5, frames: int = 100) -> dict[str, float]:
    """Milliseconds of server work per talking lip frame, in this process, best of `rounds`
    (the share of the CPU a loaded machine leaves hardly touches it): pose, the mouth's
    outlines, the message. Baseline: the whole face resolved and encoded, what a server that
    re-sent everything would do."""
    from pictoon.protocol import outlines
    from pictoon.protocol.mouth import INNER_LOWER, NEUTRAL_LIP
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.render.pose import Pose
    from pictoon.render.web.channel import Channel
    from pictoon.render.web.query import page_look

    cartoon = sample_cartoon()
    pose = Pose(cartoon)
    look = page_look({"size": ["512"], "theme": ["colour"]})
    channel = Channel(look, look.picture(cartoon, None), cartoon)

    def lip(k: int):
        out = NEUTRAL_LIP.copy()
        out[list(INNER_LOWER), 1] += 0.15 * abs(np.sin(k * 0.3))
        return out

    def mouth(k: int) -> bytes:
        return channel.update(pose.pose(0.0, lip(k)), {"mouth"}, {"seq": k})

    def whole(k: int) -> bytes:
        return outlines.encode({"type": "frame"}, channel._resolve(pose.pose(0.0, lip(k))))

    out = {}
    for name, step in (("mouth", mouth), ("whole", whole)):
        best = float("inf")
        for _ in range(rounds):
            t = time.perf_counter()
            for k in range(frames):
                step(k)
            best = min(best, (time.perf_counter() - t) / frames)
        out[name] = 1000 * best
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="length of each measurement")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        wav = speech(Path(tmp))
        bind = endpoint()
        with Daemon(wav, bind, "--loop"), Server(connect=bind) as server:
            time.sleep(4.0)  # the daemon loads its model
            cpu0, t0 = cpu_seconds(server.process.pid), time.monotonic()
            time.sleep(args.seconds)
            idle = (cpu_seconds(server.process.pid) - cpu0) / (time.monotonic() - t0)
            with Browser() as browser:
                one = measure(browser, server, bind, 1, args.seconds)
            # twenty pages drawing at 60 fps take both cores: that browser runs below the
            # server and the daemon (nice 10), as a streaming machine's would not need to
            with Browser(nice=10) as browser:
                many = measure(browser, server, bind, 20, args.seconds)
    work = frame_work()
    print(f"== pictoon serve, GRID speech looped, {args.seconds:g} s per figure")
    print(f"server work per talking lip frame (512 px page, in-process, best of 5): "
          f"{work['mouth']:.2f} ms = {2.5 * work['mouth']:.1f} % of a core at 25 fps "
          f"(baseline, the whole face each frame: {work['whole']:.2f} ms)")
    for label, r in (("1 page (512 px)", one), ("20 pages (160 px, browser at nice 10)", many)):
        print(f"-- {label}")
        print("  " + figures("baseline: capture -> Python subscriber", r["base"]))
        print("  " + figures("capture -> applied in the page's DOM ", r["taken"]))
        print("  " + figures("capture -> first animation frame    ", r["drawn"]))
        print(f"  frames applied {r['applied']}, skipped {r['skipped']}")
        print(f"  requestAnimationFrame: min {min(r['fps']):.1f} fps, "
              f"median {np.median(r['fps']):.1f} fps over {len(r['fps'])} page(s)")
        print(f"  server CPU: {100 * r['cpu']:.1f} % of a core "
              f"(baseline, no page: {100 * idle:.1f} %)")
    print("targets: DOM median <= 15 ms, p99 <= 40 ms; no frame skipped; rAF >= 50 fps; "
          "server < 5 % of a core with 20 pages")


if __name__ == "__main__":
    main()
