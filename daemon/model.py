"""The lip model of the paper (section 3): basic lip shapes and per-class audio Gaussians.

* Lip vectors v (the 20 canonical lip points) follow a Gaussian mixture: weights π_i, means μ_i
  (the *basic lip shapes*), covariances R_i, kept in the lip space's principal subspace
  (`lip_mean`, `lip_basis`) where nearly all of the lips' variance lives.
* A training frame's class is argmin_k (v − μ_k)ᵀ R_k⁻¹ (v − μ_k)   (eq. 5, `assign`).
* Per class i and feature j, a Gaussian over the normalised audio features: α_ij, σ_ij.
* Synthesis: log p(α|μ_i) = Σ_j log N(α_j; α_ij, σ_ij)  (6); the posterior with the priors
  π_i (7), in the log domain; v = Σ_i μ_i p(μ_i|α)  (8)  (`log_posterior`, `lips`).

Version 2 files may also hold a `PosteriorNet` (`net.py`): a discriminative posterior over the
same basic shapes from several past frames, used instead of (6)–(7) when present unless the
paper's Gaussians are asked for (`posterior="paper"`).

A model file is a NumPy archive (no pickles) with a JSON header: format name, version, feature
configuration, training corpus and languages, order selection. `load` checks every array.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from pictoon.protocol.atomic import write_atomic
from pictoon.protocol.errors import PictoonError
from pictoon.protocol.mouth import NEUTRAL_LIP, lip_scalars

from .features import FeatureConfig
from .net import PosteriorNet

FORMAT = "pictoon.lipmodel"
VERSION = 2
READABLE_VERSIONS = (1, 2)
DEFAULT_FILE = "default.lipmodel.npz"
LIP_POINTS = 20


class ModelError(PictoonError):
    """A lip-model file that cannot be used; the message names the file and the problem."""


@dataclass
class Smoothing:
    """The causal Gaussian filter over frames: half-kernel σ in frames, its reach, and an
    optional look-ahead (frames of delay) that makes it a centred kernel."""

    sigma: float = 1.0
    span: int = 3
    lookahead: int = 0

    def kernel(self, lookahead: int | None = None) -> np.ndarray:
        """Weights for offsets −lookahead…+span (positive = past), summing to 1."""
        ahead = self.lookahead if lookahead is None else lookahead
        k = np.arange(-ahead, self.span + 1, dtype=np.float64)
        w = np.exp(-0.5 * (k / max(self.sigma, 1e-6)) ** 2)
        return w / w.sum()


@dataclass
class VoiceGate:
    """How much of a frame's posterior survives the voice gate, from its voice v: 0 below
    `low`, 1 above `high`, linear between. (0, 1) is the plain gate w' = v·w + (1 − v)·e_rest;
    a model that reads the voice itself needs the gate only where there is no voice at all."""

    low: float = 0.0
    high: float = 1.0

    def __call__(self, voice: np.ndarray) -> np.ndarray:
        return np.clip((voice - self.low) / (self.high - self.low), 0.0, 1.0)

    def one(self, voice: float) -> float:
        """The same for one frame's voice, in floats (the stream's step)."""
        return min(max((voice - self.low) / (self.high - self.low), 0.0), 1.0)


@dataclass
class LipModel:
    """The lip model: K basic lip shapes (a GMM in a lip subspace) with per-class diagonal audio
    Gaussians, the feature configuration and normalisation it was trained with, its smoothing and
    voice gate, and optionally a discriminative posterior network."""

    features: FeatureConfig
    lip_means: np.ndarray  # (K, 20, 2) canonical basic lip shapes μ_i
    priors: np.ndarray  # (K,) π_i
    lip_mean: np.ndarray  # (40,) centre of the lip subspace
    lip_basis: np.ndarray  # (D, 40) orthonormal rows
    lip_covs: np.ndarray  # (K, D, D) R_i in the subspace
    audio_means: np.ndarray  # (K, F) α_ij
    audio_sds: np.ndarray  # (K, F) σ_ij
    norm_mean: np.ndarray  # (F,) training statistics that start the running normalisation
    norm_var: np.ndarray  # (F,)
    rest: int = 0  # the class of the closed, relaxed mouth (silence)
    smoothing: Smoothing = field(default_factory=Smoothing)
    meta: dict = field(default_factory=dict)
    net: PosteriorNet | None = None  # the discriminative posterior, if trained
    gate: VoiceGate = field(default_factory=VoiceGate)

    def __post_init__(self) -> None:
        self._prepare()

    def _prepare(self) -> None:
        self._inv_sd = 1.0 / self.audio_sds
        self._const = (np.log(self.priors) - np.log(self.audio_sds).sum(axis=1)
                       - 0.5 * self.audio_means.shape[1] * np.log(2 * np.pi))
        self._scaled_means = self.audio_means * self._inv_sd
        self._lip_flat = self.lip_means.reshape(len(self.priors), -1)
        self._prec = np.linalg.inv(self.lip_covs)

    @property
    def n_classes(self) -> int:
        """The number of basic lip shapes K."""
        return len(self.priors)

    @property
    def model_id(self) -> str:
        """Name and content hash: the same bytes of model give the same id everywhere."""
        h = hashlib.sha256()
        nets = tuple(self.net.arrays().values()) if self.net is not None else ()
        for a in (self.lip_means, self.priors, self.audio_means, self.audio_sds, self.norm_mean,
                  *nets):
            h.update(np.ascontiguousarray(a, dtype="<f4").tobytes())
        return f"{self.meta.get('name', 'lipmodel')}-{h.hexdigest()[:8]}"

    def basic_shapes(self) -> list[dict]:
        """The basic lip shapes in the order of a lip frame's class weights, as lipsyncd's
        status message publishes them: each shape's 20 canonical points (flat x0 y0 x1 y1 …),
        its scalars and whether it is the rest (closed, relaxed) class. A frame's points are
        Σ weights[i] · points[i]."""
        return [{"points": np.round(mu, 5).ravel().tolist(),
                 **{k: round(v, 5) for k, v in lip_scalars(mu).items()}, "rest": i == self.rest}
                for i, mu in enumerate(self.lip_means.astype(np.float32).astype(float))]

    # --- the paper's equations ---------------------------------------------------------------
    def log_likelihood(self, feats: np.ndarray) -> np.ndarray:
        """log p(α|μ_i) + log π_i for feature frames `feats` (N, F) → (N, K) (eq. 6 times the
        prior)."""
        z = feats[:, None, :] * self._inv_sd[None] - self._scaled_means[None]
        return self._const[None] - 0.5 * np.einsum("nkf,nkf->nk", z, z)

    def log_posterior(self, feats: np.ndarray) -> np.ndarray:
        """log p(μ_i|α) (eq. 7) of feature frames `feats` (N, F) → (N, K), normalised in the log
        domain so nothing underflows."""
        ll = self.log_likelihood(np.asarray(feats, dtype=np.float64))
        top = ll.max(axis=1, keepdims=True)  # log-sum-exp, inline: it runs on every block
        return ll - (top + np.log(np.exp(ll - top).sum(axis=1, keepdims=True)))

    def posterior(self, feats: np.ndarray) -> np.ndarray:
        """p(μ_i|α) (eq. 7) of feature frames `feats` (N, F) → (N, K): the likelihoods over their
        largest before exponentiating, so nothing underflows; the same numbers as
        exp(log_posterior), in fewer steps."""
        ll = self.log_likelihood(np.asarray(feats, dtype=np.float64))
        e = np.exp(ll - ll.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def lips(self, weights: np.ndarray) -> np.ndarray:
        """v = Σ_i μ_i w_i (eq. 8) for weights (N, K) → lips (N, 20, 2)."""
        return (np.asarray(weights) @ self._lip_flat).reshape(-1, LIP_POINTS, 2)

    def project(self, lips: np.ndarray) -> np.ndarray:
        """Lips `lips` (N, 20, 2) → coordinates in the lip subspace (N, D)."""
        return (np.asarray(lips).reshape(len(lips), -1) - self.lip_mean) @ self.lip_basis.T

    def assign(self, lips: np.ndarray) -> np.ndarray:
        """The class (N,) of each of `lips` (N, 20, 2) by Mahalanobis distance to the basic shapes
        (eq. 5)."""
        d = self.project(lips)[:, None, :] - self.project(self.lip_means)[None]
        return np.einsum("nkd,kde,nke->nk", d, self._prec, d).argmin(axis=1)

    # --- files ---------------------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | os.PathLike | None = None) -> "LipModel":
        """A model file, or the one shipped in the package when `path` is None."""
        if path is None:
            ref = resources.files("pictoon.daemon").joinpath("data", DEFAULT_FILE)
            return cls.from_bytes(ref.read_bytes(), f"default model ({DEFAULT_FILE})")
        path = Path(path)
        if not path.is_file():
            raise ModelError(f"{path}: no such model file")
        return cls.from_bytes(path.read_bytes(), str(path))

    def save(self, path: str | Path) -> None:
        """Write the model to `path` atomically (an .npz with a JSON header)."""
        write_atomic(path, self.to_bytes())

    def to_bytes(self) -> bytes:
        """The model file's bytes (what `save` writes)."""
        header = {"format": FORMAT, "version": VERSION, "features": self.features.to_dict(),
                  "rest": int(self.rest), "smoothing": vars(self.smoothing),
                  "gate": vars(self.gate), "meta": self.meta,
                  "net": None if self.net is None else {"context": self.net.context}}
        arrays = {name: np.asarray(getattr(self, name), dtype=np.float32) for name in _ARRAYS}
        if self.net is not None:
            arrays.update({k: np.asarray(v, np.float32) for k, v in self.net.arrays().items()})
        buf = io.BytesIO()
        np.savez_compressed(buf, header=np.frombuffer(json.dumps(header).encode(), np.uint8),
                            **arrays)  # type: ignore[arg-type]  # the stub types **kwds as a bool
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes, name: str = "model") -> "LipModel":
        """The model in a file's bytes `data`; `name` names it in errors (`ModelError` for anything
        that is not a model of this version)."""
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except Exception as exc:  # zip, npy and pickle errors all mean "not a model file"
            raise ModelError(f"{name}: not a lip model file ({type(exc).__name__})") from None
        try:
            header = json.loads(bytes(arrays.pop("header")).decode("utf-8"))
        except (KeyError, UnicodeDecodeError, json.JSONDecodeError, TypeError):
            raise ModelError(f"{name}: not a lip model file (no readable header)") from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise ModelError(f"{name}: not a lip model file (format is not {FORMAT!r})")
        if header.get("version") not in READABLE_VERSIONS:
            raise ModelError(f"{name}: lip model version {header.get('version')!r} is not "
                             f"supported (this pictoon reads versions 1 and {VERSION})")
        try:
            features = FeatureConfig.from_dict(header["features"])
            smoothing = Smoothing(**header["smoothing"])
            gate = VoiceGate(**header.get("gate", {}))
            rest, meta = int(header["rest"]), dict(header.get("meta", {}))
        except (KeyError, TypeError, ValueError, PictoonError) as exc:
            raise ModelError(f"{name}: bad header ({exc})") from None
        missing = [k for k in _ARRAYS if k not in arrays]
        if missing:
            raise ModelError(f"{name}: missing arrays {missing}")
        a = {k: arrays[k].astype(np.float64) for k in _ARRAYS}
        _validate(a, features, rest, smoothing, name)
        net = _read_net(header.get("net"), arrays, len(a["priors"]), features.dim, name)
        if not 0.0 <= gate.low < gate.high <= 1.0:
            raise ModelError(f"{name}: voice gate needs 0 ≤ low < high ≤ 1")
        return cls(features=features, rest=rest, smoothing=smoothing, meta=meta, net=net,
                   gate=gate, **a)


_ARRAYS = ("lip_means", "priors", "lip_mean", "lip_basis", "lip_covs", "audio_means",
           "audio_sds", "norm_mean", "norm_var")


def _validate(a: dict, features: FeatureConfig, rest: int, smoothing: Smoothing,
              name: str) -> None:
    def bad(msg: str) -> ModelError:
        return ModelError(f"{name}: {msg}")

    k, f = len(a["priors"]), features.dim
    d = a["lip_basis"].shape[0] if a["lip_basis"].ndim == 2 else -1
    shapes = {"lip_means": (k, LIP_POINTS, 2), "priors": (k,), "lip_mean": (2 * LIP_POINTS,),
              "lip_basis": (d, 2 * LIP_POINTS), "lip_covs": (k, d, d), "audio_means": (k, f),
              "audio_sds": (k, f), "norm_mean": (f,), "norm_var": (f,)}
    if not 1 <= k <= 255 or d < 1:
        raise bad(f"needs 1–255 classes and a lip subspace, has {k} and {d}")
    for key, shape in shapes.items():
        if a[key].shape != shape:
            raise bad(f"array {key} has shape {a[key].shape}, expected {shape}")
        if not np.isfinite(a[key]).all():
            raise bad(f"array {key} holds NaN or infinite values")
    if (a["priors"] <= 0).any() or abs(a["priors"].sum() - 1) > 1e-4:
        raise bad("class priors must be positive and sum to 1")
    if (a["audio_sds"] <= 0).any() or (a["norm_var"] <= 0).any():
        raise bad("audio deviations and variances must be positive")
    if (np.linalg.eigvalsh(a["lip_covs"]) <= 0).any():
        raise bad("lip covariances must be positive definite")
    if not 0 <= rest < k:
        raise bad(f"rest class {rest} out of range")
    if smoothing.sigma <= 0 or smoothing.span < 0 or smoothing.lookahead < 0:
        raise bad("smoothing needs sigma > 0, span ≥ 0, lookahead ≥ 0")
    a["priors"] = a["priors"] / a["priors"].sum()


def _read_net(spec, arrays: dict, k: int, dim: int, name: str) -> PosteriorNet | None:
    if spec is None:
        return None
    try:
        context = int(spec["context"])
        a = {key: arrays[key].astype(np.float64) for key in _NET_ARRAYS}
    except (KeyError, TypeError, ValueError):
        raise ModelError(f"{name}: bad posterior network (needs context and {_NET_ARRAYS})"
                         ) from None
    if not 0 <= context <= 50:
        raise ModelError(f"{name}: posterior network context {context} out of range 0–50")
    hidden = a["net_b1"].shape[0] if a["net_b1"].ndim == 1 else -1
    shapes = {"net_w1": ((context + 1) * (dim + 1), hidden), "net_b1": (hidden,),
              "net_w2": (hidden, k), "net_b2": (k,)}
    for key, shape in shapes.items():
        if a[key].shape != shape or hidden < 1:
            raise ModelError(f"{name}: array {key} has shape {a[key].shape}, expected {shape}")
        if not np.isfinite(a[key]).all():
            raise ModelError(f"{name}: array {key} holds NaN or infinite values")
    return PosteriorNet.from_arrays(context, a)


_NET_ARRAYS = ("net_w1", "net_b1", "net_w2", "net_b2")


def rest_class(lip_means: np.ndarray) -> int:
    """The class whose basic shape in `lip_means` (K, 20, 2) is nearest the neutral closed mouth."""
    return int(np.linalg.norm((lip_means - NEUTRAL_LIP).reshape(len(lip_means), -1),
                              axis=1).argmin())
