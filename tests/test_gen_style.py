"""Style files: the shipped default, round trips, and damaged files refused by name."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from pictoon.generator import align
from pictoon.generator.style import Style, StyleError, load_style, resolve_style
from pictoon.protocol.face import interocular


@pytest.fixture(scope="module")
def default() -> Style:
    return resolve_style(None)


def test_the_shipped_default_style_is_complete(default):
    assert default.name == "default" and default.n_pairs >= 40
    assert default.photos.shape[1:] == (align.SIZE, align.SIZE)
    assert default.drawings.max() == 255 and (default.drawings > 0).mean() < 0.2  # lines
    assert interocular(default.mean_shape) == pytest.approx(align.IOD, rel=1e-3)
    priors = default.template_priors
    keys = {lp.key for lp in priors.lines}
    for key in ("eye_left.upper_lid", "eye_left.crease", "nose.nostril_left", "mouth.lip_line",
                "face.contour", "face.ear_left", "face.fold_left"):
        assert key in keys
    assert default.hair_model is not None
    assert default.strokes["face.contour"]["width"] > 0
    assert len(default.info["pairs"]) == default.n_pairs


def test_a_style_round_trips_through_its_file(default, tmp_path):
    path = tmp_path / "copy.style.npz"
    small = Style("copy", default.mean_shape, default.photos[:4], default.drawings[:4],
                  default.priors, default.hair, default.strokes, {"pairs": ["a", "b", "c", "d"]})
    small.save(path)
    again = load_style(path)
    assert again.name == "copy" and again.n_pairs == 4
    np.testing.assert_array_equal(again.photos, small.photos)
    np.testing.assert_allclose(again.mean_shape, small.mean_shape, atol=1e-4)
    assert again.priors == json.loads(json.dumps(small.priors))


def _rewrite(src, dst, **changes):
    with np.load(src) as z:
        arrays = {k: z[k] for k in z.files}
    head = json.loads(str(arrays["header"]))
    for k, v in changes.items():
        if k in ("photos", "drawings"):
            arrays[k] = v
        else:
            head[k] = v
    arrays["header"] = np.array(json.dumps(head))
    np.savez(dst, **arrays)
    return dst


@pytest.mark.parametrize("change, message", [
    ({"schema": "something.else"}, "header.schema"),
    ({"version": 99}, "unknown version 99"),
    ({"mean_shape": [[0, 0]] * 10}, "mean_shape"),
    ({"photos": np.zeros((4, 10, 10), np.uint8)}, "photos: expected"),
    ({"drawings": np.zeros((3, 256, 256), np.uint8)}, "differ in number"),
    ({"priors": {"lines": "nope"}}, "damaged priors"),
    ({"size": 128}, "retrain the style"),
])
def test_damaged_style_files_are_refused_naming_the_problem(default, tmp_path, change, message):
    src = tmp_path / "ok.style.npz"
    Style("ok", default.mean_shape, default.photos[:4], default.drawings[:4], default.priors,
          default.hair, default.strokes, {}).save(src)
    bad = _rewrite(src, tmp_path / "bad.style.npz", **change)
    with pytest.raises(StyleError, match=message):
        load_style(bad)


def test_files_that_are_not_styles(tmp_path):
    (tmp_path / "a.npz").write_text("hello")
    with pytest.raises(StyleError, match="not a pictoon style"):
        load_style(tmp_path / "a.npz")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("other.npy", b"x")
    (tmp_path / "b.npz").write_bytes(buf.getvalue())
    with pytest.raises(StyleError):
        load_style(tmp_path / "b.npz")
    np.savez(tmp_path / "c.npz", header=np.array([object()], dtype=object))
    with pytest.raises(StyleError, match="not a pictoon style"):
        load_style(tmp_path / "c.npz")  # pickles are never loaded
    with pytest.raises(StyleError, match="no such style"):
        load_style(tmp_path / "missing.style.npz")


def test_the_default_style_is_trained_on_the_drawings_in_the_repository(default):
    """A stale default (drawings or template changed without retraining) fails here; retrain
    with the command in docs/generator.md."""
    from pathlib import Path

    from pictoon.generator.line_template import TEMPLATE
    training = Path(__file__).resolve().parent.parent / "generator" / "training" / "default"
    drawings = sorted(p.name[: -len(".toon.json")] for p in training.glob("*.toon.json"))
    assert sorted(default.info["pairs"]) == drawings
    assert {s.key for s in TEMPLATE} <= {lp.key for lp in default.template_priors.lines}
