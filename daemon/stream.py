"""The causal streaming lip-sync processor: audio blocks in, `LipFrame`s out.

One object does what both the daemon and `pictoon lipsync` do, so their output is the same:
features → running normalisation → class posteriors (eq. 7) → voice gate → causal Gaussian
smoothing of the posteriors → lip = Σ μ_i w_i (eq. 8) → scalars.

The voice gate moves the weight of silent frames onto the model's rest (closed) class:
w' = voice · w + (1 − voice) · e_rest, so the mouth shuts in silence and noise whatever the
features' tails say, and the weights still sum to 1. Smoothing the weights is the same as
smoothing the lips (eq. 8 is linear) and keeps the published weights consistent with the points.
"""

from __future__ import annotations

import numpy as np

from pictoon.protocol.wire import FRAME_SECONDS, LipFrame

from .features import FeatureBatch, FeatureStream, RunningNorm
from .lipspace import lip_measures
from .model import LipModel


class LipSync:
    """Feed `push` any number of samples at `rate`; it returns the frames completed so far.

    With `lookahead` > 0 (frames) the smoothing kernel also sees that many future frames and
    every frame comes out that much later; `flush` releases the held ones at the end.
    """

    def __init__(self, model: LipModel, rate: int = 48000, lookahead: int | None = None):
        self.model = model
        self.model_id = model.model_id
        cfg = model.features
        self.features = FeatureStream(cfg, rate)
        self.norm = RunningNorm.for_config(cfg, model.norm_mean, model.norm_var)
        self.lookahead = model.smoothing.lookahead if lookahead is None else int(lookahead)
        self.kernel = model.smoothing.kernel(self.lookahead)[::-1]  # oldest frame first
        self.rest = np.zeros(model.n_classes)
        self.rest[model.rest] = 1.0
        # gated weights from `span` frames before the next frame to emit up to the newest;
        # before the stream began the mouth was at rest
        self.buf = np.repeat(self.rest[None], model.smoothing.span, axis=0)
        self.voice = np.zeros(0)  # voice of the next frame to emit up to the newest
        self.seq = 0

    def push(self, samples: np.ndarray) -> list[LipFrame]:
        return self._emit(self.features.push(samples), final=False)

    def flush(self) -> list[LipFrame]:
        """End of input: the partial frame (padded with silence) and any look-ahead frames."""
        return self._emit(self.features.flush(), final=True)

    def weights(self, batch: FeatureBatch) -> np.ndarray:
        """Voice-gated posteriors of a feature batch (before smoothing)."""
        feats = self.norm.push(batch.raw, batch.voice > 0.5)
        w = np.exp(self.model.log_posterior(feats))
        v = batch.voice[:, None]
        return v * w + (1.0 - v) * self.rest

    def _emit(self, batch: FeatureBatch, final: bool) -> list[LipFrame]:
        if len(batch):
            self.buf = np.vstack((self.buf, self.weights(batch)))
            self.voice = np.concatenate((self.voice, batch.voice))
        if final and self.lookahead and self.voice.size:  # the future ends as it was
            self.buf = np.vstack((self.buf, np.repeat(self.buf[-1:], self.lookahead, axis=0)))
        k = len(self.kernel)
        n_out = min(self.buf.shape[0] - k + 1, self.voice.size)
        if n_out <= 0:
            return []
        windows = np.lib.stride_tricks.sliding_window_view(self.buf[:n_out + k - 1], k, axis=0)
        smooth = windows @ self.kernel
        voice = self.voice[:n_out]
        self.buf, self.voice = self.buf[n_out:], self.voice[n_out:]
        lips = self.model.lips(smooth)
        m = lip_measures(lips)
        out = []
        for i, (lip, w) in enumerate(zip(lips, smooth)):
            scalars = {"open": float(m["open"][i]), "width": float(m["width"][i]),
                       "round": float(m["round"][i]), "voice": float(voice[i])}
            out.append(LipFrame(seq=self.seq, t=self.seq * FRAME_SECONDS, points=lip,
                                scalars=scalars, weights=w, model_id=self.model_id))
            self.seq += 1
        return out
