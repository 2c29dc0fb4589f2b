"""The tracked mouth opening as truth: landmark archives, NaN gaps, r, `pictoon lipsync --truth`."""

from __future__ import annotations

import re

import numpy as np
import pytest

from conftest import SHARED
from lip_fixtures import pictoon
from pictoon.daemon.lipspace import (canonical_track, inner_gap, lag0_r, read_landmarks,
                                     tracked_opening)
from pictoon.protocol.errors import PictoonError

S1 = SHARED / "data" / "grid_s1"
CLIP = "bbaf3s"


def test_lost_faces_are_gaps_and_do_not_move_the_rest_mouth():
    faces = read_landmarks(S1 / "landmarks.npz", CLIP)
    lost = faces.copy()
    lost[[3, 40]] = np.nan
    got = tracked_opening(lost)
    assert np.isnan(got[[3, 40]]).all() and np.isfinite(np.delete(got, [3, 40])).all()
    keep = np.isfinite(lost).all(axis=(1, 2))
    np.testing.assert_allclose(got[keep], inner_gap(canonical_track(faces[keep])))
    assert lag0_r(got, tracked_opening(faces)) > 0.99  # the gaps are skipped, not zeros


def test_lag0_r_uses_the_common_finite_frames():
    a = np.array([0.0, 1.0, 2.0, np.nan, 4.0, 9.0])
    assert lag0_r(a, np.array([0.0, 2.0, 4.0, 5.0, 8.0])) == pytest.approx(1.0)
    assert np.isnan(lag0_r(np.ones(5), np.arange(5.0)))


@pytest.mark.parametrize("content, key, message", [
    (None, None, "no such file"),
    ({"a": np.zeros((5, 68, 2)), "b": np.zeros((5, 68, 2))}, None, "holds 2 arrays"),
    ({"a": np.zeros((5, 68, 2))}, "b", "no array 'b'"),
    ({"a": np.zeros((5, 20, 2))}, None, "expected (frames, 68, 2)"),
    (b"not an archive", None, "not a readable NumPy .npz"),
])
def test_bad_landmark_files_name_the_file(tmp_path, content, key, message):
    path = tmp_path / "marks.npz"
    if isinstance(content, dict):
        np.savez(path, **content)
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(PictoonError, match=re.escape(str(path))) as err:
        read_landmarks(path, key)
    assert message in str(err.value)


def test_plot_with_truth_from_an_archive_keyed_by_the_audio_stem(tmp_path):
    png = tmp_path / "truth.png"
    out = pictoon("lipsync", str(S1 / "audio" / f"{CLIP}.flac"), "--plot", str(png),
                  "--truth", str(S1 / "landmarks.npz"))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000


def test_truth_with_a_bad_key_exits_2_naming_the_file(tmp_path):
    png = tmp_path / "truth.png"
    out = pictoon("lipsync", str(S1 / "audio" / f"{CLIP}.flac"), "--plot", str(png),
                  "--truth", f"{S1 / 'landmarks.npz'}:nosuchclip")
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1
    assert "landmarks.npz" in out.stderr and "nosuchclip" in out.stderr
    assert not png.exists()
