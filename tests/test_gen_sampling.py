"""Non-parametric sampling: the paper's estimator, checked by brute force and on real faces."""

from __future__ import annotations

import numpy as np
import pytest

from gen_fixtures import HELD_OUT, TRAIN, rgb
from pictoon.generator import align, sampling
from pictoon.generator.landmarks import default_detector


def brute_force(q, photos, drawings, centre, k):
    """Eqs. 1-3 at one patch centre, written out: every (pair, offset) sample, the k nearest
    7 x 7 neighbourhoods, weights exp(-d), the weighted 3 x 3 drawing patch."""
    cy, cx = centre
    samples = []
    for i in range(len(photos)):
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                a = q[cy - 3:cy + 4, cx - 3:cx + 4]
                b = photos[i, cy + dy - 3:cy + dy + 4, cx + dx - 3:cx + dx + 4]
                samples.append((np.sqrt(((a - b) ** 2).sum()), i, dy, dx))
    samples.sort(key=lambda s: s[0])
    chosen = samples[:k]
    w = np.exp(-np.array([s[0] for s in chosen]))
    w /= w.sum()
    patch = np.zeros((3, 3))
    for wk, (_, i, dy, dx) in zip(w, chosen):
        patch += wk * drawings[i, cy + dy - 1:cy + dy + 2, cx + dx - 1:cx + dx + 2]
    return patch


def test_the_sampler_computes_the_papers_estimator_exactly():
    rng = np.random.default_rng(1)
    n, h, w = 8, 30, 33
    photos = rng.random((n, h, w)).astype(np.float32)
    drawings = rng.integers(0, 256, (n, h, w)).astype(np.uint8)
    q = rng.random((h, w)).astype(np.float32)
    sampler = sampling.Sampler(photos, drawings)
    assert sampler.k == round(0.25 * n * 9)  # K = 25% of the samples
    t = sampler.expected_sketch(q)
    for centre in [(7, 7), (13, 16), (19, 25), (22, 10)]:  # interior patch centres
        ref = brute_force(q, photos, drawings.astype(float) / 255, centre, sampler.k)
        cy, cx = centre
        np.testing.assert_allclose(t[cy - 1:cy + 2, cx - 1:cx + 2], ref, atol=1e-5)


def test_a_query_equal_to_a_training_photo_copies_its_drawing_when_k_is_one():
    rng = np.random.default_rng(2)
    photos = rng.random((5, 36, 36)).astype(np.float32)
    drawings = (rng.random((5, 36, 36)) > 0.8).astype(np.float32)
    params = sampling.SamplingParams(k_fraction=1 / 45)  # K = 1 of 45 samples
    t = sampling.expected_sketch(photos[3], photos, drawings, params)
    np.testing.assert_allclose(t[4:-4, 4:-4], drawings[3, 4:-4, 4:-4], atol=1 / 255)


def test_the_region_of_interest_limits_the_work_and_agrees_inside():
    rng = np.random.default_rng(4)
    photos = rng.random((6, 40, 40)).astype(np.float32)
    drawings = rng.random((6, 40, 40)).astype(np.float32)
    q = rng.random((40, 40)).astype(np.float32)
    full = sampling.expected_sketch(q, photos, drawings)
    part = sampling.expected_sketch(q, photos, drawings, roi=(9, 30, 12, 33))
    assert (part[:9] == 0).all() and (part[:, :12] == 0).all()
    np.testing.assert_allclose(part[13:27, 16:30], full[13:27, 16:30], atol=1e-6)


def test_leaving_a_pair_out_equals_training_without_it():
    rng = np.random.default_rng(5)
    photos = rng.random((6, 24, 24)).astype(np.float32)
    drawings = rng.random((6, 24, 24)).astype(np.float32)
    q = rng.random((24, 24)).astype(np.float32)
    a = sampling.Sampler(photos, drawings).without(2).expected_sketch(q)
    b = sampling.expected_sketch(q, np.delete(photos, 2, 0), np.delete(drawings, 2, 0))
    np.testing.assert_allclose(a, b, atol=1e-6)


def valley(aligned_rgb: np.ndarray) -> np.ndarray:
    """A drawing that depends on the photo: its dark thin lines (blur difference)."""
    import cv2
    g = sampling.to_gray(aligned_rgb).astype(np.float32) / 255
    return np.clip((cv2.GaussianBlur(g, (0, 0), 4) - cv2.GaussianBlur(g, (0, 0), 1.5)) * 12, 0, 1)


def test_on_real_faces_the_expected_sketch_follows_the_new_photo():
    """Drawings made from each photo's own dark lines: T' of an unseen face must resemble
    that face's lines much more than the average drawing does, and more than T' does when
    the training drawings are shuffled among the photos."""
    det = default_detector()
    names = TRAIN[:16]
    faces = {n: det.find(rgb(n)).points for n in names + HELD_OUT[:3]}
    aligner = align.Aligner(align.mean_shape(np.stack([faces[n] for n in names])))
    aligned = {n: aligner.to_aligned(rgb(n), faces[n]) for n in faces}
    photos = np.stack([sampling.normalise(sampling.to_gray(aligned[n])) for n in names])
    drawings = np.stack([valley(aligned[n]) for n in names])
    roi = align.face_box(aligner.mean)
    sampler = sampling.Sampler(photos, drawings, roi=roi)
    shuffled = sampling.Sampler(photos, np.roll(drawings, 1, axis=0), roi=roi)
    y0, y1, x0, x1 = roi
    corr = lambda a, b: np.corrcoef(a[y0:y1, x0:x1].ravel(), b[y0:y1, x0:x1].ravel())[0, 1]  # noqa: E731
    for n in HELD_OUT[:3]:
        truth = valley(aligned[n])
        t = sampler.expected_sketch(sampling.normalise(sampling.to_gray(aligned[n])))
        assert t.min() >= 0 and t.max() <= 1
        assert corr(t, truth) > corr(drawings.mean(axis=0), truth) + 0.15, n
        t_bad = shuffled.expected_sketch(sampling.normalise(sampling.to_gray(aligned[n])))
        assert corr(t, truth) > corr(t_bad, truth) + 0.1, n


def test_normalise_removes_exposure():
    g = rgb(HELD_OUT[0]).mean(axis=2)
    a = sampling.normalise(g.astype(np.uint8))
    b = sampling.normalise(np.clip(g * 0.6 + 40, 0, 255).astype(np.uint8))
    assert np.abs(a - b).mean() < 0.1 * a.std()  # the same picture, exposure aside
    assert a.mean() == pytest.approx(0.5, abs=0.02)


def test_mismatched_inputs_are_refused():
    with pytest.raises(ValueError):
        sampling.Sampler(np.zeros((3, 10, 10)), np.zeros((3, 10, 11)))
    s = sampling.Sampler(np.zeros((3, 12, 12)), np.zeros((3, 12, 12)))
    with pytest.raises(ValueError):
        s.expected_sketch(np.zeros((10, 10)))
