"""Life's measures over several seeds: 60 s of `pictoon animate` each (the sample cartoon saying
the demo sentence with pauses, an accent schedule standing in for the daemon's prosody until it
sends its own), measured on the posed cartoons the animator renders; and what life costs a
frame.

    .venv/bin/python bench/bench_life.py [--seeds 5]

Prints blinks per minute, blink lengths (a second run of each seed at 100 fps), the head's
largest tilt and shift, Pearson r of the nod and of the brows with the accent, and the pose's
time per frame with life and with --still.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the measuring helpers the tests use

from life_fixtures import Watched, accent_schedule, long_speech  # noqa: E402
from pictoon.animate import animate, lip_track  # noqa: E402
from pictoon.editor.expressions import make_life  # noqa: E402
from pictoon.protocol.sample import sample_cartoon  # noqa: E402
from pictoon.render.pose import Pose  # noqa: E402


def run(cartoon, wav: Path, track, seed: int, fps: float, folder: Path) -> Watched:
    watched = Watched(cartoon)
    animate(cartoon, wav, folder, size=16, fps=fps, track=track, progress=False,
            life=make_life(seed), watch=watched)
    return watched


def lengths(watched: Watched, fps: float) -> tuple[np.ndarray, int]:
    """Each blink's length (seconds), and how many came right after another (a double)."""
    closed = np.array([max(g) < 1.0 - 1e-6 for g in watched.gaps]).astype(int)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], closed, [0]])))
    starts, ends = edges[::2], edges[1::2]
    doubles = int((starts[1:] - ends[:-1] < 0.3 * fps).sum())
    return (ends - starts) / fps, doubles


def pose_ms(cartoon, track, life) -> float:
    pose = Pose(cartoon, life=life)
    start = time.perf_counter()
    for k, (t, scalars) in enumerate(zip(track.times[:250], track.scalars)):
        pose.feed(t, scalars)
        pose.pose(t, track.points[k])
    return (time.perf_counter() - start) / 250 * 1000


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    cartoon = sample_cartoon()
    with tempfile.TemporaryDirectory() as tmp:
        wav = long_speech(Path(tmp) / "speech.wav")
        track = accent_schedule(lip_track(wav))
        rates, lens, tilts, shifts, rs, brs, doubles = [], [], [], [], [], [], 0
        for seed in range(args.seeds):
            w = run(cartoon, wav, track, seed, 25, Path(tmp) / f"a{seed}")
            rates.append(len(w.blinks()) * 60.0 / (len(w.t) / 25))
            accent = np.array([track.scalars[min(round(t / 0.04), len(track.scalars) - 1)]
                               ["accent"] for t in w.t])
            shift = np.array(w.shift)
            tilts.append(np.abs(w.tilt).max())
            shifts.append(np.linalg.norm(shift, axis=1).max())
            rs.append(np.corrcoef(shift[:, 1], accent)[0, 1])
            brs.append(np.corrcoef(w.brow, accent)[0, 1])
            fast = run(cartoon, wav, track, seed, 100, Path(tmp) / f"b{seed}")
            more, twice = lengths(fast, 100)
            lens.extend(more)
            doubles += twice
            print(f"seed {seed}: {rates[-1]:.1f} blinks/min, |tilt| <= {tilts[-1]:.2f} deg, "
                  f"|shift| <= {100 * shifts[-1]:.2f} % face height, r(nod, accent) "
                  f"{rs[-1]:.2f}, r(brows, accent) {brs[-1]:.2f}", flush=True)
        alive, still = pose_ms(cartoon, track, make_life(0)), pose_ms(cartoon, track, None)
    lens = np.array(lens)
    print(f"blinks per minute: {min(rates):.1f}-{max(rates):.1f} (mean {np.mean(rates):.1f}; "
          f"target 10-25)")
    print(f"blink lengths at 100 fps: {1000 * lens.min():.0f}-{1000 * lens.max():.0f} ms, "
          f"median {1000 * np.median(lens):.0f} ms over {len(lens)} blinks (target 100-300); "
          f"{doubles} double blinks")
    print(f"head: |tilt| <= {max(tilts):.2f} deg (<= 4), |shift| <= {100 * max(shifts):.2f} % "
          f"of the face height (<= 3)")
    print(f"r(nod, accent) {min(rs):.2f}-{max(rs):.2f}; r(brows, accent) "
          f"{min(brs):.2f}-{max(brs):.2f}")
    print(f"pose per frame: {alive:.2f} ms with life, {still:.2f} ms still")
    return 0


if __name__ == "__main__":
    sys.exit(main())
