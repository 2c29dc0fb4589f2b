"""How good can a model trained on our articulation labels get on GRID? A diagnostic, not a
benchmark: it needs Festival (`apt-get install festival festvox-us-slt-hts`), which nothing
else in the project uses.

  .venv/bin/python bench/diag_lipsync_labels.py [--plot out.png]

The default model learns audio → lips from the espeak corpus, whose lips come from the
articulation model (`pictoon.daemon.articulation`) driven by espeak's phonemes. Here the
articulation model is driven by each GRID clip's *true* phonemes at their real times: the
transcript (GRID's file names encode it) is spoken by Festival's recorded-voice HTS voice, and
dynamic time warping of MFCCs aligns that to the real audio. The Pearson r of the resulting
opening with the mouth tracked in the video is what the labels themselves score; an audio
model trained on them is not expected to pass it. (espeak's formant voice aligns to real
speech too unreliably for this: r swings by 0.4 between its voices on one clip.)
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import wave
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
GRID = ROOT.parent / "shared" / "data" / "grid"
VOICE = "cmu_us_slt_arctic_hts"

# GRID sentences: command colour preposition letter digit adverb, one letter each in the name
WORDS = [dict(b="bin", l="lay", p="place", s="set"), dict(b="blue", g="green", r="red", w="white"),
         dict(a="at", b="by", i="in", w="with"), None,
         dict(zip("z123456789", "zero one two three four five six seven eight nine".split())),
         dict(a="again", n="now", p="please", s="soon")]

# Festival's US phones → the espeak mnemonics the articulation model knows
PHONES = {"aa": "A", "ae": "&", "ah": "V", "ao": "O", "aw": "aU", "ax": "@", "axr": "3",
          "ay": "aI", "eh": "E", "er": "3", "ey": "eI", "ih": "I", "iy": "i", "ow": "oU",
          "oy": "OI", "uh": "U", "uw": "u", "ch": "tS", "jh": "dZ", "sh": "S", "zh": "Z",
          "dh": "D", "th": "T", "hh": "h", "ng": "N", "y": "j", "pau": "_"}


def transcript(name: str) -> str:
    return " ".join(w[c] if w else c for w, c in zip(WORDS, name))


def festival(text: str) -> tuple[np.ndarray, int, list[tuple[str, float]]]:
    """Festival speaks `text`: samples, rate, and (phoneme, start second) pairs."""
    with tempfile.TemporaryDirectory() as d:
        wav, script = Path(d) / "s.wav", Path(d) / "s.scm"
        script.write_text(f'(voice_{VOICE})\n(set! utt (SynthText "{text}"))\n'
                          f'(utt.save.wave utt "{wav}" \'riff)\n'
                          '(mapcar (lambda (s) (format t "%s %f\\n" (item.name s) '
                          '(item.feat s "end"))) (utt.relation.items utt \'Segment))\n')
        out = subprocess.run(["festival", "-b", str(script)], capture_output=True, text=True,
                             check=True).stdout
        with wave.open(str(wav)) as w:
            rate = w.getframerate()
            audio = np.frombuffer(w.readframes(w.getnframes()), np.int16) / 32768.0
    phones, start = [], 0.0
    for name, end in (line.split() for line in out.splitlines() if len(line.split()) == 2):
        phones.append((PHONES.get(name, name), start))
        start = float(end)
    return audio, rate, phones


def mfcc(audio: np.ndarray, rate: int) -> np.ndarray:
    from python_speech_features import mfcc as psf_mfcc
    from scipy.signal import resample_poly

    x = resample_poly(audio, 16000, rate)
    c = psf_mfcc(x, 16000, winstep=0.01, numcep=13)[:, 1:]
    return (c - c.mean(axis=0)) / c.std(axis=0)


def warp(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each frame of `b`, the first frame of `a` that dynamic time warping pairs with it."""
    cost = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1)
    acc = np.full((len(a) + 1, len(b) + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            acc[i, j] = cost[i - 1, j - 1] + min(acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1])
    i, j, first = len(a), len(b), np.zeros(len(b), int)
    while i > 0 and j > 0:
        first[j - 1] = i - 1
        step = int(np.argmin([acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]]))
        i, j = (i - 1, j - 1) if step == 0 else (i - 1, j) if step == 1 else (i, j - 1)
    return first


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--plot", type=Path, help="draw labels against the tracked mouths here")
    args = p.parse_args()
    if shutil.which("festival") is None:
        print("diag_lipsync_labels: error: needs Festival and its voice "
              "(apt-get install festival festvox-us-slt-hts)", file=sys.stderr)
        return 2
    from pictoon.commands.train_lips import read_video
    from pictoon.daemon.articulation import Articulator
    from pictoon.daemon.audio import to_mono_float
    from pictoon.daemon.lipspace import canonical_track, inner_gap
    from pictoon.generator.landmarks import LandmarkDetector

    detector, rows = LandmarkDetector(light=False, dlib_predictor=True), []
    for path in sorted(GRID.glob("*.mpg")):
        track = read_video(path, detector)
        tracked = inner_gap(canonical_track(track.faces))
        audio = to_mono_float(track.audio).astype(np.float64)
        said, rate, phones = festival(transcript(path.stem))
        first = warp(mfcc(audio, track.rate), mfcc(said, rate))
        real = [(name, first[min(int(t * 100), len(first) - 1)] / 100) for name, t in phones]
        times = np.arange(len(tracked)) * 0.04 + 0.02
        label = Articulator(tau=0.03).track(real, len(audio) / track.rate, times)[:, 0]
        r = float(np.corrcoef(label, tracked)[0, 1])
        rows.append((path.stem, r, times, tracked, label, real))
        print(f"{path.stem} ({transcript(path.stem)}): r(labels, tracked) {r:.3f}")
    print(f"mean {np.mean([row[1] for row in rows]):.3f}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(len(rows), 1, figsize=(9, 1.8 * len(rows)), sharex=True,
                                 layout="constrained")
        for ax, (name, r, times, tracked, label, real) in zip(np.atleast_1d(axes), rows):
            ax.plot(times, tracked, color="0.2", label="tracked in the video")
            ax.plot(times, label, color="C2", label="articulation model, true phonemes")
            for ph, t in real:
                ax.text(t, 0.97, ph, fontsize=6, transform=ax.get_xaxis_transform(),
                        va="top", color="0.4")
            ax.set_title(f"{name}: r {r:.2f}", fontsize=9)
            ax.set_ylabel("opening")
        np.atleast_1d(axes)[0].legend(fontsize=7, loc="center right")
        np.atleast_1d(axes)[-1].set_xlabel("time (s)")
        fig.savefig(args.plot, dpi=100)
        print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
