"""bench/bench_artist.py's scoring of line maps, its artist's line map, the FS2K split and the
`make style-fs2k` target (FS2K is read from ../shared/data; nothing derived is kept)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
_spec = importlib.util.spec_from_file_location("bench_artist", ROOT / "bench" / "bench_artist.py")
bench = importlib.util.module_from_spec(_spec)
sys.modules["bench_artist"] = bench  # dataclasses look their module up
_spec.loader.exec_module(bench)
fs2k = bench.fs2k
needs_fs2k = pytest.mark.skipif(not (fs2k.FS2K / "pairs.csv").is_file(),
                                reason="no ../shared/data/fs2k_train")


def _circle(shape=(120, 120), centre=(60, 60), radius=30) -> np.ndarray:
    img = np.zeros(shape, np.uint8)
    cv2.circle(img, centre, radius, 255, 1)
    return img > 0


def test_identical_maps_score_one():
    a = _circle()
    s = bench.score(a, a.copy(), tolerance=2.0)
    assert s.precision == s.recall == s.f == 1.0


def test_maps_shifted_past_the_tolerance_score_zero_and_within_it_one():
    h = np.zeros((100, 100), bool)
    h[50, 10:90] = True
    far = np.roll(h, 4, axis=0)
    assert bench.score(h, far, tolerance=3.0).f == 0.0
    assert bench.score(h, np.roll(h, 3, axis=0), tolerance=3.0).f == 1.0


def test_partial_overlap_gives_the_expected_precision_and_recall():
    art = np.zeros((100, 100), bool)
    art[50, 0:100] = True                  # 100 px
    ours = np.zeros((100, 100), bool)
    ours[50, 0:40] = True                  # 40 px on the artist's line
    ours[90, 0:60] = True                  # 60 px far from it
    s = bench.score(ours, art, tolerance=2.0)
    assert s.precision == pytest.approx(0.4)
    assert s.recall == pytest.approx(0.42)  # 40 px and the 2 px the tolerance reaches past
    assert s.f == pytest.approx(2 * 0.4 * 0.42 / 0.82)


def test_only_the_region_counts_and_empty_maps_score_zero():
    art, ours = np.zeros((50, 50), bool), np.zeros((50, 50), bool)
    art[10, :] = ours[10, :] = True
    ours[40, :] = True                     # unmatched, but outside the region
    region = np.zeros((50, 50), bool)
    region[:25] = True
    assert bench.score(ours, art, 1.5, region).f == 1.0
    assert bench.score(ours, art, 1.5).precision == pytest.approx(0.5)
    empty = np.zeros((50, 50), bool)
    assert bench.score(empty, art, 1.5).f == 0.0 and bench.score(ours, empty, 1.5).f == 0.0


def test_cartoon_lines_are_one_pixel_centre_lines_of_the_strokes():
    from pictoon.protocol.cartoon import load
    cartoon = load(ROOT / "generator" / "training" / "default" / "A000357.toon.json")
    lines = bench.cartoon_lines(cartoon, (cartoon.height, cartoon.width))
    from pictoon.generator.draw import ink
    strokes = ink(cartoon.parts, (cartoon.height, cartoon.width)) > 0.5
    assert lines.sum() > 500
    assert (lines & strokes).sum() / lines.sum() > 0.97  # inside the drawn strokes
    assert lines.sum() < 0.6 * strokes.sum()             # and thinner than them


@needs_fs2k
def test_the_artists_line_map_is_thin_and_keeps_the_lines_not_the_paper():
    from pictoon.generator.drawing_ink import drawing_ink
    from pictoon.generator.photo import load_photo
    pair = next(p for p in fs2k.pairs() if p.name == "image0111")
    drawing, _ = load_photo(pair.drawing)
    lines = bench.artist_lines(drawing_ink(drawing))
    blocks = lines[:-1, :-1] & lines[1:, :-1] & lines[:-1, 1:] & lines[1:, 1:]
    assert blocks.sum() < 0.002 * lines.sum()            # thin: hardly a 2 x 2 block of ink
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    inside = cv2.erode(lines.astype(np.uint8), cross)     # all four neighbours ink: a crossing
    assert inside.sum() < 0.002 * lines.sum()
    assert 1000 < lines.sum() < 0.1 * lines.size
    ink = drawing_ink(drawing)
    assert (ink[lines] > 0.12).mean() > 0.9             # on the pencil (filled holes aside)
    corner = ink[:30, :30]                              # bare paper (top left of image0111)
    assert corner.max() < 0.1 and (corner == 0).mean() > 0.9


@needs_fs2k
def test_the_split_is_fixed_disjoint_and_tests_frontal_faces_only():
    train, test = fs2k.split(fs2k.pairs())
    assert (len(train), len(test)) == (300, 57)
    assert all(p.frontal for p in test)
    assert not {p.name for p in train} & {p.name for p in test}
    again = fs2k.split(fs2k.pairs())[1]
    assert [p.name for p in again] == [p.name for p in test]
    assert test[0].name == "image0111" and test[-1].name == "image1390"


def test_make_style_fs2k_builds_a_git_ignored_style():
    plan = subprocess.run(["make", "-n", "-B", "style-fs2k"], cwd=ROOT, capture_output=True,
                          text=True, check=True).stdout
    assert "train-style --pairs build/fs2k/train -o build/fs2k.style.npz" in plan
    assert "bench/fs2k.py --link build/fs2k/train" in plan
    for path in ("build/fs2k.style.npz", "build/fs2k.report.png", "build/fs2k/train/x.jpg"):
        assert subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode == 0, path


@needs_fs2k
@pytest.mark.parametrize("content", [None, b"not a style"])
def test_a_missing_or_damaged_style_is_exit_2_and_one_line(tmp_path, content):
    style = tmp_path / "x.style.npz"
    if content is not None:
        style.write_bytes(content)
    run = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_artist.py"), "--style",
                          str(style), "--limit", "1"], capture_output=True, text=True)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr


def test_matching_along_tells_crossing_lines_from_lines_that_run_together():
    vertical, horizontal = np.zeros((120, 120), bool), np.zeros((120, 120), bool)
    vertical[:, 4::8] = True
    horizontal[4::8, :] = True
    assert bench.score(horizontal, vertical, 3.0).f > 0.7           # any line nearby counts
    assert bench.score(horizontal, vertical, 3.0, along=True).f < 0.1
    circle = _circle()
    assert bench.score(circle, circle, 2.0, along=True).f == 1.0
    shifted = np.roll(circle, 2, axis=1)
    assert bench.score(shifted, circle, 2.5, along=True).f > 0.95
