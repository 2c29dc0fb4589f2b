"""Rhubarb Lip Sync as a baseline mouth opening: the bar issue 11 sets for pictoon's lips.

Run: .venv/bin/python bench/rhubarb.py [--s1 N] [--recognizers phonetic,pocketSphinx]
(after `make rhubarb`, which puts the official 1.13.0 Linux build in .tools/rhubarb/).

Rhubarb is a benchmark baseline only, never a dependency of pictoon: it is run as a program on a
temporary WAV, and its mouth cues are mapped to an opening per 40 ms frame by the inner-lip gap
of Rhubarb's own reference drawings relative to shape D (`SHAPE_OPENING`), each frame the
time-weighted mean of the cues overlapping it. Scored as bench_lipsync.py scores pictoon:
Pearson r at lag 0 against the opening tracked in the video, on the four other-speaker GRID
clips and on every 10th grid_s1 sentence, beside a volume-driven mouth (log RMS) and ours.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RHUBARB = ROOT / ".tools" / "rhubarb" / "rhubarb"
S1 = ROOT.parent / "shared" / "data" / "grid_s1"
FRAME = 0.04

SHAPE_OPENING = {"X": 0.0, "A": 0.0, "G": 0.0, "F": 0.07, "E": 0.26, "B": 0.35, "C": 0.59,
                 "H": 0.93, "D": 1.0}
"""Inner-lip gap of Rhubarb's reference drawing of each mouth shape, relative to shape D."""

RECOGNIZERS = ("phonetic", "pocketSphinx")


class RhubarbMissing(RuntimeError):
    """The Rhubarb binary is not where `make rhubarb` puts it."""


def rhubarb_available(binary: Path = RHUBARB) -> bool:
    return binary.is_file() and binary.stat().st_mode & 0o111 != 0


def cues_to_opening(cues: list[tuple[float, float, str]], n_frames: int) -> np.ndarray:
    """Mouth cues (start s, end s, shape) → opening per 40 ms frame, (n_frames,): each frame the
    mean of `SHAPE_OPENING` over the cues overlapping it, weighted by the overlap's duration, so
    a frame that is half C and half A is half C's opening. A frame no cue covers is at rest (0)."""
    edges = np.arange(n_frames + 1) * FRAME
    if not cues or n_frames == 0:
        return np.zeros(n_frames)
    start, end = (np.array([c[i] for c in cues], dtype=np.float64) for i in (0, 1))
    value = np.array([SHAPE_OPENING[c[2]] for c in cues])
    overlap = np.clip(np.minimum(end[None, :], edges[1:, None])
                      - np.maximum(start[None, :], edges[:-1, None]), 0.0, None)
    covered = overlap.sum(axis=1)
    return np.divide(overlap @ value, covered, out=np.zeros(n_frames), where=covered > 0)


def rhubarb_cues(audio: np.ndarray, rate: int, recognizer: str = "phonetic",
                 binary: Path = RHUBARB, threads: int = 1) -> list[tuple[float, float, str]]:
    """Rhubarb's mouth cues for mono samples, extended shapes G, H, X on. The WAV is 32-bit
    float, which Rhubarb reads, so decoded audio that overshoots ±1 is not clipped."""
    from scipy.io import wavfile

    if recognizer not in RECOGNIZERS:
        raise ValueError(f"recognizer must be one of {RECOGNIZERS}, got {recognizer!r}")
    if not rhubarb_available(binary):
        raise RhubarbMissing(f"Rhubarb Lip Sync is not installed at {binary}: run `make rhubarb`"
                             " (a benchmark baseline only, not needed by pictoon)")
    with tempfile.TemporaryDirectory(prefix="rhubarb-") as tmp:
        wav = Path(tmp) / "audio.wav"
        wavfile.write(wav, rate, np.asarray(audio, dtype=np.float32))
        out = subprocess.run([str(binary), "-q", "-r", recognizer, "--exportFormat", "json",
                              "--extendedShapes", "GHX", "--threads", str(threads), str(wav)],
                             capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"rhubarb failed ({out.returncode}): {out.stderr.strip()[-500:]}")
    return [(float(c["start"]), float(c["end"]), c["value"])
            for c in json.loads(out.stdout)["mouthCues"]]


def rhubarb_opening(audio: np.ndarray, rate: int, n_frames: int,
                    recognizer: str = "phonetic") -> np.ndarray:
    """Rhubarb's mouth opening per 40 ms frame (relative to shape D) for mono samples."""
    return cues_to_opening(rhubarb_cues(audio, rate, recognizer), n_frames)


def clips(s1_count: int):
    """(set, name, audio, rate, tracked opening) for the four GRID clips (tracked here with dlib,
    as bench_lipsync.grid does) and `s1_count` grid_s1 sentences spread over the corpus."""
    from bench_lipsync import GRID

    from pictoon.commands.train_lips import read_video
    from pictoon.daemon.audio import read_audio
    from pictoon.daemon.lipspace import read_landmarks, tracked_opening
    from pictoon.generator.landmarks import LandmarkDetector

    detector = LandmarkDetector(light=False, dlib_predictor=True)
    for path in sorted(GRID.glob("*.mpg")):
        tr = read_video(path, detector)
        yield "grid", path.stem, tr.audio, tr.rate, tracked_opening(tr.faces)
    names = sorted(p.stem for p in (S1 / "audio").glob("*.flac"))
    for name in names[::max(1, len(names) // s1_count)][:s1_count]:
        audio, rate = read_audio(S1 / "audio" / f"{name}.flac")
        yield "s1", name, audio, rate, tracked_opening(read_landmarks(S1 / "landmarks.npz", name))


def main() -> int:
    from bench_lipsync import log_rms, opening

    from pictoon.daemon.lipspace import lag0_r
    from pictoon.daemon.model import LipModel

    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--s1", type=int, default=100, help="grid_s1 sentences (default 100)")
    p.add_argument("--recognizers", default=",".join(RECOGNIZERS))
    args = p.parse_args()
    if not rhubarb_available():
        print(f"bench/rhubarb.py: Rhubarb Lip Sync is not installed at {RHUBARB}: run "
              "`make rhubarb`", file=sys.stderr)
        return 2
    recognizers = args.recognizers.split(",")
    model = LipModel.load()
    cols = ["ours", "log_rms"] + recognizers
    rows: dict[str, list[dict]] = {"grid": [], "s1": []}
    spent = dict.fromkeys(recognizers, 0.0)
    print(f"r at lag 0 against the tracked opening ({model.model_id}; Rhubarb 1.13.0)")
    print(f"  {'clip':<10}" + "".join(f"{c:>14}" for c in cols))
    for group, name, audio, rate, truth in clips(args.s1):
        n = min(len(truth), len(audio) // round(rate * FRAME))
        row = {"ours": lag0_r(opening(model, audio, rate), truth),
               "log_rms": lag0_r(log_rms(audio, rate, n), truth)}
        for rec in recognizers:
            t0 = time.perf_counter()
            row[rec] = lag0_r(rhubarb_opening(audio, rate, n, rec), truth)
            spent[rec] += time.perf_counter() - t0
        rows[group].append(row)
        if group == "grid" or len(rows["s1"]) % 10 == 1:
            print(f"  {group}/{name:<5}" + "".join(f"{row[c]:>14.3f}" for c in cols), flush=True)
    for group, label in (("grid", "GRID, 4 other speakers"), ("s1", "grid_s1 sentences")):
        if not rows[group]:
            continue
        table = np.array([[r[c] for c in cols] for r in rows[group]])
        print(f"{label} ({len(table)}): mean " + "  ".join(
            f"{c} {v:.3f}" for c, v in zip(cols, np.nanmean(table, axis=0))))
        print(f"{'':>{len(label) + len(str(len(table))) + 4}}median " + "  ".join(
            f"{c} {v:.3f}" for c, v in zip(cols, np.nanmedian(table, axis=0))))
    clips_run = sum(len(v) for v in rows.values())
    print("Rhubarb time per 3 s clip (one thread): " + "  ".join(
        f"{rec} {spent[rec] / max(1, clips_run):.1f} s" for rec in recognizers))
    return 0


if __name__ == "__main__":
    sys.exit(main())
