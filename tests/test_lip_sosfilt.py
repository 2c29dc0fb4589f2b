"""daemon/audio.py filters with SciPy's private C kernel (`scipy.signal._sosfilt`, because the
public wrapper's checks cost more than filtering 40 ms); the public `signal.sosfilt` is its
fallback. Both paths give the same numbers, chunk by chunk, so a SciPy that moves the kernel
cannot change what the daemon computes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from pictoon.daemon import audio


def filtered(sos: np.ndarray, x: np.ndarray, chunk: int) -> np.ndarray:
    f = audio.SosFilter(sos)
    return np.concatenate([f(x[i:i + chunk]) for i in range(0, len(x), chunk)])


@pytest.mark.parametrize("sos", [signal.butter(2, 60, "highpass", fs=16000, output="sos"),
                                 signal.butter(8, 0.45 * 16000, fs=48000, output="sos")])
def test_the_public_fallback_gives_the_kernels_numbers(monkeypatch, sos):
    x = np.random.default_rng(0).normal(0, 0.3, 48000) + 0.2  # a DC offset: zi matters
    fast = filtered(sos, x, 640)
    monkeypatch.setattr(audio, "_sosfilt", None)  # as on a SciPy without the private kernel
    public = filtered(sos, x, 640)
    np.testing.assert_allclose(public, fast, rtol=0, atol=1e-12)
    np.testing.assert_allclose(filtered(sos, x, 977), fast, rtol=0, atol=1e-12)  # any chunking
    zi = signal.sosfilt_zi(sos) * x[0]
    np.testing.assert_allclose(fast, signal.sosfilt(sos, x, zi=zi)[0], rtol=0, atol=1e-12)


def test_this_scipy_has_the_fast_kernel():
    """Not a correctness check (the fallback above is exact) but a speed one: fails, rather
    than slowing the daemon silently, when a SciPy upgrade moves its private kernel."""
    assert audio._sosfilt is not None, "scipy.signal._sosfilt is gone: audio.py falls back to "\
        "the slower public signal.sosfilt; find the kernel's new place or drop the fast path"
