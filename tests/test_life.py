"""Life in the moving outputs: blinks, head motion and brows, measured on `pictoon animate`'s
own frames (the posed cartoons it renders, and the PNGs it writes), on the CLI, and on a real
UDP VMC receiver.

The daemon's prosody scalars (`pitch`, `voiced`, `accent`) are added to a real lip track here
by a small accent schedule, as a daemon that publishes them would send them.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from PIL import Image

from daemon_fixtures import VmcReceiver
from life_fixtures import EYES, SECONDS, Watched, accent_schedule, long_speech
from pictoon.animate import animate, lip_track
from pictoon.daemon.osc import VmcSender
from pictoon.demo import data
from pictoon.editor.expressions import Timeline, make_life, parse_key
from pictoon.editor.templates import library
from pictoon.main import main
from pictoon.protocol.life import BLINK_LENGTH, MAX_SHIFT, MAX_TILT, Life, LifeState, \
    blink_closure
from pictoon.protocol.sample import sample_cartoon

FPS = 25
WINK, SLEEPY = (20.0, 24.0), (40.0, 44.0)  # expression keys of the long run (seconds)
RAMP = 0.35


@pytest.fixture(scope="module")
def long_run(tmp_path_factory):
    """60 s of `animate` (PNG frames, 96 px) of the sample saying the demo sentence again and
    again, with a wink at 20-24 s and sleepy lids at 40-44 s."""
    sample = sample_cartoon()
    folder = tmp_path_factory.mktemp("life")
    wav = long_speech(folder / "speech.wav")
    track = accent_schedule(lip_track(wav))
    lib = library()
    timeline = Timeline([parse_key(f"wink@{WINK[0]}-{WINK[1]}", sample, lib, RAMP),
                         parse_key(f"sleepy@{SLEEPY[0]}-{SLEEPY[1]}", sample, lib, RAMP)])
    watched = Watched(sample)
    n = animate(sample, wav, folder / "frames", timeline, size=96, fps=FPS, track=track,
                progress=False, life=make_life(seed=7), watch=watched)
    return watched, track, folder / "frames", n


def test_sixty_seconds_of_animate_blink_like_a_person(long_run):
    watched, _, _, n = long_run
    assert n == SECONDS * FPS
    away = [(lo - RAMP, hi + RAMP) for lo, hi in (WINK, SLEEPY)]
    runs = watched.blinks(away)
    per_minute = len(runs) * 60.0 / (SECONDS - sum(hi - lo for lo, hi in away))
    print(f"\nblinks: {per_minute:.0f}/min, frames each {[b - a + 1 for a, b in runs]}")
    assert 10 <= per_minute <= 25
    for a, b in runs:
        # at 25 fps a blink of 100-300 ms shows under 3/4 open for 1 to 7 frames
        assert 1 <= b - a + 1 <= 7, (a, b)
        middle = [watched.gaps[k] for k in {(a + b) // 2, (a + b + 1) // 2}]
        assert any(max(g) == 0.0 for g in middle), (a, b, middle)  # fully shut at the middle


def test_no_blink_while_an_expression_shuts_the_eyes(long_run):
    watched, *_ = long_run
    for span, eye in ((WINK, 0), (SLEEPY, None)):  # the open eye of the wink stays open
        frames = [k for k, t in enumerate(watched.t) if span[0] + RAMP <= t < span[1] - RAMP]
        gaps = np.array([watched.gaps[k] for k in frames])
        if eye is not None:
            assert gaps[:, 1].max() == 0.0 and gaps[:, 0].min() > 0.9  # winked, left open
        else:
            assert gaps.min() > 0.3  # sleepy lids, never shut all the way by a blink
        assert np.ptp(gaps, axis=0).max() < 0.05  # and nothing moves them


def test_blinks_last_100_to_300_ms_at_100_fps(sample, tmp_path):
    """The same pipeline at 100 fps, for the blinks' length to 10 ms."""
    wav = long_speech(tmp_path / "speech.wav", 15.0)
    watched = Watched(sample)
    animate(sample, wav, tmp_path / "frames", size=16, fps=100, progress=False,
            track=accent_schedule(lip_track(wav)), life=make_life(seed=7), watch=watched)
    closed = np.array([max(g) < 1.0 - 1e-6 for g in watched.gaps])  # any closure at all
    edges = np.flatnonzero(np.diff(np.concatenate([[0], closed.astype(int), [0]])))
    lengths = (edges[1::2] - edges[::2]) / 100.0
    print(f"\nblink lengths at 100 fps: {lengths.round(2).tolist()} s")
    assert len(lengths) >= 3
    assert all(0.1 <= x <= 0.3 for x in lengths)
    assert BLINK_LENGTH[0] >= 0.1 and BLINK_LENGTH[1] <= 0.3


def test_the_eyes_close_in_the_pixels(long_run):
    """In the PNG frames animate wrote: a mid-blink frame has lost most of the eyes' ink (the
    irises and lower lids), an open one a few frames before has it all."""
    watched, _, folder, _ = long_run
    shut = next(k for k, g in enumerate(watched.gaps) if max(g) == 0.0 and watched.t[k] < 19)
    open_ = shut - 8
    assert min(watched.gaps[open_]) > 0.95
    scale = 96 / max(watched.base.width, watched.base.height)
    box = np.vstack([watched.base.parts[e].control_points() for e in EYES]) * scale
    (x0, y0), (x1, y1) = np.floor(box.min(axis=0)) - 3, np.ceil(box.max(axis=0)) + 3

    def ink(k: int) -> float:
        img = np.asarray(Image.open(folder / f"frame_{k:05d}.png").convert("L"), np.float64)
        return float((255.0 - img[int(y0):int(y1), int(x0):int(x1)]).sum())

    assert len(sorted(folder.glob("*.png"))) == len(watched.t)
    print(f"\nink in the eyes' box: open {ink(open_):.0f}, mid-blink {ink(shut):.0f}")
    assert ink(shut) < 0.6 * ink(open_)


def test_head_motion_is_bounded_and_nods_with_the_accent(long_run):
    watched, track, _, _ = long_run
    tilt, shift = np.array(watched.tilt), np.array(watched.shift)
    accent = np.array([track.scalars[min(int(round(t / 0.04)), len(track.scalars) - 1)]
                       ["accent"] for t in watched.t])
    r = float(np.corrcoef(shift[:, 1], accent)[0, 1])
    lagged = max(float(np.corrcoef(shift[lag:, 1], accent[:len(accent) - lag])[0, 1])
                 for lag in range(1, 6))
    brow_r = float(np.corrcoef(watched.brow, accent)[0, 1])
    print(f"\nhead: |tilt| max {np.abs(tilt).max():.2f} deg, |shift| max "
          f"{np.linalg.norm(shift, axis=1).max() * 100:.2f} % face height; r(nod, accent) "
          f"{r:.2f} (best lag of 1-5 frames {lagged:.2f}); r(brow, accent) {brow_r:.2f}; brow "
          f"raise max {max(watched.brow) * 100:.1f} % face height")
    assert np.abs(tilt).max() <= MAX_TILT + 1e-6
    assert np.linalg.norm(shift, axis=1).max() <= MAX_SHIFT + 1e-6
    assert np.abs(tilt).max() > 0.5 and np.ptp(shift[:, 1]) > 0.005  # it does move
    assert r > 0.3 and brow_r > 0.3
    assert max(watched.brow) > 0.01  # the brows visibly rise


def test_seed_repeats_and_still_stands_still(sample, tmp_path):
    src = tmp_path / "face.toon.json"
    sample.save(src)
    wav = str(data("speech.wav"))
    for name, extra in (("a.gif", ["--seed", "4"]), ("b.gif", ["--seed", "4"]),
                        ("c.gif", ["--seed", "5"]), ("still", ["--still"]),
                        ("alive", ["--seed", "4"])):
        assert main(["animate", str(src), wav, "-o", str(tmp_path / name), "--size", "64",
                     *extra]) == 0
    gifs = [(tmp_path / n).read_bytes() for n in ("a.gif", "b.gif", "c.gif")]
    assert gifs[0] == gifs[1] and gifs[0] != gifs[2]

    def above_mouth(folder: str) -> np.ndarray:
        return np.stack([np.asarray(Image.open(f))[: int(0.55 * 64)]
                         for f in sorted((tmp_path / folder).glob("*.png"))])

    still, alive = above_mouth("still"), above_mouth("alive")
    assert len(still) == len(alive) > 100
    assert (still == still[0]).all()  # nothing but the mouth moves
    assert not (alive == alive[0]).all()


def test_life_reads_absent_scalars_as_zero_and_is_causal():
    """Today's daemon sends no prosody: life still blinks and sways; a frame fed later does
    not change what was already shown."""
    a, b = Life(seed=1), Life(seed=1)
    states_a = []
    for k in range(500):
        a.feed(k * 0.04, {"open": 0.1, "voice": 1.0})
        states_a.append(a.at(k * 0.04))
    for k in range(500):
        b.feed(k * 0.04, {"open": 0.1, "voice": 1.0, "accent": 0.0 if k < 499 else 1.0})
    states_b = [b.at(k * 0.04) for k in range(500)]
    assert states_a[:-1] == states_b[:-1]
    assert a.blinked >= 3 and max(abs(s.tilt) for s in states_a) > 0.1
    assert all(s.nod == 0 and s.brow == 0 for s in states_a)
    assert Life(still=True).at(3.0) == LifeState()
    junk = Life(seed=1)
    for k, bad in enumerate([float("nan"), float("inf"), -1e30, "x", None] * 20):
        junk.feed(k * 0.04, {"voice": bad, "accent": bad, "pitch": bad, "voiced": bad})
        s = junk.at(k * 0.04)
        assert all(math.isfinite(v) for v in (s.blink, s.brow, s.nod, s.tilt, *s.shift))
    assert blink_closure(0.1, 0.2) == 1.0 and blink_closure(0.0, 0.2) == 0.0


def test_vmc_receiver_gets_blinks_and_the_head_bone():
    receiver = VmcReceiver()
    sender = VmcSender(receiver.target, Life(seed=2))
    try:
        for k in range(500):  # 20 s of frames, an accent every second
            t = k * 0.04
            sender.send({"open": 0.1, "voice": 1.0, "voiced": 1.0,
                         "accent": float(t % 1.0 < 0.2)}, t)
            time.sleep(0.003)  # a Python receiver drops a faster burst (lipsyncd: 40 ms)
        frames = receiver.wait(500)
    finally:
        sender.close()
        receiver.close()
    assert len(frames) >= 490 and not receiver.other
    blinks = np.array([f["Blink_L"] for f in frames])
    assert (blinks == np.array([f["Blink_R"] for f in frames])).all()
    assert blinks.max() == 1.0 and np.median(blinks) == 0.0
    heads = np.array([b["Head"] for b in receiver.bones])
    assert heads.shape[1] == 7 and np.allclose(np.linalg.norm(heads[:, 3:], axis=1), 1, atol=1e-5)
    pitch = 2 * np.degrees(np.arcsin(np.clip(heads[:, 3], -1, 1)))  # about x: the nod
    accent = np.array([float((k * 0.04) % 1.0 < 0.2) for k in range(len(pitch))])
    assert np.corrcoef(pitch, accent)[0, 1] > 0.3
    assert np.abs(pitch).max() <= 10


def test_the_served_page_is_sent_blinks_and_head_motion():
    """`pictoon serve` (a real server process, a real lip stream, the page's WebSocket): with
    life the lip frames bring the head's transform (it moves, by at most 4 degrees), the eyes'
    outlines when they blink (their irises' layers are sent empty) and no outlines of what did not
    move (the nose rides on the transform); with --still only the mouth, and no transform."""
    from websockets.sync.client import connect

    from pictoon.protocol import outlines
    from pictoon.protocol.client import LipPublisher
    from pictoon.protocol.mouth import NEUTRAL_LIP
    from pictoon.protocol.wire import LipFrame
    from serve_fixtures import Server, endpoint

    def watch(*args: str, seconds: float) -> list[tuple[dict, dict]]:
        publisher = LipPublisher(endpoint())
        got = []
        with publisher, Server(*args, connect=publisher.endpoint) as server:
            url = server.page(size="128").replace("http://", "ws://").replace(
                f":{server.port}/", f":{server.port}/ws")
            with connect(url, open_timeout=10) as ws:
                got.append(outlines.decode(ws.recv(timeout=10)))
                assert publisher.wait_for_subscriber(10)
                for k in range(int(seconds / 0.04)):
                    t = k * 0.04
                    publisher.send(LipFrame(k, t, NEUTRAL_LIP, {"open": 0.0, "voice": 1.0,
                                   "accent": float(t % 1.0 < 0.2)}, [1.0], t_wall=time.time()))
                    time.sleep(0.04)
                    while True:
                        try:
                            got.append(outlines.decode(ws.recv(timeout=0)))
                            ws.send(f'{{"got": {len(got)}}}')
                        except TimeoutError:
                            break
        return got

    alive = watch(seconds=6.0)
    kinds = [h["type"] for h, _ in alive]
    heads = np.array([h["head"] for h, _ in alive if h.get("head") is not None])
    noses = [h for h, body in alive[1:] if h["type"] == "frame" and "nose/tip" in body]
    irises = ["eye_left/iris" in body for h, body in alive if h["type"] == "scene"]
    shut = [h for h, body in alive[1:] if body.get("eye_left/iris", [0]) == []]  # emptied
    assert kinds.count("frame") > 60 and len(heads) > 60
    tilt = np.degrees(np.arctan2(heads[:, 1], heads[:, 0]))
    assert 0.05 < np.ptp(tilt) and np.abs(tilt).max() <= 4.0  # the head turned, a little
    assert np.ptp(heads[:, 4:], axis=0).max() > 0.5  # and moved (canvas pixels)
    assert not noses  # the nose moves with the transform: its outline is never re-sent
    assert irises[0] and shut  # a blink took the iris out (sent as frames, its layer empty)
    still = watch("--still", seconds=1.5)
    layers = {ly for h, _ in still[1:] for ly in (e["id"] for e in h.get("layers", []))}
    assert layers and all(ly.startswith("mouth") for ly in layers)
    assert all(h.get("head") is None for h, _ in still)


def test_render_lips_replays_life_from_the_recording_scalars(sample, tmp_path):
    """`pictoon render --lips`: the recording's `accent` reaches life (the same seed nods only
    where the recording carries accents), and --still leaves all but the mouth unchanged."""
    import json

    from pictoon.protocol.mouth import NEUTRAL_LIP
    from pictoon.protocol.wire import LipFrame

    src = tmp_path / "face.toon.json"
    sample.save(src)

    def recording(name: str, accents: bool) -> str:
        path = tmp_path / name
        lines = [json.dumps(LipFrame(k, k * 0.04, NEUTRAL_LIP, {
            "open": 0.0, "voice": 1.0, **({"accent": float(k % 25 < 5)} if accents else {})},
            [1.0]).to_json()) for k in range(150)]
        path.write_text("\n".join(lines) + "\n")
        return str(path)

    def frames(rec: str, out: str, *extra: str) -> np.ndarray:
        assert main(["render", str(src), "--lips", rec, "--out", str(tmp_path / out), "--size",
                     "64", *extra]) == 0
        return np.stack([np.asarray(Image.open(f), np.int16)[: int(0.55 * 64)]
                         for f in sorted((tmp_path / out).glob("*.png"))])

    plain, accented = recording("plain.jsonl", False), recording("accent.jsonl", True)
    a, b = frames(plain, "a"), frames(accented, "b")
    still = frames(accented, "c", "--still")
    assert len(a) == len(b) == len(still) > 150
    assert (still == still[0]).all()
    assert not (a == a[0]).all()  # no prosody: it still blinks and sways
    assert np.abs(a - b).mean() > 0.05  # the accents nod the head and raise the brows


def test_render_connect_follows_life_from_a_live_stream(sample, tmp_path):
    """`pictoon render --connect` on a real ZeroMQ stream: the frames' scalars reach life
    through the live source, and the face above the mouth moves."""
    import subprocess
    import sys

    from pictoon.protocol.client import LipPublisher
    from pictoon.protocol.mouth import NEUTRAL_LIP
    from pictoon.protocol.wire import LipFrame
    from serve_fixtures import endpoint

    src = tmp_path / "face.toon.json"
    sample.save(src)
    publisher = LipPublisher(endpoint())
    with publisher:
        render = subprocess.Popen([sys.executable, "-m", "pictoon.main", "render", str(src),
                                   "--connect", publisher.endpoint, "--out",
                                   str(tmp_path / "f"), "--frames", "100", "--size", "64"],
                                  stderr=subprocess.PIPE)
        assert publisher.wait_for_subscriber(30)
        k = 0
        while render.poll() is None and k < 500:
            publisher.send(LipFrame(k, k * 0.04, NEUTRAL_LIP, {
                "open": 0.0, "voice": 1.0, "accent": float(k % 25 < 5)}, [1.0],
                t_wall=time.time()))
            k += 1
            time.sleep(0.04)
        assert render.wait(30) == 0, render.stderr.read().decode()
    shots = np.stack([np.asarray(Image.open(f), np.int16)[: int(0.55 * 64)]
                      for f in sorted((tmp_path / "f").glob("*.png"))])
    assert len(shots) == 100
    assert np.abs(shots - shots[0]).mean(axis=(1, 2, 3)).max() > 1.0


class _Scripted(Life):
    """Life that is at the (blink, brow) pair a test names, the head at rest."""

    def at(self, t: float) -> LifeState:
        return LifeState(blink=self.script[t][0], brow=self.script[t][1])


def _points(cartoon) -> list:
    return [(name, ln.name, ln.on, ln.points.tolist()) for name, part in cartoon.parts.items()
            for ln in part.lines]


@pytest.mark.parametrize("landmarks", [True, False])
def test_the_pose_keeps_blinks_and_brows_apart_and_draws_what_both_templates_draw(landmarks):
    """The pose keeps the shut eyes per blink and the raised brows per brow: whatever order the
    pairs come in (the blink changing alone, the brow alone, both, pairs seen before) and
    when an expression changes the cartoon under them, each pose is the cartoon the blink
    template then the brows template make of it, and the brows are the same objects while only
    the blink changes on a cartoon with landmarks (the server's cue that they did not move)."""
    from dataclasses import replace

    from pictoon.render.pose import Pose

    base = sample_cartoon()
    base = base if landmarks else replace(base, landmarks=None)
    from pictoon.editor.expressions import life_template

    blink, brows, smile = life_template("blink"), life_template("brows_up"), library()["smile"]
    life = _Scripted(shut=blink.apply, raise_brows=brows.apply)
    pairs = [(0, 0), (0.5, 0), (0.5, 0.3), (1.0, 0.3), (1.0, 0.6), (0, 0.6), (0.5, 0.6),
             (0.5, 0.3), (0, 0), (1.0, 0.6)]
    life.script = {float(i): pair for i, pair in enumerate(pairs + pairs)}
    smiling, smiled = len(pairs), smile.apply(base, 0.8)  # an expression's cartoon, kept
    pose = Pose(base, lambda c, t: c if t < smiling else smiled, life=life)
    shown = None
    for t, (b, w) in life.script.items():
        got = pose.pose(t, move_head=False)
        expressed = base if t < smiling else smiled
        want = brows.apply(blink.apply(expressed, b), w)
        assert _points(got) == _points(want), (t, b, w)
        if landmarks and shown is not None and w == life.script[t - 1][1] and t != smiling:
            assert got.parts["brow_left"] is shown.parts["brow_left"], (t, b, w)
        shown = got
