"""Hair strands learnt per style (`generator/strand_fit.py`, the style file's `strands`): the
search follows a drawing's strand density, train-style on pencil drawings writes the field
(FS2K pairs read from ../shared/data; the style goes to a temporary folder only), vector
drawings keep the hand-set strands, old files load with them, damaged ones are refused, and
a style with other strand parameters draws other strands."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from pictoon.generator import strand_fit, strands
from pictoon.generator.line_score import part_lines
from pictoon.generator.style import Style, StyleError, load_style, resolve_style
from pictoon.generator.train import Pair, train_style
from pictoon.protocol.cartoon import Part

from gen_b_fixtures import PORTRAITS, TRAINING, landmarks, photo, portrait_lists
from test_gen_strands import IOD, swirl

DENSE = replace(strands.DEFAULT, spacing=0.06, count=96, min_length=0.2, width=0.045)


@pytest.fixture(scope="module")
def default() -> Style:
    return resolve_style(None)


def _synthetic(drawn_by: strands.StrandParams) -> strand_fit.Sample:
    """The swirl's hair with an 'artist' who drew its strands as `drawn_by` traces them."""
    grey, mask, _ = swirl()
    field = strands.hair_field(grey, mask, np.zeros_like(mask), IOD)
    assert field is not None
    artist = part_lines([Part(strands.PART, strands.strand_lines(field, drawn_by))], mask.shape)
    none = np.zeros_like(mask)
    return strand_fit.Sample(field, artist, none, mask, strand_fit.TOLERANCE * IOD, 0.025)


def test_the_search_keeps_strands_the_drawing_agrees_with_and_moves_off_others():
    same = strand_fit.fit_strands([_synthetic(strands.DEFAULT)])
    assert same.f_start == pytest.approx(1.0) and replace(same.params, width=0.03) == strands.DEFAULT
    assert same.params.width == 0.025  # measured, not searched
    for drawn_by in (replace(strands.DEFAULT, spacing=0.2, count=16),
                     replace(strands.DEFAULT, spacing=0.2, count=8, min_length=1.0)):
        fit = strand_fit.fit_strands([_synthetic(drawn_by)])
        assert fit.f_fit > fit.f_start + 0.1, drawn_by
        assert replace(fit.params, width=0.03) != strands.DEFAULT


def test_the_search_leaves_paper_between_strands():
    """Left free, the score kept rising as strands crowded until they filled the hair."""
    fit = strand_fit.fit_strands([_synthetic(replace(strands.DEFAULT, spacing=0.05, count=128))])
    assert strand_fit.paper(fit.params) >= strand_fit.MIN_PAPER
    assert fit.params.spacing >= 2 * (1 + strand_fit.MIN_PAPER) * fit.params.width


def test_train_style_on_pencil_drawings_writes_fitted_strands(pencil_style):
    out = pencil_style
    head = json.loads(str(np.load(out)["header"]))
    assert isinstance(head["strands"], dict) and set(head["strands"]) == set(
        strands.DEFAULT.to_dict())
    style = load_style(out)
    fit = style.info["strands"]
    assert fit["fitted_on_pairs"] >= 2 and fit["mean_f_fitted"] >= fit["mean_f_hand_set"]
    assert style.strand_params != strands.DEFAULT
    assert strand_fit.WIDTH_RANGE[0] <= style.strand_params.width <= strand_fit.WIDTH_RANGE[1]


def test_vector_drawings_keep_the_hand_set_strands():
    """The default style's drawings are the generator's cartoons corrected: no strands of an
    artist's to fit, so the hand-set ones stay."""
    names = portrait_lists()["train"][:3]
    pairs = [Pair(n, PORTRAITS / f"{n}.jpg", TRAINING / f"{n}.toon.json") for n in names]
    style = train_style(pairs, "vector", calibrate=False)
    assert style.strands is None and style.strand_params == strands.DEFAULT
    assert style.info["strands"].startswith("hand-set")


def test_an_old_style_file_without_strands_loads_with_the_hand_set_ones(default, tmp_path):
    path = tmp_path / "new.style.npz"
    Style("new", default.mean_shape, default.photos[:3], default.drawings[:3], default.priors,
          default.hair, default.strokes, {}, DENSE.to_dict()).save(path)
    assert load_style(path).strand_params == DENSE
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    head = json.loads(str(arrays["header"]))
    del head["strands"]  # as written before strands were learnt
    arrays["header"] = np.array(json.dumps(head))
    np.savez(tmp_path / "old.style.npz", **arrays)
    assert load_style(tmp_path / "old.style.npz").strand_params == strands.DEFAULT


@pytest.mark.parametrize("value, message", [
    ("dense", "header.strands: expected an object"),
    ({"count": -4}, "'count': expected a positive number"),
    ({"wiggle": 1.0}, "unknown strand parameter 'wiggle'"),
])
def test_damaged_strands_are_refused_naming_the_problem(default, tmp_path, value, message):
    path = tmp_path / "bad.style.npz"
    Style("bad", default.mean_shape, default.photos[:3], default.drawings[:3], default.priors,
          default.hair, default.strokes, {}).save(path)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    head = json.loads(str(arrays["header"]))
    head["strands"] = value
    arrays["header"] = np.array(json.dumps(head))
    np.savez(path, **arrays)
    with pytest.raises(StyleError, match=message):
        load_style(path)


def test_a_style_with_other_strand_params_draws_other_strands(default):
    from pictoon.generator.cartoonize import Cartoonizer

    rgb = photo("K000367")
    plain = Cartoonizer(default)(rgb).cartoon.parts[strands.PART]
    dense = Cartoonizer(replace(default, strands=DENSE.to_dict()))(rgb).cartoon.parts[strands.PART]
    assert len(dense.lines) > len(plain.lines)
    iod = np.hypot(*(landmarks("K000367")[42:48].mean(0) - landmarks("K000367")[36:42].mean(0)))
    assert plain.lines[0].width == pytest.approx(strands.DEFAULT.width * iod, rel=0.05)
    assert dense.lines[0].width == pytest.approx(DENSE.width * iod, rel=0.05)
    # denser: a strand's nearest neighbour is nearer than among the hand-set strands

    def gap(part: Part) -> float:
        pts = [ln.points for ln in part.lines]
        return float(np.median([min(np.hypot(*(a[:, None] - b[None]).T).min()
                                    for j, b in enumerate(pts) if j != i)
                                for i, a in enumerate(pts)]))
    assert gap(dense) < gap(plain)
