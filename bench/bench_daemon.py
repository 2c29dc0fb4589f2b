"""Benchmarks for lipsyncd: latency on the real microphone path, delivery to a subscriber,
fan-out to 100 subscribers, and how fast it stops. Prints figures and ratios against
baselines measured in the same run.

  .venv/bin/python bench/bench_daemon.py [--seconds 30] [--fanout-seconds 60] [--subscribers 100]
      [--parts latency,against,fanout,stop] [--against REV] [--rounds 3]

1. Processing latency: the daemon's own worker (the code `lipsyncd --mic` runs) on a PulseAudio
   virtual microphone fed with speech; per frame, from the capture of the last sample of the
   40 ms block that completed it (the PortAudio callback) to the message leaving the socket.
   Baseline: the lip model's step alone (inside that latency).
1b. The same latency against an earlier revision (`--against`, default the commit before prosody
   joined the step): both trees exported and pip-installed into a temporary folder, each run in
   a child process with its install first on PYTHONPATH, runs alternated on one virtual
   microphone; medians and p99 side by side, and their ratio.
2. Delivery: from the send to receipt in a subscriber in another process, joined by sequence
   number. Baseline: bare pyzmq PUB → SUB of messages of the same size at the same rate.
3. Fan-out: `lipsyncd --wav --loop` (real time) to N subscriber sockets in two processes for a
   minute: frames each got, gaps, and the daemon's CPU time. Baseline: the same with one.
4. Stop: SIGTERM → exit, five times.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from revisions import export

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the PulseAudio virtual microphone the tests use
BIN = Path(sys.executable).parent
TEXT = ("The quick brown fox jumps over the lazy dog. Peter Piper picked a peck of pickled "
        "peppers, and then we sat down for a while, and talked about the weather.")


def pct(values, scale=1000.0) -> str:
    v = np.asarray(values, float) * scale
    return f"median {np.median(v):6.3f}  p99 {np.percentile(v, 99):6.3f}  max {v.max():7.3f} ms"


def speech(folder: Path) -> Path:
    out = folder / "speech.wav"
    subprocess.run(["espeak-ng", "-w", str(out), TEXT], check=True, capture_output=True)
    return out


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


# -- subscribers in other processes --------------------------------------------------------

def receive_seqs(address: str, stop, queue) -> None:
    """Receipt time of every lip frame, by sequence number, until `stop` is set."""
    from pictoon.protocol.client import LipSubscriber
    from pictoon.protocol.wire import LipFrame

    got = {}
    with LipSubscriber(address, status=False) as sub:
        while not stop.is_set():
            msg = sub.recv(timeout=0.2)
            if isinstance(msg, LipFrame):
                got[msg.seq] = time.time()
    queue.put(got)


def receive_many(address: str, n: int, seconds: float, queue) -> None:
    """n SUB sockets on one poller; per socket: frames received and sequence gaps."""
    import zmq

    from pictoon.protocol.wire import TOPIC_LIP, decode

    ctx = zmq.Context()
    poller, socks = zmq.Poller(), []
    for _ in range(n):
        s = ctx.socket(zmq.SUB)
        s.setsockopt(zmq.SUBSCRIBE, TOPIC_LIP)
        s.setsockopt(zmq.RCVHWM, 1000)
        s.connect(address)
        poller.register(s, zmq.POLLIN)
        socks.append(s)
    seqs: list[list[int]] = [[] for _ in range(n)]
    index = {s: i for i, s in enumerate(socks)}
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        for s, _ in poller.poll(100):
            while True:
                try:
                    data = s.recv(zmq.NOBLOCK)
                except zmq.Again:
                    break
                seqs[index[s]].append(decode(data).seq)
    queue.put([(len(q), q[0] if q else -1, q[-1] if q else -1,
                sum(b - a - 1 for a, b in zip(q, q[1:]))) for q in seqs])
    for s in socks:
        s.close(linger=0)
    ctx.term()


# -- 1 + 2: latency on the microphone path ------------------------------------------------

class MicRun:
    """The daemon's own worker (what `lipsyncd --mic` runs) on the virtual microphone.

    Built from whichever `pictoon` is importable, so the same code measures this tree and, in a
    child process with another revision's install first on PYTHONPATH, that revision: only
    the classes both share (MicSource, SampleRing, LipSync, StreamPublisher, Worker) are used.
    """

    def __init__(self, folder: Path, rate: int | None, publisher=None):
        from pictoon.daemon import sources
        from pictoon.daemon.lipsyncd import Worker
        from pictoon.daemon.model import LipModel
        from pictoon.daemon.publishers import Percentiles, StreamPublisher
        from pictoon.daemon.ring import SampleRing
        from pictoon.daemon.stream import LipSync

        sources._sounddevice()._terminate()  # a fresh PortAudio that sees this run's server
        sources._sounddevice()._initialize()
        self.source = sources.MicSource(None, rate)
        self.lipsync = LipSync(LipModel.load(), self.source.rate)
        self.pub = (publisher or StreamPublisher)(f"ipc://{folder}/latency.sock",
                                                  model_id=self.lipsync.model_id)
        self.worker = Worker(self.source, SampleRing(self.source.rate * 10), self.lipsync,
                             self.pub)
        self.worker.latency, self.worker.model_time = Percentiles(10 ** 6), Percentiles(10 ** 6)

    def run(self, play, seconds: float) -> tuple[list[float], list[float]]:
        """Speech played (`play(wav)` → a process) for `seconds` after a second's warm-up:
        (capture → sent, lip model step) per frame, in seconds."""
        self.source.start(self.worker.ring)
        thread = threading.Thread(target=self.worker.run)
        thread.start()
        time.sleep(1.0)
        # counted, not cleared: the worker's heartbeat reads these in its own thread
        skip = len(self.worker.latency.values), len(self.worker.model_time.values)
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            play().wait()
        self.worker.stop.set()
        thread.join()
        self.source.stop()
        return (list(self.worker.latency.values)[skip[0]:],
                list(self.worker.model_time.values)[skip[1]:])


def bench_latency(folder: Path, wav: Path, seconds: float, rate: int | None) -> None:
    from virtual_mic import PulseServer

    pulse = PulseServer(folder / "pulse").start()
    os.environ.update(pulse.env)  # before PortAudio starts, so that it finds this server
    from pictoon.daemon.publishers import StreamPublisher

    sent: dict[int, float] = {}

    class Recording(StreamPublisher):
        def send(self, frame):  # delivery is timed from just before the hand-off to ZeroMQ
            seq, before = self.seq, time.time()
            t = super().send(frame)
            sent[seq] = before
            return t

    mic = MicRun(folder, rate, Recording)
    ctx = mp.get_context("spawn")
    queue, stop = ctx.Queue(), ctx.Event()
    sub = ctx.Process(target=receive_seqs, args=(f"ipc://{folder}/latency.sock", stop, queue))
    sub.start()
    time.sleep(2.0)
    lat, model = mic.run(lambda: pulse.play(wav), seconds)
    time.sleep(0.5)
    stop.set()
    got = queue.get(timeout=30)
    sub.join()
    mic.pub.close()
    pulse.cleanup()

    how = "the device's own rate" if rate is None else "PulseAudio resampling"
    print(f"\n== 1. processing latency, mic path: PulseAudio → PortAudio at {mic.source.rate} Hz "
          f"({how}), {len(lat)} frames")
    print(f"  capture → sent        {pct(lat)}")
    print(f"  of which lip model    {pct(model)}")
    print(f"  daemon's own share    median {1000 * (np.median(lat) - np.median(model)):.3f} ms")
    delivery = [got[s] - sent[s] for s in got if s in sent]
    missing = sum(1 for s in sent if s not in got and s >= min(got, default=0))
    print(f"\n== 2. delivery to a subscriber in another process (ipc://, {len(delivery)} frames, "
          f"{missing} missing after its first)")
    print(f"  sent → received       {pct(delivery)}")
    baseline = bare_zmq(folder, 25.0, 10.0, 300)
    print(f"  baseline bare pyzmq   {pct(baseline)}")
    print(f"  ratio (p99)           {np.percentile(delivery, 99) / np.percentile(baseline, 99):.2f}")
    lipsync = mic.lipsync
    k = lipsync.kernel[::-1]  # newest frame first: offsets 0, 1, 2… frames in the past
    delay = float(np.dot(np.arange(len(k)) - lipsync.lookahead, k)) * 40
    print(f"\n== algorithmic latency: a frame is published once its 40 ms of audio are complete "
          f"(its centre is 20 ms old); the causal smoothing adds a group delay of {delay:.1f} ms "
          f"(look-ahead {lipsync.lookahead} frames) → {20 + delay:.1f} ms from the frame centre, "
          f"{40 + delay:.1f} ms from its start")


# -- 1b: the same latency against an earlier revision, runs alternated ----------------------

def child_latency(folder: Path, wav: Path, seconds: float, rate: int | None, out: Path) -> None:
    """In a child process (PYTHONPATH: one revision's install; environment: the parent's
    PulseAudio server): one MicRun, its figures to `out` as JSON."""
    import pictoon.daemon.stream as stream
    from virtual_mic import PulseServer

    pulse = PulseServer(folder / "pulse")  # the running server's client side: env and play
    mic = MicRun(folder, rate)
    lat, model = mic.run(lambda: pulse.play(wav), seconds)
    mic.pub.close()
    out.write_text(json.dumps({"latency": lat, "model": model, "rate": mic.source.rate,
                               "module": stream.__file__}))


def bench_against(folder: Path, wav: Path, rev: str, seconds: float, rounds: int,
                  rates: list[int | None]) -> None:
    """Alternate (ABBA) runs of this tree's and `rev`'s worker on one virtual microphone and
    print both side by side: "latency unchanged" measured in one run, not against old docs."""
    from virtual_mic import PulseServer

    trees = {}
    for label, r in (("this tree", None), (rev, rev)):
        dest = folder / ("new" if r is None else "old")
        trees[label] = (export(r, dest), dest / "site")
    pulse = PulseServer(folder / "pulse").start()
    print(f"\n== 1b. capture → sent against {rev}, {rounds} rounds of {seconds:.0f} s, runs "
          f"alternated (old/new, then new/old); load {os.getloadavg()[0]:.2f}")
    for label, (what, _) in trees.items():
        print(f"  {label:<10} {what}")
    try:
        for rate in rates:
            runs: dict[str, list[dict]] = {label: [] for label in trees}
            for i in range(rounds):
                order = list(trees) if i % 2 else list(trees)[::-1]
                for label in order:
                    out = folder / f"run-{label.replace(' ', '_').replace('^', '_')}.json"
                    env = {**pulse.env, "PYTHONPATH": str(trees[label][1]),
                           "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
                    subprocess.run([sys.executable, __file__, "--child", str(folder), str(wav),
                                    str(seconds), str(rate or 0), str(out)], env=env, check=True)
                    runs[label].append(json.loads(out.read_text()))
            print_against(runs, rate)
    finally:
        pulse.cleanup()


def print_against(runs: dict[str, list[dict]], rate: int | None) -> None:
    device = next(iter(runs.values()))[0]["rate"]
    how = "the device's own rate" if rate is None else "PulseAudio resampling"
    print(f"\n  at {device} Hz ({how}); pooled over the runs, in ms (per-run medians in brackets)")
    pooled = {}
    for label, rs in runs.items():
        lat = np.concatenate([r["latency"] for r in rs])
        model = np.concatenate([r["model"] for r in rs])
        pooled[label] = (lat, model)
        per_run = ", ".join(f"{1000 * np.median(r['latency']):.2f}" for r in rs)
        print(f"  {label:<10} capture → sent {pct(lat)} ({per_run}; {lat.size} frames)")
        print(f"  {'':<10} of which lip model  {pct(model)}")
    (new_lat, new_model), (old_lat, old_model) = pooled.values()
    print(f"  ratio this tree / old: capture → sent median "
          f"{np.median(new_lat) / np.median(old_lat):.2f}, p99 "
          f"{np.percentile(new_lat, 99) / np.percentile(old_lat, 99):.2f}; lip model median "
          f"{np.median(new_model) / np.median(old_model):.2f}", flush=True)


def bare_zmq(folder: Path, fps: float, seconds: float, size: int) -> list[float]:
    """Bare PUB → SUB in another process: the floor for delivery latency."""
    import zmq

    address = f"ipc://{folder}/bare.sock"
    ctx = zmq.Context.instance()
    pub = ctx.socket(zmq.PUB)
    pub.bind(address)
    queue = mp.get_context("spawn").Queue()
    proc = mp.get_context("spawn").Process(target=bare_sub, args=(address, seconds + 3, queue))
    proc.start()
    time.sleep(1.5)
    sent = {}
    pad = bytes(size - 12)
    for seq in range(int(fps * seconds)):
        sent[seq] = time.time()
        pub.send(b"plip" + seq.to_bytes(8, "little") + pad)
        time.sleep(1 / fps)
    got = queue.get(timeout=30)
    proc.join()
    pub.close(linger=0)
    return [got[s] - sent[s] for s in got]


def bare_sub(address: str, seconds: float, queue) -> None:
    import zmq

    s = zmq.Context.instance().socket(zmq.SUB)
    s.setsockopt(zmq.SUBSCRIBE, b"plip")
    s.connect(address)
    got, deadline = {}, time.monotonic() + seconds
    while time.monotonic() < deadline:
        if s.poll(100):
            data = s.recv()
            got[int.from_bytes(data[4:12], "little")] = time.time()
    queue.put(got)


# -- 3: fan-out -------------------------------------------------------------------------

def fanout(folder: Path, wav: Path, n: int, seconds: float) -> tuple[float, list]:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    ctx = mp.get_context("spawn")
    queues, procs = [], []
    for part in (n - n // 2, n // 2):
        if part:
            q = ctx.Queue()
            p = ctx.Process(target=receive_many, args=(address, part, seconds + 4, q))
            p.start()
            queues.append(q)
            procs.append(p)
    time.sleep(1.0)
    daemon = subprocess.Popen([str(BIN / "lipsyncd"), "--wav", str(wav), "--loop", "-q",
                               "--bind", address], stderr=subprocess.PIPE)
    time.sleep(2.0)  # start-up (imports, model) is not the steady state
    cpu0, t0 = cpu_seconds(daemon.pid), time.monotonic()
    time.sleep(seconds)
    cpu = (cpu_seconds(daemon.pid) - cpu0) / (time.monotonic() - t0)
    daemon.send_signal(signal.SIGTERM)
    daemon.wait(10)
    results = [r for q in queues for r in q.get(timeout=30)]
    for p in procs:
        p.join()
    return cpu, results


def bench_fanout(folder: Path, wav: Path, n: int, seconds: float) -> None:
    base_cpu, _ = fanout(folder, wav, 1, min(seconds, 20.0))
    cpu, results = fanout(folder, wav, n, seconds)
    counts = np.array([r[0] for r in results])
    gaps = sum(r[3] for r in results)
    first = max(r[1] for r in results)  # the span every subscriber was there for
    last = min(r[2] for r in results)
    whole = all(r[1] <= first and r[2] >= last and r[3] == 0 for r in results)
    print(f"\n== 3. fan-out: {n} subscribers (tcp://, two processes), {seconds:.0f} s at 25 fps")
    print(f"  frames per subscriber min {counts.min()}  max {counts.max()}  "
          f"(published {max(r[2] for r in results) + 1}); sequence gaps in all: {gaps}")
    print(f"  every subscriber holds every frame of seq {first}…{last}: {'yes' if whole else 'NO'}")
    print(f"  daemon CPU            {100 * cpu:.1f}% of one core "
          f"(baseline with 1 subscriber {100 * base_cpu:.1f}%, ratio {cpu / base_cpu:.2f})")


# -- 4: stopping ------------------------------------------------------------------------

def bench_stop(folder: Path, wav: Path) -> None:
    times = []
    for i in range(5):
        d = subprocess.Popen([str(BIN / "lipsyncd"), "--wav", str(wav), "--loop", "-q",
                              "--bind", f"ipc://{folder}/stop{i}.sock"], stderr=subprocess.PIPE)
        time.sleep(2.5)
        t = time.monotonic()
        d.send_signal(signal.SIGTERM if i % 2 else signal.SIGINT)
        rc = d.wait(10)
        times.append(time.monotonic() - t)
        assert rc == 0, d.stderr.read()
    print(f"\n== 4. SIGINT/SIGTERM → exit: {pct(times)}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=30.0, help="latency run (default 30)")
    p.add_argument("--fanout-seconds", type=float, default=60.0, help="fan-out run (default 60)")
    p.add_argument("--subscribers", type=int, default=100)
    p.add_argument("--parts", default="latency,against,fanout,stop",
                   help="which benchmarks to run (default all: latency,against,fanout,stop)")
    p.add_argument("--against", default="c7f6618^", metavar="REV",
                   help="the revision the 'against' part compares with (default c7f6618^, "
                        "the commit before prosody joined the lip step)")
    p.add_argument("--rounds", type=int, default=3,
                   help="'against': rounds, each one run of either tree (default 3)")
    p.add_argument("--against-rates", default="device,16000",
                   help="'against': capture rates, 'device' for the device's own (default "
                        "device,16000)")
    if sys.argv[1:2] == ["--child"]:  # one run of `against`, in the revision's environment
        folder, wav, seconds, rate, out = sys.argv[2:7]
        child_latency(Path(folder), Path(wav), float(seconds), int(rate) or None, Path(out))
        return 0
    args = p.parse_args()
    parts = set(args.parts.split(","))
    print(f"lipsyncd benchmarks on {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory(prefix="bench-lipsyncd-") as tmp:
        folder = Path(tmp)
        wav = speech(folder)
        if "latency" in parts:
            bench_latency(folder, wav, args.seconds, None)
            bench_latency(folder, wav, args.seconds, 16000)
        if "against" in parts:
            rates = [None if r == "device" else int(r) for r in args.against_rates.split(",")]
            bench_against(folder, wav, args.against, args.seconds, args.rounds, rates)
        if "fanout" in parts:
            bench_fanout(folder, wav, args.subscribers, args.fanout_seconds)
        if "stop" in parts:
            bench_stop(folder, wav)
    return 0


if __name__ == "__main__":
    sys.exit(main())
