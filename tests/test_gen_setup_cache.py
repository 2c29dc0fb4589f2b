"""A style's set-up tables kept on disk (`generator/setup_cache.py`): a second load takes the
kept tables and gives the same warp and the same expected sketch; another style file gets
tables of its own; damaged or foreign tables are rebuilt; a style made in the process keeps
nothing; an unwritable cache only costs the rebuild."""

from __future__ import annotations

import numpy as np
import pytest

from pictoon.generator import sampling, setup_cache
from pictoon.generator.style import Style, default_style_path, load_style


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("PICTOON_CACHE", str(folder))
    return folder


def _outputs(style: Style) -> tuple[np.ndarray, np.ndarray]:
    """The aligned photo of a training photo's landmarks and the expected sketch of one."""
    lm = style.mean_shape * 1.3 + 20
    photo = np.random.default_rng(0).integers(0, 255, (400, 400, 3), np.uint8)
    aligned = style.aligner.to_aligned(photo, lm)
    sketch = style.sampler.expected_sketch(sampling.normalise(style.photos[0], style.face_mask))
    return aligned, sketch


def test_a_second_load_takes_the_kept_tables_and_draws_the_same(cache):
    first = load_style(default_style_path())
    built = _outputs(first)
    kept = sorted(p.name for p in cache.iterdir())
    assert [n.rsplit("-", 1)[1] for n in kept] == ["aligner", "sampler"]
    again = load_style(default_style_path())
    assert again.setup_key == first.setup_key
    assert isinstance(again.sampler._table, np.memmap)  # read from the cache, not laid out
    assert isinstance(again.aligner._grid_bary, np.memmap)
    for a, b in zip(built, _outputs(again)):
        np.testing.assert_array_equal(a, b)


def test_another_style_file_gets_its_own_tables(cache, tmp_path):
    default = load_style(default_style_path())
    small = tmp_path / "small.style.npz"
    Style("small", default.mean_shape, default.photos[:5], default.drawings[:5], default.priors,
          default.hair, default.strokes, {}).save(small)
    other = load_style(small)
    assert other.setup_key != default.setup_key
    assert other.sampler.n == 5 and default.sampler.n == default.n_pairs
    assert sorted(p.name.split("-")[1] for p in cache.iterdir()) == sorted([other.setup_key,
                                                                     default.setup_key])


def test_damaged_or_foreign_tables_are_rebuilt(cache):
    style = load_style(default_style_path())
    built = _outputs(style)
    for folder in cache.iterdir():
        if folder.name.endswith("sampler"):
            np.save(folder / "_table.npy", np.zeros((7, 9), np.uint8))  # not this style's
        else:
            (folder / "grid_bary.npy").write_bytes(b"cut off")
    again = load_style(default_style_path())
    for a, b in zip(built, _outputs(again)):
        np.testing.assert_array_equal(a, b)
    third = load_style(default_style_path())  # the rebuilt tables were kept
    assert isinstance(third.sampler._table, np.memmap)
    assert isinstance(third.aligner._grid_bary, np.memmap)


def test_a_style_made_in_the_process_keeps_nothing(cache):
    default = load_style(default_style_path())
    made = Style("made", default.mean_shape, default.photos[:4], default.drawings[:4],
                 default.priors, default.hair, default.strokes, {})
    assert made.setup_key is None and made.sampler.n == 4
    assert not cache.exists()


def test_an_unwritable_cache_only_costs_the_rebuild(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("PICTOON_CACHE", str(blocked / "cache"))
    style = load_style(default_style_path())
    assert style.sampler.n == style.n_pairs and style.aligner.triangles.shape[1] == 3


def test_one_folder_writer_serves_the_tables_and_the_converted_predictor(tmp_path):
    """`predictor.write_folder` writes both caches (`setup_cache.save`, `predictor.convert`): a
    cut-off copy is replaced, a whole one already there is kept, nothing is left aside."""
    import inspect

    from pictoon.generator import predictor

    for fn in (setup_cache.save, predictor.convert):
        assert "write_folder(" in inspect.getsource(fn) and "mkdtemp" not in inspect.getsource(fn)
    target = tmp_path / "style-x-sampler"
    target.mkdir()
    (target / "a.npy").write_bytes(b"cut off")  # no index: not whole
    whole = lambda folder: (folder / "index.json").exists()  # noqa: E731
    predictor.write_folder(target, {"a": np.arange(3)}, ("index.json", "[\"a\"]"), whole)
    np.testing.assert_array_equal(np.load(target / "a.npy"), np.arange(3))
    predictor.write_folder(target, {"a": np.zeros(5)}, ("index.json", "[\"a\"]"), whole)
    np.testing.assert_array_equal(np.load(target / "a.npy"), np.arange(3))  # theirs kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["style-x-sampler"]
