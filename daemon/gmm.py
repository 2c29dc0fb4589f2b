"""Gaussian mixtures with model-order selection by minimum description length.

The method of Bouman's CLUSTER: start with many components, fit by EM, then repeatedly merge
the two components whose merge costs the least likelihood, refit, and keep the order with the
smallest Rissanen MDL = −log L + ½ · (parameters) · log(N·D). Covariances are full, each
loaded with a small multiple of the data's average variance so none collapses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.special import logsumexp


@dataclass
class Mixture:
    """A Gaussian mixture: `weights` (K,), `means` (K, D) and full covariances `covs` (K, D, D)."""

    weights: np.ndarray  # (K,)
    means: np.ndarray  # (K, D)
    covs: np.ndarray  # (K, D, D)

    @property
    def k(self) -> int:
        """The number of components K."""
        return len(self.weights)

    def log_joint(self, x: np.ndarray) -> np.ndarray:
        """log π_k + log N(x; μ_k, R_k) for points (N, D) → (N, K)."""
        n, d = x.shape
        out = np.empty((n, self.k))
        for k in range(self.k):
            chol = np.linalg.cholesky(self.covs[k])
            z = np.linalg.solve(chol, (x - self.means[k]).T)
            out[:, k] = (np.log(self.weights[k]) - np.log(np.diag(chol)).sum()
                         - 0.5 * d * np.log(2 * np.pi) - 0.5 * (z ** 2).sum(axis=0))
        return out

    def loglik(self, x: np.ndarray) -> float:
        """The total log-likelihood of points `x` (N, D)."""
        return float(logsumexp(self.log_joint(x), axis=1).sum())

    def n_parameters(self) -> int:
        """Free parameters of the mixture (weights summing to 1, means, symmetric covariances), for
        the MDL penalty."""
        d = self.means.shape[1]
        return self.k * (1 + d + d * (d + 1) // 2) - 1

    def mdl(self, x: np.ndarray) -> float:
        """The description length of points `x` (N, D): minus the log-likelihood plus half the
        parameters times log(N D); the mixture that minimises it is chosen."""
        n, d = x.shape
        return -self.loglik(x) + 0.5 * self.n_parameters() * np.log(n * d)


def em(x: np.ndarray, mix: Mixture, reg: float, iterations: int = 100,
       tol: float = 1e-5) -> Mixture:
    """Refine `mix` on points `x` (N, D) by expectation-maximisation, covariances regularised by
    `reg`, until the mean log-likelihood changes by less than `tol` (at most `iterations`
    rounds)."""
    n, d = x.shape
    last = -np.inf
    for _ in range(iterations):
        lj = mix.log_joint(x)
        norm = logsumexp(lj, axis=1, keepdims=True)
        resp = np.exp(lj - norm)
        nk = resp.sum(axis=0) + 1e-10
        keep = nk > d + 1  # a component with too few points cannot hold a covariance
        resp, nk = resp[:, keep], nk[keep]
        means = (resp.T @ x) / nk[:, None]
        covs = np.empty((len(nk), d, d))
        for k in range(len(nk)):
            c = x - means[k]
            covs[k] = (resp[:, k, None] * c).T @ c / nk[k] + reg * np.eye(d)
        mix = Mixture(nk / nk.sum(), means, covs)
        ll = float(norm.mean())
        if abs(ll - last) < tol * max(1.0, abs(ll)):
            break
        last = ll
    return mix


def _seed(x: np.ndarray, k: int, reg: float, rng: np.random.Generator) -> Mixture:
    """k-means++ seeds; each component starts with the data's covariance around it."""
    picked = [x[rng.integers(len(x))]]
    d2 = ((x - picked[0]) ** 2).sum(axis=1)
    for _ in range(1, k):
        picked.append(x[rng.choice(len(x), p=d2 / d2.sum())])
        d2 = np.minimum(d2, ((x - picked[-1]) ** 2).sum(axis=1))
    centres = np.array(picked)
    label = ((x[:, None, :] - centres[None]) ** 2).sum(axis=2).argmin(axis=1)
    dim = x.shape[1]
    covs = np.array([np.cov(x[label == j].T) + reg * np.eye(dim)
                     if (label == j).sum() > dim else np.cov(x.T) / k + reg * np.eye(dim)
                     for j in range(k)])
    weights = np.bincount(label, minlength=k) + 1.0
    return Mixture(weights / weights.sum(), centres, covs)


def _merged(mix: Mixture, a: int, b: int) -> tuple[float, np.ndarray, np.ndarray]:
    w = mix.weights[a] + mix.weights[b]
    mean = (mix.weights[a] * mix.means[a] + mix.weights[b] * mix.means[b]) / w
    cov = sum(mix.weights[i] * (mix.covs[i] + np.outer(mix.means[i] - mean, mix.means[i] - mean))
              for i in (a, b)) / w
    return w, mean, cov


def merge_closest(mix: Mixture) -> Mixture:
    """`mix` with the pair of components of the smallest CLUSTER distance d(a,b) =
    π_a/2·log(|R_ab|/|R_a|) + π_b/2·log(|R_ab|/|R_b|) merged into one."""
    logdet = np.linalg.slogdet(mix.covs)[1]
    best, pair = np.inf, (0, 1)
    for a in range(mix.k):
        for b in range(a + 1, mix.k):
            _, _, cov = _merged(mix, a, b)
            ld = np.linalg.slogdet(cov)[1]
            dist = 0.5 * (mix.weights[a] * (ld - logdet[a]) + mix.weights[b] * (ld - logdet[b]))
            if dist < best:
                best, pair = dist, (a, b)
    w, mean, cov = _merged(mix, *pair)
    keep = [i for i in range(mix.k) if i not in pair]
    return Mixture(np.r_[mix.weights[keep], w], np.vstack((mix.means[keep], mean)),
                   np.concatenate((mix.covs[keep], cov[None])))


def select_order(x: np.ndarray, k_max: int = 30, k_min: int = 2, fixed: int | None = None,
                 seed: int = 0, progress: Callable[[int], None] | None = None,
                 ) -> tuple[Mixture, list[tuple[int, float]]]:
    """The mixture of points `x` (N, D) of minimum MDL from `k_max` down to `k_min` components (or
    exactly `fixed`), started from `seed`, with the table of (order, MDL) it chose from;
    `progress(k)` hears each order."""
    rng = np.random.default_rng(seed)
    reg = 1e-3 * float(np.trace(np.cov(x.T))) / x.shape[1]
    start = fixed if fixed else k_max
    mix = em(x, _seed(x, start, reg, rng), reg)
    table, best = [], None
    while True:
        score = mix.mdl(x)
        table.append((mix.k, score))
        if best is None or score < best[1]:
            best = (mix, score)
        if progress:
            progress(mix.k)
        if fixed or mix.k <= k_min:
            break
        mix = em(x, merge_closest(mix), reg)
    return best[0], table
