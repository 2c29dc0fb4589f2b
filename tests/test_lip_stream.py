"""The streaming processor: same output however the audio is cut, closed in silence, robust."""

from __future__ import annotations

import numpy as np
import pytest

from lip_fixtures import dbfs_noise, speech
from pictoon.daemon.model import LipModel
from pictoon.daemon.stream import LipSync
from pictoon.protocol.mouth import lip_scalars
from pictoon.protocol.wire import LipFrame, decode, encode_lip


@pytest.fixture(scope="module")
def model() -> LipModel:
    return LipModel.load()


def run(model, x, rate, block=None, **kw) -> list[LipFrame]:
    sync = LipSync(model, rate=rate, **kw)
    if block is None:
        return sync.push(x) + sync.flush()
    out = []
    for i in range(0, len(x), block):
        out += sync.push(x[i:i + block])
    return out + sync.flush()


def assert_valid(frames, model):
    for i, f in enumerate(frames):
        assert f.seq == i and f.t == pytest.approx(0.04 * i)
        assert f.points.shape == (20, 2) and np.isfinite(f.points).all()
        assert f.weights.shape == (model.n_classes,)
        assert f.weights.sum() == pytest.approx(1.0, abs=1e-5) and (f.weights >= 0).all()
        assert set(f.scalars) == {"open", "width", "round", "voice", "pitch", "voiced", "accent"}
        assert all(np.isfinite(v) for v in f.scalars.values())
        assert 0.0 <= f.scalars["voice"] <= 1.0 and f.model_id == model.model_id
        assert f.t_wall == 0.0


def test_blocks_of_any_size_give_the_same_frames(model):
    x, rate = speech()
    whole = run(model, x, rate)
    assert len(whole) == int(np.ceil(len(x) / rate / 0.04 - 1e-9))
    for block in (rate // 25, 333, 4096):
        cut = run(model, x, rate, block)
        assert len(cut) == len(whole)
        np.testing.assert_allclose([f.points for f in cut], [f.points for f in whole],
                                   atol=1e-5)
    assert_valid(whole, model)


def test_points_weights_and_scalars_agree(model):
    x, rate = speech()
    for f in run(model, x, rate)[::7]:
        np.testing.assert_allclose(f.points, model.lips(f.weights[None].astype(float))[0],
                                   atol=1e-5)
        for k, v in lip_scalars(f.points).items():
            assert f.scalars[k] == pytest.approx(v, abs=1e-5)


def test_speech_opens_the_mouth(model):
    x, rate = speech()
    frames = run(model, x, rate)
    opening = np.array([f.scalars["open"] for f in frames])
    voice = np.array([f.scalars["voice"] for f in frames])
    assert opening[voice > 0.5].mean() > 0.06
    assert opening[voice > 0.5].max() > 0.12
    assert opening[:10].max() < 0.05  # the half second of silence before it


@pytest.mark.parametrize("noise_dbfs", [None, -40.0])
def test_silence_keeps_the_mouth_closed(model, noise_dbfs):
    rate = 48000
    x = np.zeros(rate * 10, np.float32) if noise_dbfs is None else dbfs_noise(10, rate, noise_dbfs)
    frames = run(model, x, rate, block=rate // 25)
    closed = np.mean([f.scalars["open"] < 0.05 for f in frames])
    assert closed >= 0.95


def test_silence_after_speech_closes_the_mouth(model):
    x, rate = speech()
    x = np.concatenate((x, dbfs_noise(3, rate, -40)))
    frames = run(model, x, rate)
    tail = [f.scalars["open"] for f in frames[-60:]]
    assert np.mean(np.array(tail) < 0.05) >= 0.95


@pytest.mark.parametrize("case", ["nan", "inf", "clipping", "dc", "8khz", "int16", "stereo",
                                  "huge", "tiny_blocks", "empty"])
def test_bad_samples_give_valid_frames(model, case):
    x, rate = speech()
    if case == "nan":
        x = x.copy()
        x[::50] = np.nan
    elif case == "inf":
        x = x.copy()
        x[1000:1500] = np.inf
        x[3000] = -np.inf
    elif case == "clipping":
        x = np.clip(x * 30, -1, 1)
    elif case == "dc":
        x = x * 0.5 + 0.5
    elif case == "8khz":
        from pictoon.daemon.audio import Resampler
        x, rate = Resampler(rate, 8000).push(x), 8000
    elif case == "int16":
        x = (x * 32767).astype(np.int16)
    elif case == "stereo":
        x = np.stack((x, -x * 0.5), axis=1)
    elif case == "huge":
        x = x * 1e6
    elif case == "empty":
        x = np.zeros(0, np.float32)
    frames = run(model, x, rate, block=7 if case == "tiny_blocks" else 960)
    assert_valid(frames, model)
    if case in ("clipping", "dc", "8khz", "int16"):
        assert max(f.scalars["open"] for f in frames) > 0.05  # still talks


def test_dc_offset_alone_is_silence(model):
    frames = run(model, np.full(48000 * 3, 0.4, np.float32), 48000)
    assert np.mean([f.scalars["open"] < 0.05 for f in frames]) >= 0.95


def test_lookahead_delays_nothing_but_sees_ahead(model):
    x, rate = speech()
    plain = run(model, x, rate)
    ahead = run(model, x, rate, lookahead=2)
    assert len(ahead) == len(plain)
    sync = LipSync(model, rate=rate, lookahead=2)
    assert len(sync.push(x[: rate // 25 * 5])) == 3  # five frames in, three out


def test_frames_travel_over_the_wire(model):
    x, rate = speech()
    for f in run(model, x, rate)[::10]:
        g = decode(encode_lip(f))
        np.testing.assert_array_equal(g.points, f.points)
        assert g.scalars == pytest.approx(f.scalars) and g.model_id == f.model_id
