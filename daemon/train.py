"""Training a lip model: the lip mixture from real mouths, the audio Gaussians from pairs.

1. Lip space: the canonical lips of real tracked mouths, reduced to their principal subspace
   (`LIP_DIMS` dimensions hold ~99 % of the variance).
2. Basic lip shapes: a Gaussian mixture over those lips, its order chosen by MDL (`gmm`).
3. Pairs of (audio features, lips) — the espeak corpus, or a user's own video — are normalised
   with the same causal running normalisation the stream uses, each frame's lip is assigned a
   class (eq. 5), and per class and feature dimension a mean and deviation are estimated.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Iterable, Sequence

import numpy as np

from .features import FeatureConfig, RunningNorm
from .gmm import Mixture, select_order
from .model import LipModel, Smoothing, rest_class
from .pairs import Pair

LIP_DIMS = 8
SD_FLOOR = 0.05  # in normalised feature units


def lip_space(lips: np.ndarray, dims: int = LIP_DIMS) -> tuple[np.ndarray, np.ndarray]:
    """(mean (40,), orthonormal basis (dims, 40)) of the lips' principal subspace."""
    flat = np.asarray(lips).reshape(len(lips), -1)
    mean = flat.mean(axis=0)
    _, _, vt = np.linalg.svd(flat[:: max(1, len(flat) // 20000)] - mean, full_matrices=False)
    return mean, vt[:dims]


def lip_mixture(lips: np.ndarray, n_classes: int | None = None, k_max: int = 30,
                seed: int = 0, every: int = 4,
                progress: Callable[[int], None] | None = None,
                ) -> tuple[np.ndarray, np.ndarray, Mixture, list[tuple[int, float]]]:
    """The basic lip shapes of real `lips` (N, 20, 2): (subspace mean, basis, mixture, MDL table),
    `n_classes` of them (default by MDL up to `k_max`, from `seed`); `every` thins the 25 fps
    frames, whose neighbours are nearly the same mouth; `progress(k)` hears each order."""
    mean, basis = lip_space(lips)
    x = (np.asarray(lips).reshape(len(lips), -1)[::every] - mean) @ basis.T
    mix, table = select_order(x, k_max=k_max, fixed=n_classes, seed=seed, progress=progress)
    return mean, basis, mix, table


def lip_model(cfg: FeatureConfig, mean: np.ndarray, basis: np.ndarray, mix: Mixture,
              meta: dict, smoothing: Smoothing | None = None) -> LipModel:
    """A model with the lip subspace (`mean`, `basis`), the lip mixture `mix`, features by `cfg`,
    `meta` and `smoothing`, and a flat (uninformative) audio model, for `fit_audio`."""
    k, f = mix.k, cfg.dim
    means = (mix.means @ basis + mean).reshape(k, -1, 2)
    return LipModel(features=cfg, lip_means=means, priors=mix.weights, lip_mean=mean,
                    lip_basis=basis, lip_covs=mix.covs, audio_means=np.zeros((k, f)),
                    audio_sds=np.ones((k, f)), norm_mean=np.zeros(f), norm_var=np.ones(f),
                    rest=rest_class(means), smoothing=smoothing or Smoothing(), meta=meta)


def normalised(model: LipModel, pairs: Iterable[Pair]) -> list[np.ndarray]:
    """The features of each of `pairs` through a fresh running normaliser of `model`, as the stream
    would see them."""
    out = []
    for p in pairs:
        norm = RunningNorm.for_config(model.features, model.norm_mean, model.norm_var)
        out.append(norm.push(p.features.raw, p.features.voice > 0.5))
    return out


def fit_audio(model: LipModel, pairs: Sequence[Pair], prior_weight: float = 0.0,
              relevance: float = 0.0) -> LipModel:
    """Per-class audio Gaussians from paired frames.

    With `relevance` r > 0 the result is a MAP adaptation of `model`'s own Gaussians (class
    with n frames: new = (n·estimate + r·old) / (n + r)), which is how a short personal video
    adapts the default model instead of replacing it. `prior_weight` blends the lip mixture's
    weights towards the classes' frequencies in the pairs (0 keeps the paper's π_i).
    """
    if relevance == 0.0:
        voiced = np.vstack([p.features.raw[p.features.voice > 0.5] for p in pairs])
        if len(voiced) < 2:
            voiced = np.vstack([p.features.raw for p in pairs])
        model = replace(model, norm_mean=voiced.mean(axis=0),
                        norm_var=np.maximum(voiced.var(axis=0), 1e-6))
    lips = np.vstack([p.lips for p in pairs])
    tracked = np.isfinite(lips).all(axis=(1, 2))  # frames with a face in view
    feats = np.vstack(normalised(model, pairs))[tracked]
    labels = model.assign(lips[tracked])
    k, f = model.n_classes, feats.shape[1]
    counts = np.bincount(labels, minlength=k).astype(np.float64)
    sums = np.zeros((k, f))
    squares = np.zeros((k, f))
    np.add.at(sums, labels, feats)
    np.add.at(squares, labels, feats ** 2)
    r = relevance
    if r > 0:
        old_sq = model.audio_sds ** 2 + model.audio_means ** 2
        mean = (sums + r * model.audio_means) / (counts[:, None] + r)
        sq = (squares + r * old_sq) / (counts[:, None] + r)
    else:
        seen = np.maximum(counts, 1.0)[:, None]
        pooled_mean, pooled_sq = feats.mean(axis=0), (feats ** 2).mean(axis=0)
        few = counts < 2 * f  # too few frames: lean on the pooled statistics
        w = (counts / (2 * f))[:, None]
        mean = np.where(few[:, None], w * sums / seen + (1 - w) * pooled_mean, sums / seen)
        sq = np.where(few[:, None], w * squares / seen + (1 - w) * pooled_sq, squares / seen)
    sds = np.sqrt(np.maximum(sq - mean ** 2, SD_FLOOR ** 2))
    freq = (counts + 1.0) / (counts.sum() + k)
    priors = (1 - prior_weight) * model.priors + prior_weight * freq
    meta = dict(model.meta, class_frames=counts.astype(int).tolist())
    return replace(model, audio_means=mean, audio_sds=sds, priors=priors / priors.sum(),
                   meta=meta)
