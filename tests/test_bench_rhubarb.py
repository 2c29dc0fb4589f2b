"""bench/rhubarb.py's mapping of Rhubarb mouth cues to an opening per 40 ms frame (no binary)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "bench_rhubarb", Path(__file__).resolve().parent.parent / "bench" / "rhubarb.py")
rhubarb = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rhubarb)


def test_each_frame_is_the_time_weighted_mean_of_its_cues():
    cues = [(0.00, 0.05, "X"), (0.05, 0.07, "C"), (0.07, 0.12, "D"), (0.12, 0.20, "A")]
    got = rhubarb.cues_to_opening(cues, 5)
    c, d = rhubarb.SHAPE_OPENING["C"], rhubarb.SHAPE_OPENING["D"]
    expected = [0.0,                          # 0-40 ms: all X
                (0.01 * 0 + 0.02 * c + 0.01 * d) / 0.04,  # 40-80 ms: 10 X, 20 C, 10 D
                d,                            # 80-120 ms: all D
                0.0, 0.0]                     # A is closed
    np.testing.assert_allclose(got, expected, atol=1e-12)


def test_shapes_follow_the_reference_drawings_and_uncovered_frames_rest():
    order = sorted(rhubarb.SHAPE_OPENING, key=rhubarb.SHAPE_OPENING.get)
    assert order[-3:] == ["C", "H", "D"] and rhubarb.SHAPE_OPENING["D"] == 1.0
    # a cue that ends early: covered part averaged on its own, frames past it at rest (0)
    got = rhubarb.cues_to_opening([(0.0, 0.02, "B")], 3)
    np.testing.assert_allclose(got, [rhubarb.SHAPE_OPENING["B"], 0.0, 0.0])
    assert rhubarb.cues_to_opening([], 4).tolist() == [0.0] * 4


def test_missing_binary_names_the_make_target(tmp_path):
    assert not rhubarb.rhubarb_available(tmp_path / "rhubarb")
    with pytest.raises(rhubarb.RhubarbMissing, match="make rhubarb"):
        rhubarb.rhubarb_cues(np.zeros(1600), 16000, binary=tmp_path / "rhubarb")
