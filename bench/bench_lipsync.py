"""Lip-sync benchmark: what a user asks of the lips, for each model and baselines in one run.

Run: .venv/bin/python bench/bench_lipsync.py [--model M] [--quick] [--rhubarb] [--figures DIR]

Mouths compared on the same frames (Pearson r at lag 0 against the opening dlib tracks in the
video, `lipspace.tracked_opening`):
* ours: the model's posterior network (the default), and the paper's eq. 6–7 Gaussians of the
  same file (`--posterior paper`);
* a volume-driven mouth (log RMS per 40 ms frame);
* with `--rhubarb` (after `make rhubarb`): Rhubarb Lip Sync 1.13.0, phonetic and PocketSphinx
  recognisers, its shapes mapped to an opening by its reference drawings (`bench/rhubarb.py`).

Test sets, never trained or calibrated on:
* GRID, other speakers: the four clips of `../shared/data/grid` (four speakers, not s1);
* grid_s1 test sentences: the tenth of s1 that `pairs.split_names` keeps for testing (the
  model trains on eight tenths and calibrates its opening range on another tenth).
Per set: r over whole clips; r inside the sentence (first to last word); on s1 the share of the
speaker's bilabial closures (b/p onsets: bin, blue, by, place, please, letters b, p) that the
mouth also makes, and the opening range (95th − 5th percentile) over the tracked one.
Then held-out languages (espeak speech, lip error ratio), silence and noise (share closed),
speed (offline real-time factor; per-frame step in a tight loop and "cold", one block every
40 ms as the daemon calls it, at 16, 44.1 and 48 kHz).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the target says
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Callable  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
GRID = ROOT.parent / "shared" / "data" / "grid"
S1 = ROOT.parent / "shared" / "data" / "grid_s1"
BILABIAL = {"bin", "blue", "by", "place", "please", "b", "p"}

Mouth = Callable[[np.ndarray, int, int], np.ndarray]  # (audio, rate, frames) → opening


def opening(model, audio, rate, posterior: str | None = None, lookahead: int = 0) -> np.ndarray:
    from pictoon.daemon.stream import LipSync
    sync = LipSync(model, rate=rate, posterior=posterior, lookahead=lookahead)
    return np.array([f.scalars["open"] for f in sync.push(audio) + sync.flush()])


def log_rms(audio, rate, n) -> np.ndarray:
    hop = round(rate * 0.04)
    frames = audio[:n * hop].reshape(n, hop).astype(np.float64)
    return np.log(np.sqrt((frames ** 2).mean(axis=1)) + 1e-5)


def mouths(model, rhubarb: bool) -> dict[str, Mouth]:
    """Every mouth this run compares, by name."""
    out: dict[str, Mouth] = {}
    if model.net is not None:
        out["ours"] = lambda a, r, n: opening(model, a, r, "net")
        for k in (1, 2):  # a user's choice: k × 40 ms more latency
            out[f"ours, look-ahead {k}"] = lambda a, r, n, k=k: opening(model, a, r, "net", k)
    out["ours (paper 6-7)"] = lambda a, r, n: opening(model, a, r, "paper")
    out["log-RMS"] = lambda a, r, n: log_rms(a, r, n)
    if rhubarb:
        from rhubarb import rhubarb_opening
        out["Rhubarb phonetic"] = lambda a, r, n: rhubarb_opening(a, r, n, "phonetic")
        out["Rhubarb PocketSphinx"] = lambda a, r, n: rhubarb_opening(a, r, n, "pocketSphinx")
    return out


def speech_span(level: np.ndarray, below: float = 20.0) -> slice:
    """Frames from the first to the last one within `below` dB of the clip's loudest frame (by
    `log_rms` level): where the sentence is, found from the audio alone (offline analysis)."""
    db = 20 * level / np.log(10)
    loud = np.flatnonzero(db > db.max() - below)
    return slice(int(loud[0]), int(loud[-1]) + 1)


def grid_clips() -> list[dict]:
    """The four other-speaker GRID clips: audio, tracked opening, sentence span (from sound)."""
    from pictoon.commands.train_lips import read_video
    from pictoon.daemon.lipspace import tracked_opening
    from pictoon.generator.landmarks import LandmarkDetector

    detector = LandmarkDetector(light=False, dlib_predictor=True)  # the truth as before
    out = []
    for path in sorted(GRID.glob("*.mpg")):
        tr = read_video(path, detector)
        truth = tracked_opening(tr.faces)
        n = min(len(truth), len(tr.audio) // round(tr.rate * 0.04))
        out.append({"name": path.stem, "audio": tr.audio, "rate": tr.rate, "truth": truth[:n],
                    "span": speech_span(log_rms(tr.audio, tr.rate, n)), "words": None})
    return out


def s1_test_clips(limit: int | None = None) -> list[dict]:
    """grid_s1's test tenth: audio, tracked opening, sentence span and words (alignments)."""
    from pictoon.daemon.lipspace import tracked_opening
    from pictoon.daemon.pairs import read_pairs_folder, split_names

    recs = read_pairs_folder(S1)
    test = set(split_names([r.name for r in recs])[2][:limit])
    out = []
    for r in (r for r in recs if r.name in test):
        truth = tracked_opening(r.faces)
        n = min(len(truth), len(r.audio) // round(r.rate * 0.04))
        spoken = [(a, b) for a, b, w in r.words or [] if w not in ("sil", "sp")]
        span = slice(int(spoken[0][0] / 0.04), int(np.ceil(spoken[-1][1] / 0.04)))
        out.append({"name": r.name, "audio": r.audio, "rate": r.rate, "truth": truth[:n],
                    "span": span, "words": r.words})
    return out


def closures(pred: np.ndarray, truth: np.ndarray, words) -> tuple[int, int]:
    """(bilabial onsets where the tracked mouth closes, of those where `pred` closes too). A
    mouth closes at an onset when its least opening within 80 ms before to 40 ms after the word
    starts is below a quarter of its 95th percentile over the clip (each mouth by its own scale,
    so a volume meter is judged fairly)."""
    def shut(x, i):
        lo, hi = np.nanpercentile(x, [2, 95])
        seg = x[max(0, i - 2):i + 2]
        return bool(np.nanmin(seg) <= lo + 0.25 * (hi - lo))

    made = both = 0
    for start, _, word in words:
        i = int(round(start / 0.04))
        if word in BILABIAL and 2 <= i < len(truth) - 2 and shut(truth, i):
            made += 1
            both += shut(pred, i)
    return made, both


def score(clips: list[dict], mouth: Mouth) -> dict:
    from pictoon.daemon.lipspace import lag0_r

    whole, inside, preds, made, both = [], [], [], 0, 0
    for c in clips:
        truth = c["truth"]
        pred = mouth(c["audio"], c["rate"], len(truth))[:len(truth)]
        whole.append(lag0_r(pred, truth))
        inside.append(lag0_r(pred[c["span"]], truth[c["span"]]))
        if c["words"]:
            m, b = closures(pred, truth, c["words"])
            made, both = made + m, both + b
        preds.append(pred)
    truths = np.concatenate([c["truth"] for c in clips])
    pred_all = np.concatenate(preds)
    ok = np.isfinite(truths)
    lo, hi = np.percentile(pred_all[ok], [5, 95])
    tlo, thi = np.percentile(truths[ok], [5, 95])
    return {"r": float(np.nanmean(whole)), "per_clip": whole, "inside": float(np.nanmean(inside)),
            "closure": both / made if made else float("nan"), "closures": made,
            "range": (hi - lo) / (thi - tlo), "preds": preds}


def figures(model, clips: list[dict], results: dict, folder: Path) -> None:
    """The basic lip shapes, and each mouth's opening against the tracked one on the GRID
    clips."""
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

    fig, axes = plt.subplots(len(clips), 1, figsize=(9, 1.8 * len(clips)), sharex=True,
                             layout="constrained")
    for i, (ax, c) in enumerate(zip(np.atleast_1d(axes), clips)):
        t = np.arange(len(c["truth"])) * 0.04
        top = np.nanmax(c["truth"])
        ax.plot(t, c["truth"], color="0.2", lw=1.6, label="tracked in the video")
        title = []
        drawn = {k: v for k, v in results.items() if "look-ahead" not in k}
        for (name, res), colour in zip(drawn.items(), ("C3", "C1", "C0", "C2", "C4")):
            pred = res["preds"][i]
            if not name.startswith("ours"):  # other units: scaled onto the tracked range
                pred = (pred - pred.min()) / max(np.ptp(pred), 1e-9) * top
            ax.plot(t[:len(pred)], pred, color=colour, lw=1.1 if name == "ours" else 0.8,
                    alpha=1.0 if name == "ours" else 0.6, label=name)
            title.append(f"{name} {res['per_clip'][i]:.2f}")
        sp = c["span"]
        for a, b in ((0, sp.start), (sp.stop, len(t))):
            if b > a:
                ax.axvspan(t[a] - 0.02, t[b - 1] + 0.02, color="0.92", zorder=0)
        ax.set_title(f"{c['name']} (r): " + ", ".join(title), fontsize=8)
        ax.set_ylabel("opening")
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right", ncol=2)
    np.atleast_1d(axes)[-1].set_xlabel("time (s); grey: before/after the sentence")
    fig.savefig(folder / "lipsync-grid.png", dpi=100)
    plt.close(fig)


def languages(model, renditions: int) -> dict:
    from pictoon.daemon.articulation import ShapeBank
    from pictoon.daemon.corpus import HELD_OUT_LANGUAGES
    from pictoon.daemon.espeak_recipe import TRACKS, CorpusRecipe, build_corpus
    from pictoon.daemon.lipspace import load_tracks
    from pictoon.daemon.stream import LipSync

    trained = tuple(model.meta["corpus"].get("languages", ("en", "de", "fr", "es")))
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
    from pictoon.daemon.augment import noise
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
    """Offline real-time factors (CPU time of this process, best of 3: what the work costs one
    core, not how long the shared machine's other jobs kept it waiting) and the tight
    streaming step (wall clock)."""
    from pictoon.daemon.features import FeatureStream
    from pictoon.daemon.stream import LipSync

    rng = np.random.default_rng(0)
    seconds = 120
    out = {}
    for rate in (48000, 16000):
        x = (rng.standard_normal(rate * seconds) * 0.05).astype(np.float32)
        x *= (np.sin(np.arange(x.size) / rate * 2 * np.pi * 2) > 0)  # talk-pause pattern
        best = np.inf
        for _ in range(3):
            t0 = time.process_time()
            sync = LipSync(model, rate=rate)
            sync.push(x)
            sync.flush()
            best = min(best, time.process_time() - t0)
        t0 = time.process_time()
        log_rms(x, rate, len(x) // round(rate * 0.04))
        base = time.process_time() - t0
        feat = np.inf
        for _ in range(3):
            t0 = time.process_time()
            FeatureStream(model.features, rate).push(x)
            feat = min(feat, time.process_time() - t0)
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
    tight, cold, meter = [], [], []
    for k in range(blocks + 25):
        t0 = time.perf_counter()
        sync.push(x[k * n:(k + 1) * n])
        tight.append(time.perf_counter() - t0)
    for k in range(blocks + 25, 2 * blocks + 25):
        time.sleep(0.04)
        t0 = time.perf_counter()
        sync.push(x[k * n:(k + 1) * n])
        cold.append(time.perf_counter() - t0)
        time.sleep(0.04)  # the volume meter's step, woken the same way: what waking costs here
        t0 = time.perf_counter()
        log_rms(x[k * n:(k + 1) * n], rate, 1)
        meter.append(time.perf_counter() - t0)
    tight = np.array(tight[25:]) * 1e3
    cold, meter = np.array(cold) * 1e3, np.array(meter) * 1e3
    return {"tight_median": float(np.median(tight)), "tight_p99": float(np.percentile(tight, 99)),
            "cold_median": float(np.median(cold)), "cold_p99": float(np.percentile(cold, 99)),
            "meter_cold_median": float(np.median(meter))}


def speed_figures(model) -> dict:
    """`speed` and the cold step at 16, 44.1 and 48 kHz, in one dict (JSON-able)."""
    out: dict = speed(model)
    for rate in (16000, 44100, 48000):
        out[f"cold_{rate}"] = cold_step(model, rate)
    return out


def print_speed(sp: dict) -> None:
    for rate in ("48k", "16k"):
        print(f"  offline {rate}: {sp[f'offline_x_realtime_{rate}']:.0f}x real time "
              f"(features {sp[f'features_share_{rate}']:.0%} of it; log-RMS baseline "
              f"{sp[f'log_rms_x_realtime_{rate}']:.0f}x)   target >= 500x")
    print(f"  streaming step (40 ms block at 48 kHz): median {sp['step_median_ms']:.3f} ms, "
          f"p99 {sp['step_p99_ms']:.3f} ms   targets <= 0.5 / 2 ms")
    for rate in (16000, 44100, 48000):
        c = sp[f"cold_{rate}"]
        print(f"  step, one block every 40 ms at {rate / 1000:g} kHz: cold median "
              f"{c['cold_median']:.3f} ms, p99 {c['cold_p99']:.3f} ms   (tight loop baseline "
              f"{c['tight_median']:.3f} / {c['tight_p99']:.3f} ms: cold x"
              f"{c['cold_median'] / c['tight_median']:.1f}; log-RMS meter woken alike "
              f"{c['meter_cold_median']:.3f} ms)")


def speed_against(rev: str, rounds: int) -> None:
    """The speed figures of this tree and of `rev` (each installed into a temporary folder by
    `revisions.export`), measured in child processes alternated ABBA, side by side: on a
    shared machine only a same-run comparison says whether a change made the step faster."""
    import json
    import subprocess
    import tempfile

    from revisions import export

    with tempfile.TemporaryDirectory(prefix="bench-lipsync-") as tmp:
        folder = Path(tmp)
        trees = {"this tree": export(None, folder / "new"), rev: export(rev, folder / "old")}
        sites = {"this tree": folder / "new" / "site", rev: folder / "old" / "site"}
        runs: dict[str, list[dict]] = {label: [] for label in trees}
        load = [os.getloadavg()[0]]
        for i in range(rounds):
            for label in (list(trees) if i % 2 else list(trees)[::-1]):
                out = folder / "speed.json"
                env = {**os.environ, "PYTHONPATH": str(sites[label])}
                subprocess.run([sys.executable, __file__, "--child-speed", str(out)], env=env,
                               check=True)
                runs[label].append(json.loads(out.read_text()))
                load.append(os.getloadavg()[0])
    print(f"\n== Speed against {rev}: {rounds} rounds, runs alternated, load "
          f"{min(load):.2f}-{max(load):.2f}; each figure the range over the runs")
    for label, what in trees.items():
        print(f"  {label:<10} {what}")
    rows = [("offline 48 kHz, x real time", lambda f: f["offline_x_realtime_48k"], "{:.0f}"),
            ("offline 16 kHz, x real time", lambda f: f["offline_x_realtime_16k"], "{:.0f}"),
            ("tight step 48 kHz median, ms", lambda f: f["step_median_ms"], "{:.3f}"),
            ("tight step 48 kHz p99, ms", lambda f: f["step_p99_ms"], "{:.3f}")]
    for rate in (16000, 44100, 48000):
        rows += [(f"cold step {rate / 1000:g} kHz median, ms",
                  lambda f, r=rate: f[f"cold_{r}"]["cold_median"], "{:.3f}"),
                 (f"cold step {rate / 1000:g} kHz p99, ms",
                  lambda f, r=rate: f[f"cold_{r}"]["cold_p99"], "{:.3f}"),
                 (f"log-RMS meter woken alike {rate / 1000:g} kHz, ms",
                  lambda f, r=rate: f[f"cold_{r}"]["meter_cold_median"], "{:.3f}")]
    new, old = runs.values()
    print(f"  {'':<36} {'this tree':>15} {rev:>15}   ratio of medians")
    for name, get, fmt in rows:
        a, b = [get(f) for f in new], [get(f) for f in old]
        span = [f"{fmt.format(min(v))}-{fmt.format(max(v))}" for v in (a, b)]
        print(f"  {name:<36} {span[0]:>15} {span[1]:>15}   {np.median(a) / np.median(b):.2f}")


def report(title: str, clips: list[dict], results: dict, words: bool) -> None:
    print(f"\n== {title}: r(open, tracked opening) at lag 0, {len(clips)} clips")
    for name, res in results.items():
        extra = (f"   bilabial closures made {res['closure']:.0%} of {res['closures']}"
                 if words else "")
        rng = f"   opening range {res['range']:.2f}x tracked" if name.startswith("ours") else ""
        clipwise = ("  (" + ", ".join(f"{x:.2f}" for x in res["per_clip"]) + ")"
                    if len(clips) <= 6 else "")
        print(f"  {name:<22} r {res['r']:.3f}{clipwise}   inside the sentence "
              f"{res['inside']:.3f}{extra}{rng}")


def main() -> int:
    from pictoon.daemon.model import LipModel

    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=None)
    p.add_argument("--quick", action="store_true",
                   help="fewer espeak renditions and 30 s1 test sentences")
    p.add_argument("--rhubarb", action="store_true",
                   help="also run Rhubarb Lip Sync (after `make rhubarb`; slow: ~3 s a clip)")
    p.add_argument("--figures", type=Path, default=None, metavar="DIR",
                   help="also draw the basic lip shapes and the GRID comparison there")
    p.add_argument("--against", metavar="REV", default=None,
                   help="also time the speed section for this tree and REV (e.g. c7f6618^), "
                        "in child processes, runs alternated")
    p.add_argument("--rounds", type=int, default=2, help="--against: rounds (default 2)")
    p.add_argument("--speed-only", action="store_true",
                   help="skip the accuracy sections: speed (and --against) only")
    if sys.argv[1:2] == ["--child-speed"]:  # one run of --against, in that tree's install
        import json
        Path(sys.argv[2]).write_text(json.dumps(speed_figures(LipModel.load())))
        return 0
    args = p.parse_args()
    model = LipModel.load(args.model)
    if args.speed_only:
        print("\n== Speed (one core)")
        print_speed(speed_figures(model))
        if args.against:
            speed_against(args.against, args.rounds)
        return 0
    corpus = model.meta.get("corpus", {})
    print(f"model {model.model_id}: {model.n_classes} basic lip shapes "
          f"({model.meta.get('lip_shapes', {}).get('order_selection', '?')}), "
          f"{'posterior network + ' if model.net is not None else ''}Gaussians; trained on "
          f"{corpus.get('kind', '?')} {', '.join(model.meta.get('speakers', []))}")
    if args.rhubarb:
        from rhubarb import rhubarb_available
        if not rhubarb_available():
            print("bench_lipsync: --rhubarb needs `make rhubarb` first", file=sys.stderr)
            return 2
    compared = mouths(model, args.rhubarb)
    grid = grid_clips()
    results = {name: score(grid, m) for name, m in compared.items()}
    report("GRID, 4 other speakers (never trained on)", grid, results, words=False)
    best = max((r["r"] for n, r in results.items() if not n.startswith("ours")), default=0)
    ours = results[next(iter(results))]["r"]
    print(f"  ours / best baseline: {ours / best:.2f}   target r >= 0.65: "
          f"{'met' if ours >= 0.65 else 'NOT met'}")
    if args.figures:
        figures(model, grid, results, args.figures)
    s1 = s1_test_clips(30 if args.quick else None)
    report("grid_s1 test sentences (held out: neither trained nor calibrated on)", s1,
           {name: score(s1, m) for name, m in compared.items()}, words=True)

    print("\n== Languages never trained on (espeak): lip error, neutral mouth widths")
    lang = languages(model, 1 if args.quick else 3)
    print("  " + "  ".join(f"{k} {v:.4f}" for k, v in lang["per_language"].items()))
    print(f"  reference {lang['trained_languages']}: {lang['trained']:.4f}   held out "
          f"{lang['held_out_languages']}: {lang['held_out']:.4f}   ratio {lang['ratio']:.3f}"
          f"   target <= 1.25: {'met' if lang['ratio'] <= 1.25 else 'NOT met'}")

    print("\n== Silence and noise: share of frames with open < 0.05 (target >= 0.95)")
    for name, share in silence(model).items():
        print(f"  {name}: {share:.3f}")

    print("\n== Speed (one core)")
    print_speed(speed_figures(model))
    if args.against:
        speed_against(args.against, args.rounds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
