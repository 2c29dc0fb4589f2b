"""Raster drawings on textured paper: `drawing_ink` and train-style on real FS2K pencil
drawings (read from ../shared/data; the style is written to a temporary folder only)."""

from __future__ import annotations


import numpy as np
import pytest

from pictoon.generator.drawing_ink import drawing_ink

from gen_fixtures import FS2K_PAIRS



def test_paper_grain_is_no_ink_and_strokes_are_full_ink():
    rng = np.random.default_rng(0)
    paper = np.clip(rng.normal(238, 3, (80, 80)), 0, 255)  # off-white, grainy
    paper[40:43, 10:70] = 60                                # a pencil stroke
    paper[20, 10:70] = 170                                  # a faint one
    ink = drawing_ink(paper.astype(np.uint8))
    assert ink[40:43, 10:70].min() == 1.0
    assert 0.3 < ink[20, 10:70].mean() < 0.7
    grain = np.ones(ink.shape, bool)
    grain[40:43], grain[20] = False, False
    assert ink[grain].max() < 0.05 and (ink[grain] == 0).mean() > 0.99


def test_a_clean_drawing_keeps_its_ink():
    img = np.full((60, 60, 3), 255, np.uint8)
    img[30, 5:55] = 0
    img[10, 5:55] = 128
    ink = drawing_ink(img)
    assert ink[30, 5:55].min() == 1.0 and abs(ink[10, 5:55].mean() - 0.5) < 0.02
    assert ink.sum() == pytest.approx(50 + 50 * ink[10, 5])


def test_train_style_learns_from_pencil_drawings_named_drawing_jpg(pencil_style):
    out = pencil_style
    from pictoon.generator.style import load_style
    s = load_style(out)
    assert s.info["drawings"] == ["raster"] and sorted(s.info["pairs"]) == list(FS2K_PAIRS)
    face = s.face_mask
    # the paper's grain is gone: most of the face is bare, the lines are there
    for ink in s.drawings:
        assert (ink[face] == 0).mean() > 0.6 and (ink[face] > 128).mean() > 0.01
    lids = s.template_priors["eye_left.upper_lid"]
    assert abs(lids.mean[:, 1].mean() - s.mean_shape[36:42, 1].mean()) < 6
