"""A lip model learned from real paired speech (`pictoon train-lips --pairs DIR`).

The paper's pipeline, trained on recordings of real mouths:

1. the basic lip shapes: the Gaussian mixture (MDL order) of the speakers' canonical lips;
2. every training clip is heard as recorded and `variations` more times as another vocal
   tract, microphone, room and level (`augment.vary`), so one speaker's recordings teach a model
   for every voice;
3. the paper's per-class Gaussians (eq. 6–7) and the feature normalisation from those pairs;
4. the discriminative posterior (`net.PosteriorNet`) over the same basic shapes, from the
   current and `context` past frames: `ensemble` networks from different seeds, their logits
   averaged (one seed's network is a draw whose r on unheard voices varies by ±0.03);
5. calibration on held-out sentences (never trained on; another tenth is left untouched for
   testing, `pairs.split_names`): the basic shapes are spread about the rest shape until the
   predicted opening spans the tracked one (the posterior mean of an unsure classifier would
   otherwise shrink every opening towards the middle).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from typing import Callable, Iterable

import numpy as np

from pictoon.protocol.mouth import NEUTRAL_LIP

from .augment import vary
from .features import FeatureConfig, FeatureStream
from .lipspace import MEASURE_MAP, inner_gap
from .model import LipModel, Smoothing, VoiceGate
from .net import PosteriorNet, ensemble, fit, frame_inputs, stack_context
from .pairs import Pair, Recording, canonical_lips, frame_lips, recorded_pairs, split_names
from .train import fit_audio, lip_mixture, lip_model, normalised

Progress = Callable[..., Iterable]  # (items, description, total, unit="clip") → items


@dataclass
class PairsRecipe:
    """Every choice of the training; recorded in the model file."""

    variations: int = 4  # varied copies of each training clip, beside the clip itself
    context: int = 6  # past frames the posterior network reads (240 ms)
    hidden: int = 64
    ensemble: int = 5  # networks from different seeds, their logits averaged
    epochs: int = 4
    classes: int | None = None  # basic lip shapes; None: chosen by MDL
    norm_halflife: float = 0.5  # seconds of voiced speech: a new voice is adapted within ~1 s
    floor_window: float = 1.0  # seconds of the voice detector's noise floor: noise after
    # speech (after digital silence, even) is no longer voice within a second
    smoothing: float = 0.6  # σ of the causal Gaussian, frames: the network already sees 240 ms
    gate: tuple[float, float] = (0.15, 0.4)  # voice → gate ramp: steady noise reaches ~0.15
    held_out_every: int = 10  # of every 10 clips by name, one calibrates and one tests
    seed: int = 1

    def describe(self) -> dict:
        """The recipe as the model's metadata records it (where its training data came from)."""
        return {"kind": "real pairs", **asdict(self)}


def varied_pairs(recordings: list[Recording], lips: list[np.ndarray], cfg: FeatureConfig,
                 copies: int, seed: int, progress: Progress | None = None) -> list[Pair]:
    """`copies` random variations (from `seed`) of every one of `recordings`, each paired with its
    `lips` at the times its audio now plays them, features by `cfg`; `progress` shows a bar."""
    rngs = np.random.default_rng(seed).spawn(len(recordings))
    work: Iterable = list(zip(recordings, lips, rngs))
    if progress is not None:
        work = progress(work, "varying voices", len(recordings))
    out = []
    for rec, track, rng in work:
        for _ in range(copies):
            v = vary(rec.audio, rec.rate, rng)
            feats = FeatureStream(cfg, v.rate).push(v.audio)
            framed = frame_lips(track, rec.fps, len(feats), cfg, v.tempo)
            after = np.arange(len(feats)) * cfg.frame >= v.speech / v.rate  # noise alone
            framed[after] = NEUTRAL_LIP
            out.append(Pair(feats, framed, rec.name))
    return out


def net_data(model: LipModel, pairs: list[Pair], context: int
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the network of `model` seeing `context` past frames: stacked inputs, target lips in the
    lip subspace and their classes, for the frames of `pairs` that have a tracked lip; the
    features pass the stream's normaliser."""
    inputs, lips = [], []
    for p, feats in zip(pairs, normalised(model, pairs)):
        x = stack_context(frame_inputs(feats, p.features.voice), context)
        inputs.append(x[p.tracked])
        lips.append(p.lips[p.tracked])
    lips_all = np.vstack(lips)
    return np.vstack(inputs), model.project(lips_all), model.assign(lips_all)


def opening_range(openings: np.ndarray) -> float:
    """The span of a mouth's openings: 95th minus 5th percentile."""
    lo, hi = np.percentile(openings, [5, 95])
    return float(hi - lo)


def predicted_openings(model: LipModel, pairs: list[Pair]) -> tuple[np.ndarray, np.ndarray]:
    """(predicted, tracked) openings over the tracked frames of `pairs`, as the stream makes them
    with `model`."""
    from .stream import LipSync

    pred, true = [], []
    for p in pairs:
        sync = LipSync(model, rate=model.features.rate)
        frames = sync.push_features(p.features) + sync.flush()
        pred.append(np.array([f.scalars["open"] for f in frames])[p.tracked])
        true.append(inner_gap(p.lips[p.tracked]))
    return np.concatenate(pred), np.concatenate(true)


def calibrate(model: LipModel, pairs: list[Pair]) -> tuple[LipModel, float, float]:
    """The model with its basic shapes spread about the rest shape by the gain γ that makes the
    predicted opening range match the tracked one on `pairs`: (model, γ, range ratio after).
    Eq. 8 is linear, so this is the same as speaking the posterior mean γ times as boldly."""
    pred, true = predicted_openings(model, pairs)
    gain = float(np.clip(opening_range(true) / max(opening_range(pred), 1e-6), 1.0, 2.5))
    rest = model.lip_means[model.rest]
    spread = replace(model, lip_means=rest + gain * (model.lip_means - rest))
    pred, true = predicted_openings(spread, pairs)
    return spread, gain, opening_range(pred) / opening_range(true)


def train_pairs(recordings: list[Recording], recipe: PairsRecipe | None = None,
                name: str = "pictoon-default", progress: Progress | None = None,
                log: Callable[[str], None] = lambda s: None) -> LipModel:
    """The whole recipe (see the module's steps) on `recordings` of real faces, with `recipe`
    (default: the shipped one's), for a model called `name`; `progress` shows bars and `log`
    hears each step."""
    recipe = recipe or PairsRecipe()
    cfg = FeatureConfig(norm_halflife=recipe.norm_halflife, floor_window=recipe.floor_window)
    lips = canonical_lips(recordings)
    train_names, held_names, test_names = split_names([r.name for r in recordings],
                                                      recipe.held_out_every)
    if not held_names:  # too few clips to hold any out: calibrate on the training clips
        held_names = train_names
    index = {r.name: i for i, r in enumerate(recordings)}
    train_i = [index[n] for n in train_names]
    held_i = [index[n] for n in held_names]
    tracked = np.vstack([lips[i] for i in train_i])
    tracked = tracked[np.isfinite(tracked).all(axis=(1, 2))]
    log(f"lip mixture over {len(tracked)} tracked frames")
    bar = progress(None, "lip shapes (MDL)") if progress is not None else None
    mean, basis, mix, table = lip_mixture(tracked, n_classes=recipe.classes,
                                          k_max=min(30, max(2, len(tracked) // 200)),
                                          progress=getattr(bar, "update_to", None))
    if bar is not None and hasattr(bar, "close"):  # a tqdm-like bar (an iterable has no close)
        bar.close()
    meta = {"name": name, "created": time.strftime("%Y-%m-%d"), "corpus": recipe.describe(),
            "speakers": sorted({r.speaker for r in recordings}),
            "clips": {"train": len(train_i), "calibration": len(held_i),
                      "test": len(test_names)},
            "lip_shapes": {"source": "real pairs (tracked lips)", "frames": int(len(tracked)),
                           "order_selection": "fixed" if recipe.classes else "MDL",
                           "mdl": [[k, round(s, 1)] for k, s in table], "n": mix.k}}
    model = replace(lip_model(cfg, mean, basis, mix, meta, Smoothing(sigma=recipe.smoothing)),
                    gate=VoiceGate(*recipe.gate))
    train_recs = [recordings[i] for i in train_i]
    train_lips = [lips[i] for i in train_i]
    pairs = recorded_pairs(train_recs, cfg, train_lips)
    pairs += varied_pairs(train_recs, train_lips, cfg, recipe.variations, recipe.seed, progress)
    model = fit_audio(model, pairs)
    net = _train_network(model, pairs, recipe, progress, log) if recipe.epochs > 0 else None
    held = recorded_pairs([recordings[i] for i in held_i], cfg, [lips[i] for i in held_i])
    model, gain, ratio = calibrate(replace(model, net=net), held)  # (net None: eq. 6-7)
    log(f"calibrated on {len(held)} held-out clips: basic shapes spread x{gain:.3f}, "
        f"opening range ratio {ratio:.3f}")
    return replace(model, meta=dict(model.meta, calibration={
        "shape_gain": round(gain, 4), "range_ratio": round(ratio, 4), "clips": held_names}))


def _train_network(model: LipModel, pairs: list[Pair], recipe: PairsRecipe,
                   progress: Progress | None, log: Callable[[str], None]) -> PosteriorNet:
    inputs, targets, labels = net_data(model, pairs, recipe.context)
    shapes = model.project(model.lip_means)
    log(f"posterior network: {len(inputs)} frames, {recipe.ensemble} x {recipe.epochs} epochs")
    total = recipe.ensemble * recipe.epochs
    ticks = iter(progress(range(total), "training the posterior", total, unit="epoch")
                 if progress else ())
    net = ensemble([fit(inputs, targets, labels, shapes, recipe.context, recipe.hidden,
                        recipe.epochs, seed=recipe.seed + i, opening=_opening_axis(model),
                        progress=lambda epoch, loss: next(ticks, None))
                    for i in range(max(1, recipe.ensemble))])
    for _ in ticks:  # close the bar
        pass
    return net


def adapt(base: LipModel, recordings: list[Recording], relevance: float = 16.0,
          epochs: int = 3) -> LipModel:
    """`base` adapted to a few `recordings` of one voice: MAP adaptation of the paper's Gaussians
    (`train.fit_audio`, `relevance` weighing the old against the new) and, when the model has a
    network, `epochs` gentle passes of training started from its weights (the held lip shapes and
    normaliser stay)."""
    pairs = recorded_pairs(recordings, base.features)
    model = fit_audio(base, pairs, relevance=relevance)
    if base.net is None:
        return model
    inputs, targets, labels = net_data(model, pairs, base.net.context)
    net = fit(inputs, targets, labels, model.project(model.lip_means), base.net.context,
              epochs=epochs, rate=5e-4, start=base.net,
              opening=_opening_axis(model))
    return replace(model, net=net)


def _opening_axis(model: LipModel) -> np.ndarray:
    """Lip-subspace coordinates → the inner-lip gap (up to a constant), for the loss."""
    return model.lip_basis @ MEASURE_MAP[:, 0]
