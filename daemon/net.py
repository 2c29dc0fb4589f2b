"""A discriminative posterior over the basic lip shapes: a small causal MLP in NumPy.

The paper's eq. 6–7 scores each basic lip shape by per-dimension Gaussians of one frame's
features. `PosteriorNet` replaces only that step: it reads the normalised features and voice of
the current frame and `context` frames before it (never after), one hidden tanh layer, and a
softmax over the same basic shapes, so the voice gate, the causal smoothing and eq. 8
(v = Σ μ_i w_i) stay as they are.

It is trained (`fit`) on what the viewer sees: the loss is the squared distance between the
posterior mean of the basic shapes and the real tracked lip (in the lip subspace), the error of
the opening counted 30 times more (optionally plus cross-entropy to each frame's class, eq. 5;
measured, it only lowered r). Adam, fixed seed, minibatches: the same data gives the same
network.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass
class PosteriorNet:
    """A one-hidden-layer network from `context` + 1 stacked feature frames to class posteriors:
    weights `w1` (inputs, hidden), `b1` (hidden,), `w2` (hidden, classes), `b2` (classes,)."""

    context: int  # past frames seen besides the current one
    w1: np.ndarray  # (inputs, hidden)
    b1: np.ndarray  # (hidden,)
    w2: np.ndarray  # (hidden, classes)
    b2: np.ndarray  # (classes,)

    @property
    def n_classes(self) -> int:
        """The number of classes it gives posteriors over."""
        return self.w2.shape[1]

    @property
    def per_frame(self) -> int:
        """The features a frame contributes to the stacked input."""
        return self.w1.shape[0] // (self.context + 1)

    def posterior(self, inputs: np.ndarray) -> np.ndarray:
        """Stacked inputs (N, inputs) → posteriors (N, classes)."""
        z = np.tanh(inputs @ self.w1 + self.b1) @ self.w2 + self.b2
        e = np.exp(z - z.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def arrays(self) -> dict[str, np.ndarray]:
        """The weights by the names the model file stores them under."""
        return {"net_w1": self.w1, "net_b1": self.b1, "net_w2": self.w2, "net_b2": self.b2}

    @classmethod
    def from_arrays(cls, context: int, a: dict[str, np.ndarray]) -> "PosteriorNet":
        """The network stored in a model file's arrays `a`, seeing `context` past frames."""
        return cls(context, a["net_w1"], a["net_b1"], a["net_w2"], a["net_b2"])


class NetStep:
    """`PosteriorNet.posterior` for the stream's usual step, one frame, in fewer array calls
    (each costs several times its tight-loop price when the step runs once every 40 ms):

    * the biases ride in the products: the input row ends in a constant 1 (`row`, which the
      caller fills: inputs, then 1) and so does the hidden row, whose `tanh` is written in place;
    * the softmax skips subtracting the largest logit: with tanh in −1…1 no logit can exceed
      Σ|w2| + |b2| (checked once, here), far inside exp's range, so exp cannot overflow and
      the quotient is the same to rounding.
    """

    def __init__(self, net: PosteriorNet):
        hidden = net.w1.shape[1]
        self.w1 = np.vstack((net.w1, net.b1))  # (inputs + 1, hidden)
        self.w2 = np.vstack((net.w2, net.b2))  # (hidden + 1, classes)
        self.row = np.zeros((1, net.w1.shape[0] + 1))
        self.row[0, -1] = 1.0
        self.hidden = np.ones((1, hidden + 1))
        self.bounded = float(np.abs(net.w2).sum(axis=0).max() + np.abs(net.b2).max()) < 600.0

    def __call__(self) -> np.ndarray:
        """Posteriors (1, classes) of the inputs in `row`."""
        np.tanh(self.row @ self.w1, out=self.hidden[:, :-1])
        z = self.hidden @ self.w2
        if not self.bounded:  # pragma: no cover - no trained network comes near it
            z -= z.max()
        e = np.exp(z, out=z)
        return np.divide(e, np.add.reduce(e, axis=1, keepdims=True), out=e)


def ensemble(nets: list[PosteriorNet]) -> PosteriorNet:
    """The networks `nets`, trained from different seeds, as one: the mean of their logits is a
    network whose hidden layer holds all of theirs side by side. One seed's network is a draw;
    their mean varies far less from seed to seed on voices none of them heard."""
    n = len(nets)
    return PosteriorNet(nets[0].context, np.hstack([q.w1 for q in nets]),
                        np.concatenate([q.b1 for q in nets]),
                        np.vstack([q.w2 for q in nets]) / n, np.mean([q.b2 for q in nets], axis=0))


def frame_inputs(feats: np.ndarray, voice: np.ndarray) -> np.ndarray:
    """One frame's own inputs: its normalised features `feats` (N, dim) and its `voice` (N,): (N,
    dim + 1)."""
    return np.hstack((feats, np.asarray(voice, dtype=np.float64)[:, None]))


def stack_context(inputs: np.ndarray, context: int, history: np.ndarray | None = None
                  ) -> np.ndarray:
    """Per-frame inputs (N, d) → the network's inputs (N, (context + 1)·d): the current frame,
    then each earlier one. `history` (context, d), oldest first, is what came before; by
    default silence at the mean (zeros)."""
    n, d = inputs.shape
    if history is None:
        history = np.zeros((context, d))
    ext = np.ascontiguousarray(np.vstack((history, inputs)))
    cols = [ext[context - p:context - p + n] for p in range(context + 1)]
    return np.hstack(cols)


def fit(inputs: np.ndarray, targets: np.ndarray, labels: np.ndarray, shapes: np.ndarray,
        context: int, hidden: int = 64, epochs: int = 8, batch: int = 256, rate: float = 3e-3,
        cross_entropy: float = 0.0, decay: float = 1e-4, seed: int = 0,
        progress: Callable[[int, float], None] | None = None,
        start: PosteriorNet | None = None, opening: np.ndarray | None = None,
        opening_weight: float = 30.0) -> PosteriorNet:
    """Train a network on stacked `inputs` (N, inputs) seeing `context` past frames, with `hidden`
    units: `targets`, the lips in the lip subspace (N, D), their class `labels` (N,) and the
    basic `shapes` in the subspace (K, D); from `start`'s weights if given (adaptation), else
    from a random start by `seed`. `epochs` passes of minibatches of `batch` at learning rate
    `rate`, weight `decay`, and `cross_entropy` weighing a class loss beside the lip error.
    `opening` (D,) maps subspace coordinates to the inner-lip gap (up to a constant): its error
    counts `opening_weight` times more, since how far the mouth opens is what a viewer reads
    first. `progress(epoch, mean loss)`."""
    rng = np.random.default_rng(seed)
    n, k, width = len(inputs), len(shapes), inputs.shape[1]
    if start is not None:
        params = [a.copy() for a in (start.w1, start.b1, start.w2, start.b2)]
    else:
        params = [rng.normal(0.0, np.sqrt(2.0 / (width + hidden)), (width, hidden)),
                  np.zeros(hidden), rng.normal(0.0, np.sqrt(2.0 / (hidden + k)), (hidden, k)),
                  np.zeros(k)]
    first = [np.zeros_like(p) for p in params]
    second = [np.zeros_like(p) for p in params]
    step = 0
    for epoch in range(epochs):
        order = rng.permutation(n)
        total = 0.0
        for first_row in range(0, n, batch):
            b = order[first_row:first_row + batch]
            x, m = inputs[b], len(b)
            h = np.tanh(x @ params[0] + params[1])
            z = h @ params[2] + params[3]
            w = np.exp(z - z.max(axis=1, keepdims=True))
            w /= w.sum(axis=1, keepdims=True)
            err = w @ shapes - targets[b]
            total += float((err ** 2).sum())
            g_w = 2.0 * err @ shapes.T / m
            if opening is not None:
                g_w += (2.0 * opening_weight / m) * np.outer(err @ opening, shapes @ opening)
            g_z = w * (g_w - (g_w * w).sum(axis=1, keepdims=True))
            g_z += cross_entropy * (w - np.eye(k)[labels[b]]) / m
            g_h = (g_z @ params[2].T) * (1.0 - h ** 2)
            grads = [x.T @ g_h + decay * params[0], g_h.sum(axis=0),
                     h.T @ g_z + decay * params[2], g_z.sum(axis=0)]
            step += 1
            for p, g, m1, m2 in zip(params, grads, first, second):
                m1 *= 0.9
                m1 += 0.1 * g
                m2 *= 0.999
                m2 += 0.001 * g * g
                p -= rate * (m1 / (1 - 0.9 ** step)) / (np.sqrt(m2 / (1 - 0.999 ** step)) + 1e-8)
        if progress is not None:
            progress(epoch, total / n)
    return PosteriorNet(context, *params)
