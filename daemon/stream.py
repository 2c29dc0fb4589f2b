"""The causal streaming lip-sync processor: audio blocks in, `LipFrame`s out.

One object does what both the daemon and `pictoon lipsync` do, so their output is the same:
features → running normalisation → class posteriors (eq. 7, or the model's discriminative
`PosteriorNet` over the same basic shapes, which also reads a few past frames) → voice gate →
causal Gaussian smoothing of the posteriors → lip = Σ μ_i w_i (eq. 8) → scalars, with the voice's
pitch, voicing and accent (`prosody.py`) from the same 16 kHz frames.

The voice gate moves the weight of silent frames onto the model's rest (closed) class:
w' = g · w + (1 − g) · e_rest, g the model's `VoiceGate` of the voice (by default g = voice),
so the mouth shuts in silence and noise whatever the features' tails say, and the weights still
sum to 1. Smoothing the weights is the same as
smoothing the lips (eq. 8 is linear) and keeps the published weights consistent with the points.
"""

from __future__ import annotations

import numpy as np

from pictoon.protocol.wire import FRAME_SECONDS, PROSODY_SCALARS, SCALAR_NAMES, LipFrame

from .features import FeatureBatch, FeatureStream, RunningNorm
from .lipspace import MEASURE_MAP, measures_of, measures_one
from .model import LIP_POINTS, LipModel, ModelError
from .net import NetStep, frame_inputs, stack_context
from .prosody import Prosody


class LipSync:
    """Feed `push` any number of samples at `rate`; it returns the frames completed so far.

    With `lookahead` > 0 (frames) the smoothing kernel also sees that many future frames and
    every frame comes out that much later; `flush` releases the held ones at the end.
    `posterior` is "net" (the model's discriminative posterior; the default when it has one)
    or "paper" (the per-class Gaussians of eq. 6–7).
    """

    def __init__(self, model: LipModel, rate: int = 48000, lookahead: int | None = None,
                 posterior: str | None = None):
        self.model = model
        self.model_id = model.model_id
        cfg = model.features
        posterior = posterior or ("net" if model.net is not None else "paper")
        if posterior not in ("net", "paper"):
            raise ValueError(f"posterior must be 'net' or 'paper', not {posterior!r}")
        if posterior == "net" and model.net is None:
            raise ModelError(f"{model.model_id}: has no posterior network (use 'paper')")
        self.net = model.net if posterior == "net" else None
        if self.net is not None:  # the newest frame's inputs, then the past; before: zeros
            self.step = NetStep(self.net)
            self.context = self.step.row  # and a constant 1 (the step's bias) at its end
        self.features = FeatureStream(cfg, rate, samples=True)
        self.norm = RunningNorm.for_config(cfg, model.norm_mean, model.norm_var)
        self.lookahead = model.smoothing.lookahead if lookahead is None else int(lookahead)
        self.kernel = model.smoothing.kernel(self.lookahead)[::-1]  # oldest frame first
        self.rest = np.zeros(model.n_classes)
        self.rest[model.rest] = 1.0
        # gated weights from `span` frames before the next frame to emit up to the newest;
        # before the stream began the mouth was at rest
        self.buf = np.repeat(self.rest[None], model.smoothing.span, axis=0)
        self.voice = np.zeros(0)  # voice of the next frame to emit up to the newest
        self.prosody = Prosody()  # from the same 16 kHz frames; its scalars wait with the voice
        self.pros = np.zeros((0, len(PROSODY_SCALARS)))
        self.seq = 0
        # One product takes the kernel's frames of gated weights (side by side, oldest first)
        # to the smoothed weights, the lip (eq. 8) and the linear part of its measures.
        k = model.n_classes
        lips = model.lips(np.eye(k)).reshape(k, -1)
        per_frame = np.hstack((np.eye(k), lips, lips @ MEASURE_MAP))
        self.readout = np.vstack([w * per_frame for w in self.kernel])

    def push(self, samples: np.ndarray) -> list[LipFrame]:
        """Lip frames of every frame `samples` (N,) complete (and look-ahead allows), in order."""
        return self._emit(self.features.push(samples), final=False)

    def push_features(self, batch: FeatureBatch) -> list[LipFrame]:
        """Frames for features already computed (by a `FeatureStream` of the model's
        configuration): training measures the stream without computing them twice."""
        return self._emit(batch, final=False)

    def flush(self) -> list[LipFrame]:
        """End of input: the partial frame (padded with silence) and any look-ahead frames."""
        return self._emit(self.features.flush(), final=True)

    def weights(self, batch: FeatureBatch) -> np.ndarray:
        """Voice-gated posteriors of a feature batch (before smoothing)."""
        feats = self.norm.push(batch.raw, batch.voice > 0.5)
        if self.net is None:
            w = self.model.posterior(feats)
        elif len(batch) == 1:  # the stream's usual step: the past moves one frame back
            row, d = self.context, self.net.per_frame
            row[0, d:-1] = row[0, :-d - 1]
            row[0, :d - 1] = feats[0]
            row[0, d - 1] = batch.voice[0]
            w = self.step()
            one = self.model.gate.one(float(batch.voice[0]))  # w' = g·w + (1 − g)·e_rest
            w *= one
            w[0, self.model.rest] += 1.0 - one
            return w
        else:
            d = self.net.per_frame
            history = self.context[0, :-d - 1].reshape(self.net.context, d)[::-1]  # oldest first
            stacked = stack_context(frame_inputs(feats, batch.voice), self.net.context, history)
            w = self.net.posterior(stacked)
            self.context[0, :-1] = stacked[-1]
        g = self.model.gate(batch.voice)[:, None]
        return g * w + (1.0 - g) * self.rest

    def _emit(self, batch: FeatureBatch, final: bool) -> list[LipFrame]:
        if len(batch):
            self.buf = np.concatenate((self.buf, self.weights(batch)))
            self.voice = np.concatenate((self.voice, batch.voice))
            pros = (self.prosody.push(batch.samples, batch.voice, batch.level)
                    if batch.samples is not None else np.zeros((len(batch), self.pros.shape[1])))
            self.pros = np.concatenate((self.pros, pros))  # (features made elsewhere: no audio)
        if final and self.lookahead and self.voice.size:  # the future ends as it was
            self.buf = np.vstack((self.buf, np.repeat(self.buf[-1:], self.lookahead, axis=0)))
        k, n_classes = len(self.kernel), self.model.n_classes
        n_out = min(self.buf.shape[0] - k + 1, self.voice.size)
        if n_out <= 0:
            return []
        windows = np.ndarray((n_out, k * n_classes), np.float64, np.ascontiguousarray(self.buf),
                             strides=(8 * n_classes, 8))
        out = windows @ self.readout
        voice, pros = self.voice[:n_out], self.pros[:n_out]
        self.buf, self.voice, self.pros = self.buf[n_out:], self.voice[n_out:], self.pros[n_out:]
        lips_end = n_classes + 2 * LIP_POINTS  # then the measures' linear part
        if n_out == 1:  # the stream's usual step: the scalars in floats
            scalars = [[*measures_one(*out[0, lips_end:].tolist()), float(voice[0]),
                        *pros[0].tolist()]]
        else:
            m = measures_of(out[:, lips_end:])
            table = np.empty((n_out, 4 + pros.shape[1]))  # the scalars, in SCALAR_NAMES order
            table[:, 0], table[:, 1], table[:, 2] = m["open"], m["width"], m["round"]
            table[:, 3], table[:, 4:] = voice, pros
            scalars = table.tolist()
        out32 = out.astype(np.float32)
        seq = self.seq
        self.seq += n_out
        return [LipFrame(seq=seq + i, t=(seq + i) * FRAME_SECONDS, points=row[n_classes:lips_end],
                         scalars=dict(zip(SCALAR_NAMES, values)), weights=row[:n_classes],
                         model_id=self.model_id) for i, (row, values) in
                enumerate(zip(out32, scalars))]
