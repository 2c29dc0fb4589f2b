"""The lip model's mathematics (eqs. 5–8), order selection, and its file format."""

from __future__ import annotations

import io
import json
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import multivariate_normal, norm

from pictoon.daemon.gmm import Mixture, em, select_order
from pictoon.daemon.model import LipModel, ModelError, Smoothing


@pytest.fixture(scope="module")
def model() -> LipModel:
    return LipModel.load()


def test_shipped_model_loads_with_its_provenance(model):
    assert 2 <= model.n_classes <= 40
    assert model.features.dim == 18
    assert model.model_id.startswith("pictoon-default-")
    corpus = model.meta["corpus"]
    # learned from real paired speech of GRID's s1 only: the other speakers are the test
    assert corpus["kind"] == "real pairs" and model.meta["speakers"] == ["grid_s1"]
    assert model.meta["clips"]["train"] >= 700 and model.meta["clips"]["test"] >= 90
    assert model.meta["lip_shapes"]["n"] == model.n_classes
    assert model.meta["lip_shapes"]["order_selection"] == "MDL"
    assert model.net is not None and model.net.context == corpus["context"]
    assert model.net.w1.shape[1] == corpus["hidden"] * corpus["ensemble"]
    # the rest class is the closed mouth
    assert model.lip_means[model.rest][[13, 14, 15], 1] == pytest.approx(
        model.lip_means[model.rest][[19, 18, 17], 1], abs=0.03)


def test_likelihood_is_equation_6_times_the_prior(model):
    rng = np.random.default_rng(0)
    a = rng.normal(size=(5, 18))
    expected = np.array([[np.log(model.priors[i]) + norm.logpdf(x, model.audio_means[i],
                                                                 model.audio_sds[i]).sum()
                          for i in range(model.n_classes)] for x in a])
    np.testing.assert_allclose(model.log_likelihood(a), expected, rtol=1e-10)


def test_posterior_is_equation_7_and_never_underflows(model):
    rng = np.random.default_rng(1)
    a = np.vstack((rng.normal(size=(50, 18)), np.full((1, 18), 1e3), np.full((1, 18), -1e4)))
    post = np.exp(model.log_posterior(a))
    assert np.isfinite(post).all()
    np.testing.assert_allclose(post.sum(axis=1), 1.0, atol=1e-12)
    ll = model.log_likelihood(a[:3])
    direct = np.exp(ll) / np.exp(ll).sum(axis=1, keepdims=True)
    np.testing.assert_allclose(post[:3], direct, atol=1e-12)


def test_lips_are_equation_8(model):
    w = np.random.default_rng(2).dirichlet(np.ones(model.n_classes), size=4)
    expected = np.einsum("nk,kpd->npd", w, model.lip_means)
    np.testing.assert_allclose(model.lips(w), expected, atol=1e-12)
    np.testing.assert_allclose(model.lips(np.eye(model.n_classes)), model.lip_means, atol=1e-12)


def test_assignment_is_equation_5(model):
    rng = np.random.default_rng(3)
    lips = model.lip_means[rng.integers(model.n_classes, size=30)] + rng.normal(
        scale=0.02, size=(30, 20, 2))
    centres = model.project(model.lip_means)
    brute = []
    for v in model.project(lips):
        d = [(v - c) @ np.linalg.inv(r) @ (v - c) for c, r in zip(centres, model.lip_covs)]
        brute.append(int(np.argmin(d)))
    np.testing.assert_array_equal(model.assign(lips), brute)
    np.testing.assert_array_equal(model.assign(model.lip_means), np.arange(model.n_classes))


def test_smoothing_kernel_is_a_one_sided_gaussian():
    k = Smoothing(sigma=1.0, span=3).kernel()
    assert k == pytest.approx(np.exp(-0.5 * np.arange(4) ** 2) / np.exp(
        -0.5 * np.arange(4) ** 2).sum())
    centred = Smoothing(sigma=1.0, span=2, lookahead=2).kernel()
    assert centred == pytest.approx(centred[::-1]) and centred.argmax() == 2


def _blobs(rng, k=3, n=600, d=4):
    centres = rng.normal(scale=6, size=(k, d))
    return np.vstack([c + rng.normal(size=(n, d)) for c in centres]), centres


def test_em_fits_a_known_mixture():
    rng = np.random.default_rng(4)
    x, centres = _blobs(rng)
    start = Mixture(np.full(3, 1 / 3), x[[0, 600, 1200]] + 1.0, np.repeat(np.eye(4)[None], 3, 0))
    mix = em(x, start, reg=1e-3)
    order = [np.argmin(np.linalg.norm(mix.means - c, axis=1)) for c in centres]
    np.testing.assert_allclose(mix.means[order], centres, atol=0.2)
    assert mix.loglik(x) > start.loglik(x)
    direct = sum(np.log(sum(w * multivariate_normal(m, c).pdf(x[:5]) for w, m, c in
                            zip(mix.weights, mix.means, mix.covs))))
    assert mix.loglik(x[:5]) == pytest.approx(direct, rel=1e-9)


def test_mdl_picks_the_true_order_and_can_be_fixed():
    rng = np.random.default_rng(5)
    x, _ = _blobs(rng, k=4)
    mix, table = select_order(x, k_max=8, seed=0)
    assert mix.k == 4
    orders = [k for k, _ in table]
    assert orders[0] <= 8 and orders[-1] == 2 and np.all(np.diff(orders) == -1)
    assert min(table, key=lambda row: row[1])[0] == 4
    fixed, table = select_order(x, fixed=6, seed=0)
    assert fixed.k == 6 and len(table) == 1


def test_save_and_load_round_trip(tmp_path, model):
    path = tmp_path / "m.lipmodel.npz"
    model.save(path)
    again = LipModel.load(path)
    assert again.model_id == model.model_id
    assert again.features == model.features and again.smoothing == model.smoothing
    np.testing.assert_allclose(again.audio_means, model.audio_means, rtol=1e-6)
    assert again.meta == json.loads(json.dumps(model.meta))


def _tamper(model, **arrays) -> bytes:
    with np.load(io.BytesIO(model.to_bytes())) as z:
        content = {k: z[k] for k in z.files}
    content.update(arrays)
    buf = io.BytesIO()
    np.savez(buf, **content)
    return buf.getvalue()


def _header(model, **changes) -> np.ndarray:
    with np.load(io.BytesIO(model.to_bytes())) as z:
        header = json.loads(bytes(z["header"]).decode())
    header.update(changes)
    return np.frombuffer(json.dumps(header).encode(), np.uint8)


@pytest.mark.parametrize("case,message", [
    ("garbage", "not a lip model file"),
    ("truncated", "not a lip model file"),
    ("format", "format"),
    ("version", "version 99"),
    ("nan", "NaN"),
    ("shape", "shape"),
    ("sd", "positive"),
    ("priors", "priors"),
    ("covariance", "positive definite"),
    ("missing", "missing arrays"),
    ("features", "bad header"),
])
def test_bad_model_files_are_refused_with_a_reason(tmp_path, model, case, message):
    k = model.n_classes
    data = {
        "garbage": lambda: b"\x00not a model" * 10,
        "truncated": lambda: model.to_bytes()[:300],
        "format": lambda: _tamper(model, header=_header(model, format="something.else")),
        "version": lambda: _tamper(model, header=_header(model, version=99)),
        "nan": lambda: _tamper(model, audio_means=np.full((k, 18), np.nan, np.float32)),
        "shape": lambda: _tamper(model, audio_sds=np.ones((k, 17), np.float32)),
        "sd": lambda: _tamper(model, audio_sds=np.zeros((k, 18), np.float32)),
        "priors": lambda: _tamper(model, priors=np.full(k, 0.5, np.float32)),
        "covariance": lambda: _tamper(model, lip_covs=-model.lip_covs.astype(np.float32)),
        "missing": lambda: _without(model, "lip_means"),
        "features": lambda: _tamper(model, header=_header(model, features={"rate": "fast"})),
    }[case]()
    path = tmp_path / "bad.npz"
    path.write_bytes(data)
    with pytest.raises(ModelError, match=message):
        LipModel.load(path)


def _without(model, name) -> bytes:
    with np.load(io.BytesIO(model.to_bytes())) as z:
        content = {k: z[k] for k in z.files if k != name}
    buf = io.BytesIO()
    np.savez(buf, **content)
    return buf.getvalue()


def test_missing_model_file_is_refused(tmp_path):
    with pytest.raises(ModelError, match="no such model file"):
        LipModel.load(tmp_path / "nope.npz")


def test_model_id_follows_the_content(model):
    other = replace(model, audio_means=model.audio_means + 0.1)
    assert other.model_id != model.model_id
    assert replace(model).model_id == model.model_id
