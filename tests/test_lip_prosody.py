"""Prosody in the lip stream: pitch against known pitch and pYIN, voicing, accent, the wire."""

from __future__ import annotations

import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from lip_fixtures import dbfs_noise
from prosody_fixtures import compare, espeak_voices, grid_clips, pooled, track
from pictoon.daemon.prosody import SCALARS, PitchTracker, Prosody
from pictoon.protocol.wire import LipFrame, decode, encode_lip

ROOT = Path(__file__).resolve().parent.parent
PREVIOUS_WIRE = "4579e57"  # the last commit before prosody joined the lip frames


def bursts(freqs, rate=16000, on=0.4, off=0.2, amps=None) -> np.ndarray:
    """Tones of the given f0 (with two harmonics, like a voice), `on` seconds each, with `off`
    seconds of silence after each: syllables, so the voice detector's floor stays low."""
    parts = []
    for i, f in enumerate(freqs):
        t = np.arange(int(on * rate)) / rate
        a = 0.2 if amps is None else amps[i]
        x = a * (np.sin(2 * np.pi * f * t) + 0.5 * np.sin(4 * np.pi * f * t + 0.3)
                 + 0.25 * np.sin(6 * np.pi * f * t + 1.0))
        parts += [x * np.hanning(x.size) ** 0.2, np.zeros(int(off * rate))]
    return np.concatenate(parts).astype(np.float32)


def semitones(a, b):
    return 12.0 * np.log2(np.asarray(a) / b)


@pytest.mark.parametrize("rate", [16000, 44100, 48000])
def test_tones_have_their_pitch_at_any_rate(rate):
    freqs = [65.0, 98.0, 147.0, 220.0, 330.0, 440.0]
    x = bursts(freqs, rate)
    tr = track(x, rate)
    step = round(0.6 / 0.04)
    for k, f in enumerate(freqs):
        inside = slice(k * step + 2, k * step + 8)  # well inside the burst
        assert np.all(tr.voiced[inside] > 0.7), f
        assert np.max(np.abs(semitones(tr.f0[inside], f))) < 0.1, f


def test_a_sweep_follows_its_analytic_pitch():
    rate, seconds, f_lo, f_hi = 16000, 1.2, 90.0, 360.0
    t = np.arange(int(seconds * rate)) / rate
    # f(t) = f_lo (f_hi / f_lo)^(t / T): two octaves, exponentially, as intonation moves
    k = np.log(f_hi / f_lo) / seconds
    lead = int(0.4 * rate)  # silence first, as before an utterance (the voice detector's floor)
    x = np.concatenate((np.zeros(lead), 0.2 * np.sin(2 * np.pi * f_lo * (np.exp(k * t) - 1) / k)))
    tr = track(x.astype(np.float32), rate)
    centre = (np.arange(len(tr.f0)) * 640 + 160 - lead) / rate  # each frame's window centre
    truth = f_lo * np.exp(k * centre)
    inside = (centre > 0.1) & (centre < seconds - 0.1)
    assert np.all(tr.voiced[inside] > 0.9)
    assert np.max(np.abs(semitones(tr.f0[inside], truth[inside]))) < 0.3


def test_espeak_voices_at_set_pitches_agree_with_pyin():
    results, medians = [], {}
    for name, x, rate in espeak_voices():
        r = compare(x, rate)
        results.append(r)
        tr = track(x, rate)
        medians[name] = float(np.median(tr.f0[tr.voiced >= 0.5]))
    for voice in ("en", "en+f3", "de"):  # espeak's -p raises the voice
        assert medians[f"{voice} -p 20"] < medians[f"{voice} -p 50"] < medians[f"{voice} -p 80"]
    all_ = pooled(results)
    assert all_.median_error <= 0.5
    assert all_.agree / all_.frames >= 0.9
    assert all(r.median_error <= 0.5 for r in results)


def test_grid_speakers_agree_with_pyin_without_octave_jumps():
    results = [compare(x, rate) for _, x, rate in grid_clips()]
    all_ = pooled(results)
    assert all_.median_error <= 0.5
    assert all_.agree / all_.frames >= 0.9
    assert all_.octave_errors == 0 and all_.jumps == 0  # no halving or doubling


def test_pitch_is_semitones_against_the_running_median():
    # four syllables at 150 Hz set the median, then one 3 semitones up, one 4 down
    up, down = 150.0 * 2 ** (3 / 12), 150.0 * 2 ** (-4 / 12)
    x = bursts([150.0] * 6 + [up, down])
    tr = track(x, 16000)
    step = round(0.6 / 0.04)
    at = lambda k: slice(k * step + 2, k * step + 8)  # noqa: E731
    np.testing.assert_allclose(tr.pitch[at(3)], 0.0, atol=0.1)
    np.testing.assert_allclose(tr.pitch[at(6)], 3.0, atol=0.15)
    np.testing.assert_allclose(tr.pitch[at(7)], -4.0, atol=0.15)
    assert np.all(tr.pitch[tr.voiced < 0.5] == 0.0)


def test_accent_marks_the_higher_or_louder_syllable():
    x = bursts([120.0] * 5 + [120.0 * 2 ** (5 / 12)] + [120.0] * 3 + [120.0],
               amps=[0.1] * 9 + [0.4])
    tr = track(x, 16000)
    step = round(0.6 / 0.04)
    peak = [float(tr.accent[k * step + 2:k * step + 8].mean()) for k in range(10)]
    assert peak[5] > 0.6 and peak[9] > 0.6  # 5 semitones up; 12 dB louder
    assert max(peak[2:5] + peak[6:9]) < 0.15
    assert np.all((tr.accent >= 0) & (tr.accent <= 1))


@pytest.mark.parametrize("x", [np.zeros(32000, np.float32), dbfs_noise(2.0, 16000, -30.0),
                               dbfs_noise(2.0, 16000, -60.0, seed=3)],
                         ids=["silence", "noise -30 dBFS", "noise -60 dBFS"])
def test_silence_and_noise_are_not_voiced(x):
    tr = track(x, 16000)
    assert np.mean(tr.voiced < 0.5) >= 0.97
    assert np.all(tr.pitch[tr.voiced < 0.5] == 0.0) and np.all(tr.accent < 0.5)


def test_the_tracker_is_causal_and_cut_anywhere_the_same():
    x = bursts([110.0, 180.0, 140.0]).astype(np.float64)
    frames = x[:len(x) // 640 * 640].reshape(-1, 640)
    whole = PitchTracker().push(frames)
    one = PitchTracker()
    f0 = np.concatenate([one.push(frames[i:i + 1]).f0 for i in range(len(frames))])
    np.testing.assert_allclose(f0, whole.f0, rtol=1e-9)
    changed = frames.copy()
    changed[20:] = np.random.default_rng(0).normal(size=changed[20:].shape)
    np.testing.assert_array_equal(PitchTracker().push(changed).f0[:20], whole.f0[:20])


def test_a_batch_picks_what_frame_by_frame_picks():
    """A file's frames are picked all at once (`picks`), the stream's one by one (`pick`): the
    same f0 and aperiodicity, to the bit, on voiced frames, noise (no dip below the
    threshold: the range's lowest point) and silence (a flat d')."""
    rng = np.random.default_rng(1)
    x = np.concatenate((bursts([95.0, 210.0, 380.0]), rng.normal(0, 0.1, 6400),
                        np.zeros(3200))).astype(np.float64)
    frames = x[:len(x) // 640 * 640].reshape(-1, 640)
    tracker = PitchTracker()
    dn = tracker.normalised_difference(tracker.windows(frames))
    f0, ap = tracker.picks(dn)
    one = np.array([tracker.pick(row) for row in dn])
    np.testing.assert_array_equal(f0, one[:, 0])
    np.testing.assert_array_equal(ap, one[:, 1])
    assert (ap < 0.2).sum() > 10 and (ap > 0.5).sum() > 5  # both kinds of frame were there


def test_prosody_scalars_are_in_every_frame_in_order():
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync

    frames = LipSync(LipModel.load(), rate=16000).push(bursts([130.0, 170.0]))
    assert frames and all(tuple(f.scalars)[4:] == SCALARS for f in frames)
    assert Prosody().push(np.zeros((0, 640)), np.zeros(0), np.zeros(0)).shape == (0, 3)


def _previous_wire() -> types.ModuleType:
    """protocol/wire.py as it was before the prosody scalars, loaded as a module beside the
    current one (its relative import finds today's `pictoon.protocol.errors`)."""
    try:
        source = subprocess.run(
            ["git", "-C", str(ROOT), "show", f"{PREVIOUS_WIRE}:protocol/wire.py"],
            capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip(f"not a git checkout with commit {PREVIOUS_WIRE}")
    name = "pictoon.protocol._wire_before_prosody"
    module = types.ModuleType(name)
    module.__package__ = "pictoon.protocol"
    sys.modules[name] = module  # dataclasses look their module up there
    try:
        exec(compile(source, f"{PREVIOUS_WIRE}:protocol/wire.py", "exec"), module.__dict__)
    finally:
        del sys.modules[name]
    return module


def test_the_previous_reader_decodes_frames_with_prosody():
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync

    old = _previous_wire()
    assert "pitch" not in old.SCALAR_NAMES  # it is the reader from before
    x = bursts([120.0, 160.0, 200.0])
    for new in LipSync(LipModel.load(), rate=16000).push(x)[::5]:
        msg = encode_lip(new)
        got = old.decode(msg)
        assert isinstance(got, old.LipFrame)
        assert got.scalars == decode(msg).scalars  # every scalar, the new ones included
        assert set(SCALARS) <= set(got.scalars) and got.seq == new.seq
        np.testing.assert_array_equal(got.points, new.points)
        np.testing.assert_array_equal(got.weights, new.weights)
        # and what the old writer makes, today's reader reads
        back = decode(old.encode_lip(old.LipFrame(seq=got.seq, t=got.t, points=got.points,
                                                  scalars=got.scalars, weights=got.weights)))
        assert isinstance(back, LipFrame) and back.scalars == got.scalars


def test_features_kept_for_training_hold_no_audio_and_give_zero_prosody():
    from pictoon.daemon.features import FeatureStream
    from pictoon.daemon.model import LipModel
    from pictoon.daemon.stream import LipSync

    model = LipModel.load()
    x = bursts([130.0, 170.0])
    batch = FeatureStream(model.features, 16000).push(x)  # as training pairs keep them
    assert batch.samples is None
    frames = LipSync(model, rate=16000).push_features(batch)
    assert frames and all(f.scalars[k] == 0.0 for f in frames for k in SCALARS)
    live = LipSync(model, rate=16000).push(x)  # the daemon's way: the same lips, and prosody
    np.testing.assert_array_equal([f.points for f in live], [f.points for f in frames])
    assert max(f.scalars["voiced"] for f in live) > 0.9
