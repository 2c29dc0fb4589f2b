"""Soak run for lipsyncd (bounded, not part of the test suite): looped speech into a PulseAudio
virtual microphone for ten minutes, `lipsyncd --mic` on it, one subscriber counting every
frame. Reports the daemon's resident memory at the start and the end, sequence gaps (must be
zero), input samples dropped, and the heartbeat's latency percentiles once a minute.

  .venv/bin/python bench/soak_daemon.py [--minutes 10] [--wav]   (--wav: lipsyncd --wav --loop)
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
BIN = Path(sys.executable).parent
TEXT = ("Now is the time for all good people to come to the aid of the party. She sells sea "
        "shells by the sea shore, and the shells she sells are surely sea shells.")


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--minutes", type=float, default=10.0)
    p.add_argument("--wav", action="store_true", help="a looped file instead of the microphone")
    args = p.parse_args()

    from pictoon.protocol.client import LipSubscriber
    from pictoon.protocol.wire import LipFrame
    from virtual_mic import PulseServer

    with tempfile.TemporaryDirectory(prefix="soak-lipsyncd-") as tmp:
        folder = Path(tmp)
        wav = folder / "speech.wav"
        subprocess.run(["espeak-ng", "-w", str(wav), TEXT], check=True, capture_output=True)
        pulse = PulseServer(folder / "pulse").start()
        address = f"ipc://{folder}/soak.sock"
        source = ["--wav", str(wav), "--loop"] if args.wav else ["--mic"]
        log = open(folder / "daemon.log", "w")
        daemon = subprocess.Popen([str(BIN / "lipsyncd"), *source, "--bind", address],
                                  env=pulse.env, stderr=log)
        done = threading.Event()

        def play() -> None:
            while not done.is_set():
                pulse.play(wav).wait()

        if not args.wav:
            threading.Thread(target=play, daemon=True).start()
        frames = gaps = restarts = 0
        last_seq, status, rss = None, {}, []
        start = time.monotonic()
        next_sample, next_report = start + 30.0, start + 60.0
        print(f"soak: lipsyncd {' '.join(source[:1])} for {args.minutes:g} min "
              f"(pid {daemon.pid}, load {os.getloadavg()[0]:.2f})")
        print("   min   RSS MB    frames  gaps  dropped  latency p50/p99 ms  level dBFS")
        with LipSubscriber(address) as sub:
            while time.monotonic() - start < args.minutes * 60:
                msg = sub.recv(timeout=0.5)
                if isinstance(msg, LipFrame):
                    if last_seq is not None and msg.seq != last_seq + 1:
                        gaps += msg.seq - last_seq - 1
                    last_seq = msg.seq
                    frames += 1
                elif msg is not None:
                    status = msg.info
                now = time.monotonic()
                if now >= next_sample:
                    rss.append((now - start, rss_mb(daemon.pid)))
                    next_sample += 10.0
                if now >= next_report:
                    lat = status.get("latency_ms", {})
                    print(f"  {(now - start) / 60:4.1f}  {rss[-1][1]:7.1f}  {frames:8d}  {gaps:4d}"
                          f"  {status.get('dropped', '?'):>7}  {lat.get('p50', 0):7.2f}/"
                          f"{lat.get('p99', 0):<7.2f}    {status.get('level_dbfs', 0):6.1f}",
                          flush=True)
                    next_report += 60.0
            restarts = sub.restarts
        done.set()
        daemon.send_signal(signal.SIGTERM)
        rc = daemon.wait(10)
        pulse.cleanup()
        log.close()
        errors = [x for x in (folder / "daemon.log").read_text().splitlines()
                  if " ERROR " in x or " WARNING " in x]
    print(f"\nframes received {frames}, sequence gaps {gaps}, publisher restarts {restarts}, "
          f"dropped input samples {status.get('dropped')}, exit code {rc}")
    print(f"RSS at 30 s {rss[0][1]:.1f} MB, at the end {rss[-1][1]:.1f} MB "
          f"(change {rss[-1][1] - rss[0][1]:+.1f} MB over {(rss[-1][0] - rss[0][0]) / 60:.1f} min)")
    print(f"warnings/errors in the daemon's log: {len(errors)}")
    for line in errors[:5]:
        print("  ", line)
    return 0 if gaps == 0 and rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
