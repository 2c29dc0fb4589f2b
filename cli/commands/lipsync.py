"""Lip frames from an audio file: JSON lines, Rhubarb mouth cues or a plot.

Reads WAV (any rate, width, channels) or anything ffmpeg reads (mp4, mpg, mp3, ...), and runs
exactly the causal processing the lip-sync daemon runs, so what it prints is what a subscriber
of `lipsyncd` would see for the same audio.

Outputs (any combination; JSON lines on standard output when none is chosen):
  --jsonl          one JSON object per 40 ms frame: t (start, s), open, width, round, voice,
                   points (20 [x, y] pairs in the canonical mouth frame), weights (class
                   posteriors)
  --rhubarb        mouth cues in Rhubarb Lip Sync's TSV (time, shape A-F, X for rest), for
                   Spine, After Effects or Moho pipelines
  --plot OUT.png   waveform, mouth opening and class posteriors over time; with
                   --truth LANDMARKS.npz[:KEY] also the opening tracked in the video (68-point
                   landmarks, one (frames, 68, 2) array, or KEY, by default the audio's stem)
                   and Pearson r between the two

Examples:
  pictoon lipsync talk.wav --jsonl > frames.jsonl
  pictoon lipsync talk.mp4 --rhubarb -o cues.tsv
  pictoon lipsync talk.wav --plot talk.png
  pictoon lipsync grid_s1/audio/bbaf3s.flac --plot p.png --truth grid_s1/landmarks.npz
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def add_arguments(parser) -> None:
    """The options of `pictoon lipsync` on `parser` (its argparse sub-parser)."""
    parser.add_argument("audio", type=Path, help="audio or video file")
    parser.add_argument("--model", type=Path, default=None,
                        help="lip model file (default: the shipped model)")
    parser.add_argument("--jsonl", action="store_true", help="print one JSON object per frame")
    parser.add_argument("--rhubarb", action="store_true",
                        help="print Rhubarb Lip Sync mouth cues (TSV)")
    parser.add_argument("--plot", type=Path, metavar="OUT.png",
                        help="write a plot of the opening and class posteriors")
    parser.add_argument("--truth", metavar="LANDMARKS.npz[:KEY]", default=None,
                        help="with --plot: draw the opening tracked in these landmarks beside "
                             "ours (KEY defaults to the audio file's stem when the archive "
                             "holds several tracks)")
    parser.add_argument("-o", "--out", type=Path, default=None,
                        help="write the JSON lines or cues to this file instead of stdout")
    parser.add_argument("--posterior", choices=("net", "paper"), default=None,
                        help="class posteriors from the model's network ('net', the default when "
                             "it has one) or the paper's eq. 6-7 Gaussians ('paper')")
    parser.add_argument("--lookahead", type=int, default=None, metavar="FRAMES",
                        help="smoothing look-ahead in frames (adds 40 ms latency each; "
                             "default: the model's, as the daemon uses it)")


REST_FRAMES = 3
"""Silence shorter than this many frames inside speech is a closed mouth (A), not rest (X)."""


def rhubarb_shape(scalars: dict[str, float]) -> str:
    """Rhubarb's basic mouth shapes from our scalars: A closed (M B P), B barely open (most
    consonants), C open (EH), D wide open (AA), E slightly rounded (AO), F puckered (OO)."""
    o = scalars["open"]
    if o < 0.03:
        return "A"
    if scalars["round"] > 0.45:
        return "F" if o < 0.12 else "E"
    if o < 0.08:
        return "B"
    return "C" if o < 0.18 else "D"


def rhubarb_cues(frames) -> list[str]:
    """One TSV line per change of shape (time with two decimals, shape), as Rhubarb writes;
    X (rest) where the voice stays off for at least REST_FRAMES frames."""
    silent = np.array([f.scalars["voice"] < 0.5 for f in frames], dtype=bool)
    rest = silent.copy()
    start = None
    for i, s in enumerate(np.r_[silent, False]):
        if s and start is None:
            start = i
        elif not s and start is not None:
            rest[start:i] = i - start >= REST_FRAMES
            start = None
    lines, last = [], None
    for f, r in zip(frames, rest):
        shape = "X" if r else rhubarb_shape(f.scalars)
        if shape != last:
            lines.append(f"{f.t:.2f}\t{shape}")
            last = shape
    if frames and last != "X":
        lines.append(f"{frames[-1].t + frames[-1].duration:.2f}\tX")
    return lines


def read_truth(spec: str, audio: Path) -> np.ndarray:
    """`spec` as `--truth FILE.npz[:KEY]` → the tracked opening per video frame (NaN where no face).
    An archive of many tracks (grid_s1's `landmarks.npz`) is keyed by clip name, so KEY defaults
    to the stem of `audio` there; a single-track file needs none."""
    from pictoon.daemon.lipspace import read_landmarks, tracked_opening

    head, colon, tail = spec.rpartition(":")
    path, key = (Path(head), tail or None) if colon and head.endswith(".npz") else (Path(spec), None)
    return tracked_opening(read_landmarks(path, key, default_key=audio.stem))


def plot(frames, model, samples: np.ndarray, rate: int, path: Path, title: str,
         truth: np.ndarray | None = None) -> None:
    """Plot a run to the PNG `path`: the waveform `samples` at `rate` Hz, the mouth opening of
    `frames` (and of a measured `truth` track (n,), if given) and the `model`'s class posteriors
    over time, under `title`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pictoon.protocol.atomic import atomic_path
    from pictoon.protocol.mouth import lip_scalars

    t = np.array([f.t for f in frames])
    weights = np.array([f.weights for f in frames])
    fig, (ax_w, ax_o, ax_p) = plt.subplots(3, 1, figsize=(11, 6.5), sharex=True,
                                           layout="constrained",
                                           gridspec_kw={"height_ratios": [1, 1.3, 1.3]})
    step = max(1, len(samples) // 20000)
    ax_w.plot(np.arange(0, len(samples), step) / rate, samples[::step], lw=0.4, color="0.3")
    ax_w.set_ylabel("waveform")
    opening = np.array([f.scalars["open"] for f in frames])
    if truth is not None:
        from pictoon.daemon.lipspace import lag0_r

        # NaN (no face) stays a gap in the line
        ax_o.plot(np.arange(len(truth)) * 0.04, truth, color="0.15", lw=1.4,
                  label="tracked in the video (truth)")
        title += f" — r(open, tracked) = {lag0_r(opening, truth):.2f} at lag 0"
    ax_o.plot(t, opening, color="C3", label="open (ours)")
    ax_o.fill_between(t, 0, [f.scalars["voice"] * 0.02 for f in frames], color="C2",
                      alpha=0.4, step="post", label="voice (× 0.02)")
    ax_w.set_title(title)
    ax_o.set_ylabel("mouth opening\n(neutral widths)")
    ax_o.legend(loc="upper right", fontsize=8)
    # classes from most closed (bottom) to most open, each labelled with its opening
    openings = np.array([lip_scalars(m)["open"] for m in model.lip_means])
    order = np.argsort(openings)
    image = ax_p.imshow(weights[:, order].T, aspect="auto", origin="lower",
                        interpolation="nearest", cmap="magma", vmin=0, vmax=1,
                        extent=(0, t[-1] + 0.04 if len(t) else 1, -0.5, len(order) - 0.5))
    ax_p.set_yticks(range(len(order)), [f"{openings[i]:.2f}" for i in order], fontsize=6)
    ax_p.set_ylabel("class posterior\n(by class opening)")
    ax_p.set_xlabel("time (s)")
    fig.colorbar(image, ax=ax_p, fraction=0.02, pad=0.01)
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


def run(args) -> int:
    """Run `pictoon lipsync` with the parsed `args`; returns the exit code."""
    from pictoon.daemon.audio import read_audio
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync
    from pictoon.protocol.atomic import write_atomic
    from pictoon.protocol.errors import PictoonError

    if args.truth and not args.plot:
        raise PictoonError("--truth needs --plot OUT.png")
    model = LipModel.load(args.model)
    samples, rate = read_audio(args.audio)
    truth = read_truth(args.truth, args.audio) if args.truth else None
    sync = LipSync(model, rate=rate, lookahead=args.lookahead, posterior=args.posterior)
    frames = sync.push(samples) + sync.flush()
    want_jsonl = args.jsonl or not (args.rhubarb or args.plot)
    lines = []
    if want_jsonl:
        lines += [json.dumps(f.to_json(), separators=(",", ":")) for f in frames]
    if args.rhubarb:
        lines += rhubarb_cues(frames)
    if args.plot:
        plot(frames, model, samples, rate, args.plot, f"{args.audio.name} — {model.model_id}",
             truth)
    if lines:
        text = "\n".join(lines) + "\n"
        if args.out:
            write_atomic(args.out, text)
        else:
            sys.stdout.write(text)
    return 0
