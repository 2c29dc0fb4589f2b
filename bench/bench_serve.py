"""`pictoon serve` benchmarks: lip frame → page DOM latency, frames applied, display rate, and
the server's CPU with twenty pages.

Targets (issue #14, page and server on this machine): lip frame published → applied in the
page's DOM median <= 15 ms, p99 <= 40 ms; every lip frame applied (none skipped at 25 fps);
requestAnimationFrame >= 50 fps in headless Chromium; the server < 5 % of a core serving 20
pages. `lipsyncd --wav --loop` on a GRID sentence feeds a real `pictoon serve`; Debian's
headless Chromium shows the pages. Clocks: the daemon stamps each frame with the wall-clock
time of its last captured sample (`t_wall`, a little *before* it is published, so the figures
are upper bounds); the page stamps with `performance.timeOrigin + now()`, the same system clock.
Baselines from the same run: a Python subscriber on the same stream (capture → received); for
the server's CPU, twenty Python clients on it and on a bare `websockets` broadcast of messages
of the same size on the same stream (serve_baseline.py: the least a server of this design can
cost), and in-process the work per frame against resolving the whole face each frame. The
machine is shared: its load averages are printed with the figures.

    .venv/bin/python bench/bench_serve.py [--seconds 20]
    .venv/bin/python bench/bench_serve.py --against main [--rounds 3] [--seconds 10]

`--against REV` measures this tree and revision REV alternately in one run (this machine is
shared, so figures move by half from one run to the next): both trees are exported and
installed beside each other (`revisions.export`), and each round runs each tree's `pictoon
serve` on one daemon (ABBA order): 20 Python clients (and the bare broadcast, the floor, in
the same round), one Chromium page (latency, frames applied, rAF), 20 Chromium pages (the
browser in the idle scheduling class) and the in-process stage figures in a child process of that tree.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from contextlib import ExitStack
from dataclasses import replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the Chromium driver and server helpers the tests use

from revisions import export  # noqa: E402

from cdp import Browser  # noqa: E402
from pictoon.protocol.client import LipSubscriber  # noqa: E402
from pictoon.protocol.wire import LipFrame  # noqa: E402
from serve_fixtures import Daemon, Server, endpoint, free_port  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far."""
    return cpu_of(Path(f"/proc/{pid}/stat"))


def speech(folder: Path) -> Path:
    grid = ROOT.parent / "shared" / "data" / "grid" / "sbia1a.mpg"
    out = folder / "speech.wav"
    subprocess.run(["ffmpeg", "-v", "error", "-i", str(grid), "-ac", "1", "-ar", "16000",
                    str(out)], check=True)
    return out


def subscriber_latency(bind: str, seconds: float, out: list[float],
                       frames: list[LipFrame] | None = None) -> None:
    """Baseline: capture → received by a plain Python subscriber, milliseconds (and the
    frames themselves into `frames`, if given)."""
    with LipSubscriber(bind, status=False) as sub:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            msg = sub.recv(timeout=0.5)
            if isinstance(msg, LipFrame):
                out.append(1000 * (time.time() - msg.t_wall))
                if frames is not None:
                    frames.append(msg)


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


def replay(frames: list[LipFrame], size: int, pace: float = 0.04,
           watch: Callable[[], None] | None = None) -> tuple[float, float]:
    """Thread CPU milliseconds per lip frame of `WebServer._on_frame` (the pose with life,
    the parts that changed, their outlines, the message) and the mean message size, the
    daemon's frames replayed in this process at their own pace (`pace` 40 ms apart, so
    caches are as cold as in the server; 0: a hot loop), one page look of `size` px that
    keeps what it is sent. `watch` is called around the frames alone (profiling)."""
    from pictoon.editor.expressions import make_life
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.render.lips import LipMotion
    from pictoon.render.pose import Pose
    from pictoon.render.web.channel import Channel
    from pictoon.render.web.query import page_look
    from pictoon.render.web.server import WebServer

    server = WebServer(Pose(sample_cartoon(), life=make_life(0)), "ipc://unused", LipMotion())
    look = page_look({"size": [str(size)]})
    shown = server.pose.pose(time.perf_counter(), None, move_head=False)
    server._shown, server._head = shown, server._head_matrix()
    channel = Channel(look, look.picture(shown, None), shown, server._head)
    sent: list[bytes] = []
    channel.send = sent.append  # type: ignore[method-assign]
    server.channels[("bench",)] = channel
    cpu = 0.0
    for frame in frames:
        t0, c0 = time.perf_counter(), time.thread_time()
        if watch is not None:
            watch()
        server._on_frame(frame)
        if watch is not None:
            watch()
        cpu += time.thread_time() - c0
        if pace:
            time.sleep(max(0.0, pace - (time.perf_counter() - t0)))
    return 1000 * cpu / len(frames), float(np.mean([len(m) for m in sent]))


def silence(frames: list[LipFrame]) -> list[LipFrame]:
    """As many frames of silence as `frames`: the stream's first frame that repeats the one
    before it (the daemon holds one neutral frame while nobody speaks), sent again and again."""
    quiet = next((b for a, b in zip(frames, frames[1:]) if np.array_equal(a.points, b.points)),
                 frames[0])
    return [replace(quiet, seq=quiet.seq + i) for i in range(len(frames))]


def calls_per_frame(frames: list[LipFrame], size: int) -> tuple[float, float]:
    """(NumPy calls, Python calls) per lip frame of `replay`, counted by `sys.setprofile`:
    NumPy's functions and array methods (a ufunc called as an operator is no call to it, so
    this is a floor), and every Python function call."""
    counts = [0, 0]

    def hook(_frame, event: str, arg) -> None:
        if event == "call":
            counts[1] += 1
        elif event == "c_call":
            owner = getattr(arg, "__module__", None) or type(getattr(arg, "__self__", None)).__module__
            counts[0] += "numpy" in str(owner)

    def watch() -> None:
        sys.setprofile(None if sys.getprofile() else hook)

    replay(frames, size, pace=0.0, watch=watch)
    return counts[0] / len(frames), counts[1] / len(frames)


def whole_face(frames: list[LipFrame], size: int) -> float:
    """Baseline: thread CPU milliseconds per frame to resolve and encode the whole face (what
    a server that re-sent everything would do), paced the same way."""
    from pictoon.protocol import outlines
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.render.pose import Pose
    from pictoon.render.web.channel import Channel
    from pictoon.render.web.query import page_look

    cartoon = sample_cartoon()
    pose, look = Pose(cartoon), page_look({"size": [str(size)]})
    channel = Channel(look, look.picture(cartoon, None), cartoon)
    cpu = 0.0
    for frame in frames:
        t0, c0 = time.perf_counter(), time.thread_time()
        outlines.encode({"type": "frame"}, channel._resolve(pose.pose(0.0, frame.points)))
        cpu += time.thread_time() - c0
        time.sleep(max(0.0, 0.04 - (time.perf_counter() - t0)))
    return 1000 * cpu / len(frames)


def client_script(site: Path | None = None) -> Path:
    """The Python page clients (serve_baseline.py) of the tree installed at `site` by
    `revisions.export` (this tree's for None): a revision's server is measured with clients
    that acknowledge as its own page does (a server skips a page that acknowledges less often
    than it expects, and would look cheaper for it)."""
    theirs = None if site is None else site.parent / "src" / "bench" / "serve_baseline.py"
    return theirs if theirs is not None and theirs.exists() else ROOT / "bench" / "serve_baseline.py"


def python_pages(bind: str, seconds: float, cmd: list[str] | None = None,
                 pages: int = 20, client: Path | None = None) -> float:
    """Server CPU (fraction of a core) of `pictoon serve` (or `cmd`) with `pages` Python
    WebSocket clients of a 160 px page on it (serve_baseline.py pages, or `client`), the
    daemon's stream at `bind`: `side_by_side` of the one server."""
    return side_by_side(bind, seconds, [cmd], pages, None if client is None else [client])[0]


def side_by_side(bind: str, seconds: float, cmds: Sequence[list[str] | None], pages: int = 20,
                 clients: list[Path] | None = None) -> list[float]:
    """Server CPU (fraction of a core) of each of the servers `cmds` (None: this tree's
    `pictoon serve`), all running at once on
    the daemon's stream at `bind`, each with its own `pages` Python clients of a 160 px page:
    measured over the same seconds, so the machine's load (shared, and moving by half from
    one minute to the next) weighs on each alike."""
    with ExitStack() as stack:
        servers = [stack.enter_context(Server(connect=bind, cmd=cmd)) for cmd in cmds]
        scripts = clients or [client_script()] * len(servers)
        pages_run = [subprocess.Popen([sys.executable, str(script), "pages",
                                       server.base.replace("http://", "ws://") + "ws?size=160",
                                       str(pages), str(seconds + 4)])
                     for server, script in zip(servers, scripts)]
        time.sleep(3.0)
        cpu0, t0 = [cpu_seconds(s.process.pid) for s in servers], time.monotonic()
        time.sleep(seconds)
        spent = [cpu_seconds(s.process.pid) - c for s, c in zip(servers, cpu0)]
        wall = time.monotonic() - t0
        for c in pages_run:
            c.wait(30)
    return [c / wall for c in spent]


def lagging(bind: str, seconds: float, cmd: list[str] | None, slow: bool, pages: int = 5,
            delay: float = 0.06, client: Path | None = None) -> dict:
    """A page that cannot keep up beside `pages` that can: server CPU (fraction of a core) of
    `pictoon serve` (or `cmd`) with `pages` Python clients of a 160 px page and, if `slow`,
    one more of the same look that takes a message every `delay` seconds (serve_baseline.py
    slow: 1 / `delay` a second, under the stream's 25); what each client got (`Tally`)."""
    base = [sys.executable, str(client or client_script())]
    with tempfile.TemporaryDirectory() as tmp, Server(connect=bind, cmd=cmd) as server:
        url = server.base.replace("http://", "ws://") + "ws?size=160"
        out = Path(tmp)
        clients = [subprocess.Popen([*base, "pages", url, str(pages), str(seconds + 4),
                                     str(out / "pages.json")])]
        if slow:
            clients.append(subprocess.Popen([*base, "slow", url, str(seconds + 4), str(delay),
                                             str(out / "slow.json")]))
        time.sleep(3.0)
        cpu0, t0 = cpu_seconds(server.process.pid), time.monotonic()
        time.sleep(seconds)
        cpu = (cpu_seconds(server.process.pid) - cpu0) / (time.monotonic() - t0)
        for c in clients:
            c.wait(30)
        normal = json.loads((out / "pages.json").read_text())
        lag = json.loads((out / "slow.json").read_text())[0] if slow else None
    return {"cpu": cpu, "pages": normal, "slow": lag}


def lagging_rounds(rev: str | None, rounds: int, seconds: float) -> None:
    """Alternate (ABBA) this tree's `pictoon serve` (and `rev`'s, if given) with and without
    a lagging page, on one daemon; print each round and the ranges."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        trees = {"this tree": (export(None, folder / "this"), folder / "this" / "site")}
        if rev:
            trees[rev] = (export(rev, folder / "rev"), folder / "rev" / "site")
        wav = speech(folder)
        bind = endpoint()
        runs: dict[tuple[str, bool], list[dict]] = {}
        loads = [load()]
        with Daemon(wav, bind, "--loop"):
            time.sleep(4.0)
            for i in range(rounds):
                cases = [(label, slow) for label in trees for slow in (True, False)]
                for label, slow in cases if i % 2 == 0 else cases[::-1]:
                    r = lagging(bind, seconds, serve_cmd(trees[label][1], bind), slow,
                                client=client_script(trees[label][1]))
                    runs.setdefault((label, slow), []).append(r)
                    print(f"   round {i + 1}, {label}, {'a lagging page' if slow else 'no lagging page'}"
                          f" (load {load()}): " + lag_line(r), flush=True)
        loads.append(load())
    print(f"\n== pictoon serve, a lagging page (takes a message every 60 ms) beside 5 that keep "
          f"up (160 px, Python clients), {rounds} rounds of {seconds:g} s, alternated; load "
          f"average at the start and the end: " + "; ".join(loads))
    for label, (what, _) in trees.items():
        print(f"  {label:<10} {what}")
    for (label, slow), rs in runs.items():
        print(f"-- {label}, {'with' if slow else 'without'} the lagging page: server CPU "
              f"{span([100 * r['cpu'] for r in rs])} % of a core; " + "; ".join(
                  lag_line(r) for r in rs))


def lag_line(r: dict) -> str:
    """One round of `lagging`, in words."""
    normal = r["pages"]
    text = (f"server {100 * r['cpu']:.1f} % of a core; the 5 pages: frames "
            f"{span([p['frames'] for p in normal], '{:.0f}')}, lost "
            f"{sum(p['lost'] for p in normal)}, scenes {sum(p['scenes'] for p in normal)}")
    if r["slow"]:
        s = r["slow"]
        text += (f"; the lagging page: {s['messages']} messages ({s['bytes'] / 1024:.0f} KB), "
                 f"{s['scenes']} scenes, {s['frames']} lip frames, {s['catch_ups']} catch-ups "
                 f"({s['catch_up_bytes'] / 1024 / max(s['catch_ups'], 1):.1f} KB each)")
    return text


def serve_cmd(site: Path, bind: str) -> list[str]:
    """`pictoon serve` of the sample cartoon from the tree installed at `site`, on `bind`."""
    from serve_fixtures import SAMPLE
    return ["env", f"PYTHONPATH={site}", sys.executable, "-m", "pictoon", "serve", str(SAMPLE),
            "--connect", bind, "--port", "0"]


def against(rev: str, rounds: int, seconds: float) -> None:
    """Alternate (ABBA) rounds of this tree and `rev` on one daemon; print each round's figures
    and both trees' ranges side by side."""
    loads = [load()]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        trees = {label: (export(r, folder / label), folder / label / "site")
                 for label, r in (("this tree", None), (rev, rev))}
        wav = speech(folder)
        bind = endpoint()
        runs: dict[str, list[dict]] = {label: [] for label in trees}
        with Daemon(wav, bind, "--loop"):
            time.sleep(4.0)
            for i in range(rounds):
                order = list(trees) if i % 2 == 0 else list(trees)[::-1]
                size = 3400  # bytes: this server's 160 px messages (docs/obs.md)
                bare_cmd = [sys.executable, str(ROOT / "bench" / "serve_baseline.py"), "bare",
                            bind, str(free_port()), str(size)]
                together = side_by_side(bind, seconds, [serve_cmd(trees[label][1], bind)
                                                        for label in order] + [bare_cmd],
                                        clients=[client_script(trees[label][1])
                                                 for label in order] + [client_script()])
                print(f"   round {i + 1}, side by side (load {load()}): 20 Python clients each, "
                      + ", ".join(f"{label} {100 * c:.1f} %" for label, c
                                  in zip([*order, "bare broadcast"], together)), flush=True)
                for label in order:
                    site = trees[label][1]
                    r: dict = {"load": load(), "together": together[order.index(label)],
                               "together_bare": together[-1]}
                    r["clients"] = python_pages(bind, seconds, serve_cmd(site, bind),
                                                client=client_script(site))
                    with Server(connect=bind, cmd=serve_cmd(site, bind)) as server:
                        with Browser() as browser:
                            r["one"] = measure(browser, server, bind, 1, seconds)
                        with Browser(idle=True) as browser:
                            r["many"] = measure(browser, server, bind, 20, seconds)
                    out = folder / "stages.json"
                    subprocess.run(["env", f"PYTHONPATH={site}", sys.executable, __file__,
                                    "--stages", str(seconds), bind, str(out)], check=True)
                    r["stages"] = json.loads(out.read_text())
                    runs[label].append(r)
                    print_round(i, label, r, flush=True)
                bare = python_pages(bind, seconds, bare_cmd)
                for label in trees:
                    runs[label][-1]["bare"] = bare
                print(f"   round {i + 1}: bare broadcast of {size}-byte messages to 20 Python "
                      f"clients {100 * bare:.1f} % of a core", flush=True)
        loads.append(load())
    print(f"\n== pictoon serve, this tree against {rev}, {rounds} rounds of {seconds:g} s per "
          f"figure, alternated; load average (1, 5, 15 min) at the start and the end: "
          + "; ".join(loads))
    for label, (what, _) in trees.items():
        print(f"  {label:<10} {what}")
    for label, rs in runs.items():
        print(f"-- {label} ({len(rs)} runs; ranges over the runs)")
        print_ranges(rs)


def span(values: list[float], fmt: str = "{:.1f}") -> str:
    """`lo-hi` of `values` in `fmt`."""
    lo, hi = min(values), max(values)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else f"{fmt.format(lo)}-{fmt.format(hi)}"


def print_round(i: int, label: str, r: dict, flush: bool = False) -> None:
    one, many = r["one"], r["many"]
    print(f"   round {i + 1}, {label} (load {r['load']}): 20 Python clients "
          f"{100 * r['clients']:.1f} %; 20 pages {100 * many['cpu']:.1f} %, applied "
          f"{many['applied']}; 1 page DOM median {np.median(one['taken']):.1f} ms, p99 "
          f"{np.percentile(one['taken'], 99):.1f} ms, applied {one['applied']}, skipped "
          f"{one['skipped']}, rAF {min(one['fps']):.1f} fps; in-process frame "
          f"{r['stages']['frame']:.2f} ms; replayed 40 ms apart: speech "
          f"{r['stages']['talk']:.2f} ms, silence {r['stages']['quiet']:.2f} ms a frame",
          flush=flush)


def print_ranges(rs: list[dict]) -> None:
    one = [r["one"] for r in rs]
    many = [r["many"] for r in rs]
    print(f"  server CPU, 20 Python clients each, both trees and the bare broadcast running at "
          f"once: {span([100 * r['together'] for r in rs])} % of a core (bare "
          f"{span([100 * r['together_bare'] for r in rs])} %)")
    print(f"  server CPU, 20 Python clients (160 px): {span([100 * r['clients'] for r in rs])} % "
          f"of a core (the bare broadcast in the same rounds: "
          f"{span([100 * r['bare'] for r in rs])} %)")
    print(f"  server CPU, 20 Chromium pages (160 px, browser idle class): "
          f"{span([100 * m['cpu'] for m in many])} %; frames applied "
          f"{span([m['applied'] for m in many], '{:.0f}')}; DOM median "
          f"{span([float(np.median(m['taken'])) for m in many if m['taken']])} ms; rAF "
          f"{span([float(np.median(m['fps'])) for m in many])} fps")
    print(f"  1 page (512 px): DOM median {span([float(np.median(o['taken'])) for o in one])} ms, "
          f"p99 {span([float(np.percentile(o['taken'], 99)) for o in one])} ms (the Python "
          f"subscriber: {span([float(np.median(o['base'])) for o in one])} / "
          f"{span([float(np.percentile(o['base'], 99)) for o in one])} ms); applied "
          f"{span([o['applied'] for o in one], '{:.0f}')}, skipped "
          f"{span([o['skipped'] for o in one], '{:.0f}')}; rAF "
          f"{span([min(o['fps']) for o in one])} fps")
    st = [r["stages"] for r in rs]
    print(f"  in-process, 20 Python clients: loop thread {span([100 * s['cpu'] for s in st])} % "
          f"of a core; per lip frame (ms):")
    for k, (label, *_) in enumerate(STAGES):
        print(f"    {label:48s} {span([s['per'][k] for s in st], '{:.2f}')}")
    print(f"  in-process, `WebServer._on_frame` of the stream's frames replayed 40 ms apart (one "
          f"160 px look, thread CPU): speech {span([s['talk'] for s in st], '{:.2f}')} ms a "
          f"frame, silence (one frame repeated) {span([s['quiet'] for s in st], '{:.2f}')} ms")


STAGES = (  # (label, module, owner, method): the server's parts, outermost first
    ("the whole frame (from the socket's callback)", "pictoon.render.web.server", "WebServer",
     "_take"),
    ("  the lip frame received and decoded", "pictoon.protocol.client", "LipSubscriber", "recv"),
    ("  the pose (expressions, life, the lips)", "pictoon.render.pose", "Pose", "pose"),
    ("    life's blink and brows (kept, or laid on)", "pictoon.render.pose", "Pose",
     "_features"),
    ("  the moved parts resolved (look.resolve)", "pictoon.protocol.look", None, "resolve"),
    ("  ... as outline layers", "pictoon.protocol.outlines", None, "layers"),
    ("  the message encoded", "pictoon.protocol.outlines", None, "encode"),
    ("  the message written to every page", "pictoon.render.web.channel", "Channel", "send"),
)


def stages(bind: str, seconds: float, pages: int = 20) -> tuple[float, int, list[float]]:
    """Where the server's CPU goes: a `WebServer` (life on, as `pictoon serve` runs it) on
    its own loop thread in this process, `pages` Python clients of a 160 px page on it (the
    daemon's stream at `bind`), each of `STAGES` wrapped to sum its thread CPU. Returns the
    loop thread's CPU (fraction of a core), the lip frames it took and each stage's
    milliseconds per frame, over `seconds` after as long again to warm life's caches."""
    import importlib

    from pictoon.editor.expressions import make_life
    from pictoon.protocol.sample import sample_cartoon
    from pictoon.render.lips import LipMotion
    from pictoon.render.pose import Pose
    from pictoon.render.web.server import WebServer
    from serve_fixtures import InProcess

    spent = [0] * len(STAGES)
    restore = []
    for i, (_, module, owner, name) in enumerate(STAGES):
        where = importlib.import_module(module)
        holder = getattr(where, owner) if owner else where
        inner = getattr(holder, name)

        def timed(*args, _inner=inner, _i=i, **kwargs):
            t0 = time.thread_time_ns()
            try:
                return _inner(*args, **kwargs)
            finally:
                spent[_i] += time.thread_time_ns() - t0

        setattr(holder, name, timed)  # the server calls each through its module or class
        restore.append((holder, name, inner))
    try:
        server = WebServer(Pose(sample_cartoon(), life=make_life(None)), bind, LipMotion(0.3, 0.4),
                           port=0)
        with InProcess(server) as running:
            import pictoon  # the tree this process serves (a revision's, under --against)
            site = Path(pictoon.__file__).resolve().parent.parent
            clients = subprocess.Popen([sys.executable, str(client_script(site)),
                                        "pages", running.ws("/ws", size="160"), str(pages),
                                        str(2 * seconds + 4)])
            time.sleep(2.0 + seconds)
            task = Path(f"/proc/self/task/{running._thread.native_id}/stat")
            cpu0, t0, n0 = cpu_of(task), time.monotonic(), server.frames
            before = list(spent)
            time.sleep(seconds)
            cpu, frames = (cpu_of(task) - cpu0) / (time.monotonic() - t0), server.frames - n0
            per = [(b - a) / 1e6 / max(frames, 1) for a, b in zip(before, spent)]
            clients.wait(30)
    finally:
        for holder, name, inner in reversed(restore):
            setattr(holder, name, inner)
    return cpu, frames, per


def cpu_of(stat: Path) -> float:
    """User + system CPU seconds of a process or thread from its /proc stat file."""
    fields = stat.read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def load() -> str:
    """The machine's load averages (1, 5, 15 minutes): the machine is shared."""
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="length of each measurement")
    ap.add_argument("--against", metavar="REV", help="alternate rounds of this tree and REV")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of --against (default 3)")
    ap.add_argument("--lagging", action="store_true",
                    help="only the lagging-page scenario: this tree (and --against REV), "
                         "alternated, with and without one page that cannot keep up")
    ap.add_argument("--stages", nargs=3, metavar=("SECONDS", "ENDPOINT", "OUT"),
                    help=argparse.SUPPRESS)  # a child of --against: stages() as JSON to OUT
    args = ap.parse_args()
    if args.stages:
        cpu, frames, per = stages(args.stages[1], float(args.stages[0]))
        recorded: list[LipFrame] = []
        subscriber_latency(args.stages[1], 8.0, [], recorded)
        talk, quiet = (replay(f, 160)[0] for f in (recorded, silence(recorded)))
        Path(args.stages[2]).write_text(json.dumps({"cpu": cpu, "frames": frames, "per": per,
                                                    "frame": per[0], "talk": talk,
                                                    "quiet": quiet}))
        return
    if args.lagging:
        lagging_rounds(args.against, args.rounds, args.seconds)
        return
    if args.against:
        against(args.against, args.rounds, args.seconds)
        return
    loads = [load()]
    with tempfile.TemporaryDirectory() as tmp:
        wav = speech(Path(tmp))
        bind = endpoint()
        with Daemon(wav, bind, "--loop"), Server(connect=bind) as server:
            time.sleep(4.0)  # the daemon loads its model
            recorded: list[LipFrame] = []
            probe = threading.Thread(target=subscriber_latency, args=(bind, 12.0, [], recorded))
            probe.start()
            cpu0, t0 = cpu_seconds(server.process.pid), time.monotonic()
            time.sleep(args.seconds)
            idle = (cpu_seconds(server.process.pid) - cpu0) / (time.monotonic() - t0)
            probe.join()
            with Browser() as browser:
                one = measure(browser, server, bind, 1, args.seconds)
            # twenty pages drawing at 60 fps take both cores: that browser runs below the
            # server and the daemon (the idle scheduling class), as a streaming machine's would not need to
            with Browser(idle=True) as browser:
                many = measure(browser, server, bind, 20, args.seconds)
            loads.append(load())
        with Daemon(wav, bind, "--loop"):
            time.sleep(4.0)
            work = {size: replay(recorded, size) for size in (512, 160)}
            hot = {size: min(replay(recorded, size, pace=0.0)[0] for _ in range(7))
                   for size in (512, 160)}
            numpy_calls, python_calls = calls_per_frame(recorded, 160)
            whole = whole_face(recorded, 512)
            served = python_pages(bind, args.seconds)
            loop_cpu, loop_frames, per_stage = stages(bind, args.seconds)
            size = int(work[160][1])
            bare = python_pages(bind, args.seconds, [
                sys.executable, str(ROOT / "bench" / "serve_baseline.py"), "bare", bind,
                str(free_port()), str(size)])
    loads.append(load())
    print(f"== pictoon serve, GRID speech looped, {args.seconds:g} s per figure; "
          f"load average (1, 5, 15 min) at the start, after the pages, at the end: "
          + "; ".join(loads))
    print(f"server work per lip frame, in-process, the daemon's {len(recorded)} frames replayed "
          f"40 ms apart (thread CPU): 512 px page {work[512][0]:.2f} ms = "
          f"{2.5 * work[512][0]:.1f} % of a core at 25 fps, 160 px {work[160][0]:.2f} ms; "
          f"messages {work[512][1]:.0f} / {work[160][1]:.0f} bytes on average "
          f"(baseline, the whole face each frame at 512 px: {whole:.2f} ms); in a hot loop "
          f"(least of 7 passes) {hot[512]:.2f} / {hot[160]:.2f} ms; per frame at 160 px "
          f"{numpy_calls:.0f} NumPy calls (functions and array methods) and {python_calls:.0f} "
          f"Python calls")
    print(f"-- no page: server CPU {100 * idle:.1f} % of a core (it is not subscribed)")
    for label, r in (("1 page (512 px)", one), ("20 pages (160 px, browser in the idle class)", many)):
        print(f"-- {label}")
        print("  " + figures("baseline: capture -> Python subscriber", r["base"]))
        print("  " + figures("capture -> applied in the page's DOM ", r["taken"]))
        print("  " + figures("capture -> first animation frame    ", r["drawn"]))
        print(f"  frames applied {r['applied']}, skipped {r['skipped']}")
        print(f"  requestAnimationFrame: min {min(r['fps']):.1f} fps, "
              f"median {np.median(r['fps']):.1f} fps over {len(r['fps'])} page(s)")
        print(f"  server CPU: {100 * r['cpu']:.1f} % of a core")
    print(f"-- 20 Python clients (160 px): server CPU {100 * served:.1f} % of a core "
          f"(baseline, a bare websockets broadcast of {size}-byte messages on the same stream "
          f"to the same clients: {100 * bare:.1f} %)")
    print(f"-- where it goes: the server in-process with 20 Python clients (160 px), life on, "
          f"{loop_frames} lip frames: its loop thread {100 * loop_cpu:.1f} % of a core = "
          f"{1000 * loop_cpu / 25:.2f} ms a frame at 25 fps; thread CPU per lip frame:")
    for (label, *_), ms in zip(STAGES, per_stage):
        print(f"  {label:48s} {ms:.3f} ms")
    print("targets: DOM median <= 15 ms, p99 <= 40 ms; no frame skipped; rAF >= 50 fps; "
          "server < 5 % of a core with 20 pages")


if __name__ == "__main__":
    main()
