"""Prosody benchmark: the pitch tracker's cost and accuracy, and the lip step with and without it.

Run: .venv/bin/python bench/bench_prosody.py [--blocks N]

* cost per 40 ms frame of `Prosody.push` alone (YIN + voicing + accent), on speech;
* the full streaming lip step (`LipSync.push` of one 40 ms block at 48 kHz, tight loop) with the
  tracker and with it replaced by zeros, alternating in the same run so load hits both alike;
* pitch against pYIN (librosa) on espeak-ng voices at set pitches and on the four GRID clips:
  median error on frames both call voiced, voicing agreement, octave errors and jumps
  (`tests/prosody_fixtures.py`, the measure the tests hold to their targets).
Targets: tracker <= 0.2 ms; step with prosody median <= 0.5 ms, p99 <= 2 ms; median error
<= 0.5 semitone, voicing agreement >= 90 %, no octave jumps on GRID.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the targets say
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the reference measure the tests use


class _NoProsody:
    """Stands in for the tracker: the same scalars, all zero, at almost no cost."""

    def push(self, frames, voice, level):
        return np.zeros((len(voice), 3))


def speech(rate: int) -> np.ndarray:
    """The four GRID clips, end to end, at `rate`."""
    from scipy.signal import resample_poly

    from prosody_fixtures import grid_clips

    return np.concatenate([resample_poly(x, rate, r).astype(np.float32)
                           for _, x, r in grid_clips()])


def ms(times: list[float]) -> tuple[float, float]:
    a = np.asarray(times) * 1e3
    return float(np.median(a)), float(np.percentile(a, 99))


def tracker_cost(x16: np.ndarray) -> tuple[float, float]:
    from pictoon.daemon.features import FeatureConfig, FeatureStream
    from pictoon.daemon.prosody import Prosody

    batch = FeatureStream(FeatureConfig(), 16000, samples=True).push(x16)
    times = []
    for _ in range(3):
        pro = Prosody()
        for i in range(len(batch)):
            f, v, lv = batch.samples[i:i + 1], batch.voice[i:i + 1], batch.level[i:i + 1]
            t0 = time.perf_counter()
            pro.push(f, v, lv)
            times.append(time.perf_counter() - t0)
    return ms(times)


def step_costs(x: np.ndarray, rate: int, rounds: int) -> dict[str, tuple[float, float]]:
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync

    model = LipModel.load()
    block = rate // 25
    times: dict[str, list[float]] = {"with prosody": [], "without": []}
    for _ in range(rounds):
        for name in times:
            sync = LipSync(model, rate=rate)
            if name == "without":
                sync.prosody = _NoProsody()
            for i in range(0, len(x) - block + 1, block):
                t0 = time.perf_counter()
                sync.push(x[i:i + block])
                times[name].append(time.perf_counter() - t0)
    return {k: ms(v) for k, v in times.items()}


def accuracy() -> None:
    from prosody_fixtures import compare, espeak_voices, grid_clips, pooled

    for title, clips in (("espeak-ng voices at -p 20/50/80", espeak_voices()),
                         ("GRID, 4 speakers", grid_clips())):
        results = [compare(x, rate) for _, x, rate in clips]
        p = pooled(results)
        print(f"  {title}: median |error| {p.median_error:.3f} semitone over {p.errors.size} "
              f"frames voiced in both (per clip max {max(r.median_error for r in results):.3f}),"
              f" 90th percentile {np.percentile(np.abs(p.errors), 90):.3f}; voicing agreement "
              f"{p.agree / p.frames:.1%} of {p.frames} frames (per clip min "
              f"{min(r.agree / r.frames for r in results):.1%}); octave errors vs pYIN "
              f"{p.octave_errors}, octave jumps {p.jumps}, largest step between voiced frames "
              f"{p.largest_step:.1f} semitones")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=3, help="alternating rounds of the step test")
    args = p.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    x48 = speech(48000)
    med, p99 = tracker_cost(speech(16000))
    print(f"== tracker alone (Prosody.push, one 40 ms frame of GRID speech): median {med:.3f} ms,"
          f" p99 {p99:.3f} ms   target <= 0.2 ms")
    print("== lip step, one 40 ms block at 48 kHz, tight loop, GRID speech "
          f"({args.rounds} alternating rounds)")
    for name, (m, q) in step_costs(x48, 48000, args.rounds).items():
        print(f"  {name:<13} median {m:.3f} ms, p99 {q:.3f} ms   targets <= 0.5 / 2 ms")
    print("== pitch against pYIN (librosa)")
    accuracy()
    return 0


if __name__ == "__main__":
    sys.exit(main())
