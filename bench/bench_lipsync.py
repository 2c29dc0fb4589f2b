"""Lip-sync benchmark: real speech (GRID), held-out languages, silence, speed.

Run: .venv/bin/python bench/bench_lipsync.py [--model M] [--quick]

* GRID: Pearson r between our `open` and the mouth opening tracked (dlib) in the video, for the
  four shared clips, against a volume-driven mouth (log RMS per 40 ms frame) on the same frames.
  The default model never trained on GRID. Also leave-one-out adaptation (`train-lips --video`
  on three clips, tested on the fourth). Then where r is lost: r inside each sentence (first to
  last sound), and the best whole-clip r of a perfect mouth that rests shut outside it.
* Languages: lip error (RMS distance of the 20 canonical points, neutral mouth widths) on espeak
  speech in languages the model never trained on, over the error in languages it trained on.
* Silence: share of frames with open < 0.05 for digital silence and −40 dBFS noises.
* Speed, one core: offline real-time factor; per-frame streaming step (40 ms blocks) median/p99,
  in a tight loop and "cold" (one block every 40 ms, as the daemon calls it: caches and CPU
  have gone cold between frames; the tight loop is the baseline), at 16, 44.1 and 48 kHz.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the target says
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
GRID = ROOT.parent / "shared" / "data" / "grid"


def opening(model, audio, rate) -> np.ndarray:
    from pictoon.daemon.stream import LipSync
    sync = LipSync(model, rate=rate)
    return np.array([f.scalars["open"] for f in sync.push(audio) + sync.flush()])


def log_rms(audio, rate, n) -> np.ndarray:
    hop = round(rate * 0.04)
    frames = audio[:n * hop].reshape(n, hop).astype(np.float64)
    return np.log(np.sqrt((frames ** 2).mean(axis=1)) + 1e-5)


def speech_span(level: np.ndarray, below: float = 20.0) -> slice:
    """Frames from the first to the last one within `below` dB of the clip's loudest frame (by
    `log_rms` level): where the sentence is, found from the audio alone (offline analysis)."""
    db = 20 * level / np.log(10)
    loud = np.flatnonzero(db > db.max() - below)
    return slice(int(loud[0]), int(loud[-1]) + 1)


def grid(model) -> dict:
    from pictoon.commands.train_lips import read_video, video_pairs
    from pictoon.daemon.lipspace import canonical_track, inner_gap
    from pictoon.daemon.train import fit_audio
    from pictoon.generator.landmarks import LandmarkDetector

    detector = LandmarkDetector()
    tracks = {p.stem: read_video(p, detector) for p in sorted(GRID.glob("*.mpg"))}
    rows = {}
    for name, tr in tracks.items():
        tracked = inner_gap(canonical_track(tr.faces))
        n = min(len(tracked), len(tr.audio) // round(tr.rate * 0.04))
        others = [t for k, t in tracks.items() if k != name]
        adapted = fit_audio(model, video_pairs(others, model.features), relevance=16.0)
        r = lambda x: float(np.corrcoef(x[:n], tracked[:n])[0, 1])  # noqa: E731
        ours, level = opening(model, tr.audio, tr.rate), log_rms(tr.audio, tr.rate, n)
        span = speech_span(level)
        inside = lambda x: float(np.corrcoef(x[span], tracked[span])[0, 1])  # noqa: E731
        # the best any mouth that is shut outside the sentence can score: perfect inside it
        perfect = np.zeros(n)
        perfect[span] = tracked[span]
        rows[name] = {"ours": r(ours), "log_rms": r(level),
                      "ours_in_speech": inside(ours[:n]), "log_rms_in_speech": inside(level),
                      "shut_outside_ceiling": r(perfect), "span": span,
                      "adapted_loo": r(opening(adapted, tr.audio, tr.rate)),
                      "faces": int(tr.found.sum()), "frames": len(tr.faces),
                      "tracked": tracked[:n], "open": ours[:n], "level": level}
    return rows


def figures(model, rows: dict, folder: Path) -> None:
    """The basic lip shapes, and our opening against the tracked one on the GRID clips."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pictoon.daemon.lipspace import lip_measures
    from pictoon.protocol.mouth import NEUTRAL_LIP, OUTER_LOWER, OUTER_UPPER

    folder.mkdir(parents=True, exist_ok=True)
    order = np.argsort(lip_measures(model.lip_means)["open"])
    fig, axes = plt.subplots(1, len(order), figsize=(1.3 * len(order), 1.9), layout="constrained")
    for ax, k in zip(np.atleast_1d(axes), order):
        for lip, style in ((NEUTRAL_LIP, dict(color="0.8", lw=1)), (model.lip_means[k],
                                                                     dict(color="C3", lw=1.6))):
            for ring in (list(OUTER_UPPER) + list(OUTER_LOWER)[1:], list(range(12, 20)) + [12]):
                ax.plot(lip[ring, 0], lip[ring, 1], **style)
        ax.set_title(f"π={model.priors[k]:.2f}", fontsize=8)
        ax.set_xlim(-0.65, 0.65)
        ax.set_ylim(0.55, -0.4)
        ax.set_aspect("equal")
        ax.axis("off")
    fig.suptitle(f"{model.n_classes} basic lip shapes (MDL), most closed to most open; grey: "
                 "neutral", fontsize=9)
    fig.savefig(folder / "lipsync-shapes.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(len(rows), 1, figsize=(9, 1.8 * len(rows)), sharex=True,
                             layout="constrained")
    for ax, (name, row) in zip(np.atleast_1d(axes), rows.items()):
        t = np.arange(len(row["tracked"])) * 0.04
        ax.plot(t, row["tracked"], color="0.2", label="tracked in the video")
        ax.plot(t[:len(row["open"])], row["open"], color="C3", label="ours (causal)")
        lr = row["level"]
        ax.plot(t[:len(lr)], (lr - lr.min()) / np.ptp(lr) * row["tracked"].max(), color="C0",
                alpha=0.5, lw=0.9, label="log RMS (scaled)")
        sp = row["span"]
        for a, b in ((0, sp.start), (sp.stop, len(t))):
            if b > a:
                ax.axvspan(t[a] - 0.02, t[b - 1] + 0.02, color="0.9", zorder=0)
        ax.set_title(f"{name}: r ours {row['ours']:.2f}, log RMS {row['log_rms']:.2f}; inside "
                     f"the sentence ours {row['ours_in_speech']:.2f}, log RMS "
                     f"{row['log_rms_in_speech']:.2f} (grey: before/after it)", fontsize=9)
        ax.set_ylabel("opening")
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time (s)")
    fig.savefig(folder / "lipsync-grid.png", dpi=100)
    plt.close(fig)


def languages(model, renditions: int) -> dict:
    from pictoon.daemon.articulation import ShapeBank
    from pictoon.daemon.espeak_recipe import TRACKS, CorpusRecipe, build_corpus
    from pictoon.daemon.corpus import HELD_OUT_LANGUAGES
    from pictoon.daemon.lipspace import load_tracks
    from pictoon.daemon.stream import LipSync

    trained = tuple(model.meta["corpus"]["languages"])
    held = tuple(lang for lang in HELD_OUT_LANGUAGES if lang not in trained)
    bank = ShapeBank(np.vstack(load_tracks(TRACKS)))
    recipe = CorpusRecipe(languages=trained[:4] + held, renditions=renditions, seed=12345)
    errors: dict[str, list[float]] = {}
    for clip in build_corpus(recipe, bank, model.features):
        sync = LipSync(model, rate=clip.rate)
        points = np.array([f.points for f in sync.push(clip.audio)])
        n = min(len(points), len(clip.lips))
        err = float(np.sqrt(((points[:n] - clip.lips[:n]) ** 2).sum(axis=-1).mean()))
        errors.setdefault(clip.language, []).append(err)
    mean = {k: float(np.mean(v)) for k, v in errors.items()}
    seen = float(np.mean([mean[k] for k in trained[:4]]))
    unseen = float(np.mean([mean[k] for k in held]))
    return {"per_language": mean, "trained": seen, "held_out": unseen, "ratio": unseen / seen,
            "held_out_languages": held, "trained_languages": trained[:4]}


def silence(model) -> dict:
    from pictoon.daemon.corpus import noise
    from pictoon.daemon.stream import LipSync

    rate, seconds = 48000, 20
    rng = np.random.default_rng(0)
    t = np.arange(rate * seconds) / rate
    cases = {"digital silence": np.zeros(rate * seconds),
             "white noise -40 dBFS": noise(rate * seconds, np.random.default_rng(1)) * 0.01,
             "-40 dBFS noise, coloured": noise(rate * seconds, rng) * 0.01,
             "50 Hz hum -40 dBFS": 0.01 * np.sqrt(2) * np.sin(2 * np.pi * 50 * t),
             "DC offset 0.3": np.full(rate * seconds, 0.3)}
    out = {}
    for name, x in cases.items():
        sync = LipSync(model, rate=rate)
        block = rate // 25
        frames = []
        for i in range(0, len(x), block):
            frames += sync.push(x[i:i + block].astype(np.float32))
        out[name] = float(np.mean([f.scalars["open"] < 0.05 for f in frames]))
    return out


def speed(model) -> dict:
    from pictoon.daemon.stream import LipSync
    from pictoon.daemon.features import FeatureStream

    rng = np.random.default_rng(0)
    seconds = 120
    out = {}
    for rate in (48000, 16000):
        x = (rng.standard_normal(rate * seconds) * 0.05).astype(np.float32)
        x *= (np.sin(np.arange(x.size) / rate * 2 * np.pi * 2) > 0)  # talk-pause pattern
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            sync = LipSync(model, rate=rate)
            sync.push(x)
            sync.flush()
            best = min(best, time.perf_counter() - t0)
        t0 = time.perf_counter()
        log_rms(x, rate, len(x) // round(rate * 0.04))
        base = time.perf_counter() - t0
        feat = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            FeatureStream(model.features, rate).push(x)
            feat = min(feat, time.perf_counter() - t0)
        out[f"offline_x_realtime_{rate // 1000}k"] = seconds / best
        out[f"log_rms_x_realtime_{rate // 1000}k"] = seconds / base
        out[f"features_share_{rate // 1000}k"] = feat / best
    rate = 48000
    x = (rng.standard_normal(rate * 60) * 0.05).astype(np.float32)
    sync = LipSync(model, rate=rate)
    block = rate // 25
    steps = []
    for i in range(0, len(x), block):
        t0 = time.perf_counter()
        sync.push(x[i:i + block])
        steps.append(time.perf_counter() - t0)
    steps = np.array(steps[25:]) * 1e3
    out["step_median_ms"] = float(np.median(steps))
    out["step_p99_ms"] = float(np.percentile(steps, 99))
    return out


def cold_step(model, rate: int, blocks: int = 150) -> dict:
    """The streaming step per 40 ms block, tight (back to back) and cold (one block every 40 ms,
    like the daemon), in ms."""
    from pictoon.daemon.stream import LipSync

    n = rate // 25
    x = (np.random.default_rng(0).normal(size=n * (2 * blocks + 25)) * 0.1).astype(np.float32)
    sync = LipSync(model, rate=rate)
    tight, cold = [], []
    for k in range(blocks + 25):
        t0 = time.perf_counter()
        sync.push(x[k * n:(k + 1) * n])
        tight.append(time.perf_counter() - t0)
    for k in range(blocks + 25, 2 * blocks + 25):
        time.sleep(0.04)
        t0 = time.perf_counter()
        sync.push(x[k * n:(k + 1) * n])
        cold.append(time.perf_counter() - t0)
    tight = np.array(tight[25:]) * 1e3
    cold = np.array(cold) * 1e3
    return {"tight_median": float(np.median(tight)), "tight_p99": float(np.percentile(tight, 99)),
            "cold_median": float(np.median(cold)), "cold_p99": float(np.percentile(cold, 99))}


def main() -> int:
    from pictoon.daemon.model import LipModel

    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=None)
    p.add_argument("--quick", action="store_true", help="fewer renditions for the languages")
    p.add_argument("--figures", type=Path, default=None, metavar="DIR",
                   help="also draw the basic lip shapes and the GRID comparison there")
    args = p.parse_args()
    model = LipModel.load(args.model)
    print(f"model {model.model_id}: {model.n_classes} basic lip shapes "
          f"({model.meta.get('lip_shapes', {}).get('order_selection', '?')}), trained on "
          f"{', '.join(model.meta['corpus']['languages'])}")

    print("\n== GRID real speech: r(open, tracked mouth opening), zero lag")
    rows = grid(model)
    for name, row in rows.items():
        print(f"  {name}: ours {row['ours']:.3f}   log-RMS {row['log_rms']:.3f}   "
              f"adapted (leave-one-out) {row['adapted_loo']:.3f}   faces {row['faces']}/"
              f"{row['frames']}")
    mean = {k: float(np.mean([r[k] for r in rows.values()])) for k in
            ("ours", "log_rms", "adapted_loo", "ours_in_speech", "log_rms_in_speech",
             "shut_outside_ceiling")}
    print(f"  mean: ours {mean['ours']:.3f}   log-RMS {mean['log_rms']:.3f}   adapted "
          f"{mean['adapted_loo']:.3f}   ratio ours/log-RMS {mean['ours'] / mean['log_rms']:.2f}"
          f"   target r >= 0.65: {'met' if mean['ours'] >= 0.65 else 'NOT met'}")
    print("  where it is lost: only the frames of the sentence (first to last sound, from the "
          "audio)")
    for name, row in rows.items():
        sp = row["span"]
        print(f"  {name}: frames {sp.start}-{sp.stop - 1}: ours {row['ours_in_speech']:.3f}   "
              f"log-RMS {row['log_rms_in_speech']:.3f}   ceiling of a perfect mouth shut outside "
              f"the sentence, whole clip {row['shut_outside_ceiling']:.3f}")
    print(f"  mean: ours {mean['ours_in_speech']:.3f}   log-RMS {mean['log_rms_in_speech']:.3f}"
          f"   ceiling {mean['shut_outside_ceiling']:.3f}")
    if args.figures:
        figures(model, rows, args.figures)

    print("\n== Languages never trained on (espeak): lip error, neutral mouth widths")
    lang = languages(model, 1 if args.quick else 3)
    print("  " + "  ".join(f"{k} {v:.4f}" for k, v in lang["per_language"].items()))
    print(f"  trained {lang['trained_languages']}: {lang['trained']:.4f}   held out "
          f"{lang['held_out_languages']}: {lang['held_out']:.4f}   ratio {lang['ratio']:.3f}"
          f"   target <= 1.25: {'met' if lang['ratio'] <= 1.25 else 'NOT met'}")

    print("\n== Silence and noise: share of frames with open < 0.05 (target >= 0.95)")
    for name, share in silence(model).items():
        print(f"  {name}: {share:.3f}")

    print("\n== Speed (one core)")
    sp = speed(model)
    for rate in ("48k", "16k"):
        print(f"  offline {rate}: {sp[f'offline_x_realtime_{rate}']:.0f}x real time "
              f"(features {sp[f'features_share_{rate}']:.0%} of it; log-RMS baseline "
              f"{sp[f'log_rms_x_realtime_{rate}']:.0f}x)   target >= 500x")
    print(f"  streaming step (40 ms block at 48 kHz): median {sp['step_median_ms']:.3f} ms, "
          f"p99 {sp['step_p99_ms']:.3f} ms   targets <= 0.5 / 2 ms")
    for rate in (16000, 44100, 48000):
        c = cold_step(model, rate)
        print(f"  step, one block every 40 ms at {rate / 1000:g} kHz: cold median "
              f"{c['cold_median']:.3f} ms, p99 {c['cold_p99']:.3f} ms   (tight loop baseline "
              f"{c['tight_median']:.3f} / {c['tight_p99']:.3f} ms: cold x"
              f"{c['cold_median'] / c['tight_median']:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
