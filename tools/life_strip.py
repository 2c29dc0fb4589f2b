"""docs/img/life-strip.png: the demo cartoon saying the demo sentence, alive — a strip of
`pictoon animate`'s own frames, with guide lines at the still face's brows and chin, over the
voice, the accent and what life made of them (brows, nod, blinks).

    .venv/bin/python tools/life_strip.py [OUT.png]

The lip frames' `accent` and `pitch` come from the daemon's prosody when it publishes them;
until then (a lip model without prosody) a stand-in accent is made here from the loudness:
how far each 40 ms frame's level stands above the median of the half second around it
(3 dB above: nothing; 7 dB: a full accent).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SHOWN = 7   # frames in the strip
SIZE = 384  # pixels, the longer side of each rendered frame


def stand_in_prosody(track, samples: np.ndarray, rate: int) -> bool:
    """Add a loudness-prominence `accent` (and `voiced`) where the track has no prosody;
    returns whether it had to."""
    if all("accent" in s for s in track.scalars):
        return False
    hop = int(rate * 0.04)
    level = np.array([np.sqrt(np.mean(samples[int(t * rate):int(t * rate) + hop] ** 2) + 1e-12)
                      for t in track.times])
    db = 20 * np.log10(level)
    around = np.array([np.median(db[max(0, k - 6):k + 7]) for k in range(len(db))])
    for s, d, m in zip(track.scalars, db, around):
        voiced = float(s.get("voice", 0.0) >= 0.5)
        s.setdefault("voiced", voiced)
        s["accent"] = float(np.clip((d - m - 3.0) / 4.0, 0.0, 1.0)) * voiced
    return True


def pick(times: list[float], brows: list[float], blinks: list[float]) -> list[int]:
    """Frames to show, in time order: for the brows' three highest peaks (0.5 s apart at least)
    the lowest moment in the half second before each and the peak, and the deepest blink."""
    b, t = np.array(brows), np.array(times)
    chosen: list[int] = []
    peaks = [k for k in range(3, len(b) - 3) if b[k] == b[k - 3:k + 4].max()]
    for k in sorted(peaks, key=lambda k: -b[k]):
        before = np.flatnonzero((t >= t[k] - 0.6) & (t <= t[k] - 0.15))
        if len(before) and all(abs(t[k] - t[j]) >= 0.5 for j in chosen[1::2]):
            chosen += [int(before[np.argmin(b[before])]), k]
        if len(chosen) == SHOWN - 1:
            break
    shut = int(np.argmax(blinks))
    if max(blinks) > 0.9 and all(abs(t[shut] - t[j]) >= 0.1 for j in chosen):
        chosen.append(shut)
    return sorted(chosen)


def main(argv: list[str]) -> int:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    from pictoon.animate import animate, lip_track
    from pictoon.daemon.audio import read_audio
    from pictoon.demo import data
    from pictoon.editor.expressions import make_life
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style
    from pictoon.protocol.life import NOD_SHIFT, HeadFrame

    out = Path(argv[0]) if argv else ROOT / "docs" / "img" / "life-strip.png"
    image, scale = load_photo(data("portrait.jpg"))
    cartoon = Cartoonizer(resolve_style("default"))(image, scale).cartoon.framed()
    speech = data("speech.wav")
    samples, rate = read_audio(speech)
    track = lip_track(speech)
    stand_in = stand_in_prosody(track, samples, rate)
    times, states = [], []

    def watch(t, posed, state) -> None:
        times.append(t)
        states.append(state)

    with tempfile.TemporaryDirectory() as tmp:
        animate(cartoon, speech, Path(tmp) / "frames", size=SIZE, track=track, progress=False,
                life=make_life(0), watch=watch)
        shown = pick(times, [s.brow for s in states], [s.blink for s in states])
        seen = {k: np.asarray(Image.open(Path(tmp) / "frames" / f"frame_{k:05d}.png")
                              .convert("RGB")) for k in shown}
    head = HeadFrame.of(cartoon)
    k = SIZE / max(cartoon.width, cartoon.height)  # the frames are the canvas, scaled
    brow_y = np.vstack([cartoon.parts[b].control_points() for b in ("brow_left", "brow_right")
                        ])[:, 1].mean() * k
    chin_y = head.pivot[1] * k
    drawn = np.vstack([ln.points for _, ln in cartoon.lines() if ln.on]) * k
    left, right = int(max(0, drawn[:, 0].min() - 8)), int(min(SIZE, drawn[:, 0].max() + 8))
    top, bottom = int(max(0, drawn[:, 1].min() - 8)), int(min(SIZE, chin_y + 16))

    fig = plt.figure(figsize=(12, 6.6), dpi=110)
    grid = fig.add_gridspec(2, SHOWN, height_ratios=[1.5, 1], hspace=0.22, wspace=0.03)
    for i, f in enumerate(shown):
        ax = fig.add_subplot(grid[0, i])
        ax.imshow(seen[f][top:bottom, left:right], extent=(left, right, bottom, top))
        for y, colour in ((brow_y, "#3a7bd5"), (chin_y, "#d5543a")):
            ax.axhline(y, color=colour, lw=0.9, alpha=0.7, ls="--")
        s = states[f]
        ax.set_title(f"{times[f]:.2f} s" + (", a blink" if s.blink > 0.5 else "")
                     + f"\nbrows {s.brow:.2f}, nod {s.nod:.2f}", fontsize=8)
        ax.axis("off")
    ax = fig.add_subplot(grid[1, :])
    tt = np.array(times)
    voice = np.array([s.get("voice", 0.0) for s in track.scalars])
    accent = np.array([s.get("accent", 0.0) for s in track.scalars])
    ax.fill_between(track.times, 0, voice * 0.25, color="#bbbbbb", lw=0,
                    label="voice (lip frames)")
    ax.plot(track.times, accent, color="#222222", lw=1.0,
            label="accent" + (" (stand-in: loudness prominence)" if stand_in else ""))
    ax.plot(tt, [s.brow for s in states], color="#3a7bd5", lw=1.6, label="brows up (0-1)")
    ax.plot(tt, [s.shift[1] / NOD_SHIFT for s in states], color="#d5543a", lw=1.6,
            label="head down (1 = 2 % of the face)")
    ax.plot(tt, [-0.3 * s.blink for s in states], color="#2a9d55", lw=1.6, label="blink")
    for f in shown:
        ax.axvline(times[f], color="#888888", lw=0.6, ls=":")
    ax.set_xlim(0, track.duration)
    ax.set_ylim(-0.4, 1.1)
    ax.set_xlabel("seconds (dotted: the frames above)")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize=8, ncol=5, frameon=False)
    ax.spines[["top", "right"]].set_visible(False)
    fig.suptitle("pictoon animate, alive: brows and head follow the voice (dashed: the still "
                 "face's brows and chin)", fontsize=11)
    fig.savefig(out, bbox_inches="tight")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
