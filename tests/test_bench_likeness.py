"""bench/bench_likeness.py's measures, its bootstrap over real photos, the contact sheet's picks
and its refusal to write FS2K's pictures into the repository."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
_spec = importlib.util.spec_from_file_location("bench_likeness",
                                               ROOT / "bench" / "bench_likeness.py")
bench = importlib.util.module_from_spec(_spec)
sys.modules["bench_likeness"] = bench  # dataclasses look their module up
_spec.loader.exec_module(bench)
import likeness_lids  # noqa: E402  (bench/, on the path above)
import likeness_sheet  # noqa: E402

LANDMARKS = np.asarray(json.loads((ROOT / "tests" / "data" / "everyday" / "masks.json")
                                  .read_text())["astronaut"]["landmarks"], float)


def _stretch(lm: np.ndarray, idx: slice, k: float) -> np.ndarray:
    """`lm` with the points `idx` stretched `k` times across the eye line about their centre."""
    from pictoon.generator.line_template import FaceFrame

    f = FaceFrame.of(lm)
    out = lm.copy()
    p = out[idx] - out[idx].mean(axis=0)
    out[idx] = out[idx].mean(axis=0) + p + (k - 1) * np.outer(p @ f.ey, f.ey)
    return out


def test_taller_eyes_raise_only_the_eye_aspect_ratio():
    before = bench.photo_measures(LANDMARKS)
    lm = _stretch(_stretch(LANDMARKS, slice(36, 42), 1.5), slice(42, 48), 1.5)
    after = bench.photo_measures(lm)
    assert abs(after[0] / before[0] - 1.5) < 0.02
    assert np.allclose(after[1:4], before[1:4]) and np.isclose(after[5], before[5])


def test_a_thicker_lower_lip_is_measured_as_one():
    before = bench.photo_measures(LANDMARKS)
    lm = LANDMARKS.copy()
    from pictoon.generator.line_template import FaceFrame

    lm[55:60] += 0.05 * FaceFrame.of(LANDMARKS).iod * FaceFrame.of(LANDMARKS).ey
    after = bench.photo_measures(lm)
    assert abs(after[3] - before[3] - 0.05) < 0.01 and np.isclose(after[2], before[2])


@pytest.fixture(scope="module")
def made():
    """(style, a held-out test portrait's cartoon)."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo
    from pictoon.generator.style import resolve_style

    style = resolve_style(None)
    face = bench.PORTRAITS / f"{bench.SPLIT['test'][0]}.jpg"
    return style, Cartoonizer(style)(*load_photo(face)).cartoon


def test_the_cartoon_of_a_portrait_measures_close_to_its_photo(made):
    cartoon = made[1]
    photo = bench.photo_measures(cartoon.landmarks)
    drawn = bench.cartoon_measures(cartoon)
    assert abs(drawn[1] - photo[1]) < 0.02  # mouth width / face width
    assert abs(drawn[5] / photo[5] - 1) < 0.1  # face width / height
    assert 0.7 < drawn[0] / photo[0] < 1.2  # eye aspect: the lids follow the landmarks


def test_the_experiments_shares_redraw_the_eyes_as_cartoonize_draws_them(made):
    """`likeness_lids.held` at a share gives the eyes `cartoonize` draws at that `lid_follow`,
    and nothing else changes."""
    from pictoon.generator.cartoonize import Cartoonizer
    from pictoon.generator.photo import load_photo

    style, cartoon = made
    priors = style.template_priors
    face = load_photo(bench.PORTRAITS / f"{bench.SPLIT['test'][0]}.jpg")
    was, priors.lid_follow = priors.lid_follow, 0.0
    try:
        matched = Cartoonizer(style)(*face)
    finally:
        priors.lid_follow = was
    same, shipped = (likeness_lids.held(style, matched, w) for w in (0.0, was))
    for side in ("eye_left", "eye_right"):
        for line in cartoon.parts[side].lines:
            assert np.allclose(shipped.parts[side].line(line.name).points, line.points)
            assert np.allclose(same.parts[side].line(line.name).points,
                               matched.cartoon.parts[side].line(line.name).points)
    assert np.allclose(shipped.parts["mouth"].lip, cartoon.parts["mouth"].lip)
    # the lids that follow the landmarks carry the photo's eye better than the matched ones do
    ratio = [bench.cartoon_measures(c)[0] / bench.photo_measures(cartoon.landmarks)[0]
             for c in (same, shipped)]
    assert abs(ratio[1] - 1) < abs(ratio[0] - 1)


def test_the_bootstrap_resamples_whole_groups():
    x = np.arange(12.0)
    y = x + np.tile([0.0, 3.0, -2.0], 4)
    r = bench.pearson(x, y)
    assert np.allclose(bench.bootstrap(x, y, ["one"] * 12), r)  # one photo and its copies: no spread
    lo, hi = bench.bootstrap(x, y, [str(i) for i in range(12)])
    assert lo < r < hi
    assert np.allclose(bench.bootstrap(x, 2 * x, [str(i) for i in range(12)]), 1.0)


def test_the_sheet_picks_each_extreme_once():
    pool = [("a", [0.40, 0, 0.10, 0.20, 0, 1.0]), ("b", [0.20, 0, 0.03, 0.05, 0, 1.3]),
            ("c", [0.30, 0, 0.12, 0.20, 0, 0.9]), ("d", [0.30, 0, 0.07, 0.10, 0, 1.2]),
            ("e", [0.31, 0, 0.08, 0.10, 0, 0.8]), ("f", [0.32, 0, 0.04, 0.05, 0, 1.0])]
    got = dict(likeness_sheet.picks(pool))
    assert got == {"most open eyes": "a", "narrowest eyes": "b", "fullest lips": "c",
                   "thinnest lips": "f", "widest face": "d", "narrowest face": "e"}


def test_fs2k_pictures_are_refused_inside_the_repository():
    out = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_likeness.py"), "--set",
                          "fs2k", "--sheet", str(ROOT / "docs" / "img" / "x.jpg")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1 and "FS2K" in out.stderr
    assert not (ROOT / "docs" / "img" / "x.jpg").exists()
