"""Training: espeak phoneme timings, articulation, corpus, `train-lips`, and real speech (GRID)."""

from __future__ import annotations

import numpy as np
import pytest

from lip_fixtures import GRID, grid_tracks, opening_correlations, pictoon
from pictoon.daemon import espeak
from pictoon.daemon.articulation import Articulator, classify
from pictoon.daemon.model import LipModel


@pytest.mark.parametrize("voice", ["en", "de+f3", "fr", "ru"])
def test_espeak_reports_phonemes_with_their_sample_positions(voice):
    utt = espeak.speak("Mama, bitte komm!" if voice.startswith("de") else "Hello mama, one two.",
                       voice)
    assert utt.rate == 22050 and len(utt.audio) > utt.rate // 2
    names = [n for n, _ in utt.phonemes]
    starts = np.array([s for _, s in utt.phonemes])
    assert len(names) > 6 and np.all(np.diff(starts) >= 0) and starts[-1] <= len(utt.audio)
    assert any(n.startswith("m") for n in names)
    # the speech lies between the first phoneme and the final pause
    assert names[-2].startswith("_") and starts[-1] == len(utt.audio)
    a, b = starts[0], starts[-2]
    inside = np.sqrt(np.mean(utt.audio[a:b] ** 2))
    assert inside > 5 * np.sqrt(np.mean(utt.audio[b + 500:] ** 2) + 1e-12)


def test_unknown_voice_is_an_error():
    from pictoon.protocol.errors import PictoonError
    with pytest.raises(PictoonError, match="no voice"):
        espeak.speak("hello", "xx-notalanguage")


def test_articulation_targets():
    (a_open, a_width, *_), = classify("a")
    (i_open, i_width, *_), = classify("i:")
    (u_open, u_width, *_), = classify("u:")
    assert a_open > i_open and u_width < 0.9 < i_width
    assert classify("p")[0][0] == classify("m")[0][0] == 0.0
    assert len(classify("aI")) == 2 and classify("_:")[0][0] == 0.0


def test_coarticulation_closes_the_lips_between_vowels():
    phon = [("_", 0.0), ("a", 0.1), ("m", 0.3), ("a", 0.38), ("_", 0.6)]
    times = np.arange(0, 0.7, 0.01)
    track = Articulator(tau=0.03).track(phon, 0.7, times)
    at = lambda t: track[int(round(t * 100)), 0]  # noqa: E731
    assert at(0.2) > 0.25 and at(0.34) < 0.05 and at(0.49) > 0.25 and at(0.65) < 0.05
    assert np.all(np.abs(np.diff(track[:, 0])) < 0.1)  # no jumps: the lips move


def test_corpus_is_reproducible():
    """Built twice (each time in processes that speak afresh), the corpus is the same."""
    script = """if True:
        import hashlib, numpy as np
        from pictoon.daemon.articulation import ShapeBank
        from pictoon.daemon.espeak_recipe import CorpusRecipe, build_corpus
        from pictoon.daemon.features import FeatureConfig
        from pictoon.protocol.mouth import NEUTRAL_LIP
        noise = np.random.default_rng(0).normal(scale=.05, size=(500, 20, 2))
        bank = ShapeBank(NEUTRAL_LIP + noise)
        recipe = CorpusRecipe(languages=("en", "fr"), renditions=2, sentences=slice(0, 2))
        clips = build_corpus(recipe, bank, FeatureConfig())
        assert all(len(c.lips) == len(c.features) for c in clips)
        h = hashlib.sha256()
        for c in clips:
            h.update(c.audio.tobytes()); h.update(c.lips.tobytes()); h.update(c.voice.encode())
        print(len(clips), len({c.voice for c in clips}), h.hexdigest())
    """
    import subprocess
    import sys
    runs = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           timeout=120) for _ in range(2)]
    assert all(r.returncode == 0 for r in runs), runs[0].stderr
    assert runs[0].stdout == runs[1].stdout
    n, voices, _ = runs[0].stdout.split()
    assert n == "8" and int(voices) >= 3


def test_train_lips_runs_the_recipe(tmp_path):
    out = tmp_path / "small.lipmodel.npz"
    res = pictoon("train-lips", "-o", str(out), "--languages", "en,de", "--renditions", "1",
                  "-n", "5", timeout=300)
    assert res.returncode == 0, res.stderr
    assert "corpus" in res.stderr  # the progress bar
    model = LipModel.load(out)
    assert model.n_classes == 5 and model.meta["corpus"]["languages"] == ["en", "de"]
    assert model.meta["lip_shapes"]["order_selection"] == "fixed"
    assert sum(model.meta["class_frames"]) > 500


def test_train_lips_refuses_bad_requests(tmp_path):
    out = tmp_path / "x.npz"
    res = pictoon("train-lips", "-o", str(out), "--languages", "xx")
    assert res.returncode == 2 and "no training sentences" in res.stderr
    res = pictoon("train-lips", "-o", str(out), "--video", str(tmp_path / "none.mp4"))
    assert res.returncode == 2 and "no such file" in res.stderr
    assert not out.exists()


def test_default_model_beats_a_volume_driven_mouth_on_real_speech():
    """The GRID clips are real speakers the default model never heard (it trained on espeak)."""
    ours, rms = opening_correlations(LipModel.load(), grid_tracks())
    assert np.mean(ours) > np.mean(rms) + 0.05
    assert np.mean(ours) > 0.5
    assert sum(o > r for o, r in zip(ours, rms)) >= 3


def test_train_lips_adapts_to_a_video(tmp_path):
    out = tmp_path / "me.lipmodel.npz"
    clips = [str(GRID / f"{n}.mpg") for n in ("brbk7n", "lbax4n", "lrwp9a")]
    res = pictoon("train-lips", "-o", str(out), "--video", *clips, timeout=300)
    assert res.returncode == 0, res.stderr
    base, model = LipModel.load(), LipModel.load(out)
    assert model.meta["adapted_from"] == base.model_id
    assert model.meta["video_frames"] == 3 * 75  # every video frame shows the face
    assert model.n_classes == base.n_classes and model.model_id != base.model_id
    # adapted on three speakers, it still beats the volume baseline on the fourth
    held_out = {"sbia1a": grid_tracks()["sbia1a"]}
    ours, rms = opening_correlations(model, held_out)
    assert ours[0] > rms[0]
