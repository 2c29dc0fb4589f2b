"""Training from real paired speech: pairs folders, augmentation, the posterior network."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from lip_fixtures import pictoon, speech
from pictoon.daemon.features import FeatureConfig
from pictoon.daemon.model import LipModel, ModelError
from pictoon.daemon.net import stack_context
from pictoon.daemon.pairs import frame_lips, read_pairs_folder, split_names
from pictoon.daemon.stream import LipSync
from pictoon.protocol.errors import PictoonError

S1 = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "grid_s1"


def small_folder(root: Path, n: int = 24) -> Path:
    """The first `n` clips of grid_s1, laid out as a pairs folder."""
    marks = np.load(S1 / "landmarks.npz")
    names = sorted(marks.files)[:n]
    (root / "audio").mkdir(parents=True)
    (root / "align").mkdir()
    np.savez(root / "landmarks.npz", **{k: marks[k] for k in names})
    for k in names:
        shutil.copy(S1 / "audio" / f"{k}.flac", root / "audio")
        shutil.copy(S1 / "align" / f"{k}.align", root / "align")
    return root


def test_a_pairs_folder_reads_audio_faces_and_words(tmp_path):
    recs = read_pairs_folder(small_folder(tmp_path / "s1", 3))
    assert [r.name for r in recs] == sorted(r.name for r in recs) and len(recs) == 3
    r = recs[0]
    assert r.rate == 16000 and r.faces.shape == (75, 68, 2) and r.found.all()
    assert abs(len(r.audio) / r.rate - 3.0) < 0.05
    assert r.words[0][2] == "sil" and r.words[1][2] == "bin" and r.words[-1][2] == "sil"


def test_split_keeps_a_calibration_and_a_test_tenth_apart():
    names = [f"c{i:03d}" for i in range(200)]
    train, cal, test = split_names(names)
    assert (len(train), len(cal), len(test)) == (160, 20, 20)
    assert not set(cal) & set(test) and not (set(cal) | set(test)) & set(train)
    assert split_names(reversed(names)) == (train, cal, test)  # by name, not by order


def test_frame_lips_follow_the_video_and_a_faster_tempo():
    cfg = FeatureConfig()
    lips = np.zeros((50, 20, 2))
    lips[:, 0, 0] = np.arange(50)  # video frame index in one coordinate
    same = frame_lips(lips, 25.0, 50, cfg)
    assert np.allclose(same[:, 0, 0], np.arange(50))
    fast = frame_lips(lips, 25.0, 45, cfg, tempo=1.25)  # audio plays 1.25x: frame j shows 1.25 j
    assert np.allclose(fast[:30, 0, 0], (np.arange(30) + 0.5) * 1.25 - 0.5)
    assert np.isnan(fast[-1, 0, 0])  # past the video's end


@pytest.mark.parametrize("breakage, named", [
    ("no audio", "audio/bbaf3s.flac: missing"),
    ("bad shape", "has landmarks of shape (75, 20, 2)"),
    ("too short", "shorter than one 40 ms frame"),
    ("no landmarks", "landmarks.npz: missing"),
])
def test_train_lips_refuses_a_bad_pairs_folder_and_writes_nothing(tmp_path, breakage, named):
    folder = small_folder(tmp_path / "s1", 3)
    marks = dict(np.load(folder / "landmarks.npz"))
    if breakage == "no audio":
        (folder / "audio" / "bbaf3s.flac").unlink()
    elif breakage == "bad shape":
        marks["bbaf3s"] = marks["bbaf3s"][:, :20]
        np.savez(folder / "landmarks.npz", **marks)
    elif breakage == "too short":
        import soundfile
        soundfile.write(folder / "audio" / "bbaf3s.flac", np.zeros(100, np.float32), 16000)
    else:
        (folder / "landmarks.npz").unlink()
    out = tmp_path / "m.lipmodel.npz"
    res = pictoon("train-lips", "--pairs", str(folder), "-o", str(out))
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0] and str(folder) in lines[0]
    assert not out.exists() and not list(tmp_path.glob("*.tmp*"))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A small model trained by the command on 24 real clips (one variation, two epochs)."""
    root = tmp_path_factory.mktemp("pairs")
    out = root / "s1.lipmodel.npz"
    res = pictoon("train-lips", "--pairs", str(small_folder(root / "s1")), "-o", str(out),
                  "--variations", "1", "--epochs", "2", timeout=600)
    assert res.returncode == 0, res.stderr
    return LipModel.load(out)


def test_train_lips_pairs_learns_shapes_gaussians_and_a_network(trained):
    m = trained
    assert m.net is not None and m.net.n_classes == m.n_classes >= 2
    assert m.meta["corpus"]["kind"] == "real pairs" and m.meta["speakers"] == ["s1"]
    assert m.meta["clips"] == {"train": 20, "calibration": 2, "test": 2}
    cal = m.meta["calibration"]
    assert 1.0 <= cal["shape_gain"] <= 2.5 and len(cal["clips"]) == 2
    if cal["shape_gain"] < 2.5:  # spread until the opening range is the tracked one
        assert cal["range_ratio"] == pytest.approx(1.0, abs=0.05)
    assert m.gate.low > 0  # steady noise (voice ~0.15) never opens the mouth
    # the network reads the current frame and `context` past ones: 19 inputs each
    assert m.net.w1.shape[0] == (m.net.context + 1) * (m.features.dim + 1)


def test_the_network_stream_is_the_same_for_any_chunking(trained):
    x, rate = speech()
    whole = LipSync(trained, rate=rate)
    a = whole.push(x) + whole.flush()
    parts = LipSync(trained, rate=rate)
    b = []
    for i in range(0, len(x), 1234):
        b += parts.push(x[i:i + 1234])
    b += parts.flush()
    assert len(a) == len(b) > 50
    assert np.allclose([f.weights for f in a], [f.weights for f in b], atol=1e-6)
    # the net and the paper's Gaussians are both there, and differ
    paper = LipSync(trained, rate=rate, posterior="paper")
    c = paper.push(x) + paper.flush()
    assert not np.allclose([f.weights for f in a], [f.weights for f in c], atol=1e-3)


def test_the_network_speaks_and_rests(trained):
    x, rate = speech()
    sync = LipSync(trained, rate=rate)
    opened = np.array([f.scalars["open"] for f in sync.push(x) + sync.flush()])
    pad = int(0.5 / 0.04)
    assert opened[3:pad - 2].max() < 0.05  # the silence before the sentence: shut
    assert opened[pad:-pad].max() > 0.08 and opened[pad:-pad].std() > 0.02  # it talks


def test_stack_context_puts_the_past_beside_the_present():
    x = np.arange(12, dtype=float).reshape(6, 2)
    s = stack_context(x, 2)
    assert s.shape == (6, 6)
    assert np.array_equal(s[3], [6, 7, 4, 5, 2, 3])  # t, t-1, t-2
    assert np.array_equal(s[0], [0, 1, 0, 0, 0, 0])  # before the stream: zeros
    hist = stack_context(x[4:], 2, history=x[2:4])  # a stream's later block
    assert np.array_equal(hist, s[4:])


def test_model_files_of_version_1_still_load_and_bad_networks_are_refused(trained):
    old = trained.to_bytes()
    with np.load(io.BytesIO(old)) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(bytes(arrays.pop("header")).decode())
    v1 = {k: v for k, v in header.items() if k not in ("net", "gate")} | {"version": 1}
    plain = {k: v for k, v in arrays.items() if not k.startswith("net_")}
    buf = io.BytesIO()
    np.savez(buf, header=np.frombuffer(json.dumps(v1).encode(), np.uint8), **plain)
    m = LipModel.from_bytes(buf.getvalue())
    assert m.net is None and (m.gate.low, m.gate.high) == (0.0, 1.0)
    with pytest.raises(ModelError, match="no posterior network"):
        LipSync(m, posterior="net")
    arrays["net_w2"] = arrays["net_w2"][:, :-1]
    buf = io.BytesIO()
    np.savez(buf, header=np.frombuffer(json.dumps(header).encode(), np.uint8), **arrays)
    with pytest.raises(PictoonError, match="net_w2"):
        LipModel.from_bytes(buf.getvalue(), "broken")


def test_an_ensemble_is_one_network_with_the_mean_of_the_logits():
    from pictoon.daemon.net import PosteriorNet, ensemble

    rng = np.random.default_rng(0)
    nets = [PosteriorNet(1, rng.normal(size=(6, 4)), rng.normal(size=4), rng.normal(size=(4, 3)),
                         rng.normal(size=3)) for _ in range(3)]
    x = rng.normal(size=(10, 6))
    logits = np.mean([np.tanh(x @ q.w1 + q.b1) @ q.w2 + q.b2 for q in nets], axis=0)
    expected = np.exp(logits) / np.exp(logits).sum(axis=1, keepdims=True)
    assert np.allclose(ensemble(nets).posterior(x), expected)
