"""The espeak-ng recipe: a lip model from synthetic speech in many languages and voices.

Inputs: the real mouth tracks in `../shared/data/mouth_tracks/` (lip shapes and the basic-shape
mixture) and espeak-ng (speech, lips from the articulation model). Fixed seeds make the same
model every time on the same versions of espeak-ng, NumPy and SciPy. It was the shipped default
until real paired speech arrived (`learn.py`); `pictoon train-lips --languages …` runs it, and
the benchmark's held-out-language test speaks through its corpus.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pictoon.protocol.errors import PictoonError

from . import espeak
from .articulation import ShapeBank
from .corpus import DEFAULT_LANGUAGES, Clip, draw_request, make_clip, sentences
from .features import FeatureConfig
from .lipspace import load_tracks
from .model import LipModel, Smoothing
from .train import Pair, fit_audio, lip_mixture, lip_model

REPO = Path(__file__).resolve().parent.parent
TRACKS = REPO.parent / "shared" / "data" / "mouth_tracks" / "weekly_address_68pt_25fps.npz"


@dataclass
class CorpusRecipe:
    """What the espeak corpus is made of; recorded in the model file."""

    languages: tuple[str, ...] = DEFAULT_LANGUAGES
    renditions: int = 6
    seed: int = 1
    sentences: slice = field(default_factory=lambda: slice(None))

    def describe(self) -> dict:
        """The recipe as the model's metadata records it (where its training data came from)."""
        return {"kind": "espeak-ng", "languages": list(self.languages),
                "renditions": self.renditions, "seed": self.seed}


def build_corpus(recipe: CorpusRecipe, bank: ShapeBank, cfg: FeatureConfig,
                 progress=None) -> list[Clip]:
    """The clips of `recipe`: every sentence of every language, `renditions` times, each with its
    own seeded draw of voice and acoustics, lips from `bank`, features by `cfg`; `progress` wraps
    the work in a bar."""
    texts = check_languages(recipe.languages)
    jobs = [(lang, text) for lang in recipe.languages
            for text in texts[lang][recipe.sentences] for _ in range(recipe.renditions)]
    rngs = [np.random.default_rng(s) for s in
            np.random.default_rng(recipe.seed).integers(0, 2 ** 32, size=len(jobs))]
    requests = [draw_request(text, lang, rng) for (lang, text), rng in zip(jobs, rngs)]
    spoken = espeak.speak_fresh(requests)
    work = zip(spoken, requests, jobs, rngs)
    if progress:
        work = progress(work, "corpus", len(jobs))
    return [make_clip(utt, req, lang, bank, cfg, rng) for utt, req, (lang, _), rng in work]


def check_languages(languages) -> dict[str, list[str]]:
    """The sentences of each of `languages`, once every one is known to have some (a `PictoonError`
    names an unknown one)."""
    texts = sentences()
    missing = [lang for lang in languages if lang not in texts]
    if missing:
        raise PictoonError(f"no training sentences for languages {missing} "
                           f"(have: {', '.join(sorted(texts))})")
    return texts


def train_default(tracks: Path = TRACKS, recipe: CorpusRecipe | None = None,
                  n_classes: int | None = None, cfg: FeatureConfig | None = None,
                  smoothing: Smoothing | None = None, progress=None,
                  name: str = "pictoon-default") -> LipModel:
    """The whole recipe: the lip mixture of the real `tracks` (`n_classes` basic shapes, default by
    MDL), the espeak corpus of `recipe`, the audio Gaussians over `cfg`'s features, the model
    called `name` with `smoothing`; `progress` shows bars."""
    recipe = recipe or CorpusRecipe()
    cfg = cfg or FeatureConfig()
    check_languages(recipe.languages)
    if not Path(tracks).is_file():
        raise PictoonError(f"{tracks}: mouth tracks not found (the shared data set)")
    real = np.vstack(load_tracks(tracks))
    bar = progress(None, "lip mixture (MDL)") if progress is not None else None
    mean, basis, mix, table = lip_mixture(real, n_classes=n_classes,
                                          progress=bar.update_to if bar is not None else None)
    if bar is not None:
        bar.close()
    meta = {"name": name, "created": time.strftime("%Y-%m-%d"),
            "corpus": recipe.describe(), "lip_shapes": {
                "source": "shared/data/mouth_tracks (dlib 68-point tracks, 25 fps)",
                "frames": int(len(real)), "order_selection": "MDL" if not n_classes else "fixed",
                "mdl": [[k, round(s, 1)] for k, s in table], "n": mix.k}}
    model = lip_model(cfg, mean, basis, mix, meta, smoothing)
    clips = build_corpus(recipe, ShapeBank(real), cfg, progress)
    return fit_audio(model, [Pair(c.features, c.lips) for c in clips])
