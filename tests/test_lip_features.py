"""Audio reading, streaming resampling and the causal MFCC + delta features."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest
from scipy.io import wavfile

from lip_fixtures import dbfs_noise, speech, tone
from pictoon.daemon.audio import Resampler, read_audio
from pictoon.daemon.features import FeatureConfig, FeatureStream, RunningNorm
from pictoon.protocol.errors import PictoonError


def chunked(push, x, seed=0, most=3000):
    rng = np.random.default_rng(seed)
    out, i = [], 0
    while i < len(x):
        n = int(rng.integers(1, most))
        out.append(push(x[i:i + n]))
        i += n
    return out


@pytest.mark.parametrize("rate_in", [8000, 22050, 44100, 48000])
def test_resampler_is_chunk_invariant_and_keeps_a_tone(rate_in):
    x = tone(1.0, rate_in, freq=440, amp=0.5)
    whole = Resampler(rate_in, 16000).push(x)
    parts = np.concatenate(chunked(Resampler(rate_in, 16000).push, x))
    np.testing.assert_array_equal(whole, parts)
    assert abs(len(whole) - 16000) <= 1
    t = np.arange(len(whole)) / 16000
    amp = 2 * abs(np.mean(whole[4000:] * np.exp(-2j * np.pi * 440 * t[4000:])))
    assert amp == pytest.approx(0.5, abs=0.01)


def test_resampler_removes_what_the_new_rate_cannot_hold():
    x = tone(1.0, 48000, freq=12000, amp=0.5)  # above 8 kHz: must not alias into the band
    y = Resampler(48000, 16000).push(x)
    assert np.sqrt(np.mean(y[2000:] ** 2)) < 0.005


def test_features_have_18_dims_and_ignore_chunking():
    x, rate = speech()
    cfg = FeatureConfig()
    assert cfg.dim == 18
    whole = FeatureStream(cfg, rate).push(x)
    assert whole.raw.shape == (len(x) * 16000 // rate // 640, 18)
    stream = FeatureStream(cfg, rate)
    parts = chunked(stream.push, x)
    np.testing.assert_allclose(np.vstack([p.raw for p in parts]), whole.raw, atol=1e-9)
    np.testing.assert_allclose(np.concatenate([p.voice for p in parts]), whole.voice, atol=1e-9)


def test_features_are_causal():
    """What comes after a frame never changes it."""
    x, rate = speech()
    cut = len(x) // 2
    a = FeatureStream(FeatureConfig(), rate).push(x[:cut])
    b = FeatureStream(FeatureConfig(), rate).push(np.concatenate((x[:cut], -x[cut:] * 3)))
    np.testing.assert_allclose(b.raw[:len(a)], a.raw, atol=1e-9)


def test_deltas_are_the_causal_slope_over_three_frames():
    x, rate = speech()
    f = FeatureStream(FeatureConfig(), rate).push(x).raw
    static, delta = f[:, :9], f[:, 9:]
    np.testing.assert_allclose(delta[2:], (static[2:] - static[:-2]) / 2, atol=1e-12)
    np.testing.assert_allclose(delta[0], 0.0, atol=1e-12)


def test_level_invariance_comes_from_the_running_normalisation():
    """The same speech 20 dB quieter: raw energy drops, normalised features converge."""
    x, rate = speech()
    x = np.tile(x, 3)
    cfg = FeatureConfig()
    loud, quiet = (FeatureStream(cfg, rate).push(x * g) for g in (1.0, 0.1))
    voiced = loud.voice > 0.5
    assert np.mean(loud.raw[voiced, 0] - quiet.raw[voiced, 0]) == pytest.approx(np.log(100),
                                                                                rel=0.05)
    start = loud.raw[loud.voice > 0.5]
    zs = [RunningNorm.for_config(cfg, start.mean(0), start.var(0)).push(b.raw, b.voice > 0.5)
          for b in (loud, quiet)]
    index = np.arange(len(voiced))
    early, late = voiced & (index < len(voiced) // 3), voiced & (index > len(voiced) * 2 // 3)
    before = np.abs(zs[0][early, 0] - zs[1][early, 0])
    after = np.abs(zs[0][late, 0] - zs[1][late, 0])
    assert after.mean() < 0.5 * before.mean()  # the gap halves every half-life of voice


def test_running_norm_ignores_silent_frames():
    cfg = FeatureConfig()
    norm = RunningNorm.for_config(cfg, np.zeros(18), np.ones(18))
    norm.push(np.full((500, 18), -40.0), np.zeros(500, bool))
    np.testing.assert_array_equal(norm.mean, np.zeros(18))
    norm.push(np.full((500, 18), 2.0), np.ones(500, bool))
    assert norm.mean == pytest.approx(np.full(18, 2.0), abs=0.05)


def test_voice_activity_separates_speech_from_silence_and_noise():
    x, rate = speech()
    cfg = FeatureConfig()
    silent = FeatureStream(cfg, rate).push(np.zeros(rate * 2, np.float32)).voice
    noisy = FeatureStream(cfg, rate).push(dbfs_noise(2, rate, -40)).voice
    talk = FeatureStream(cfg, rate).push(x + dbfs_noise(len(x) / rate, rate, -40)).voice
    clean = FeatureStream(cfg, rate).push(x).voice
    assert silent.max() < 0.05 and (noisy < 0.5).mean() > 0.95
    speaking = clean > 0.5
    assert 0.5 < speaking.mean() < 0.9  # the half seconds of silence around it are not voice
    # −40 dBFS noise under −20 dBFS speech: only the faintest consonants drown
    assert (talk[speaking] > 0.5).mean() > 0.65


@pytest.mark.parametrize("codec,channels,rate", [("pcm_s16le", 1, 16000), ("pcm_s24le", 2, 44100),
                                                  ("pcm_u8", 1, 8000), ("pcm_f32le", 2, 48000),
                                                  ("pcm_s32le", 1, 22050)])
def test_read_audio_reads_any_wav(tmp_path, codec, channels, rate):
    path = tmp_path / "a.wav"
    subprocess.run(["ffmpeg", "-v", "error", "-f", "lavfi", "-i",
                    "sine=frequency=300:duration=0.5", "-af", "volume=2", "-ar", str(rate),
                    "-ac", str(channels), "-c:a", codec, str(path)], check=True)
    x, r = read_audio(path)
    assert r == rate and x.dtype == np.float32 and x.ndim == 1
    assert len(x) == rate // 2
    peak = np.abs(x).max()
    assert 0.15 < peak < 0.3  # the sine's 0.25 (stereo upmix may scale it by 1/√2)


def test_read_audio_falls_back_to_ffmpeg_for_other_formats(tmp_path):
    path = tmp_path / "a.mp3"
    subprocess.run(["ffmpeg", "-v", "error", "-f", "lavfi", "-i",
                    "sine=frequency=300:duration=0.5", "-ar", "44100", str(path)], check=True)
    x, r = read_audio(path)
    assert r == 44100 and 0.4 * 44100 < len(x) < 0.6 * 44100 and np.abs(x).max() > 0.05


def test_read_audio_refuses_bad_files(tmp_path):
    good = tmp_path / "good.wav"
    wavfile.write(good, 16000, (tone(0.5, 16000) * 32767).astype(np.int16))
    cases = {"missing.wav": None, "empty.wav": b"", "text.wav": b"hello, not audio\n" * 20,
             "cut.wav": good.read_bytes()[:5000], "head.wav": good.read_bytes()[:30]}
    for name, data in cases.items():
        path = tmp_path / name
        if data is not None:
            path.write_bytes(data)
        with pytest.raises(PictoonError, match=name):
            read_audio(path)
    with pytest.raises(PictoonError, match="truncated"):
        read_audio(tmp_path / "cut.wav")


def test_fast_features_equal_python_speech_features():
    """`FeatureStream` computes with precomputed maps (`FeatureMaps`) what calling
    python_speech_features gives: its filterbank energies of the high-passed, pre-emphasised,
    Hamming-windowed signal, then log, DCT-II, lifter, c0 = log band sum, the four windows'
    mean and the causal deltas (s_t − s_{t−2}) / 2."""
    from python_speech_features import base as psf
    from python_speech_features import sigproc
    from scipy import signal
    from scipy.fftpack import dct

    from pictoon.daemon.features import _DITHER

    cfg = FeatureConfig()
    x, rate = speech()
    x = Resampler(rate, cfg.rate).push(x).astype(np.float32)
    got = FeatureStream(cfg, cfg.rate).push(x).raw

    y = np.clip(x, -1, 1).astype(np.float64) + np.tile(_DITHER, x.size // 4 + 1)[:x.size]
    sos = signal.butter(2, cfg.highpass, "highpass", fs=cfg.rate, output="sos")
    y = signal.sosfilt(sos, y, zi=signal.sosfilt_zi(sos) * y[0])[0]
    n = y.size // cfg.frame_len
    emph = sigproc.preemphasis(np.r_[0.0, y[:n * cfg.frame_len]], cfg.preemph)[1:]
    history = np.zeros(round((cfg.winlen - cfg.winstep) * cfg.rate))  # silence before
    bands, _ = psf.fbank(np.r_[history, emph], cfg.rate, cfg.winlen, cfg.winstep, cfg.nfilt,
                         cfg.nfft, cfg.lowfreq, cfg.highfreq, preemph=0, winfunc=np.hamming)
    bands = np.maximum(bands, 1e-10)
    cep = psf.lifter(dct(np.log(bands), type=2, axis=1, norm="ortho")[:, :cfg.numcep],
                     cfg.ceplifter)
    cep[:, 0] = np.log(bands.sum(axis=1))
    static = cep.reshape(n, -1, cfg.numcep).mean(axis=1)
    before = np.vstack((static[:1], static[:1], static[:-2]))  # the stream starts steady
    assert got.shape == (n, cfg.dim)
    np.testing.assert_allclose(got, np.hstack((static, (static - before) / 2)), atol=1e-9)
